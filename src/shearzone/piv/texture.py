"""Texture of the rings: the band of angular wavenumbers used, and which rings can be measured.

A ring is measured only when it holds texture: enough angular modes in the band, texture not
far below the median ring's (flat, blank or saturated) and a contrast above the camera's fixed
pattern (PRNU and noise, whose zero-shift peak would read as omega = 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._params import PivParams
from .accumulate import RingAccumulator
from .polar import RingGrid

__all__ = ["RingTexture", "band_weights", "ring_texture"]


def band_weights(nk: int, r_mm: float, mm_per_px: float, p: PivParams) -> np.ndarray:
    """1 on the angular wavenumbers of the band used at radius `r_mm`, else 0."""
    k = np.arange(nk)
    k_lo = max(1, math.ceil(2 * np.pi * r_mm / p.max_wavelength_mm))
    k_hi = 2 * np.pi * (r_mm / mm_per_px) / p.min_wavelength_px
    return ((k >= k_lo) & (k <= k_hi)).astype(float)


@dataclass(frozen=True)
class RingTexture:
    """What each ring's mean power spectrum says about its texture.

    Attributes
    ----------
    weights : list of ndarray
        Band weights per ring (:func:`band_weights`).
    texture : ndarray
        Band variance of the texture per sample (counts^2).
    contrast : ndarray
        Band-passed RMS over the mean intensity of the ring (1).
    floor_gain : ndarray
        RMS transfer of the prefilter over the band (1): the contrast floor is lowered by it.
    measurable : ndarray of bool
        The ring holds enough texture to be measured.
    low_contrast : ndarray of bool
        The ring's contrast is under the floor (``min_contrast`` times `floor_gain`): one of the
        reasons a ring is not measurable, the one a run warns about.
    """

    weights: list[np.ndarray]
    texture: np.ndarray
    contrast: np.ndarray
    floor_gain: np.ndarray
    measurable: np.ndarray
    low_contrast: np.ndarray


def ring_texture(acc: RingAccumulator, p: PivParams) -> RingTexture:
    """Band weights, texture and contrast of every ring, and which rings can be measured."""
    g: RingGrid = acc.grid
    n = g.n_rings
    rc = g.centers_mm
    weights = []
    texture = np.zeros(n)
    contrast = np.zeros(n)
    floor_gain = np.ones(n)
    for i in range(n):
        o0, o1 = int(g.ring_offset[i]), int(g.ring_offset[i + 1])
        w = band_weights(o1 - o0, rc[i], g.mm_per_px, p)
        weights.append(w)
        norm = g.n_rows[i] * g.n_theta[i] ** 2
        texture[i] = 2 * float(np.dot(w, acc.power[o0:o1])) / norm
        mean_sq = float(acc.power[o0]) / norm  # k = 0: the squared mean (plus its variance)
        contrast[i] = math.sqrt(texture[i] / mean_sq) if mean_sq > 0 else 0.0
        # the prefilter lowers grains and camera pattern alike: so does the floor (RMS of the
        # Gaussian's transfer over the band, at this ring's angular wavenumbers)
        sig = g.prefilter_sigma_px
        if sig > 0 and w.sum() > 0:
            k_px = np.arange(o1 - o0)[w > 0] / max(rc[i] / g.mm_per_px, 1e-9)
            floor_gain[i] = math.sqrt(float(np.mean(np.exp(-((sig * k_px) ** 2)))))
    tex_ref = float(np.median(texture[g.inside])) if g.inside.any() else 0.0
    low_contrast = contrast < p.min_contrast * floor_gain  # the camera's pattern, not grains
    measurable = np.zeros(n, dtype=bool)
    for i in range(n):
        measurable[i] = bool(
            g.inside[i]
            and weights[i].sum() >= p.min_band_modes  # enough angular modes: unambiguous peak
            and texture[i] >= (p.min_texture_fraction**2) * tex_ref  # not flat or saturated
            and not low_contrast[i]  # grains, not the camera
        )
    return RingTexture(weights, texture, contrast, floor_gain, measurable, low_contrast)

"""Averaging omega(r) over the rings one grain spans: the chord error of grains wider than a ring.

A grain's texture (its shading, lit by a lab-fixed lamp) translates with its centre instead of
turning, so a ring at radius r that cuts a grain centred at ``r_g`` reads it turning at about
``omega(r_g) r_g / r``: the rings inside the grain's centre read high, those outside read low,
a sawtooth about a grain wide (``PivParams.texture_chord_error``). The grains keep their radius
through a run, so this error is frozen; more frames do not reduce it. Averaging the ring
estimates over a kernel with the chord weight of one grain (``sqrt(1 - (2 x / d)**2)`` at
radial offset x, d the diameter the measured texture scale implies) weights each grain's
high and low rings as the grain itself weights its rows, so the first-order error cancels.

The cost is resolution: the averaged omega is omega over about a grain (it is no finer than
that anyway: each ring already sees the grains that overlap it). The kernel's own bias on a
curved profile, ``b sum(K x) + c sum(K x**2)`` (b the slope and c half the curvature of omega,
from the local parabola of :func:`shearzone.piv.uncertainty._parabola` over +-d), is
subtracted; the grains' own average over their chords (``curvature_error``) is left as it was.
The kernel is the identity when ``d <= 2 w`` (w the ring width: the neighbours at +-w then get
weight 0), so footage with grains up to two rings wide is not changed.

Errors: the block error of the average is the kernel applied to the rings' block errors as if
fully correlated; the grain-sampling and curvature terms are those of the averaged profile; the
chord term (:func:`~shearzone.piv.uncertainty.chord_texture_error`) is kept as it is for one
ring. On the development footage (500 px, seeds 91-92) the residual frozen error in the rigid
region fell well below that term on ``shearzone.data_synthetic`` but only to about it on
``tests/independent_footage.py`` with 14 px grains, so no reduction of it is claimed. omega0
(:mod:`shearzone.piv.omega0`) is measured from the rings before the average, whose errors its
non-rigid correction treats as independent.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .uncertainty import _parabola

__all__ = ["GrainAverage", "grain_average", "grain_kernel"]


def grain_kernel(r_mm: np.ndarray, valid: np.ndarray, grain_diameter_mm: float) -> np.ndarray:
    """The chord-weight averaging kernel over the valid rings, rows normalized (1).

    Near the first and last valid rings the kernel is narrowed to stay symmetric (full width
    ``2 x + w`` at a distance x from the end ring, w the ring spacing), so the end rings are
    not averaged one-sidedly (which a curved or sloped profile would bias).

    Parameters
    ----------
    r_mm : ndarray, shape (n,)
        Ring centre radii (mm), equally spaced.
    valid : ndarray, shape (n,)
        1 where the ring is measured; only those enter (and get) an average.
    grain_diameter_mm : float
        The kernel's full width d (mm).

    Returns
    -------
    ndarray, shape (n, n)
        ``K[i, j]``: weight of ring j in the average at ring i; rows of rings not valid are 0.
    """
    r = np.asarray(r_mm, dtype=float)
    ok = np.asarray(valid) == 1
    width = np.full(len(r), float(grain_diameter_mm))
    if ok.any() and len(r) > 1:
        w = float(np.median(np.diff(r)))
        lo, hi = r[ok].min(), r[ok].max()
        width = np.minimum(width, np.minimum(2 * (r - lo) + w, 2 * (hi - r) + w))
    x = r[None, :] - r[:, None]
    k = np.sqrt(np.clip(1.0 - (2.0 * x / width[:, None]) ** 2, 0.0, None))
    k = k * ok[None, :] * ok[:, None]
    s = k.sum(axis=1, keepdims=True)
    return np.divide(k, s, out=np.zeros_like(k), where=s > 0)


@dataclass(frozen=True)
class GrainAverage:
    """omega averaged over a grain, with what its errors need.

    Attributes
    ----------
    omega : ndarray
        Averaged angular velocity, the kernel's curvature bias removed (unit of the input).
    err_blocks : ndarray
        Block-scatter error of the average: the kernel applied to the rings' block errors, as if
        fully correlated (neighbouring rings narrower than a grain see the same grains; an upper
        bound).
    noise_gain : ndarray
        ``sqrt(sum_j K[i, j]**2)`` (1): the factor by which an error independent from ring to
        ring would shrink (1 where the kernel is the identity).
    kernel_mm : float
        The kernel's full width d (mm); 0 when it is the identity.
    """

    omega: np.ndarray
    err_blocks: np.ndarray
    noise_gain: np.ndarray
    kernel_mm: float


def grain_average(
    edges_mm: np.ndarray,
    omega: np.ndarray,
    err_blocks: np.ndarray,
    valid: np.ndarray,
    *,
    grain_diameter_mm: float,
) -> GrainAverage:
    """Average `omega` over the rings a grain of `grain_diameter_mm` spans (module notes).

    Parameters
    ----------
    edges_mm : ndarray, shape (n + 1,)
        Ring edges (mm).
    omega, err_blocks : ndarray, shape (n,)
        Angular velocity per ring (NaN where not valid) and its block error (same unit).
    valid : ndarray, shape (n,)
        1 where measured.
    grain_diameter_mm : float
        Grain diameter d (mm) implied by the measured texture scale.

    Returns
    -------
    GrainAverage
    """
    edges = np.asarray(edges_mm, dtype=float)
    r = 0.5 * (edges[:-1] + edges[1:])
    ok = np.asarray(valid) == 1
    omega = np.asarray(omega, dtype=float)
    err_blocks = np.asarray(err_blocks, dtype=float)
    d = float(grain_diameter_mm)
    k = grain_kernel(r, ok, d)
    off = (k - np.diag(k.diagonal())).sum(axis=1)
    if ok.sum() < 3 or not np.any(off > 0):
        return GrainAverage(omega.copy(), err_blocks.copy(), np.ones(len(r)), 0.0)
    y = np.where(ok, omega, 0.0)
    avg = k @ y
    x = r[None, :] - r[:, None]
    m1 = (k * x).sum(axis=1)
    m2 = (k * x * x).sum(axis=1)
    slope, half_curv = _parabola(edges, np.where(ok, avg, np.nan), ok, d)
    out = np.where(ok, avg - slope * m1 - half_curv * m2, np.nan)
    eb = np.where(ok, k @ np.where(ok, err_blocks, 0.0), err_blocks)
    gain = np.where(ok, np.sqrt((k * k).sum(axis=1)), 1.0)
    return GrainAverage(out, eb, gain, d)

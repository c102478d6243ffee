"""The texture's spatial power spectrum, measured on a frame, and the prefilter it calls for.

The rings are sampled from each frame by bilinear interpolation on a polar grid whose samples
fall at every sub-pixel position. Texture at wavelengths under about 4 px (spatial frequency
above 1/4 cycle/px) is where bilinear interpolation departs from the image it samples: its
transfer falls off, and the error it makes is locked to the pixel grid, so a pattern that turns
with the texture is read with a bias that is the same in every block of pairs (invisible to the
block scatter). Such content is also beyond the band used in the correlation (wavelengths of
``PivParams.min_wavelength_px`` = 5 px and longer), so removing it costs no signal: a Gaussian
prefilter is applied when the measured fraction of the texture's power there is high.

The nominal grain size does not say how much there is: smooth spheres of 10 px have little,
a sharp real photograph with 10 px grains has plenty (issue 9: gravel read 1-2 % low near the
axis on a smooth bottom with no prefilter; the prefilter chosen here fixes it,
``tests/test_piv_photos.py``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["TextureSpectrum", "measure_texture_spectrum", "prefilter_from_spectrum"]

#: Spatial frequency (cycles/px) above which bilinear sampling misreads the texture (4 px).
HIGH_FREQUENCY = 0.25
#: Grain diameter per texture scale (1) on round grains: measured 2.3-2.5 on smooth spheres of
#: ``shearzone.data_synthetic`` and of ``tests/independent_footage.py`` (5-20 px); the gravel
#: photograph's scale (5.4 px) gives 13 px for grains of 8-14 px.
GRAIN_PER_SCALE = 2.4
#: Largest square analysed (px); the central part about the axis, where the rings are.
MAX_WINDOW_PX = 384
#: Prefilter sigmas tried, smallest first (px). Below 0.6 px a Gaussian hardly touches the
#: 2-4 px wavelengths; above 0.9 px it takes the signal of fine grains, whose texture lies at the
#: band's short end (measured with 1.0 px instead of 0.9 on 4 px grains, ``bench_piv`` quick:
#: smooth bottom RMS 7.7e-4 against 7.1e-4, omega0 +3.0 % against -0.4 %).
SIGMAS_PX = (0.0, 0.6, 0.7, 0.8, 0.9)


@dataclass(frozen=True)
class TextureSpectrum:
    """What the power spectrum of a frame's texture says about its scale and sharpness.

    Attributes
    ----------
    scale_px : float
        Texture scale (px): twice the half-width at half maximum of the radially averaged
        autocorrelation of the band-passed texture (about the grain diameter for round grains).
    high_frequency_fraction : float
        Fraction (0..1) of the texture's power at spatial frequencies from `HIGH_FREQUENCY` to the
        Nyquist limit (wavelengths 2-4 px), among all from `low_frequency` up.
    low_frequency : float
        Lowest spatial frequency counted as texture (cycles/px); slower variation is lighting.
    frequency : ndarray
        Radial frequency bins (cycles/px), for the record.
    power : ndarray
        Radially averaged power in those bins (counts^2 per bin, arbitrary scale).
    """

    scale_px: float
    high_frequency_fraction: float
    low_frequency: float
    frequency: np.ndarray
    power: np.ndarray

    @property
    def grain_px(self) -> float:
        """The diameter (px) of round grains with this texture scale (`GRAIN_PER_SCALE`)."""
        return GRAIN_PER_SCALE * self.scale_px

    def high_frequency_fraction_after(self, sigma_px: float) -> float:
        """The high-frequency fraction after a Gaussian prefilter of `sigma_px` (px)."""
        f = self.frequency
        g = np.exp(-((2 * math.pi * sigma_px * f) ** 2))  # the Gaussian's transfer, squared
        band = f >= self.low_frequency
        tot = float(np.sum(self.power[band] * g[band]))
        hi = float(np.sum(self.power[f >= HIGH_FREQUENCY] * g[f >= HIGH_FREQUENCY]))
        return hi / tot if tot > 0 else 0.0


def measure_texture_spectrum(
    image: np.ndarray,
    center_px: tuple[float, float],
    *,
    radius_px: float,
    low_frequency: float = 1.0 / 60.0,
) -> TextureSpectrum:
    """Measure the texture's power spectrum on the part of `image` about the axis.

    Parameters
    ----------
    image : ndarray, shape (H, W) or (n, H, W)
        A grey frame, or several (their spectra are averaged).
    center_px : (float, float)
        Axis (x = column, y = row), pixel-centre coordinates (px).
    radius_px : float
        Radius of the surface (px): the square analysed stays inside it and inside the frame.
    low_frequency : float
        Lowest spatial frequency counted as texture (cycles/px).

    Returns
    -------
    TextureSpectrum

    Raises
    ------
    ValueError
        When the square about the axis is smaller than 32 px.
    """
    stack = np.asarray(image, dtype=np.float64)
    if stack.ndim == 2:
        stack = stack[None]
    _, h, w = stack.shape
    cx, cy = float(center_px[0]), float(center_px[1])
    half = min(
        MAX_WINDOW_PX // 2,
        int(radius_px / math.sqrt(2)),
        int(cx),
        int(cy),
        int(w - 1 - cx),
        int(h - 1 - cy),
    )
    if half < 16:
        raise ValueError(
            f"the square about the axis ({cx:.1f}, {cy:.1f}) inside the frame and the surface is "
            f"{2 * max(half, 0)} px wide; at least 32 px are needed to measure the texture"
        )
    n = 2 * half
    x0, y0 = round(cx) - half, round(cy) - half
    win = np.hanning(n)
    win2 = np.outer(win, win)
    fy = np.fft.fftfreq(n)[:, None]
    fx = np.fft.fftfreq(n)[None, :]
    fr = np.hypot(fx, fy)
    pw = np.zeros((n, n))
    for img in stack:
        crop = img[y0 : y0 + n, x0 : x0 + n]
        crop = (crop - crop.mean()) * win2
        pw += np.abs(np.fft.fft2(crop)) ** 2
    lo = max(low_frequency, 2.0 / n)
    # radial bins of width 1/n up to the Nyquist circle (the corners beyond are left out)
    nb = n // 2
    idx = np.floor(fr * n).astype(int)
    inside = idx < nb
    power = np.bincount(idx[inside], weights=pw[inside], minlength=nb)
    freq = (np.arange(nb) + 0.5) / n
    band = freq >= lo
    tot = float(power[band].sum())
    hi = float(power[freq >= HIGH_FREQUENCY].sum())
    # autocorrelation of the band-passed texture: inverse transform of the band's power
    pw_band = np.where((fr >= lo) & (fr < 0.5), pw, 0.0)
    ac = np.real(np.fft.ifft2(pw_band))
    ac = np.fft.fftshift(ac) / max(ac[0, 0], 1e-300)
    yy, xx = np.mgrid[0:n, 0:n] - half
    rr = np.hypot(xx, yy)
    ridx = np.rint(rr).astype(int)  # bins centred on whole radii 0, 1, 2, ... px
    m = ridx < half
    prof = np.bincount(ridx[m], weights=ac[m], minlength=half) / np.maximum(
        np.bincount(ridx[m], minlength=half), 1
    )
    below = np.nonzero(prof < 0.5)[0]
    if len(below) == 0:
        hwhm = float(half)
    else:
        j = int(below[0])
        # linear interpolation between the bins j - 1 and j about 0.5 (bin centres 0, 1, ...)
        a, b = prof[j - 1], prof[j]
        hwhm = (j - 1) + (a - 0.5) / (a - b) if a != b else float(j)
    return TextureSpectrum(
        scale_px=2.0 * hwhm,
        high_frequency_fraction=hi / tot if tot > 0 else 0.0,
        low_frequency=lo,
        frequency=freq,
        power=power,
    )


def prefilter_from_spectrum(spec: TextureSpectrum, max_fraction: float) -> float:
    """The smallest prefilter sigma (px) of `SIGMAS_PX` that leaves at most `max_fraction` of
    the texture's power at wavelengths under 4 px (the largest tried when none does)."""
    for s in SIGMAS_PX:
        if spec.high_frequency_fraction_after(s) <= max_fraction:
            return float(s)
    return float(SIGMAS_PX[-1])


def texture_spectrum_or_none(
    image: np.ndarray, center_px: tuple[float, float], radius_px: float
) -> TextureSpectrum | None:
    """:func:`measure_texture_spectrum`, or None when the frame holds no square about the axis
    large enough to measure it (the prefilter then falls back on the nominal grain size)."""
    try:
        return measure_texture_spectrum(image, center_px, radius_px=radius_px)
    except ValueError:
        return None

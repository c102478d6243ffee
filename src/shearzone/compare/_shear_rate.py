"""The shear-rate estimator on cleaned rings: shear rate -> first window -> moment window -> peak.

R_s is the radius of the maximum of the shear rate s = -d(omega/Omega)/dr, delta = sqrt(2 Var[s])
its width, the variance taken over a window iterated to a fixed point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.signal import savgol_filter


@dataclass(frozen=True)
class ShearRateZone:
    """Shear-zone centre and width from the shear rate s = -d(omega/Omega)/dr.

    Attributes
    ----------
    R_s_mm : float
        Radius of the shear-rate maximum (mm), after smoothing over two standard deviations
        of the zone; NaN when the profile shows no zone.
    delta_mm : float
        sqrt(2 * variance) of s about R_s within the window (mm); NaN when undefined.
    window_mm : tuple of float
        The radial window over which the variance was taken (mm).
    R_s_err_mm, delta_err_mm : float
        One-sigma errors from resampling (mm); NaN when no ring errors were given.
    note : str
        Why R_s and delta are NaN; empty when they are not.
    """

    R_s_mm: float
    delta_mm: float
    window_mm: tuple[float, float]
    R_s_err_mm: float = math.nan
    delta_err_mm: float = math.nan
    note: str = ""


@dataclass(frozen=True, eq=False)
class _ShearRate:
    """The shear rate s = -d(omega/Omega)/dr on a uniform grid of spacing `dr` (mm)."""

    r_mm: np.ndarray  # midpoints of the grid (mm)
    s: np.ndarray  # mean shear rate over each spacing (1/mm)
    dr: float


@dataclass(frozen=True)
class _Window:
    """The fixed point of the moment window: mean and standard deviation of s within lo..hi."""

    centre_mm: float
    sigma_mm: float
    lo_mm: float
    hi_mm: float


def _shear_rate(r: np.ndarray, w: np.ndarray, smooth_mm: float) -> _ShearRate | None:
    """The smoothed profile's shear rate, or None when the profile does not decrease anywhere."""
    # Resample on a uniform grid at the median spacing so the filter and gradient are well posed.
    dr = float(np.median(np.diff(r)))
    if not dr > 0:
        return None
    grid = np.arange(r[0], r[-1] + 0.5 * dr, dr)
    wg = np.interp(grid, r, w)
    n_win = round(smooth_mm / dr) | 1
    if n_win >= 5 and n_win < grid.size:
        # A quadratic Savitzky-Golay kernel has zero first and second moments: it smooths
        # without changing the centre or the variance of the shear-rate peak.
        wg = savgol_filter(wg, n_win, 2, mode="interp")
    # Differences between neighbours sit at the midpoints and are the exact mean of s over one
    # spacing: the variance they show is Var[s] + dr^2/12, corrected in the caller.
    s = -np.diff(wg) / dr
    drop = float(np.nanmax(wg) - np.nanmin(wg))
    if not drop > 0 or not np.nanmax(s) > 0:
        return None
    return _ShearRate(0.5 * (grid[1:] + grid[:-1]), s, dr)


def _first_window(rate: _ShearRate) -> _Window | None:
    """Where the zone is and its half-maximum width: the start of the moment iteration.

    The zone is at the maximum of s smoothed over about 6 mm: the raw maximum can be a single
    noisy ring (on a 3 %-amplitude profile, rings near the axis with errors of 2-3 % of the
    amplitude make spikes as tall as the zone's peak). The width is the contiguous run of the
    smoothed s above half its peak: any point above half anywhere (one noisy ring far off)
    would make the window span the whole profile and let signed tail noise drive the variance
    negative.
    """
    s, dr, grid = rate.s, rate.dr, rate.r_mm
    n0 = max(round(6.0 / dr) | 1, 5)
    s0 = savgol_filter(s, n0, 2, mode="interp") if n0 < s.size else s
    k = int(np.argmax(s0))
    if not s[k] > 0:
        return None
    half = s0 >= 0.5 * s0[k]
    a = k
    while a > 0 and half[a - 1]:
        a -= 1
    b = k
    while b < s0.size - 1 and half[b + 1]:
        b += 1
    sigma = max(0.5 * (grid[b] - grid[a] + dr) / 1.1774, dr)
    return _Window(float(grid[k]), sigma, grid[0], grid[-1])


def _moment_window(rate: _ShearRate, start: _Window, window_sigmas: float) -> _Window | None:
    """Iterate the mean and deviation of s over centre +- `window_sigmas` sigma to a fixed point.

    The moments use the signed shear rate: clipping noise at zero would add only positive
    weight in the tails and inflate the variance (+6 % in delta at noise 0.0015 on 0.5 mm
    rings). None when the weight or the variance in the window is not positive.
    """
    grid = rate.r_mm
    centre, sigma, lo, hi = start.centre_mm, start.sigma_mm, start.lo_mm, start.hi_mm
    for _ in range(50):
        lo = max(centre - window_sigmas * sigma, grid[0])
        hi = min(centre + window_sigmas * sigma, grid[-1])
        m = (grid >= lo) & (grid <= hi)
        wts = rate.s[m]
        total = wts.sum()
        if not total > 0:
            return None
        centre = float(np.sum(wts * grid[m]) / total)
        var_w = float(np.sum(wts * (grid[m] - centre) ** 2) / total)
        if not var_w > 0:
            return None
        new = math.sqrt(var_w)
        converged = abs(new - sigma) < 1e-9 * sigma
        sigma = new
        if converged:
            break
    return _Window(centre, sigma, float(lo), float(hi))


#: Largest bias of delta (relative) that the clipping of the moment window by an end of the
#: profile may make, for a Gaussian zone, before the estimate is NaN (the window's own
#: truncation at 4 sigma makes 0.13 %).
MAX_CLIPPING_BIAS = 0.01


def _clipping_bias(window: _Window, window_sigmas: float, ends: tuple[float, float]) -> float:
    """How much lower (relative) the ends of the profile make a Gaussian zone's width than the
    nominal window does: 0 where centre +- k sigma lies within `ends` (mm).

    With a = max(-k, (ends[0] - centre) / sigma) and b = min(k, (ends[1] - centre) / sigma),
    one minus the ratio of the standard deviations of a standard normal truncated to [a, b]
    and to [-k, k].
    """
    k = window_sigmas
    a = max(-k, (ends[0] - window.centre_mm) / window.sigma_mm)
    b = min(k, (ends[1] - window.centre_mm) / window.sigma_mm)
    if a <= -k and b >= k:
        return 0.0
    return max(0.0, 1.0 - math.sqrt(_truncated_variance(a, b) / _truncated_variance(-k, k)))


def _truncated_variance(a: float, b: float) -> float:
    """Variance of a standard normal truncated to [a, b]."""

    def pdf(x: float) -> float:
        return math.exp(-0.5 * x * x) / math.sqrt(2.0 * math.pi)

    mass = 0.5 * (math.erf(b / math.sqrt(2.0)) - math.erf(a / math.sqrt(2.0)))
    if not mass > 0:
        return 0.0
    mean = (pdf(a) - pdf(b)) / mass
    return max(0.0, 1.0 + (a * pdf(a) - b * pdf(b)) / mass - mean * mean)


def _peak_radius(rate: _ShearRate, sigma_mm: float) -> float:
    """The radius of the maximum of s (mm), smoothed over two sigma, refined by a parabola.

    A quartic Savitzky-Golay kernel over 2 sigma, then a parabola through three points. A
    trade-off, measured on 0.5 mm rings: one point's argmax follows the noise (0.7 mm spread at
    noise 0.0015; the kernel: 0.3 mm); a wider or lower-degree kernel is pulled toward the long
    tail of a skewed zone (3 mm inner, 9 mm outer: quartic over 2 sigma +0.6 mm, quadratic
    +1.3 mm, parabola fit over +-sigma +2).
    """
    s, dr = rate.s, rate.dr
    n_pk = max(round(2.0 * sigma_mm / dr) | 1, 7)
    sm = savgol_filter(s, n_pk, 4, mode="interp") if n_pk < s.size else s
    j = int(np.argmax(sm))
    peak = float(rate.r_mm[j])
    if 0 < j < sm.size - 1:
        a, b, c = sm[j - 1], sm[j], sm[j + 1]
        den = a - 2 * b + c
        if den < 0:
            peak += 0.5 * dr * (a - c) / den
    return peak


def estimate_zone(
    r: np.ndarray, w: np.ndarray, *, smooth_mm: float, window_sigmas: float, min_points: int
) -> ShearRateZone:
    """The shear-rate estimate on cleaned, sorted rings: shear rate, window, moments, peak."""

    def nan(note: str) -> ShearRateZone:
        return ShearRateZone(math.nan, math.nan, (math.nan, math.nan), note=note)

    if r.size < min_points:
        return nan(f"{r.size} usable rings, fewer than {min_points}")
    rate = _shear_rate(r, w, smooth_mm)
    if rate is None:
        return nan("the profile does not decrease: no shear zone (no flow, or a closed band)")
    start = _first_window(rate)
    if start is None:
        return nan("the smoothed shear rate has no positive peak: no shear zone")
    window = _moment_window(rate, start, window_sigmas)
    if window is None:
        return nan("the shear rate has no positive weight or variance about its peak")
    ends = (float(rate.r_mm[0]), float(rate.r_mm[-1]))
    cut = _clipping_bias(window, window_sigmas, ends)
    if cut > MAX_CLIPPING_BIAS:
        c, k = window.centre_mm, window_sigmas
        end = ends[0] if c - k * window.sigma_mm < ends[0] else ends[1]
        return nan(
            f"the shear zone reaches the end of the profile at {end:.1f} mm: its window "
            f"(R_s +- {k:g} sigma) is cut there, which alone makes delta {100 * cut:.0f} % "
            "low; the error-function fit sees the whole zone"
        )
    var = window.sigma_mm**2 - rate.dr**2 / 12.0
    if not var > 0:
        return nan("the shear zone is narrower than the ring spacing")
    peak = _peak_radius(rate, window.sigma_mm)
    return ShearRateZone(peak, math.sqrt(2.0 * var), (window.lo_mm, window.hi_mm))

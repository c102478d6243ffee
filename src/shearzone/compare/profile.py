"""Shear-zone centre and width from a surface profile omega(r)/Omega.

Two independent estimators, as in the paper:

* **shear rate** (the paper's primary one): the shear rate s(r) = -d(omega/Omega)/dr; R_s is the
  radius of its maximum and delta = sqrt(2 Var[s]) its width. For the error-function profile
  omega/Omega = A/2 (1 - erf((r - R_s)/delta)), s is a Gaussian of standard deviation delta/sqrt(2),
  so both estimators give the same (R_s, delta) there; for an asymmetric zone they differ, and the
  shear-rate one is the definition.
* **error-function fit**: least squares of A/2 (1 - erf((r - R_s)/delta)) with A, R_s, delta free.

Both work on the amplitude-free shape: a smooth-bottom profile with A = 0.03 gives the same R_s and
delta as a rough-bottom one with A = 1.

This module chooses the rings and holds the public functions; the shear-rate estimator's steps
are in ``_shear_rate`` and the resampling behind its errors in ``_resample``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy.optimize import curve_fit
from scipy.special import erf

from shearzone.errors import InputError

from ._resample import band_end_deviations, resampled, smoothed
from ._shear_rate import ShearRateZone, estimate_zone

__all__ = [
    "ErfFit",
    "ErrorStructure",
    "ShearRateZone",
    "band_end_deviations",
    "erf_profile",
    "fit_erf",
    "shear_rate_zone",
]

#: How the errors of a profile's rings are correlated (see :func:`shear_rate_zone`).
ErrorStructure = Literal["independent", "band_ends"]


def erf_profile(r_mm: np.ndarray, R_s_mm: float, delta_mm: float, amplitude: float) -> np.ndarray:
    """The paper's surface profile A/2 (1 - erf((r - R_s)/delta)) (dimensionless)."""
    return 0.5 * amplitude * (1.0 - erf((np.asarray(r_mm, float) - R_s_mm) / delta_mm))


@dataclass(frozen=True)
class ErfFit:
    """Least-squares error-function fit of a surface profile.

    Attributes
    ----------
    R_s_mm, delta_mm : float
        Centre and width (mm); NaN when the fit failed.
    amplitude : float
        A, the omega/Omega of the inner region (1).
    R_s_err_mm, delta_err_mm, amplitude_err : float
        One-sigma parameter errors from the fit covariance (scaled by the residual when no
        errors were given).
    residual_rms : float
        RMS of (data - fit) over the points used (1).
    """

    R_s_mm: float
    delta_mm: float
    amplitude: float
    R_s_err_mm: float
    delta_err_mm: float
    amplitude_err: float
    residual_rms: float


def _clean(
    r_mm: np.ndarray, omega_norm: np.ndarray, valid: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray]:
    r = np.asarray(r_mm, float)
    w = np.asarray(omega_norm, float)
    if r.shape != w.shape or r.ndim != 1:
        raise InputError(f"r and omega_norm must be 1-D of one length, got {r.shape}, {w.shape}")
    keep = np.isfinite(r) & np.isfinite(w)
    if valid is not None:
        keep &= np.asarray(valid).astype(bool)
    r, w = r[keep], w[keep]
    order = np.argsort(r)
    return r[order], w[order]


def shear_rate_zone(
    r_mm: np.ndarray,
    omega_norm: np.ndarray,
    *,
    valid: np.ndarray | None = None,
    omega_norm_err: np.ndarray | None = None,
    error_structure: ErrorStructure = "independent",
    r_range_mm: tuple[float, float] = (5.0, math.inf),
    n_resample: int = 32,
    seed: int = 0,
    smooth_mm: float = 2.0,
    window_sigmas: float = 4.0,
    min_points: int = 8,
) -> ShearRateZone:
    """Centre and width of the shear zone from the peak and variance of the shear rate.

    With `omega_norm_err` the errors of R_s and delta are the spread of the estimates over
    `n_resample` copies of the profile with Gaussian noise of that size added. The copies are
    drawn around the profile smoothed over one standard deviation of the zone (a kernel that
    keeps its first two moments), not around the noisy data: copies of the data would carry
    sqrt(2) times the stated noise and make a 3 %-amplitude smooth-bottom profile look
    unmeasurable although its estimate is right (59.7 mm for a true 60). Where the estimator
    breaks down the answer is NaN, not a number that merely looks like one, and the `note`
    says why: when more than 20 % of the copies give no zone, the spread of R_s exceeds half
    the width, or that of delta a quarter of it. Measured on the erf profile (R_s 60, delta
    8 mm) on 0.5 mm rings with independent errors: stated errors are 0.8-1.2 times the actual
    ones for noise 0.0015-0.02; at 0.02 half the profiles get NaN, at 0.05 all do.

    Parameters
    ----------
    r_mm : array (n,)
        Ring radii (mm), not necessarily uniform.
    omega_norm : array (n,)
        omega/Omega at `r_mm` (1). NaN entries and those with ``valid == 0`` are dropped.
    valid : array (n,), optional
        1 where the ring was measured.
    omega_norm_err : array (n,), optional
        One-sigma errors of `omega_norm` (1), for the error estimate. A ring whose error
        exceeds ten times the median of its ten nearest neighbours' is left out (one such ring's
        jump can exceed the whole shear-zone peak). The comparison is local because a PIV
        error grows with the shear rate: the whole zone has errors ten times the profile's
        median, and a global rule would drop exactly the zone (R_s 58.1 +- 1.7 mm for a true
        60).
    error_structure : {"independent", "band_ends"}
        How the ring errors are correlated. ``"independent"``: each ring on its own (PIV rings).
        ``"band_ends"``: the profile is the fraction of bands ending beyond each radius (a
        model profile: a band ending at radius e turns the whole surface inside e), so its
        errors are those of an empirical survival function, correlated over the whole profile;
        see :func:`band_end_deviations`. Independent copies of such a profile put shear-rate
        noise where the model has none (on the plateau inside the zone) and make every
        partial-slip model profile NaN. Measured (``bench/bench_compare_model.py``): on
        ``solve_model`` profiles (H = 20.25 mm, 20,000 bands x 4 chains, 6-8 seeds) at
        mu_rel = 0.45 (omega0 0.88) all are finite, the stated errors 0.9-1.1 (R_s) and
        0.6-0.75 (delta) times the scatter over seeds; at 0.40 (omega0 0.05) 5 in 6 to 5 in 8
        are NaN, because delta's own scatter over seeds (1.7 mm) exceeds a quarter of the
        6.6 mm width; with 80,000 bands all 4 tried are finite. On chains of bands with an
        exact truth the R_s errors are 1.5-2.5 times the scatter (conservative), delta's
        0.9-1.5 times.
    r_range_mm : (float, float)
        Rings used (mm). The default leaves out r < 5 mm, where omega0 is measured on its own
        and ring estimates are noisiest.
    n_resample : int
        Copies used for the error estimate (with `omega_norm_err`).
    seed : int
        Seed of the resampling noise.
    smooth_mm : float
        Savitzky-Golay (quadratic) window over which the profile is smoothed before it is
        differentiated (mm). About one grain: PIV rings are correlated over a grain anyway, and
        the derivative of unsmoothed data is mostly noise.
    window_sigmas : float
        The variance is taken over R_s +- `window_sigmas` standard deviations, iterated to a fixed
        point. A Gaussian truncated at 4 sigma keeps 99.7 % of its variance (delta biased by
        -0.13 %); a wider window lets far-field noise in.
    min_points : int
        Fewer usable points than this give NaN.

    Returns
    -------
    ShearRateZone
        NaN fields, with a note saying why, when the profile has no decreasing zone (e.g. all
        zero: a closed band), when the estimate is unstable (see above), or when the zone
        reaches an end of the profile (the last ring, or ``r_range_mm[0]``): there the window
        is cut, and where the cut alone would make a Gaussian zone's delta more than 1 % low
        (about 2 delta from the end) the variance is not the zone's. Before 2026-12-24 such
        zones read delta low without a word (6.08 +- 0.07 mm for a true 8 at R_s = 95 mm);
        :func:`fit_erf` fits the whole erf and reads them right.
    """
    if smooth_mm < 0 or window_sigmas <= 0:
        raise InputError("smooth_mm must be >= 0 and window_sigmas > 0")
    if error_structure not in ("independent", "band_ends"):
        raise InputError(
            f"error_structure must be 'independent' or 'band_ends', got {error_structure!r}"
        )
    kw = {"smooth_mm": smooth_mm, "window_sigmas": window_sigmas, "min_points": min_points}
    use = _rings_used(r_mm, valid, omega_norm_err, r_range_mm)
    r, w = _clean(r_mm, omega_norm, use)
    zone = estimate_zone(r, w, **kw)
    if omega_norm_err is None or n_resample < 2 or not math.isfinite(zone.R_s_mm):
        return zone
    e = _clean_like(r_mm, omega_norm, use, omega_norm_err)
    centre = smoothed(r, w, zone.delta_mm / math.sqrt(2.0))
    rng = np.random.default_rng(seed)
    if error_structure == "independent":
        noise = (rng.normal(0.0, 1.0, w.size) * e for _ in range(n_resample))
    else:
        noise = iter(band_end_deviations(w, e, n_resample, rng))
    est = np.array(
        [(z.R_s_mm, z.delta_mm) for z in (estimate_zone(r, centre + n, **kw) for n in noise)]
    )
    hint = ""
    if error_structure == "band_ends":
        hint = "; a model's spread falls as 1/sqrt(bands): solve it with more --bands"
    return resampled(zone, est, hint)


def _rings_used(
    r_mm: np.ndarray,
    valid: np.ndarray | None,
    omega_norm_err: np.ndarray | None,
    r_range_mm: tuple[float, float],
) -> np.ndarray:
    """Rings inside `r_range_mm`, measured, with a finite error that is not an outlier."""
    rr = np.asarray(r_mm, float)
    use = (rr >= r_range_mm[0]) & (rr <= r_range_mm[1])
    if valid is not None:
        use &= np.asarray(valid).astype(bool)
    if omega_norm_err is not None:
        err_all = np.asarray(omega_norm_err, float)
        use &= np.isfinite(err_all)
        use &= ~_error_outliers(rr, err_all, use)
    return use


def _error_outliers(r_mm: np.ndarray, err: np.ndarray, use: np.ndarray) -> np.ndarray:
    """Rings whose error exceeds 10x the median of the (up to) 10 nearest used rings' errors.

    Errors of exactly 0 (a model where every band agrees) are never outliers and do not count
    as neighbours.
    """
    idx = np.nonzero(use & (err > 0))[0]
    out = np.zeros(err.shape, bool)
    if idx.size < 3:
        return out
    order = idx[np.argsort(r_mm[idx])]
    e = err[order]
    for j, i in enumerate(order):
        lo, hi = max(0, j - 5), min(e.size, j + 6)
        neigh = np.delete(e[lo:hi], j - lo)
        out[i] = e[j] > 10.0 * np.median(neigh)
    return out


def _clean_like(
    r_mm: np.ndarray, omega_norm: np.ndarray, valid: np.ndarray | None, other: np.ndarray
) -> np.ndarray:
    """`other` with the rows :func:`_clean` keeps, in its order."""
    r = np.asarray(r_mm, float)
    w = np.asarray(omega_norm, float)
    keep = np.isfinite(r) & np.isfinite(w)
    if valid is not None:
        keep &= np.asarray(valid).astype(bool)
    o = np.asarray(other, float)[keep]
    return o[np.argsort(r[keep])]


def fit_erf(
    r_mm: np.ndarray,
    omega_norm: np.ndarray,
    *,
    omega_norm_err: np.ndarray | None = None,
    valid: np.ndarray | None = None,
    r_range_mm: tuple[float, float] | None = None,
) -> ErfFit:
    """Fit A/2 (1 - erf((r - R_s)/delta)) to a surface profile by least squares.

    Parameters
    ----------
    r_mm, omega_norm : array (n,)
        Radii (mm) and omega/Omega (1).
    omega_norm_err : array (n,), optional
        One-sigma errors of `omega_norm`; used as weights (absolute sigma) when given.
    valid : array (n,), optional
        1 where the ring was measured.
    r_range_mm : (float, float), optional
        Only points with r in this range are fitted.

    Returns
    -------
    ErfFit
        NaN fields when the fit does not converge or the profile has no zone.
    """
    r, w = _clean(r_mm, omega_norm, valid)
    sig = None
    if omega_norm_err is not None:
        e = _clean_like(r_mm, omega_norm, valid, omega_norm_err)
        sig = np.where(np.isfinite(e) & (e > 0), e, np.nan)
    if r_range_mm is not None:
        m = (r >= r_range_mm[0]) & (r <= r_range_mm[1])
        r, w = r[m], w[m]
        sig = sig[m] if sig is not None else None
    if sig is not None:
        ok = np.isfinite(sig)
        r, w, sig = r[ok], w[ok], sig[ok]
    nan = ErfFit(*([math.nan] * 7))
    if r.size < 4:
        return nan
    # Start where a running median of the profile first falls below half of its inner level:
    # robust to noise, so the fit does not inherit the failures of the shear-rate estimator.
    k = max(3, r.size // 40) | 1
    pad = np.pad(w, k // 2, mode="edge")
    med = np.median(np.lib.stride_tricks.sliding_window_view(pad, k), axis=1)
    amp0 = float(np.max(med))
    if not amp0 > 0:
        return nan
    below = np.nonzero(med < 0.5 * amp0)[0]
    below = below[below > int(np.argmax(med))]
    if below.size == 0:
        return nan
    p0 = (float(r[below[0]]), 0.05 * float(r[-1] - r[0]), amp0)
    try:
        popt, pcov = curve_fit(
            erf_profile,
            r,
            w,
            p0=p0,
            sigma=sig,
            absolute_sigma=sig is not None,
            bounds=([r[0] - (r[-1] - r[0]), 1e-6, 0.0], [r[-1] + (r[-1] - r[0]), np.inf, 10.0]),
            maxfev=5000,
        )
    except (RuntimeError, ValueError):
        return nan
    perr = np.sqrt(np.diag(pcov)) if np.all(np.isfinite(pcov)) else np.full(3, np.nan)
    resid = w - erf_profile(r, *popt)
    return ErfFit(
        float(popt[0]),
        float(popt[1]),
        float(popt[2]),
        float(perr[0]),
        float(perr[1]),
        float(perr[2]),
        float(np.sqrt(np.mean(resid**2))),
    )

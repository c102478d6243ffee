"""The decay of the axial rate omega0 with filling height H or pressure P (paper, Fig. 3).

The paper fits an exponential omega0 = C exp(-alpha x) to the tail of omega0 against x = H/R_c or
x = P/P0 and reports the exponent alpha.

- With errors, the fit is a weighted least squares of omega0 itself (parameters ln C and
  alpha, started from the log fit below), over every point with a finite value and error:
  zero and negative values are measurements of a small omega0 too. A fit of ln omega0 weighted
  by (omega0 / omega0_err)^2 is biased where the tail reaches its errors: a point pushed up by
  noise weighs more and stays, one pushed down weighs less or is dropped. Measured (x = 0.1-0.6
  in 8 points, omega0 = 0.5 exp(-6 x), absolute noise 0.02, 600 draws): alpha 5.31 for 6, mean
  z -1.18, 8.5 % beyond 3 sigma (`bench/measured/2026-12-24/decay_fit_criteria.md`).
- Without errors, a linear least squares of ln omega0 against x with equal weights; points with
  omega0 <= 0 (no surface flow) cannot enter a log fit and are dropped, and said so in the
  result (`n_used`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from shearzone.errors import InputError

__all__ = ["ExponentialDecay", "fit_exponential_decay"]


@dataclass(frozen=True)
class ExponentialDecay:
    """omega0 = amplitude * exp(-alpha x) fitted to a tail.

    Attributes
    ----------
    alpha, alpha_err : float
        Decay exponent and its one-sigma error (units of 1/x).
    amplitude : float
        omega0 extrapolated to x = 0 (units of omega0).
    n_used : int
        Points that entered the fit (x >= x_min and, without errors, omega0 > 0).
    reduced_chi2 : float
        Chi-square per degree of freedom when errors were given, else NaN.
    """

    alpha: float
    alpha_err: float
    amplitude: float
    n_used: int
    reduced_chi2: float


def fit_exponential_decay(
    x: np.ndarray,
    omega0: np.ndarray,
    *,
    omega0_err: np.ndarray | None = None,
    x_min: float = -math.inf,
) -> ExponentialDecay:
    """Fit omega0 = A exp(-alpha x) to the points with x >= `x_min`.

    Parameters
    ----------
    x : array (n,)
        Control parameter: H/R_c or P/P0 (1), or H in mm (then alpha is in 1/mm).
    omega0 : array (n,)
        Axial rate (any units, e.g. omega0/Omega).
    omega0_err : array (n,), optional
        One-sigma errors of `omega0`: the fit is then one of omega0 itself, over every point
        with a finite error (module notes). Without them all points weigh the same in ln
        omega0 and the parameter error comes from the scatter.
    x_min : float
        Start of the tail.

    Returns
    -------
    ExponentialDecay
        NaN fields when fewer than two usable points (two positive ones, to start the fit with
        errors) remain, or when the fit with errors does not converge.
    """
    x = np.asarray(x, float)
    y = np.asarray(omega0, float)
    if x.shape != y.shape or x.ndim != 1:
        raise InputError(f"x and omega0 must be 1-D of one length, got {x.shape}, {y.shape}")
    use = np.isfinite(x) & np.isfinite(y) & (x >= x_min)
    err = None
    if omega0_err is not None:
        err = np.asarray(omega0_err, float)
        use &= np.isfinite(err) & (err > 0)
    positive = use & (y > 0)
    if int(positive.sum()) < 2:
        return ExponentialDecay(math.nan, math.nan, math.nan, int(positive.sum()), math.nan)
    if err is None:
        return _log_fit(x[positive], y[positive], None)
    start = _log_fit(x[positive], y[positive], err[positive])
    return _fit_in_omega0(x[use], y[use], err[use], start)


def _log_fit(x: np.ndarray, y: np.ndarray, err: np.ndarray | None) -> ExponentialDecay:
    """Weighted linear least squares of ln y against x (y > 0): equal weights without `err`."""
    n = x.size
    ly = np.log(y)
    sig = err / y if err is not None else np.ones(n)
    wts = 1.0 / sig**2
    design = np.column_stack([np.ones(n), -x])
    cov = np.linalg.inv(design.T @ (wts[:, None] * design))
    beta = cov @ design.T @ (wts * ly)
    resid = ly - design @ beta
    dof = n - 2
    chi2 = float(np.sum(wts * resid**2))
    if err is None:  # scale by the scatter: errors unknown
        cov = cov * (chi2 / dof if dof > 0 else math.nan)
        red = math.nan
    else:
        red = chi2 / dof if dof > 0 else math.nan
    return ExponentialDecay(
        alpha=float(beta[1]),
        alpha_err=float(math.sqrt(cov[1, 1])) if np.isfinite(cov[1, 1]) else math.nan,
        amplitude=float(math.exp(beta[0])),
        n_used=n,
        reduced_chi2=red,
    )


def _fit_in_omega0(
    x: np.ndarray, y: np.ndarray, err: np.ndarray, start: ExponentialDecay
) -> ExponentialDecay:
    """Weighted least squares of y = exp(a - alpha x) itself, from `start` (the log fit)."""

    def model(p: np.ndarray) -> np.ndarray:
        return np.exp(p[0] - p[1] * x)

    def resid(p: np.ndarray) -> np.ndarray:
        return (model(p) - y) / err

    def jac(p: np.ndarray) -> np.ndarray:
        m = model(p) / err
        return np.column_stack([m, -x * m])

    failed = ExponentialDecay(math.nan, math.nan, math.nan, x.size, math.nan)
    p0 = np.array([math.log(start.amplitude), start.alpha])
    if not np.all(np.isfinite(p0)):
        return failed
    sol = least_squares(resid, p0, jac=jac, method="lm", xtol=1e-12, ftol=1e-12)
    if not (sol.success and np.all(np.isfinite(sol.x))):
        return failed
    jm = jac(sol.x)
    try:
        cov = np.linalg.inv(jm.T @ jm)
    except np.linalg.LinAlgError:
        cov = np.full((2, 2), math.nan)
    dof = x.size - 2
    chi2 = float(np.sum(sol.fun**2))
    return ExponentialDecay(
        alpha=float(sol.x[1]),
        alpha_err=float(math.sqrt(cov[1, 1])) if cov[1, 1] >= 0 else math.nan,
        amplitude=float(math.exp(sol.x[0])),
        n_used=x.size,
        reduced_chi2=chi2 / dof if dof > 0 else math.nan,
    )

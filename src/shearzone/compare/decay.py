"""The decay of the axial rate omega0 with filling height H or pressure P (paper, Fig. 3).

The paper fits an exponential omega0 = C exp(-alpha x) to the tail of omega0 against x = H/R_c or
x = P/P0 and reports the exponent alpha. Here the fit is a weighted linear least squares of
ln(omega0) against x, the weights from the relative errors of omega0 (the error of ln omega0 is
omega0_err / omega0); points with omega0 <= 0 (no surface flow) cannot enter a log fit and are
dropped, and said so in the result.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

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
        Points that entered the fit (omega0 > 0 and x >= x_min).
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
        One-sigma errors of `omega0`. Without them all points weigh the same in ln omega0 and
        the parameter error comes from the scatter.
    x_min : float
        Start of the tail.

    Returns
    -------
    ExponentialDecay
        NaN fields when fewer than two usable points remain.
    """
    x = np.asarray(x, float)
    y = np.asarray(omega0, float)
    if x.shape != y.shape or x.ndim != 1:
        raise InputError(f"x and omega0 must be 1-D of one length, got {x.shape}, {y.shape}")
    use = np.isfinite(x) & np.isfinite(y) & (y > 0) & (x >= x_min)
    err = None
    if omega0_err is not None:
        err = np.asarray(omega0_err, float)
        use &= np.isfinite(err) & (err > 0)
    n = int(use.sum())
    if n < 2:
        return ExponentialDecay(math.nan, math.nan, math.nan, n, math.nan)
    xu, ly = x[use], np.log(y[use])
    sig = err[use] / y[use] if err is not None else np.ones(n)
    wts = 1.0 / sig**2
    design = np.column_stack([np.ones(n), -xu])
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

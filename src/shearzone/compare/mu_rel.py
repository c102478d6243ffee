"""Fitting the model's bottom friction ratio mu_rel to a measured surface profile.

The model is solved on a grid of mu_rel values (same H, P, geometry as the experiment, ideally the
same seed: common random numbers); between grid points the model profile is interpolated in
ln(mu_rel) by displacement: the inner level omega(0) linearly in its logit (log-linear while it is
small, as omega0 in the slip regime; saturating toward 1), and the radius at which the
profile falls to each fraction of that level linearly, so that a zone that moves between two grid
points moves smoothly in between (a linear blend of two zones would make a two-step profile and
pin the fit to the grid points). chi2(mu_rel) = sum over valid rings of (omega_norm_piv -
omega_norm_model)^2 / (err_piv^2 + err_model^2) is minimised over the two grid intervals beside
the best grid point; the error is where chi2 has risen by max(1, reduced chi2) (the model is not
exact, so a poor fit widens the error rather than hiding it), added in quadrature to the error
the model grid's own noise makes: that noise is coherent (a profile is a survival function of
band ends), so it is propagated through the level and the zone position of the profile, not
counted ring by ring. Grid neighbours whose levels and zone positions agree within that noise
and the measurement's form a plateau the error spans. A minimum at the edge of the grid is no fit:
the result is NaN and says so, never the edge value.

The interpolation of the grid's profiles is :mod:`._interpolate`'s; the gamma shape of P(mu),
fitted over such mu_rel fits, is :mod:`.shape`'s.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import xarray as xr
from scipy.optimize import brentq, minimize_scalar

from shearzone.errors import InputError

from ._interpolate import _omega_norm_err, _on, interpolate_models

__all__ = ["POOR_FIT_REDUCED_CHI2", "MuRelFit", "fit_mu_rel", "profile_chi2"]

# Above this chi2 per degree of freedom the note says the fit is poor (the value is still given,
# with its error widened: the paper itself tunes mu_rel to "satisfactorily capture" profiles).
POOR_FIT_REDUCED_CHI2 = 10.0


@dataclass(frozen=True)
class MuRelFit:
    """Result of :func:`fit_mu_rel`.

    Attributes
    ----------
    mu_rel : float
        Best-fitting mu_rel (1); NaN when there is no interior minimum or chi2 is too flat
        beside it to give an error (the note says which).
    mu_rel_err : float
        One-sigma error (1): where chi2 has risen by max(1, reduced chi2), the mean of the two
        sides.
    reduced_chi2 : float
        chi2 per degree of freedom at the fitted mu_rel.
    grid : tuple of float
        The mu_rel values tried, ascending.
    chi2 : tuple of float
        chi2 at each grid value.
    note : str
        Empty, why there is no fit, or that the fit is poor (reduced chi2 above
        ``POOR_FIT_REDUCED_CHI2``).
    """

    mu_rel: float
    mu_rel_err: float
    reduced_chi2: float
    grid: tuple[float, ...]
    chi2: tuple[float, ...]
    note: str


def profile_chi2(
    measured: xr.Dataset,
    model: xr.Dataset,
    *,
    r_range_mm: tuple[float, float] = (5.0, math.inf),
) -> tuple[float, int]:
    """chi2 of a measured profile against a model profile, and the number of rings used.

    Parameters
    ----------
    measured : xarray.Dataset
        A piv.nc-like dataset: ``omega_norm(r)``, ``omega_err(r)`` or ``omega_norm_err(r)``,
        optionally ``valid(r)``.
    model : xarray.Dataset
        A model.nc-like dataset: ``omega_norm(r)``, ``omega_norm_err(r)``; interpolated
        linearly to the measured radii.
    r_range_mm : (float, float)
        Rings used (mm). The default leaves out r < 5 mm, where omega0 is measured separately.

    Returns
    -------
    (float, int)
        ``sum (omega_piv - omega_model)^2 / (err_piv^2 + err_model^2)`` over the rings used,
        and their number. The model's noise is coherent over its rings (a band-end profile):
        :func:`fit_mu_rel` adds what it does to the fit through the profile's level and zone
        position, not ring by ring.
    """
    ok = _used(measured, model, r_range_mm)
    r = np.asarray(measured["r"], float)[ok]
    e = _omega_norm_err(measured)[ok]
    w = np.asarray(measured["omega_norm"], float)[ok]
    wm, em = _on(r, model)
    return float(np.sum((w - wm) ** 2 / np.maximum(e**2 + em**2, 1e-12))), int(ok.sum())


def fit_mu_rel(
    measured: xr.Dataset,
    models: Sequence[xr.Dataset],
    *,
    r_range_mm: tuple[float, float] = (5.0, math.inf),
) -> MuRelFit:
    """Fit mu_rel: the model profile (over a grid of mu_rel) closest to a measured one.

    Parameters
    ----------
    measured : xarray.Dataset
        The measured profile (piv.nc).
    models : sequence of xarray.Dataset
        Model profiles (model.nc) that differ only in their ``mu_rel`` attribute; at least three.
    r_range_mm : (float, float)
        Rings used in chi2 (mm).

    Returns
    -------
    MuRelFit
    """
    if len(models) < 3:
        raise InputError("fitting mu_rel needs model profiles at three or more mu_rel values")
    try:
        mus = np.array([float(m.attrs["mu_rel"]) for m in models])
    except KeyError:
        raise InputError("a model dataset has no 'mu_rel' attribute") from None
    if np.any(mus <= 0) or len(set(mus)) != len(mus):
        raise InputError(f"mu_rel grid must be positive and distinct, got {sorted(mus)}")
    order = np.argsort(mus)
    mus = mus[order]
    # chi2 with independent ring errors; the model noise's coherent modes (its level and the
    # position of its zone) enter the error afterwards (_model_noise_error). A chi2 under the
    # band-end covariance let a candidate's own larger noise excuse its misfit, and a finite-band
    # realisation's details against a precise measurement picked the wrong candidate (measured on
    # the demo's smooth bottom: 0.162 and 0.109 for a true 0.136; plain chi2: 0.13).
    results = [profile_chi2(measured, models[i], r_range_mm=r_range_mm) for i in order]
    chi2 = np.array([c for c, _ in results])
    n = results[0][1]
    grid, chis = tuple(float(m) for m in mus), tuple(float(c) for c in chi2)
    if n < 3:
        return MuRelFit(math.nan, math.nan, math.nan, grid, chis, "fewer than 3 valid rings")
    k = int(np.argmin(chi2))
    red = float(chi2[k] / max(n - 1, 1))
    ordered = [models[i] for i in order]
    # Grid neighbours whose profiles the model's own noise and the measurement cannot tell
    # apart form one plateau: chi2 differences between them are noise, not information.
    same = [
        _indistinct(measured, ordered[j], ordered[j + 1], r_range_mm) for j in range(len(mus) - 1)
    ]
    a = k
    while a > 0 and same[a - 1]:
        a -= 1
    b = k
    while b < len(mus) - 1 and same[b]:
        b += 1
    if (a == 0 and b == len(mus) - 1) or (a < k and a == 0) or (b > k and b == len(mus) - 1):
        note = (
            f"model profiles from mu_rel = {mus[a]:g} to {mus[b]:g} are indistinguishable within "
            "their errors: the profile does not determine mu_rel there"
        )
        return MuRelFit(math.nan, math.nan, red, grid, chis, note)
    if k == 0 or k == len(mus) - 1:
        edge = "lowest" if k == 0 else "highest"
        return MuRelFit(
            math.nan, math.nan, red, grid, chis, f"chi2 is smallest at the {edge} mu_rel tried"
        )
    xs = np.log(mus)
    lo, hi = xs[k - 1], xs[k + 1]

    def profile(x: float) -> xr.Dataset:
        return interpolate_models(ordered, math.exp(x))

    def chi2_at(x: float) -> float:
        return profile_chi2(measured, profile(x), r_range_mm=r_range_mm)[0]

    best = minimize_scalar(chi2_at, bounds=(lo, hi), method="bounded", options={"xatol": 1e-5})
    xmin, cmin = float(best.x), float(best.fun)
    red = cmin / max(n - 1, 1)
    target = cmin + max(1.0, red)
    sides = []
    for edge in (lo, hi):
        if chi2_at(edge) < target:  # chi2 too flat within the bracket: error unknown
            sides.append(math.nan)
        else:
            sides.append(
                abs(brentq(lambda x: chi2_at(x) - target, min(xmin, edge), max(xmin, edge)) - xmin)
            )
    mu = math.exp(xmin)
    if not all(math.isfinite(v) for v in sides):
        # chi2 stays within its error bar across a neighbouring grid interval: the profile does
        # not pin mu_rel down there (e.g. every mu_rel >= 1 gives the same surface flow).
        flat = [f"{mus[k - 1]:g}", f"{mus[k + 1]:g}"][0 if math.isnan(sides[0]) else 1]
        note = f"chi2 is flat toward mu_rel = {flat}: the profile does not determine mu_rel"
        return MuRelFit(math.nan, math.nan, red, grid, chis, note)
    note = ""
    if red > POOR_FIT_REDUCED_CHI2:
        note = (
            f"poor fit (chi2/dof = {red:.3g}): no mu_rel makes the model's profile shape the "
            "measured one; the error is scaled by sqrt(chi2/dof)"
        )
    err = math.hypot(mu * 0.5 * (sides[0] + sides[1]), _model_noise_error(ordered, xmin))
    if b > a:  # a plateau of indistinguishable grid profiles: the error spans it
        err = max(err, 0.5 * (mus[b] - mus[a]))
        note = (note + "; " if note else "") + (
            f"model profiles from mu_rel = {mus[a]:g} to {mus[b]:g} are indistinguishable "
            "within their errors: the error spans them"
        )
    return MuRelFit(mu, err, red, grid, chis, note)


def _used(measured: xr.Dataset, model: xr.Dataset, r_range_mm: tuple[float, float]) -> np.ndarray:
    r = np.asarray(measured["r"], float)
    e = _omega_norm_err(measured)
    w = np.asarray(measured["omega_norm"], float)
    ok = np.isfinite(w) & np.isfinite(e) & (r >= r_range_mm[0]) & (r <= r_range_mm[1])
    if "valid" in measured:
        ok &= np.asarray(measured["valid"]).astype(bool)
    rm = np.asarray(model["r"], float)
    return ok & (r >= rm.min()) & (r <= rm.max())


def _model_noise_error(ordered: Sequence[xr.Dataset], x: float, h: float = 0.02) -> float:
    """The error of a fitted mu_rel that the model grid's own noise makes (1).

    A model profile's noise is coherent (its bands): it moves the inner level by its omega0
    error and the zone by the error of the mean band end. Each mode alone would shift the fit by
    its error over the profile's sensitivity to ln(mu_rel); with both, the fit leans on the
    better-determined one (information-weighted combination).
    """
    lo = math.log(float(ordered[0].attrs["mu_rel"]))
    hi = math.log(float(ordered[-1].attrs["mu_rel"]))
    xa, xb = max(x - h, lo), min(x + h, hi)
    if not xb > xa:
        return 0.0
    pa = interpolate_models(ordered, math.exp(xa))
    pb = interpolate_models(ordered, math.exp(xb))
    pm = interpolate_models(ordered, math.exp(x))
    r = np.asarray(pm["r"], float)
    info = 0.0
    for feature, noise in (_level(pm, r), _middle(pm, r)):
        slope = (feature(pb) - feature(pa)) / (xb - xa)  # per unit ln(mu_rel)
        if math.isfinite(slope) and abs(slope) > 0 and noise > 0:
            info += (slope / noise) ** 2
    return math.exp(x) / math.sqrt(info) if info > 0 else 0.0


def _level(pm: xr.Dataset, r: np.ndarray):
    err = float(np.nanmax(_omega_norm_err(pm))) if pm.sizes["r"] else 0.0
    return (lambda ds: float(np.asarray(ds["omega_norm"], float)[0])), err


def _middle(pm: xr.Dataset, r: np.ndarray):
    """Radius where the profile falls to half its level, and its error from the band ends."""
    from ._resample import effective_bands

    def mid(ds: xr.Dataset) -> float:
        w = np.asarray(ds["omega_norm"], float)
        if not w[0] > 0:
            return math.nan
        s = np.minimum.accumulate(w / w[0])
        return float(np.interp(0.5, s[::-1], r[::-1]))

    w = np.asarray(pm["omega_norm"], float)
    n = effective_bands(w, _omega_norm_err(pm))
    if not (np.isfinite(n) and w[0] > 0):
        return mid, 0.0
    s = np.minimum.accumulate(w / w[0])
    spread = float(np.interp(0.16, s[::-1], r[::-1]) - np.interp(0.84, s[::-1], r[::-1])) / 2
    return mid, spread / math.sqrt(max(n * w[0], 1.0))


def _indistinct(
    measured: xr.Dataset, a: xr.Dataset, b: xr.Dataset, r_range_mm: tuple[float, float]
) -> bool:
    """Whether two grid profiles are the same within their noise and the measurement's: their
    inner levels and the radii where they fall to half of it both differ by less than twice
    the combined error (the coherent modes of a band-end profile, see _model_noise_error; the
    measurement's median ring error joins the level's)."""
    ok = _used(measured, a, r_range_mm)
    e_meas = float(np.median(_omega_norm_err(measured)[ok])) if ok.any() else 0.0
    r = np.asarray(a["r"], float)
    la, sla = _level(a, r)
    lb, slb = _level(b, r)
    d_level = abs(la(a) - lb(b))
    if d_level > 2.0 * math.sqrt(sla**2 + slb**2 + e_meas**2):
        return False
    ma, sma = _middle(a, r)
    mb, smb = _middle(b, r)
    xa, xb = ma(a), mb(b)
    if math.isnan(xa) and math.isnan(xb):
        return True
    if math.isnan(xa) or math.isnan(xb):
        return False
    return abs(xa - xb) <= 2.0 * math.hypot(sma, smb)

"""Fitting the gamma shape of P(mu) jointly to a set of experiments, mu_rel per experiment.

For each shape of the model grid every experiment's mu_rel is fitted on its own
(:func:`~shearzone.compare.mu_rel.fit_mu_rel`) and the chi2 of the experiments is added; the
shape is the vertex of a parabola in ln(shape) through the three shapes around the smallest
sum, its error where that parabola has risen by max(1, chi2/dof).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import xarray as xr

from shearzone.errors import InputError

from ._interpolate import interpolate_models
from .mu_rel import POOR_FIT_REDUCED_CHI2, MuRelFit, fit_mu_rel, profile_chi2

__all__ = ["ShapeFit", "fit_shape"]


@dataclass(frozen=True)
class ShapeFit:
    """Result of :func:`fit_shape`: the gamma shape of P(mu) shared by a set of experiments.

    Attributes
    ----------
    shape : float
        Best-fitting gamma shape k (NaN when the minimum of the summed chi2 is at the edge of
        the shapes tried, or a per-experiment fit failed; the note says which).
    shape_err : float
        One-sigma error: where the summed chi2 (a parabola in ln k through the three shapes
        around its minimum) has risen by max(1, chi2/dof).
    reduced_chi2 : float
        Summed chi2 per degree of freedom at the best shape tried.
    shapes : tuple of float
        The shapes tried, ascending.
    chi2 : tuple of float
        Summed chi2 over the experiments at each shape (each with its own fitted mu_rel).
    mu_rel_fits : tuple of MuRelFit
        Per experiment, the mu_rel fit at the shape tried nearest to the best one.
    note : str
    """

    shape: float
    shape_err: float
    reduced_chi2: float
    shapes: tuple[float, ...]
    chi2: tuple[float, ...]
    mu_rel_fits: tuple[MuRelFit, ...]
    note: str


def _shape_of(ds: xr.Dataset) -> float:
    try:
        return float(ds.attrs["mu_shape"])
    except KeyError:
        raise InputError(
            "a model dataset has no 'mu_shape' attribute (fitting the shape needs gamma P(mu) "
            "models: shearzone model --distribution gamma --mu-shape K)"
        ) from None


def fit_shape(
    measured: Sequence[xr.Dataset],
    models: Sequence[Sequence[xr.Dataset]],
    *,
    r_range_mm: tuple[float, float] = (5.0, math.inf),
) -> ShapeFit:
    """Fit the gamma shape of P(mu) jointly to a set of experiments, mu_rel per experiment.

    Parameters
    ----------
    measured : sequence of xarray.Dataset
        The measured profiles (piv.nc), one per experiment.
    models : sequence of sequences of xarray.Dataset
        For each experiment, its model profiles (same H, P and geometry) over a grid of mu_rel
        and of gamma shape (attribute ``mu_shape``), at least three shapes with three mu_rel.
    r_range_mm : (float, float)
        Rings used in chi2 (mm).

    Returns
    -------
    ShapeFit
        For each shape the experiments' mu_rel are fitted independently (:func:`fit_mu_rel`)
        and their chi2 added; the shape minimises the sum.
    """
    if len(measured) != len(models) or not measured:
        raise InputError("fit_shape needs one list of model profiles per measured profile")
    per_exp = []
    for ms in models:
        by: dict[float, list[xr.Dataset]] = {}
        for m in ms:
            by.setdefault(_shape_of(m), []).append(m)
        per_exp.append(by)
    shapes = sorted(set.intersection(*(set(b) for b in per_exp)))
    if len(shapes) < 3:
        raise InputError(
            f"fitting the shape of P(mu) needs models at three or more common shapes, got {shapes}"
        )
    totals, fits, rings = [], [], 0
    for k in shapes:
        pairs = zip(measured, per_exp, strict=True)
        fk = [fit_mu_rel(ds, by[k], r_range_mm=r_range_mm) for ds, by in pairs]
        fits.append(fk)
        chi, rings = [], 0
        for ds, by, f in zip(measured, per_exp, fk, strict=True):
            if math.isfinite(f.mu_rel):
                c, n = profile_chi2(ds, interpolate_models(by[k], f.mu_rel), r_range_mm=r_range_mm)
            else:
                c, n = min(profile_chi2(ds, m, r_range_mm=r_range_mm) for m in by[k])
            chi.append(c)
            rings += n
        totals.append(float(sum(chi)))
    dof = max(rings - len(measured) - 1, 1)  # one mu_rel per experiment and the shape
    chi2 = np.array(totals)
    j = int(np.argmin(chi2))
    red = float(chi2[j] / dof)
    grid = tuple(float(k) for k in shapes)
    if j == 0 or j == len(shapes) - 1:
        edge = "smallest" if j == 0 else "largest"
        return ShapeFit(math.nan, math.nan, red, grid, tuple(totals), tuple(fits[j]),
                        f"summed chi2 is smallest at the {edge} shape tried")  # fmt: skip
    bad = [f.note for f in fits[j] if not math.isfinite(f.mu_rel)]
    x = np.log(np.array(shapes[j - 1 : j + 2]))
    a, b, c = np.polyfit(x, chi2[j - 1 : j + 2], 2)
    if not a > 0:
        return ShapeFit(math.nan, math.nan, red, grid, tuple(totals), tuple(fits[j]),
                        "summed chi2 is not convex around its minimum")  # fmt: skip
    xm = -b / (2 * a)
    rise = max(1.0, red)
    shape = math.exp(xm)
    note = ""
    if bad:
        note = "a mu_rel fit failed at the best shape: " + "; ".join(bad)
        shape = math.nan
    elif red > POOR_FIT_REDUCED_CHI2:
        note = f"poor fit (chi2/dof = {red:.3g}); the error is scaled by sqrt(chi2/dof)"
    # The parabola through three shapes a factor ~2 apart is only a guess of the minimum between
    # them: its distance from the best shape tried is part of the error (the stand-in family
    # of tests/test_compare_cli.py puts the vertex at 1.18 for a true 1.0 on the grid 0.5, 1, 2).
    err = max(shape * math.sqrt(rise / a), 0.5 * abs(shape - shapes[j]))
    return ShapeFit(shape, err, red, grid, tuple(totals), tuple(fits[j]), note)

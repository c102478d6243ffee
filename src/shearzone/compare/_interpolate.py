"""Model profiles between the points of a mu_rel grid, and on the radii of a measurement.

A fit over mu_rel needs the model profile at any mu_rel, not only at the grid's: the profile of
two grid neighbours is interpolated in ln(mu_rel) by displacement, its inner level in its logit
and the radius of every fraction of that level linearly, so that the zone moves rather than
fading from one place to the other (``method="linear"`` gives the plain blend for comparison).
Also here: the profile's error in units of Omega, and a profile read at other radii.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import xarray as xr

from shearzone.errors import InputError

__all__ = ["interpolate_models"]


def _omega_norm_err(ds: xr.Dataset) -> np.ndarray:
    if "omega_norm_err" in ds:
        return np.asarray(ds["omega_norm_err"], float)
    if "omega_err" in ds and "omega_drive" in ds.attrs:
        return np.asarray(ds["omega_err"], float) / abs(float(ds.attrs["omega_drive"]))
    return np.zeros(ds.sizes["r"])


def _on(r: np.ndarray, model: xr.Dataset) -> tuple[np.ndarray, np.ndarray]:
    rm = np.asarray(model["r"], float)
    return (
        np.interp(r, rm, np.asarray(model["omega_norm"], float)),
        np.interp(r, rm, _omega_norm_err(model)),
    )


_LEVEL_FLOOR = 1e-6


def _logit(p: float) -> float:
    p = min(max(p, _LEVEL_FLOOR), 1.0 - _LEVEL_FLOOR)
    return math.log(p / (1.0 - p))


def _expit(x: float) -> float:
    return 1.0 / (1.0 + math.exp(-x))


def _level_and_shape(r_out: np.ndarray, ds: xr.Dataset) -> tuple[float, np.ndarray]:
    """Inner level omega(0) of a profile and its shape (falling from 1 to 0) on `r_out`."""
    w = np.interp(r_out, np.asarray(ds["r"], float), np.asarray(ds["omega_norm"], float))
    w = np.nan_to_num(w, nan=0.0)
    level = float(max(w[0], 0.0))
    if level <= 0:
        return 0.0, np.zeros_like(w)
    return level, np.clip(np.minimum.accumulate(w / level), 0.0, 1.0)


def _radius_at_levels(r: np.ndarray, shape: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Radius where a falling shape crosses each level `q` (its last radius if never)."""
    return np.interp(q, shape[::-1], r[::-1], left=r[-1], right=r[0])


def interpolate_models(
    models: Sequence[xr.Dataset], mu_rel: float, *, method: str = "displacement"
) -> xr.Dataset:
    """The model profile at `mu_rel`, interpolated in ln(mu_rel) between grid profiles.

    Parameters
    ----------
    models : sequence of xarray.Dataset
        Model profiles (``omega_norm(r)``, ``omega_norm_err(r)``, attribute ``mu_rel``) at
        distinct mu_rel values, in any order.
    mu_rel : float
        Within the range of the grid.
    method : {"displacement", "linear"}
        ``displacement`` (default): the logit of the inner level and the radius of every
        fraction of it linearly (the zone moves); ``linear``: a linear blend of the profiles.

    Returns
    -------
    xarray.Dataset
        ``omega_norm(r)`` and ``omega_norm_err(r)`` on the r grid of the lower neighbour, with
        the attribute ``mu_rel``; the error is blended linearly.
    """
    if method not in ("displacement", "linear"):
        raise InputError(f"method must be 'displacement' or 'linear', got {method!r}")
    ordered = sorted(models, key=lambda m: float(m.attrs["mu_rel"]))
    xs = np.log([float(m.attrs["mu_rel"]) for m in ordered])
    x = math.log(mu_rel)
    if not xs[0] - 1e-12 <= x <= xs[-1] + 1e-12:
        raise InputError(f"mu_rel = {mu_rel:g} is outside the model grid")
    j = min(max(int(np.searchsorted(xs, x, side="right")) - 1, 0), len(xs) - 2)
    t = min(max((x - xs[j]) / (xs[j + 1] - xs[j]), 0.0), 1.0)
    a, b = ordered[j], ordered[j + 1]
    r = np.asarray(a["r"], float)

    def at(ds: xr.Dataset, values: np.ndarray) -> np.ndarray:
        return np.interp(r, np.asarray(ds["r"], float), values)

    if method == "linear":
        w = (1 - t) * at(a, np.asarray(a["omega_norm"], float)) + t * at(
            b, np.asarray(b["omega_norm"], float)
        )
    else:
        la, sa = _level_and_shape(r, a)
        lb, sb = _level_and_shape(r, b)
        level = _expit((1 - t) * _logit(la) + t * _logit(lb))
        level = 0.0 if level <= 1.0001 * _LEVEL_FLOOR else level
        q = np.linspace(0.0, 1.0, 401)[1:-1]
        rq = (1 - t) * _radius_at_levels(r, sa, q) + t * _radius_at_levels(r, sb, q)
        rq = np.minimum.accumulate(rq)  # the radius falls as the level rises
        shape = np.interp(r, rq[::-1], q[::-1], left=1.0, right=0.0)
        w = level * shape
    e = (1 - t) * at(a, _omega_norm_err(a)) + t * at(b, _omega_norm_err(b))
    return xr.Dataset(
        {"omega_norm": ("r", w), "omega_norm_err": ("r", e)},
        coords={"r": r},
        attrs={"mu_rel": mu_rel},
    )

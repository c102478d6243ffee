"""The measured runs as the paper's figures see them, and the small helpers the figures share.

:class:`FigureRun` bundles a piv.nc profile with its zone_summary row and the model drawn beside
it; the helpers here group runs by bottom, H or P, read the split radius, format H and P for
labels and read a profile's valid points. Every figure module (:mod:`.profiles`, :mod:`.trends`,
:mod:`.model`) builds on them; none of them draws.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import xarray as xr

__all__ = ["H_REF_RC", "FigureRun", "fmt_height"]

#: The paper's reference filling height for the pressure series (Fig. 2b): H = 0.27 R_c.
H_REF_RC = 0.27
#: Two runs sit at one H or one P when these agree within this (mm, and 1).
_H_TOL_MM = 0.05
_P_TOL = 1e-3

_MARKERS = {"smooth": "o", "rough": "s", "": "^"}


@dataclass(frozen=True)
class FigureRun:
    """One measured run as the figures need it.

    Attributes
    ----------
    profile : xarray.Dataset
        The piv.nc dataset (``omega_norm(r)``, ``omega_err(r)``, ``valid(r)``, attributes).
    row : mapping
        Its :func:`~shearzone.compare.summary.zone_summary` row.
    bottom : str
        ``"smooth"``, ``"rough"`` or ``""`` (unknown).
    model : xarray.Dataset, optional
        The model profile drawn beside it (at the fitted mu_rel, else the closest grid one).
    model_row : mapping, optional
        The zone_summary row of `model`.
    """

    profile: xr.Dataset
    row: Mapping[str, Any]
    bottom: str = ""
    model: xr.Dataset | None = None
    model_row: Mapping[str, Any] | None = None

    @property
    def h_mm(self) -> float:
        """Filling height H (mm)."""
        return float(self.row["fill_height_mm"])

    @property
    def p(self) -> float:
        """P/P0 (1); 0 when not recorded."""
        v = float(self.row.get("pressure_ratio", 0.0) or 0.0)
        return 0.0 if math.isnan(v) else v


def fmt_height(h_mm: float, split_radius_mm: float = 75.0) -> str:
    """``H = 0.27 R_c (20.25 mm)``: H/R_c to two decimals and H in mm as given (no false
    precision, none lost: 20.25 stays 20.25, 15 stays 15)."""
    return f"H = {h_mm / split_radius_mm:.2f} R$_c$ ({round(h_mm, 2):g} mm)"


def _fmt_p(p: float) -> str:
    return f"P/P$_0$ = {round(p, 3):g}"


def _bottom_name(bottom: str) -> str:
    return f"{bottom} bottom" if bottom else "bottom not given"


def _err(row: Mapping[str, Any], key: str) -> float:
    v = row.get(key, math.nan)
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def _yerr(values: Sequence[float]) -> np.ndarray:
    e = np.asarray(values, float)
    return np.where(np.isfinite(e), e, 0.0)


def _bottoms(runs: Sequence[FigureRun]) -> list[str]:
    order = {"smooth": 0, "rough": 1}
    return sorted({r.bottom for r in runs}, key=lambda b: (order.get(b, 2), b))


def _group(runs: Sequence[FigureRun], key: str) -> dict[tuple[str, float], list[FigureRun]]:
    """Runs grouped by bottom and by P (`key` = "p": lines against H) or by H ("h")."""
    out: dict[tuple[str, float], list[FigureRun]] = {}
    for run in runs:
        v = round(run.p, 3) if key == "p" else round(run.h_mm, 2)
        out.setdefault((run.bottom, v), []).append(run)
    for k in out:
        out[k].sort(key=lambda r: r.h_mm if key == "p" else r.p)
    return dict(sorted(out.items(), key=lambda kv: (_bottoms(runs).index(kv[0][0]), kv[0][1])))


def _rc(runs: Sequence[FigureRun]) -> float:
    for r in runs:
        v = r.profile.attrs.get("split_radius_mm")
        if v is not None and math.isfinite(float(v)):
            return float(v)
    return 75.0


def _profile_points(ds: xr.Dataset) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    r = np.asarray(ds["r"], float)
    w = np.asarray(ds["omega_norm"], float)
    ok = np.isfinite(w)
    if "valid" in ds:
        ok &= np.asarray(ds["valid"]).astype(bool)
    err = None
    if "omega_norm_err" in ds:
        err = np.asarray(ds["omega_norm_err"], float)[ok]
    elif "omega_err" in ds and "omega_drive" in ds.attrs:
        err = np.asarray(ds["omega_err"], float)[ok] / abs(float(ds.attrs["omega_drive"]))
    return r[ok], w[ok], err

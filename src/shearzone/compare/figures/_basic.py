"""The paper's figures from piv.nc / model.nc datasets, and speed-versus-accuracy charts.

Every function draws on a matplotlib Axes it is given (or a new figure) and returns the Figure;
:func:`save_figure` writes it atomically. Figures are built with matplotlib's object API, never
pyplot, so no display, backend switch or global figure state is involved.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr
from matplotlib.figure import Figure
from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter, NullLocator

from shearzone._files import atomic_path

from ..profile import erf_profile, fit_erf
from ._runs import _profile_points

__all__ = [
    "plot_omega0",
    "plot_profiles",
    "plot_speed_accuracy",
    "plot_zone_trends",
    "plot_zone_vs",
    "save_figure",
]


def save_figure(fig: Figure, path: str | os.PathLike[str], *, dpi: int = 120) -> Path:
    """Save `fig` to `path` through a temporary file and a rename."""
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=path.suffix.lstrip(".") or "png", dpi=dpi, bbox_inches="tight")
    return path


def _label(ds: xr.Dataset, bottom: str = "") -> str:
    """``smooth bottom, H = 0.27 R_c (20.25 mm), P/P0 = 0``: H as given, no false precision."""
    h = float(ds.attrs.get("fill_height_mm", math.nan))
    p = float(ds.attrs.get("pressure_ratio", 0.0))
    rc = float(ds.attrs.get("split_radius_mm", 75.0))
    where = f"{bottom} bottom, " if bottom else ""
    return f"{where}H = {h / rc:.2f} R_c ({round(h, 2):g} mm), P/P0 = {round(p, 3):g}"


def plot_profiles(
    measured: Sequence[xr.Dataset],
    *,
    models: Sequence[xr.Dataset | None] = (),
    title: str = "",
    labels: Sequence[str] = (),
) -> Figure:
    """omega/Omega against r, one panel per measured profile (like the paper's Fig. 2).

    Each panel has its own scale (a smooth-bottom profile turns at a few percent of Omega):
    the measured rings with their errors (invalid rings left out), the error-function fit
    (dashed), and the model profile given for it (solid), if any.

    Parameters
    ----------
    measured : sequence of xarray.Dataset
        piv.nc-like profiles.
    models : sequence of (xarray.Dataset or None)
        For each measured profile the model profile to draw beside it (e.g. the best fit).
    labels : sequence of str
        The bottom of each profile ("rough", "smooth"), named in its panel title.
    """
    n = len(measured)
    cols = min(n, 2)
    rows_n = (n + cols - 1) // cols
    fig = Figure(figsize=(5.5 * cols, 3.4 * rows_n))
    axes = np.atleast_1d(fig.subplots(rows_n, cols, squeeze=False)).ravel()
    for i, ds in enumerate(measured):
        ax = axes[i]
        r, w, err = _profile_points(ds)
        ax.errorbar(r, w, yerr=err, fmt="o", ms=2.0, color="C0", label="measured")
        fit = fit_erf(r, w)
        if math.isfinite(fit.R_s_mm):
            rr = np.linspace(r.min(), r.max(), 400)
            ax.plot(
                rr,
                erf_profile(rr, fit.R_s_mm, fit.delta_mm, fit.amplitude),
                "--",
                c="C1",
                label=f"erf fit: R_s={fit.R_s_mm:.1f}, delta={fit.delta_mm:.1f} mm",
            )
        model = models[i] if i < len(models) else None
        if model is not None:
            ax.plot(
                np.asarray(model["r"]),
                np.asarray(model["omega_norm"]),
                "-",
                c="C2",
                label=f"model, mu_rel={float(model.attrs.get('mu_rel', math.nan)):.3g}",
            )
        # Scale to the rings outside 5 mm: the few-pixel rings at the axis scatter widely.
        outer = r >= 5.0
        if outer.any():
            lo, hi = float(np.min(w[outer])), float(np.max(w[outer]))
            pad = 0.08 * max(hi - lo, 1e-6)
            ax.set_ylim(lo - pad, hi + pad)
        ax.set_title(_label(ds, labels[i] if i < len(labels) else ""), fontsize=9)
        ax.set_xlabel("r (mm)")
        ax.set_ylabel(r"$\omega/\Omega$ (1)")
        ax.legend(fontsize=7)
    for ax in axes[n:]:
        ax.set_visible(False)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def _series(
    rows: Sequence[Mapping[str, Any]], split_radius_mm: float
) -> list[tuple[str, list[Mapping[str, Any]], np.ndarray]]:
    """Rows grouped into lines: by ``series`` label (if any) and pressure ratio, sorted by H.

    Rows without a label that repeat an (H, P) already in their group (e.g. a rough and a smooth
    bottom at one height) start a new line in order of occurrence, so a line never doubles back.
    Returns (legend label, rows, H/R_c) per line.
    """
    groups: dict[tuple[str, float, int], list[Mapping[str, Any]]] = {}
    seen: dict[tuple[str, float], dict[float, int]] = {}
    for row in rows:
        label = str(row.get("series", "") or "")
        p = round(float(row.get("pressure_ratio", 0.0) or 0.0), 3)
        h = round(float(row["fill_height_mm"]), 3)
        count = seen.setdefault((label, p), {})
        k = count.get(h, 0)
        count[h] = k + 1
        groups.setdefault((label, p, k), []).append(row)
    out = []
    for (label, p, k), group in sorted(groups.items()):
        group = sorted(group, key=lambda r: float(r["fill_height_mm"]))
        h = np.array([float(r["fill_height_mm"]) for r in group]) / split_radius_mm
        name = f"{label + ', ' if label else ''}P/P0={p:g}{f' ({k + 1})' if k else ''}"
        out.append((name, group, h))
    return out


def plot_zone_trends(rows: Sequence[Mapping[str, Any]], *, split_radius_mm: float = 75.0) -> Figure:
    """R_s/R_c and delta/R_c against H/R_c, a line per series and pressure (the paper's Fig. 4)."""
    fig = Figure(figsize=(9, 3.5))
    a1, a2 = fig.subplots(1, 2)
    for i, (name, group, h) in enumerate(_series(rows, split_radius_mm)):
        for ax, key in ((a1, "R_s_mm"), (a2, "delta_mm")):
            y = np.array([float(r[key]) for r in group]) / split_radius_mm
            ax.plot(h, y, "o-", color=f"C{i}", label=f"{name} (shear rate)")
            y2 = np.array([float(r[key.replace("_mm", "_mm_erf")]) for r in group])
            ax.plot(h, y2 / split_radius_mm, "s:", color=f"C{i}", mfc="none", label="erf fit")
    a1.set_ylabel(r"$R_s/R_c$ (1)")
    a2.set_ylabel(r"$\delta/R_c$ (1)")
    for ax in (a1, a2):
        ax.set_xlabel(r"$H/R_c$ (1)")
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def plot_zone_vs(
    rows: Sequence[Mapping[str, Any]],
    key: str,
    *,
    split_radius_mm: float = 75.0,
    log_x: bool = True,
) -> Figure:
    """R_s/R_c and delta/R_c against a row key, one line per (H, P) (the paper's Figs. 5, 6).

    Parameters
    ----------
    rows : sequence of mappings
        Rows of :func:`~shearzone.compare.summary.zone_summary`.
    key : str
        The x quantity, e.g. ``"mu_rel"`` (Fig. 5) or ``"grain_diameter_mm"`` (Fig. 6, drawn as
        d/R_c).
    """
    fig = Figure(figsize=(9, 3.5))
    a1, a2 = fig.subplots(1, 2)
    groups: dict[tuple[float, float], list[Mapping[str, Any]]] = {}
    for row in rows:
        hp = (float(row["fill_height_mm"]), float(row.get("pressure_ratio", 0.0) or 0.0))
        groups.setdefault(hp, []).append(row)
    scale = split_radius_mm if key.endswith("_mm") else 1.0
    for i, ((h, p), group) in enumerate(sorted(groups.items())):
        group = sorted(group, key=lambda r: float(r[key]))
        x = np.array([float(r[key]) for r in group]) / scale
        for ax, name in ((a1, "R_s_mm"), (a2, "delta_mm")):
            y = np.array([float(r[name]) for r in group]) / split_radius_mm
            e = np.array([float(r.get(name.replace("_mm", "_err_mm"), np.nan)) for r in group])
            ax.errorbar(
                x,
                y,
                yerr=np.where(np.isfinite(e), e / split_radius_mm, 0),
                fmt="o-",
                color=f"C{i}",
                label=f"H/R_c={h / split_radius_mm:.2f}, P/P0={p:g}",
            )
    xlabel = f"{key.removesuffix('_mm')}/R_c (1)" if key.endswith("_mm") else f"{key} (1)"
    for ax, ylab in ((a1, r"$R_s/R_c$"), (a2, r"$\delta/R_c$")):
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylab + " (1)")
        if log_x:
            ax.set_xscale("log")
            xs = np.array([float(r[key]) for r in rows], float) / scale
            xs = np.unique(xs[np.isfinite(xs) & (xs > 0)])
            if xs.size and (xs.size <= 8 or xs.max() / xs.min() < 10):
                # Label the values used: a log axis spanning less than a decade has no major
                # tick, and matplotlib would leave it without any label.
                ax.xaxis.set_major_locator(FixedLocator(xs))
                ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _p: f"{v:.3g}"))
                ax.xaxis.set_minor_locator(NullLocator())
            ax.xaxis.set_minor_formatter(NullFormatter())  # minor labels overlap on a decade
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def plot_omega0(rows: Sequence[Mapping[str, Any]], *, split_radius_mm: float = 75.0) -> Figure:
    """omega0/Omega against H/R_c, log axis, a line per series and pressure (the paper's Fig. 3)."""
    fig = Figure(figsize=(5, 3.5))
    ax = fig.subplots()
    for i, (name, group, h) in enumerate(_series(rows, split_radius_mm)):
        y = np.array([float(r["omega0_norm"]) for r in group])
        e = np.array([float(r.get("omega0_norm_err", math.nan)) for r in group])
        pos = y > 0
        ax.errorbar(
            h[pos],
            y[pos],
            yerr=np.where(np.isfinite(e), e, 0)[pos],
            fmt="o-",
            color=f"C{i}",
            label=name,
        )
    ax.set_yscale("log")
    ax.set_xlabel(r"$H/R_c$ (1)")
    ax.set_ylabel(r"$\omega_0/\Omega$ (1)")
    ax.legend(fontsize=7)
    return fig


def plot_speed_accuracy(
    rows: Sequence[Mapping[str, Any]],
    *,
    speed_key: str = "seconds",
    error_key: str = "rms_error",
    label_key: str = "method",
    title: str = "",
) -> Figure:
    """Speed against accuracy: one point per method/setting, both axes logarithmic.

    Parameters
    ----------
    rows : sequence of mappings
        Each with a time (`speed_key`, s; smaller is faster), an error (`error_key`; smaller is
        better) and a name (`label_key`). Rows whose error is NaN (the method failed) are drawn
        as crosses on the top edge, so a failure shows instead of vanishing.
    """
    fig = Figure(figsize=(5.5, 4))
    ax = fig.subplots()
    t = np.array([float(r[speed_key]) for r in rows])
    e = np.array([float(r[error_key]) for r in rows])
    ok = np.isfinite(e) & (e > 0) & np.isfinite(t) & (t > 0)
    ax.scatter(t[ok], e[ok], s=25)
    top = np.nanmax(e[ok]) * 2 if ok.any() else 1.0
    ax.scatter(
        t[~ok & np.isfinite(t)],
        np.full((~ok & np.isfinite(t)).sum(), top),
        marker="x",
        c="r",
        label="failed (NaN)",
    )
    for r, ti, ei, good in zip(rows, t, e, ok, strict=True):
        ax.annotate(
            str(r[label_key]),
            (ti, ei if good else top),
            fontsize=7,
            xytext=(3, 3),
            textcoords="offset points",
        )
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(f"{speed_key}")
    ax.set_ylabel(f"{error_key}")
    ax.set_title(title)
    if (~ok).any():
        ax.legend(fontsize=7)
    return fig

"""The paper's model-only figures: R_s against mu_rel (Fig. 5), delta against the grain size
(Fig. 6), and the model's bulk field omega(h, r) with its mean band (``model_field``).

Figs. 5 and 6 take zone_summary rows of model profiles, grouped by every parameter except the
one varied; ``model_field`` takes model.nc datasets that carry the bulk field.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import xarray as xr
from matplotlib.figure import Figure
from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter, NullLocator

from ._runs import _err, _fmt_p, _yerr, fmt_height

__all__ = ["fig5_mu_rel", "fig6_grain_size", "model_field"]


def _model_groups(
    rows: Sequence[Mapping[str, Any]], vary: str
) -> dict[tuple[float, ...], list[Mapping[str, Any]]]:
    """Model rows grouped by everything except `vary` (mu_rel or grain_diameter_mm)."""
    others = [
        k for k in ("fill_height_mm", "pressure_ratio", "mu_rel", "grain_diameter_mm") if k != vary
    ]
    out: dict[tuple[float, ...], list[Mapping[str, Any]]] = {}
    for r in rows:
        if not math.isfinite(_err(r, vary)):
            continue
        key = tuple(round(_err(r, k) if math.isfinite(_err(r, k)) else 0.0, 4) for k in others)
        out.setdefault(key, []).append(r)
    return {
        k: sorted(v, key=lambda r: _err(r, vary))
        for k, v in sorted(out.items())
        if len({_err(r, vary) for r in v}) >= 2
    }


def _model_vs(
    rows: Sequence[Mapping[str, Any]], *, vary: str, key: str, rc: float
) -> tuple[Figure, Any, np.ndarray]:
    fig = Figure(figsize=(6, 4.2))
    ax = fig.subplots()
    groups = _model_groups(rows, vary)
    xs_all = []
    for i, (k, group) in enumerate(groups.items()):
        x = np.array([_err(r, vary) for r in group])
        if vary == "grain_diameter_mm":
            x = x / rc
        y = np.array([_err(r, key) for r in group]) / rc
        e = np.array([_err(r, key.replace("_mm", "_err_mm")) for r in group]) / rc
        ok = np.isfinite(y)
        h, p = k[0], k[1]
        third = (
            f", mu$_{{rel}}$ = {k[2]:g}" if vary == "grain_diameter_mm" else f", d = {k[2]:g} mm"
        )
        ax.errorbar(
            x[ok],
            y[ok],
            yerr=_yerr(e[ok]),
            fmt="o-",
            color=f"C{i % 10}",
            ms=4,
            capsize=2,
            label=f"H/R$_c$ = {h / rc:.2f}, {_fmt_p(p)}{third}",
        )
        xs_all.append(x[ok])
    if groups:
        ax.legend(fontsize=6)
    ax.set_xscale("log")
    return fig, ax, np.concatenate(xs_all) if xs_all else np.array([])


def fig5_mu_rel(
    model_rows: Sequence[Mapping[str, Any]], *, split_radius_mm: float = 75.0
) -> Figure:
    """R_s/R_c against mu_rel, one line per (H, P), from the model (the paper's Fig. 5).

    Parameters
    ----------
    model_rows : sequence of mappings
        zone_summary rows of model profiles (``mu_rel``, ``grain_diameter_mm`` set); groups with
        two or more mu_rel values make lines. A point without a surface zone (closed band:
        R_s is NaN) is left out.
    """
    fig, ax, xs = _model_vs(model_rows, vary="mu_rel", key="R_s_mm", rc=split_radius_mm)
    _log_ticks(ax, xs)
    ax.set_xlabel(r"$\mu_{rel}$ (1)")
    ax.set_ylabel(r"$R_s/R_c$ (1)")
    ax.set_title("model: shear-zone centre against the bottom friction ratio", fontsize=9)
    fig.tight_layout()
    return fig


def _log_ticks(ax: Any, xs: np.ndarray) -> None:
    """Label a log axis at the data values when it spans less than a decade (else matplotlib
    leaves a short log axis without any label)."""
    xs = np.unique(np.round(xs[np.isfinite(xs) & (xs > 0)], 6))
    if xs.size == 0:
        return
    if xs.max() / xs.min() < 10 or xs.size <= 8:
        if xs.size > 6:  # at most six labels, spread evenly in log, so that they do not overlap
            xs = xs[np.unique(np.round(np.linspace(0, xs.size - 1, 6)).astype(int))]
        ax.xaxis.set_major_locator(FixedLocator(xs))
        ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v:.3g}"))
        ax.xaxis.set_minor_locator(NullLocator())
    ax.xaxis.set_minor_formatter(NullFormatter())


def fig6_grain_size(
    model_rows: Sequence[Mapping[str, Any]], *, split_radius_mm: float = 75.0
) -> Figure:
    """delta/R_c against d/R_c, one line per (H, P), from the model (the paper's Fig. 6).

    The log axis is labelled at the grain sizes used (they usually span less than a decade).
    """
    fig, ax, xs = _model_vs(
        model_rows, vary="grain_diameter_mm", key="delta_mm", rc=split_radius_mm
    )
    _log_ticks(ax, xs)
    ax.set_xlabel(r"$d/R_c$ (1)")
    ax.set_ylabel(r"$\delta/R_c$ (1)")
    ax.set_title("model: shear-zone width against the grain size", fontsize=9)
    fig.tight_layout()
    return fig


def model_field(cases: Sequence[xr.Dataset], *, titles: Sequence[str] = ()) -> Figure:
    """The model's bulk omega(h, r)/Omega with the mean band, one panel per case.

    Parameters
    ----------
    cases : sequence of xarray.Dataset
        model.nc datasets with ``omega_norm_field(h, r)`` (e.g. an open and a closed case).
        The mean band is the contour omega/Omega = 1/2 (white); the fraction of bands through
        each site is drawn as thin contours.
    titles : sequence of str
        A title per panel (default from the parameters and the closed fraction).
    """
    fig = Figure(figsize=(5.2 * len(cases), 3.6))
    axes = np.atleast_1d(fig.subplots(1, len(cases), squeeze=False)).ravel()
    for i, (ax, ds) in enumerate(zip(axes, cases, strict=True)):
        r = np.asarray(ds["r"], float)
        h = np.asarray(ds["h"], float)
        field = np.asarray(ds["omega_norm_field"], float)
        mesh = ax.pcolormesh(r, h, field, shading="nearest", cmap="viridis", vmin=0, vmax=1)
        if np.nanmin(field) < 0.5 < np.nanmax(field):
            ax.contour(r, h, field, levels=[0.5], colors="white", linewidths=1.5)
        if "band_density" in ds:
            dens = np.asarray(ds["band_density"], float)
            if np.nanmax(dens) > 0:
                ax.contour(
                    r, h, dens / np.nanmax(dens), levels=[0.1, 0.5], colors="orange", linewidths=0.6
                )
        cb = fig.colorbar(mesh, ax=ax)
        cb.set_label(r"$\omega/\Omega$ (1)")
        a = ds.attrs
        if i < len(titles):
            t = titles[i]
        else:
            cf = float(ds["closed_fraction"]) if "closed_fraction" in ds else math.nan
            t = (
                f"{fmt_height(float(a.get('fill_height_mm', math.nan)))}, "
                f"{_fmt_p(float(a.get('pressure_ratio', 0.0)))}, "
                f"mu$_{{rel}}$ = {float(a.get('mu_rel', math.nan)):g}; closed fraction {cf:.2f}"
            )
        ax.set_title(t, fontsize=8)
        ax.set_xlabel("r (mm)")
        ax.set_ylabel("h (mm)")
    fig.text(
        0.5,
        0.0,
        "white: mean band (omega = Omega/2); orange: 10 % and 50 % of the peak band density",
        ha="center",
        va="bottom",
        fontsize=7,
    )
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    return fig

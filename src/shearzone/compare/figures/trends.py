"""The paper's trend figures over (H, P): omega0 with the exponential fits to its tail (Fig. 3),
and the zone centre R_s and width delta with the 5/2 law, Gaussian and sqrt(H), H guides (Fig. 4).

Each quantity is drawn over the (H/R_c, P/P0) plane, against H per P and against P per H, the
measured runs as symbols with error bars and the model beside each run as a line.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from scipy.optimize import curve_fit

from ..decay import fit_exponential_decay
from ._runs import (
    _MARKERS,
    _P_TOL,
    FigureRun,
    _bottom_name,
    _bottoms,
    _err,
    _fmt_p,
    _group,
    _rc,
    _yerr,
    fmt_height,
)

__all__ = ["TAIL_BELOW", "fig3_omega0", "fig4_zone"]

#: omega0 below this fraction of Omega is the tail of the decay (the plateau at 1 is a no-slip
#: bottom: there is nothing to decay).
TAIL_BELOW = 0.5


def _plane(
    ax: Any, fig: Figure, runs: Sequence[FigureRun], values: np.ndarray, label: str, *, log: bool
) -> None:
    """Measured values over the (H/R_c, P/P0) plane, colour-coded, one marker per bottom."""
    from matplotlib.colors import LogNorm, Normalize

    rc = _rc(runs)
    ok = np.isfinite(values) & ((values > 0) if log else True)
    if not ok.any():
        ax.text(0.5, 0.5, "no finite value", transform=ax.transAxes, ha="center")
    else:
        lo, hi = float(np.min(values[ok])), float(np.max(values[ok]))
        if hi <= lo:
            hi = lo * 1.01 + 1e-12
        norm = LogNorm(lo, hi) if log else Normalize(lo, hi)
        sc = None
        for bottom in _bottoms(runs):
            sel = np.array([r.bottom == bottom for r in runs]) & ok
            if not sel.any():
                continue
            h = np.array([r.h_mm for r in runs])[sel] / rc
            p = np.array([r.p for r in runs])[sel]
            sc = ax.scatter(
                h,
                p,
                c=values[sel],
                norm=norm,
                cmap="viridis",
                s=70,
                marker=_MARKERS.get(bottom, "^"),
                edgecolors="k",
                label=_bottom_name(bottom),
            )
        cb = fig.colorbar(sc, ax=ax)
        cb.set_label(label)
        ax.legend(fontsize=6)
    ax.set_xlabel(r"$H/R_c$ (1)")
    ax.set_ylabel(r"$P/P_0$ (1)")


def _line_label(bottom: str, key: str, value: float, rc: float) -> str:
    what = _fmt_p(value) if key == "p" else fmt_height(value, rc)
    return f"{bottom + ', ' if bottom else ''}{what}"


def _trend(
    ax: Any,
    runs: Sequence[FigureRun],
    *,
    against: str,
    key: str,
    err_key: str | None,
    scale: float,
    log_y: bool = False,
) -> dict[tuple[str, float], tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """One line per bottom and fixed P (``against="h"``) or fixed H (``against="p"``): measured
    symbols with error bars, the model as a line of the same colour. Returns the measured
    (x, y, yerr) of each group."""
    rc = _rc(runs)
    fixed = "p" if against == "h" else "h"
    out = {}
    for i, ((bottom, value), group) in enumerate(_group(runs, fixed).items()):
        x = np.array([r.h_mm / rc if against == "h" else r.p for r in group])
        y = np.array([_err(r.row, key) for r in group]) / scale
        e = (
            np.array([_err(r.row, err_key) for r in group]) / scale
            if err_key
            else np.full(x.size, np.nan)
        )
        ok = np.isfinite(y) & ((y > 0) if log_y else True)
        color = f"C{i % 10}"
        if ok.any():
            ax.errorbar(
                x[ok],
                y[ok],
                yerr=_yerr(e[ok]),
                fmt=_MARKERS.get(bottom, "^"),
                mfc="none",
                color=color,
                capsize=2,
                label=_line_label(bottom, fixed, value, rc),
            )
        ym = np.array(
            [_err(r.model_row, key) if r.model_row is not None else math.nan for r in group]
        )
        ym = ym / scale
        okm = np.isfinite(ym) & ((ym > 0) if log_y else True)
        if okm.sum() >= 2:
            ax.plot(x[okm], ym[okm], "-", color=color, lw=1.2)
        elif okm.sum() == 1:
            ax.plot(x[okm], ym[okm], "_", color=color, ms=12, mew=1.5)
        out[(bottom, value)] = (x[ok], y[ok], e[ok])
    ax.plot([], [], "-", c="0.4", label="model (line, or bar for one point)")
    if log_y:
        ax.set_yscale("log")
    ax.set_xlabel(r"$H/R_c$ (1)" if against == "h" else r"$P/P_0$ (1)")
    return out


def _tail_fits(
    ax: Any,
    ax_alpha: Any,
    series: Mapping[tuple[str, float], tuple[np.ndarray, ...]],
    *,
    fixed: str,
    rc: float,
) -> None:
    """Exponential fits to the tail (omega0 < TAIL_BELOW) of each series, dashed, and their
    exponents against the fixed parameter in the lower panel."""
    alphas: dict[str, list[tuple[float, float, float]]] = {}
    for i, ((bottom, value), (x, y, e)) in enumerate(series.items()):
        tail = y < TAIL_BELOW
        if tail.sum() < 2:
            continue
        x_min = float(np.min(x[tail]))
        err = np.where(np.isfinite(e) & (e > 0), e, np.nan)
        use_err = bool(np.all(np.isfinite(err[tail])))
        fit = fit_exponential_decay(x, y, omega0_err=err if use_err else None, x_min=x_min)
        if not math.isfinite(fit.alpha):
            continue
        xx = np.linspace(x_min, float(np.max(x)), 50)
        ax.plot(xx, fit.amplitude * np.exp(-fit.alpha * xx), "--", color=f"C{i % 10}", lw=0.9)
        fv = value / rc if fixed == "h" else value
        alphas.setdefault(bottom, []).append((fv, fit.alpha, fit.alpha_err))
    for bottom, pts in alphas.items():
        pts.sort()
        fx, a, ae = (np.array(v) for v in zip(*pts, strict=True))
        ax_alpha.errorbar(
            fx,
            a,
            yerr=_yerr(ae),
            fmt=_MARKERS.get(bottom, "^") + "-",
            capsize=2,
            label=_bottom_name(bottom),
        )
    if alphas:
        ax_alpha.legend(fontsize=6)
    else:
        ax_alpha.text(
            0.5,
            0.5,
            "fewer than 2 tail points per line",
            transform=ax_alpha.transAxes,
            ha="center",
            fontsize=7,
        )
    ax_alpha.set_xlabel(r"$P/P_0$ (1)" if fixed == "p" else r"$H/R_c$ (1)")
    per = r"$H/R_c$" if fixed == "p" else r"$P/P_0$"
    ax_alpha.set_ylabel(rf"$\alpha$ (1, per unit {per})")


def fig3_omega0(runs: Sequence[FigureRun]) -> Figure:
    """omega0/Omega over (H, P), against H per P and against P per H (the paper's Fig. 3).

    (a) the measured omega0 over the (H/R_c, P/P0) plane (colour, log scale); (b) top:
    omega0 against H/R_c, one line per bottom and P, log axis, the model as solid lines and the
    exponential fit omega0 = A exp(-alpha H/R_c) to the tail (omega0 < 0.5 Omega) dashed;
    bottom: alpha against P/P0; (c) the same against P/P0 per H, alpha against H/R_c.
    """
    rc = _rc(runs)
    fig = Figure(figsize=(14, 6.5))
    gs = fig.add_gridspec(2, 3, height_ratios=(2, 1))
    ax_a = fig.add_subplot(gs[:, 0])
    o0 = np.array([_err(r.row, "omega0_norm") for r in runs])
    _plane(ax_a, fig, runs, o0, r"$\omega_0/\Omega$ (1)", log=True)
    ax_a.set_title(r"(a) measured $\omega_0/\Omega$", fontsize=9)
    for col, against, letter in ((1, "h", "b"), (2, "p", "c")):
        top = fig.add_subplot(gs[0, col])
        bot = fig.add_subplot(gs[1, col])
        series = _trend(
            top,
            runs,
            against=against,
            key="omega0_norm",
            err_key="omega0_norm_err",
            scale=1.0,
            log_y=True,
        )
        _tail_fits(top, bot, series, fixed="p" if against == "h" else "h", rc=rc)
        top.set_ylabel(r"$\omega_0/\Omega$ (1)")
        what = "H per P" if against == "h" else "P per H"
        top.set_title(
            f"({letter}) against {what}: symbols measured, lines model, dashed exp. tail",
            fontsize=9,
        )
        top.legend(fontsize=6)
    fig.tight_layout()
    return fig


def _gaussian(x: np.ndarray, amp: float, a: float) -> np.ndarray:
    return amp * np.exp(-(x**2) / (2 * a**2))


def fig4_zone(runs: Sequence[FigureRun]) -> Figure:
    """R_s and delta over (H, P), against H per P and P per H (the paper's Fig. 4).

    Top row R_s/R_c: (a) over the plane, (b) against H/R_c with the 5/2 law
    R_s/R_c = 1 - (H/R_c)^(5/2) (dotted) and a Gaussian A exp(-(H/R_c)^2 / 2a^2) fitted to the
    P = 0 points (dashed), (c) against P/P0. Bottom row the same for delta/R_c with the guides
    delta ~ sqrt(H) (dotted) and delta ~ H (dashed) through the P = 0 points. R_s, delta are the
    shear-rate estimates with their errors; solid lines the model.
    """
    rc = _rc(runs)
    fig = Figure(figsize=(15, 8))
    axes = fig.subplots(2, 3)
    for row, key, name in ((0, "R_s_mm", "R_s"), (1, "delta_mm", r"\delta")):
        vals = np.array([_err(r.row, key) for r in runs]) / rc
        _plane(axes[row, 0], fig, runs, vals, rf"${name}/R_c$ (1)", log=False)
        axes[row, 0].set_title(f"({'ad'[row]}) measured ${name}/R_c$", fontsize=9)
        err_key = key.replace("_mm", "_err_mm")
        s_h = _trend(axes[row, 1], runs, against="h", key=key, err_key=err_key, scale=rc)
        _trend(axes[row, 2], runs, against="p", key=key, err_key=err_key, scale=rc)
        for col, what in ((1, "H per P"), (2, "P per H")):
            axes[row, col].set_ylabel(rf"${name}/R_c$ (1)")
            axes[row, col].set_title(
                f"({'abcdef'[3 * row + col]}) against {what}: symbols measured, lines model",
                fontsize=9,
            )
        # Guides through the P = 0 points of the first bottom that has three or more.
        p0 = [v for (b, p), v in s_h.items() if abs(p) <= _P_TOL and v[0].size >= 2]
        ax = axes[row, 1]
        hx = np.concatenate([v[0] for v in p0]) if p0 else np.array([])
        if hx.size:
            xx = np.linspace(max(float(hx.min()) * 0.8, 1e-3), float(hx.max()) * 1.15, 100)
        if row == 0:
            xs = xx if hx.size else np.linspace(0.05, 0.7, 100)
            ax.plot(xs, 1 - xs**2.5, ":", c="k", label=r"$1-(H/R_c)^{5/2}$")
            for x, y, e in p0[:1]:
                if x.size >= 3:
                    sig = e if np.all(np.isfinite(e) & (e > 0)) else None
                    try:
                        popt, _ = curve_fit(
                            _gaussian, x, y, p0=(float(y.max()), 1.0), sigma=sig, maxfev=5000
                        )
                    except (RuntimeError, ValueError):
                        continue
                    ax.plot(
                        xx,
                        _gaussian(xx, *popt),
                        "--",
                        c="gray",
                        label=f"Gaussian fit (P = 0): a = {abs(popt[1]):.2f}",
                    )
        else:
            for x, y, _ in p0[:1]:
                mid = int(np.argsort(x)[x.size // 2])
                ax.plot(xx, y[mid] * np.sqrt(xx / x[mid]), ":", c="k", label=r"$\propto\sqrt{H}$")
                ax.plot(xx, y[mid] * xx / x[mid], "--", c="gray", label=r"$\propto H$")
        for col in (1, 2):
            axes[row, col].legend(fontsize=6)
    fig.tight_layout()
    return fig

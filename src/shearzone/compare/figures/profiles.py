"""The paper's profile figures: the surface displacement of one run (Fig. 1b) and omega/Omega
against r, measured beside the model (Fig. 2).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from ._runs import (
    _H_TOL_MM,
    _MARKERS,
    _P_TOL,
    H_REF_RC,
    FigureRun,
    _bottom_name,
    _bottoms,
    _err,
    _fmt_p,
    _profile_points,
    _rc,
    fmt_height,
)

__all__ = ["fig1b_displacement", "fig2_profiles"]


# --------------------------------------------------------------------------------------------
# Fig. 1b


def fig1b_displacement(
    frame: np.ndarray,
    profile: xr.Dataset,
    *,
    max_arrow_mm: float = 8.0,
    title: str = "",
) -> Figure:
    """The surface displacement field of one run drawn on its first frame (the paper's Fig. 1b).

    Arrows on a polar grid give the displacement r omega(r) dt along the circle over a time step
    dt chosen so that the longest arrow is `max_arrow_mm`; their colour is its length (mm).
    omega(r) is the run's measured profile (rings that could not be measured get no arrow).

    Parameters
    ----------
    frame : array (ny, nx)
        A grey frame of the run (first row at the top).
    profile : xarray.Dataset
        Its piv.nc dataset: ``omega_norm(r)``, ``valid(r)`` and the attributes ``center_px_x``,
        ``center_px_y``, ``mm_per_px``, ``omega_drive``, ``fps``, ``cell_radius_mm`` and
        ``rotation_sense_on_screen``.
    max_arrow_mm : float
        Length of the longest arrow (mm).
    """
    a = profile.attrs
    cx, cy = float(a["center_px_x"]), float(a["center_px_y"])
    s = float(a["mm_per_px"])
    big_omega = abs(float(a.get("omega_drive", 1.0)))
    fps = float(a.get("fps", math.nan))
    cell_r = float(a.get("cell_radius_mm", 100.0))
    rc = float(a.get("split_radius_mm", 75.0))
    sense = -1.0 if str(a.get("rotation_sense_on_screen", "ccw")) == "cw" else 1.0
    img = np.asarray(frame, float)
    ny, nx = img.shape[:2]
    # Image in mm about the axis, y up (row 0 at the top).
    extent = ((-0.5 - cx) * s, (nx - 0.5 - cx) * s, (cy - ny + 0.5) * s, (cy + 0.5) * s)
    r_m, w_m, _ = _profile_points(profile)
    fig = Figure(figsize=(6.2, 5.4))
    ax = fig.subplots()
    ax.imshow(img, cmap="gray", extent=extent, origin="upper", interpolation="nearest")
    speed = np.abs(w_m) * big_omega * r_m  # mm/s
    vmax = float(np.nanmax(speed)) if speed.size else math.nan
    if r_m.size >= 2 and vmax > 0:
        dt = max_arrow_mm / vmax
        rr = np.arange(4.0, min(cell_r - 3.0, float(r_m.max())), max(cell_r / 14.0, 2.0))
        xs, ys, us, vs = [], [], [], []
        for r0 in rr:
            if r0 < r_m.min():
                continue
            n_theta = max(int(2 * math.pi * r0 / (cell_r / 9.0)), 6)
            th = np.linspace(0, 2 * math.pi, n_theta, endpoint=False)
            disp = float(np.interp(r0, r_m, w_m)) * big_omega * r0 * dt * sense
            xs.append(r0 * np.cos(th))
            ys.append(r0 * np.sin(th))
            us.append(-disp * np.sin(th))
            vs.append(disp * np.cos(th))
        x, y, u, v = (np.concatenate(q) for q in (xs, ys, us, vs))
        mag = np.hypot(u, v)
        q = ax.quiver(
            x, y, u, v, mag, angles="xy", scale_units="xy", scale=1.0, cmap="viridis", width=0.006
        )
        cb = fig.colorbar(q, ax=ax, fraction=0.046, pad=0.04)
        cb.set_label("displacement (mm)")
        frames = f", {dt * fps:.0f} frames" if math.isfinite(fps) else ""
        step = f"over dt = {dt:.3g} s{frames}, from the measured omega(r)"
    else:
        step = "no measured ring: no displacement drawn"
    t = np.linspace(0, 2 * math.pi, 200)
    ax.plot(5.0 * np.cos(t), 5.0 * np.sin(t), "-", c="red", lw=1.5, label="r = 5 mm (omega$_0$)")
    ax.plot(rc * np.cos(t), rc * np.sin(t), "--", c="orange", lw=1.0, label="r = R$_c$")
    ax.plot(cell_r * np.cos(t), cell_r * np.sin(t), ":", c="white", lw=1.0, label="wall, r = R")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_aspect("equal")
    ax.legend(fontsize=7, loc="lower left")
    ax.set_title((title + "\n" if title else "") + f"surface displacement {step}", fontsize=9)
    return fig


# --------------------------------------------------------------------------------------------
# Fig. 2


def _draw_profile(ax: Any, run: FigureRun, color: str, label: str) -> None:
    r, w, e = _profile_points(run.profile)
    ax.errorbar(
        r,
        w,
        yerr=e,
        fmt=_MARKERS.get(run.bottom, "^"),
        ms=2.5,
        mfc="none",
        color=color,
        elinewidth=0.6,
        label=label,
    )
    if run.model is not None:
        ax.plot(np.asarray(run.model["r"]), np.asarray(run.model["omega_norm"]), "-", c=color)


def fig2_profiles(runs: Sequence[FigureRun], *, h_ref_rc: float = H_REF_RC) -> Figure:
    """omega/Omega against r (the paper's Fig. 2): symbols measured, lines the model.

    One row per bottom; column (a) the runs at P = 0 (several H), column (b) the runs at
    H = `h_ref_rc` R_c (several P). The model line of a run is the model profile at its fitted
    mu_rel (its value in the legend).
    """
    rc = _rc(runs)
    bottoms = _bottoms(runs)
    fig = Figure(figsize=(10, 3.6 * len(bottoms)))
    axes = fig.subplots(len(bottoms), 2, squeeze=False)
    for row_axes, bottom in zip(axes, bottoms, strict=True):
        mine = [r for r in runs if r.bottom == bottom]
        at_p0 = sorted((r for r in mine if abs(r.p) <= _P_TOL), key=lambda r: r.h_mm)
        at_h = sorted(
            (r for r in mine if abs(r.h_mm - h_ref_rc * rc) <= max(_H_TOL_MM, 0.005 * rc)),
            key=lambda r: r.p,
        )
        for ax, group, letter, what in (
            (row_axes[0], at_p0, "a", "P = 0, several H"),
            (row_axes[1], at_h, "b", f"H = {h_ref_rc:g} R$_c$, several P"),
        ):
            for i, run in enumerate(group):
                lab = (
                    fmt_height(run.h_mm, rc)
                    if letter == "a"
                    else f"{_fmt_p(run.p)}, {round(run.h_mm, 2):g} mm"
                )
                fit = _err(run.row, "mu_rel_fit")
                if run.model is not None:
                    mu = float(run.model.attrs.get("mu_rel", fit))
                    lab += f"; model mu$_{{rel}}$ = {mu:.3g}"
                _draw_profile(ax, run, f"C{i}", lab)
            if not group:
                ax.text(0.5, 0.5, "no run", transform=ax.transAxes, ha="center")
            ax.set_title(f"({letter}) {_bottom_name(bottom)}: {what}", fontsize=9)
            ax.set_xlabel("r (mm)")
            ax.set_ylabel(r"$\omega/\Omega$ (1)")
            if group:
                ax.legend(fontsize=6)
    fig.text(
        0.5, 0.0, "symbols: measured (PIV); lines: model", ha="center", va="bottom", fontsize=8
    )
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    return fig

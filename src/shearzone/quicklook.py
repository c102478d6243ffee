"""A quick look at one PIV run: a summary line, the profile figure and a calibration overlay.

``shearzone piv`` prints :func:`piv_summary_line` on success; ``shearzone show piv.nc`` calls
:func:`show_piv`, which writes ``<name>_profile.png`` (omega/Omega against r with errors) and
``<name>_calibration.png`` (the first frame with the detected wall circle, the axis and the
rings, valid in green and refused in red), so a user sees at a glance whether the calibration is
right.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from shearzone.compare.figures import plot_profiles, save_figure
from shearzone.errors import InputError

__all__ = ["calibration_overlay", "piv_summary_line", "show_piv"]

_SOURCES = {
    "given": "given",
    "wall": "found from the wall",
    "wall+flow": "found from the wall, refined by the flow",
}


def _source(ds: xr.Dataset, key: str) -> str:
    v = str(ds.attrs.get(key, "?"))
    return _SOURCES.get(v, v)


def _scale_check_note(ds: xr.Dataset) -> str:
    """How a given scale compared with the wall seen in the image (empty if not given)."""
    if str(ds.attrs.get("scale_source", "")) != "given":
        return ""
    rel = float(ds.attrs.get("scale_check_rel", math.nan))
    err = float(ds.attrs.get("scale_check_rel_err", math.nan))
    if not math.isfinite(rel):
        return " (not checked: the wall was not found in the image)"
    return f" (the wall reads {100 * rel:+.2f} +- {100 * err:.2f} % off it)"


def piv_summary_line(ds: xr.Dataset) -> str:
    """One line: omega0/Omega with its error, rings valid, axis and scale and where they came from.

    A given scale says how the wall seen in the image agrees with it, or that it could not be
    checked (no wall found: small or blurred footage).

    Parameters
    ----------
    ds : xarray.Dataset
        A piv.nc dataset.
    """
    big = abs(float(ds.attrs.get("omega_drive", math.nan)))
    o0 = float(ds["omega0_norm"]) if "omega0_norm" in ds else math.nan
    o0e = float(ds["omega0_err"]) / big if "omega0_err" in ds and big > 0 else math.nan
    valid = np.asarray(ds["valid"]).astype(bool) if "valid" in ds else np.ones(ds.sizes["r"], bool)
    cx = float(ds.attrs.get("center_px_x", math.nan))
    cy = float(ds.attrs.get("center_px_y", math.nan))
    s = float(ds.attrs.get("mm_per_px", math.nan))
    return (
        f"omega0/Omega = {o0:.4g} +- {o0e:.2g}; {int(valid.sum())}/{valid.size} rings valid; "
        f"axis ({cx:.1f}, {cy:.1f}) px {_source(ds, 'center_source')}; "
        f"scale {s:.4g} mm/px {_source(ds, 'scale_source')}{_scale_check_note(ds)}"
    )


def _first_frame(ds: xr.Dataset) -> np.ndarray | None:
    from shearzone.piv import FrameSequence

    src = str(ds.attrs.get("source", ""))
    if not src or not Path(src).exists():
        return None
    try:
        frames = FrameSequence(src, start=int(ds.attrs.get("frame_start", 0)))
        return np.asarray(frames[0], float)
    except (InputError, OSError, IndexError, ValueError):
        return None


def calibration_overlay(ds: xr.Dataset, frame: np.ndarray) -> Figure:
    """The first frame with the detected wall circle, the axis and the ring edges.

    Parameters
    ----------
    ds : xarray.Dataset
        A piv.nc dataset (attributes ``center_px_x``, ``center_px_y``, ``mm_per_px``,
        ``cell_radius_mm``, ``wall_radius_px``; ``r_bounds`` and ``valid``).
    frame : array (ny, nx)
        A grey frame of the run.
    """
    a = ds.attrs
    cx, cy, s = float(a["center_px_x"]), float(a["center_px_y"]), float(a["mm_per_px"])
    wall_px = float(a.get("wall_radius_px", math.nan))
    cell_r = float(a.get("cell_radius_mm", 100.0))
    fig = Figure(figsize=(6.5, 6.0))
    ax = fig.subplots()
    ax.imshow(frame, cmap="gray", origin="upper", interpolation="nearest")
    t = np.linspace(0, 2 * math.pi, 400)
    if math.isfinite(wall_px):
        ax.plot(
            cx + wall_px * np.cos(t),
            cy + wall_px * np.sin(t),
            "-",
            c="cyan",
            lw=1.2,
            label=f"detected wall, {wall_px:.1f} px (fit rms "
            f"{float(a.get('wall_fit_rms_px', math.nan)):.2g} px)",
        )
    else:
        rpx = cell_r / s
        ax.plot(
            cx + rpx * np.cos(t),
            cy + rpx * np.sin(t),
            "--",
            c="cyan",
            lw=1.2,
            label=f"R = {cell_r:g} mm at the given scale",
        )
    if "r_bounds" in ds:
        edges = np.asarray(ds["r_bounds"], float)
        valid = np.asarray(ds["valid"]).astype(bool) if "valid" in ds else np.ones(len(edges), bool)
        step = max(1, len(edges) // 12)
        for i in range(0, len(edges), step):
            outer = edges[i, 1] / s
            c = "lime" if valid[i] else "red"
            ax.plot(cx + outer * np.cos(t), cy + outer * np.sin(t), "-", c=c, lw=0.5)
        bad = ~valid
        if bad.any():
            ax.plot([], [], "-", c="red", lw=0.8, label=f"{int(bad.sum())} ring(s) refused")
        ax.plot([], [], "-", c="lime", lw=0.8, label=f"every {step}th ring edge (valid)")
    r5 = float(a.get("piv_omega0_radius_mm", 5.0)) / s
    ax.plot(cx + r5 * np.cos(t), cy + r5 * np.sin(t), "-", c="red", lw=1.5, label="omega0 disk")
    ax.plot(
        [cx],
        [cy],
        "+",
        c="yellow",
        ms=14,
        mew=2,
        label=f"axis ({cx:.1f}, {cy:.1f}) px, {_source(ds, 'center_source')}",
    )
    ax.set_xlabel("x (px)")
    ax.set_ylabel("y (px)")
    ax.set_title(f"calibration: {s:.4g} mm/px, {_source(ds, 'scale_source')}", fontsize=9)
    ax.legend(fontsize=6, loc="lower left")
    return fig


def show_piv(
    path: str | os.PathLike[str], *, outdir: str | os.PathLike[str] | None = None
) -> list[Path]:
    """Write the profile figure and the calibration overlay of a piv.nc.

    Parameters
    ----------
    path : path-like
        The piv.nc.
    outdir : path-like, optional
        Folder for the figures (default: beside the piv.nc).

    Returns
    -------
    list of pathlib.Path
        The written PNG files (no overlay when the frames recorded in ``source`` are gone).
    """
    p = Path(path)
    try:
        ds = xr.load_dataset(p)
    except FileNotFoundError:
        raise InputError(f"{p}: no such file") from None
    except (OSError, ValueError) as exc:
        raise InputError(f"{p}: not a readable netCDF file ({exc})") from None
    if "omega_norm" not in ds or "mm_per_px" not in ds.attrs:
        raise InputError(f"{p}: not a piv.nc (no omega_norm or mm_per_px)")
    out = Path(outdir) if outdir is not None else p.parent
    out.mkdir(parents=True, exist_ok=True)
    written = [
        save_figure(plot_profiles([ds], title=piv_summary_line(ds)), out / f"{p.stem}_profile.png")
    ]
    frame = _first_frame(ds)
    if frame is not None:
        written.append(
            save_figure(calibration_overlay(ds, frame), out / f"{p.stem}_calibration.png")
        )
    return written

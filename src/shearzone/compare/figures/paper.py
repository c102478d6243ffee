"""The paper's figure set: one figure per file, PNG and PDF, every axis with its unit.

=====================  ==========================================================================
file (``.png/.pdf``)   what it shows
=====================  ==========================================================================
fig1b_displacement     the surface displacement over a time step, from the measured omega(r), on
                       the run's first frame; the 5 mm disk over which omega0 is averaged in red
fig2_profiles          omega/Omega against r: (a) P = 0 at several H, (b) H = 0.27 R_c at several
                       P; one row per bottom (smooth, rough); symbols measured, lines the model
fig3_omega0            (a) omega0 over the (H, P) plane; (b) omega0 against H per P, (c) against P
                       per H, log axes, the exponential tails dashed and their exponent alpha below
fig4_zone              R_s and delta: over (H, P), against H per P, against P per H; the 5/2 law,
                       the Gaussian fit (P = 0) and the sqrt(H), H guides
fig5_mu_rel            R_s/R_c against mu_rel for several (H, P), from the model
fig6_grain_size        delta/R_c against d/R_c for several (H, P), from the model
model_field            the model's bulk omega(h, r)/Omega with the mean band (omega = Omega/2),
                       an open and a closed (dome) case
=====================  ==========================================================================

Units: lengths in mm; H/R_c, P/P0, omega/Omega, mu_rel and alpha (per unit of H/R_c or P/P0) are
ratios, labelled ``(1)``. A figure whose data are missing (no model at two mu_rel, one d only, no
frame) is not drawn; :func:`write_paper_figures` says why in its result and in ``figures.txt``.

This module names the set, picks its inputs (the first frame, the model field cases) and writes
it. The figures are drawn by :mod:`.profiles` (Figs. 1b, 2), :mod:`.trends` (Figs. 3, 4) and
:mod:`.model` (Figs. 5, 6, model_field), on the runs of :mod:`._runs`; their public names are
importable from here too.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from shearzone._files import write_text_atomic

from ._basic import save_figure
from ._runs import H_REF_RC as H_REF_RC
from ._runs import FigureRun, _bottom_name, _fmt_p, _rc, fmt_height
from .model import _model_groups, fig5_mu_rel, fig6_grain_size, model_field
from .profiles import fig1b_displacement, fig2_profiles
from .trends import TAIL_BELOW as TAIL_BELOW
from .trends import fig3_omega0, fig4_zone

__all__ = [
    "FIGURE_NAMES",
    "FigureRun",
    "fig1b_displacement",
    "fig2_profiles",
    "fig3_omega0",
    "fig4_zone",
    "fig5_mu_rel",
    "fig6_grain_size",
    "fmt_height",
    "model_field",
    "write_paper_figures",
]

FIGURE_NAMES = (
    "fig1b_displacement",
    "fig2_profiles",
    "fig3_omega0",
    "fig4_zone",
    "fig5_mu_rel",
    "fig6_grain_size",
    "model_field",
)


_IMAGE_SUFFIXES = (".png", ".tif", ".tiff", ".jpg", ".jpeg", ".bmp")


def read_first_frame(folder: str | os.PathLike[str]) -> np.ndarray | None:
    """The first frame (natural sort) of a frame folder as a grey array, or None.

    ``compare`` knows the piv.nc, not the PIV code: this reads the one image Fig. 1b draws on
    directly (OpenCV), from the folder recorded in the piv.nc's ``source`` attribute.
    """
    import re

    import cv2

    path = Path(folder)
    if not str(folder) or not path.is_dir():
        return None

    def natural(p: Path) -> list[Any]:
        return [int(t) if t.isdigit() else t.lower() for t in re.split(r"(\d+)", p.name)]

    files = sorted((p for p in path.iterdir() if p.suffix.lower() in _IMAGE_SUFFIXES), key=natural)
    for f in files[:1]:
        img = cv2.imread(str(f), cv2.IMREAD_GRAYSCALE | cv2.IMREAD_ANYDEPTH)
        if img is not None:
            return img
    return None


def pick_field_cases(models: Sequence[xr.Dataset]) -> list[xr.Dataset]:
    """An open and a closed (dome) case from the model datasets that carry a bulk field.

    Open: closed fraction below 1/2, the one nearest the paper's H = 0.27 R_c, P = 0 and the
    largest mu_rel. Closed: closed fraction above 1/2, the one whose bulk turns most (a dome
    over the disk, not a band sliding along the bottom, under which nothing turns).
    """
    with_field = [m for m in models if "omega_norm_field" in m and "closed_fraction" in m]

    def attr(m: xr.Dataset, k: str, default: float) -> float:
        v = float(m.attrs.get(k, default))
        return default if math.isnan(v) else v

    opened = [m for m in with_field if float(m["closed_fraction"]) < 0.5]
    closed = [m for m in with_field if float(m["closed_fraction"]) > 0.5]
    out = []
    if opened:
        out.append(
            min(
                opened,
                key=lambda m: (
                    round(
                        abs(
                            attr(m, "fill_height_mm", 0) / attr(m, "split_radius_mm", 75) - H_REF_RC
                        ),
                        2,
                    ),
                    attr(m, "pressure_ratio", 0.0),
                    -attr(m, "mu_rel", 1.0),
                ),
            )
        )
    if closed:
        out.append(max(closed, key=lambda m: float(np.nanmean(m["omega_norm_field"]))))
    return out


def write_paper_figures(
    outdir: str | os.PathLike[str],
    runs: Sequence[FigureRun],
    *,
    model_rows: Sequence[Mapping[str, Any]] = (),
    field_cases: Sequence[xr.Dataset] = (),
    frame: tuple[np.ndarray, FigureRun] | None = None,
    formats: Sequence[str] = ("png", "pdf"),
    path_for: Callable[[Path], Path] | None = None,
) -> dict[str, str]:
    """Write the paper's figure set into `outdir` (created), one figure per file per format.

    Parameters
    ----------
    outdir : path-like
        Folder for ``<name>.png``, ``<name>.pdf`` and ``figures.txt`` (what was drawn, what was
        not and why).
    runs : sequence of FigureRun
        The measured runs (Figs. 2, 3, 4).
    model_rows : sequence of mappings
        zone_summary rows of model profiles (Figs. 5, 6).
    field_cases : sequence of xarray.Dataset
        Model datasets for ``model_field`` (see :func:`pick_field_cases`).
    frame : (array, FigureRun), optional
        A frame of one run and that run, for Fig. 1b.
    formats : sequence of str
        File types.
    path_for : callable, optional
        Maps each target file to the path actually written (e.g. the temporary name of an
        :class:`~shearzone._files.AtomicOutputs`, so that all files appear together); default
        the target itself, each file written atomically.

    Returns
    -------
    dict of str to str
        For each name of :data:`FIGURE_NAMES`: ``"written"`` or why it was not drawn.
    """
    out = Path(outdir)
    if path_for is None:
        out.mkdir(parents=True, exist_ok=True)
    where = path_for or (lambda p: p)
    rc = _rc(runs) if runs else 75.0
    status: dict[str, str] = {}

    def save(name: str, fig: Figure) -> None:
        for ext in formats:
            save_figure(fig, where(out / f"{name}.{ext}"))
        status[name] = "written"

    if frame is not None:
        img, run = frame
        t = f"{_bottom_name(run.bottom)}, {fmt_height(run.h_mm, rc)}, {_fmt_p(run.p)}"
        save("fig1b_displacement", fig1b_displacement(img, run.profile, title=t))
    else:
        status["fig1b_displacement"] = "no frame of any run could be read"
    if runs:
        save("fig2_profiles", fig2_profiles(runs))
        save("fig3_omega0", fig3_omega0(runs))
        save("fig4_zone", fig4_zone(runs))
    else:
        for n in ("fig2_profiles", "fig3_omega0", "fig4_zone"):
            status[n] = "no measured profile"
    if _model_groups(model_rows, "mu_rel"):
        save("fig5_mu_rel", fig5_mu_rel(model_rows, split_radius_mm=rc))
    else:
        status["fig5_mu_rel"] = "no (H, P) with model profiles at two or more mu_rel"
    if _model_groups(model_rows, "grain_diameter_mm"):
        save("fig6_grain_size", fig6_grain_size(model_rows, split_radius_mm=rc))
    else:
        status["fig6_grain_size"] = "no (H, P, mu_rel) with model profiles at two or more d"
    if field_cases:
        save("model_field", model_field(field_cases))
        if len(field_cases) < 2:
            status["model_field"] = "written (one case only: no model on the other side of 1/2)"
    else:
        status["model_field"] = "no model dataset with omega_norm_field and closed_fraction"
    lines = [f"{name}: {status[name]}" for name in FIGURE_NAMES]
    text = "\n".join(lines) + "\n"
    if path_for is None:
        write_text_atomic(text, out / "figures.txt")
    else:
        path_for(out / "figures.txt").write_text(text, encoding="utf-8")
    return status

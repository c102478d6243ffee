"""``run_piv``: a frame folder or video to ``piv.nc``, the one function behind ``shearzone piv``."""

from __future__ import annotations

import dataclasses
import math
import os
import threading
import warnings
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from shearzone._files import check_output_file, write_netcdf_atomic
from shearzone.errors import InputError
from shearzone.experiment import Experiment, merge_overrides, read_experiment

from ._params import PivParams
from .calibration import Calibration, calibrate, given_calibration
from .centre import check_center
from .frames import FrameSequence, frames_at
from .order import check_order
from .profile import measure_profile
from .spectrum import texture_spectrum_or_none

__all__ = ["run_piv"]

#: Fewest frames a run can use: two pairs at lag 1, one for each of the two blocks of pairs whose
#: scatter gives omega_err (:func:`shearzone.piv.accumulate.block_plan` finds no plan for fewer).
MIN_FRAMES = 3

#: Most bytes of decoded frames kept from the start-up checks for the measurement (the checks
#: read about 50 frames: 50 MB at 1000 x 1000 px, 8 bits).
KEEP_DECODED_BYTES = 512 * 2**20

_EXP_FIELDS = {f.name for f in dataclasses.fields(Experiment)}
_PIV_FIELDS = {f.name for f in dataclasses.fields(PivParams)}
#: One run_piv at a time in a process (see its Notes).
_RUN_LOCK = threading.Lock()


def _first_gap(frames: FrameSequence) -> str:
    """The name of the frame that the first missing one follows."""
    k = int(np.flatnonzero(np.diff(frames.times) > 1)[0])
    return frames.names[k]


def _calibration_frames(frames: FrameSequence, n: int = 5) -> np.ndarray:
    """A few frames spread over the video, stacked (the wall search measures the grain
    texture on each, so that moving grains keep it, and traces the wall on their mean)."""
    idx = np.unique(np.linspace(0, len(frames) - 1, min(n, len(frames))).round().astype(int))
    return np.stack(frames_at(frames, idx))


#: Bias of the wall's traced edge (px) when the method that found it does not say
#: (:data:`~shearzone.piv.calibration.STEP_EDGE_BIAS_PX`, ``RAY_EDGE_BIAS_PX``): grains touching
#: the wall move it (measured up to 0.26 px outwards on shearzone.data_synthetic at 400-600 px,
#: ``bench/bench_wall_bias.py``; 0.5 px on a real gravel photograph at 1000 px, issue 9).
WALL_EDGE_BIAS_PX = 0.4
#: Systematic of the flow's axis, each component, in grain diameters: lamp-facing highlights
#: displace each grain's texture towards the lamp, so the texture turns about an axis a fraction
#: of a grain off the cell's. Measured: 0.03-0.075 grain a component on data_synthetic (400-2000
#: px); on the independent renderer (1000 px, 10 px grains, seeds 501-506, true axis given) the
#: flow put it (+0.92..+1.17, +0.36..+0.88) px off, 0.09-0.12 and 0.04-0.09 grain (issue 9).
FLOW_AXIS_BIAS_GRAIN = 0.1


def _wall_radius_rel_err(cal: Calibration) -> float:
    """Relative standard error of the wall's radius (fit scatter and edge bias); NaN when the
    wall was not measured."""
    if cal.n_edge_points <= 0 or not np.isfinite(cal.wall_radius_px):
        return float("nan")
    bias = cal.wall_edge_bias_px if np.isfinite(cal.wall_edge_bias_px) else WALL_EDGE_BIAS_PX
    sd_r = float(np.hypot(cal.wall_fit_rms_px / np.sqrt(cal.n_edge_points), bias))
    return sd_r / cal.wall_radius_px


def _given_scale_check(cal: Calibration, cell_radius_mm: float) -> tuple[float, float]:
    """How far a given scale puts the wall seen in the image from ``cell_radius_mm``.

    Returns ``(rel, rel_err)``: ``R_px * mm_per_px / cell_radius_mm - 1`` and the wall's own
    relative error; NaN when the scale was not given or the wall was not seen. A given scale
    0.3 % off moves every ring by 0.3 % of its radius, which inside the shear zone is a few
    1e-3 of omega: more than the statistical errors, and invisible to them (issue 9).
    """
    if cal.scale_source != "given":
        return float("nan"), float("nan")
    err = _wall_radius_rel_err(cal)
    if not np.isfinite(err):
        return float("nan"), float("nan")
    return float(cal.wall_radius_px * cal.mm_per_px / cell_radius_mm - 1.0), err


def _calibration_errors(
    cal: Calibration,
    centre: dict[str, Any],
    scale_check: tuple[float, float],
    *,
    grain_diameter_mm: float,
) -> tuple[float, float]:
    """Standard errors of the scale (relative) and of each axis component (px) of `cal`.

    A given scale is taken as exact while the wall seen in the image agrees with it within the
    wall's own standard error (`scale_check`, from :func:`_given_scale_check`); beyond that the
    disagreement is the scale's error (a scale 0.3 % off is within three of the wall's errors at
    500 px, not provably wrong, yet it moves the shear zone's rings by more than their
    statistical errors: stability map, issue 9)."""
    scale = 0.0
    if cal.scale_source == "wall":
        scale = _wall_radius_rel_err(cal)
        scale = 0.0 if not np.isfinite(scale) else scale
    else:
        rel, rel_err = scale_check
        if np.isfinite(rel) and abs(rel) > rel_err:
            scale = float(np.hypot(rel, rel_err))
    axis = 0.0
    if cal.center_source.endswith("+flow"):
        bias_px = FLOW_AXIS_BIAS_GRAIN * grain_diameter_mm / cal.mm_per_px
        axis = float(np.hypot(centre.get("center_check_err_px", 0.0), bias_px))
    elif cal.center_source == "wall" and cal.n_edge_points > 0:
        axis = cal.wall_center_err_px
        if not np.isfinite(axis):
            axis = cal.wall_fit_rms_px / np.sqrt(cal.n_edge_points / 2)
    # a given axis the flow did not move is taken as given: the flow's own offset there (its
    # lamp-facing systematic) is no evidence against it
    return float(scale), float(axis)


def _fps_from_video(exp: Experiment, src: Path, frames: FrameSequence) -> Experiment:
    """Take fps from the video container when not given; warn when the two disagree."""
    found = frames.video_fps
    if found is None:
        return exp
    if exp.fps is None:
        return dataclasses.replace(exp, fps=found)
    if abs(exp.fps - found) > 1e-3 * found:
        warnings.warn(
            f"{src}: fps {exp.fps:g} given, but the video container says {found:g}; "
            f"using {exp.fps:g}",
            stacklevel=3,
        )
    return exp


def _checks(
    frames: FrameSequence,
    exp: Experiment,
    params: PivParams,
    cal: Calibration,
    cal_frames: np.ndarray,
) -> tuple[Calibration, dict[str, Any], Any]:
    """The texture spectrum, the frame-order check and the axis check against the flow.

    Returns ``(cal, centre_attrs, spectrum)``: `cal` with the axis the flow refined (if it did),
    the check's attributes and the texture spectrum.
    """
    grain_px = exp.grain_diameter_mm / cal.mm_per_px
    # the texture's spectrum on the first two calibration frames (the first, and one a quarter
    # into the video) sets the prefilter of the order check and of the measurement
    spectrum = texture_spectrum_or_none(
        cal_frames[:2], cal.center_px, exp.cell_radius_mm / cal.mm_per_px
    )
    check_order(
        frames,
        cal.center_px,
        cal.mm_per_px,
        cell_radius_mm=exp.cell_radius_mm,
        prefilter_sigma_px=params.prefilter_for(grain_px, spectrum),
    )
    center = cal.center_px
    centre_attrs: dict[str, Any] = {}
    if params.refine_center:
        given = exp.center_px is not None
        # a given axis is checked like a found one; the flow's own offset from the lamp-facing
        # highlights (~0.06 grain) sets how small an offset it may act on. A found axis is
        # moved only for gross offsets: beyond 1.5 px, and beyond three standard errors of
        # the difference of two estimates, the wall's centre (its stated error) and the
        # flow's (its systematic, FLOW_AXIS_BIAS_GRAIN)
        if given:
            min_offset = max(0.5, 0.15 * grain_px)
        else:
            wall_err = cal.wall_center_err_px if np.isfinite(cal.wall_center_err_px) else 0.0
            min_offset = max(1.5, 3.0 * math.hypot(wall_err, FLOW_AXIS_BIAS_GRAIN * grain_px))
        chk = check_center(
            frames,
            center,
            cal.mm_per_px,
            fps=exp.fps,
            cell_radius_mm=exp.cell_radius_mm,
            min_offset_px=min_offset,
        )
        centre_attrs = {
            "center_check_offset_px_x": chk.offset_px[0],
            "center_check_offset_px_y": chk.offset_px[1],
            "center_check_err_px": chk.err_px,
        }
        what = "given axis" if given else "wall's centre"
        if chk.refined:
            center = chk.center_px
            cal = dataclasses.replace(
                cal, center_px=center, center_source="given+flow" if given else "wall+flow"
            )
            if given:
                warnings.warn(
                    f"the flow's axis is ({chk.offset_px[0]:+.2f}, {chk.offset_px[1]:+.2f}) px "
                    f"off the given axis; using the flow's axis ({center[0]:.2f}, "
                    f"{center[1]:.2f})",
                    stacklevel=3,
                )
        elif chk.significant:
            warnings.warn(
                f"the flow suggests the axis is off the {what} by "
                f"({chk.offset_px[0]:.2f}, {chk.offset_px[1]:.2f}) px; not applied",
                stacklevel=3,
            )
    return cal, centre_attrs, spectrum


def run_piv(
    frames_path: str | os.PathLike[str],
    *,
    output: str | os.PathLike[str] | None = None,
    overwrite: bool = False,
    experiment: str | os.PathLike[str] | None = None,
    frame_start: int = 0,
    frame_stop: int | None = None,
    frame_step: int = 1,
    progress: bool | None = None,
    **overrides: Any,
) -> xr.Dataset:
    """Measure omega(r) and omega0 from a frame folder or a video and optionally write ``piv.nc``.

    Parameters
    ----------
    frames_path : path-like
        Frame folder (natural-sorted images) or video file.
    output : path-like, optional
        Where to write ``piv.nc`` (atomically); nothing is written on error.
    overwrite : bool
        Replace an existing `output`.
    experiment : path-like, optional
        An ``experiment.toml``; default: the one in the frame folder (or beside the video).
    frame_start, frame_stop, frame_step : int
        Frame range and stride (slice semantics).
    progress : bool, optional
        Progress bar on stderr (default: when it is a terminal).
    **overrides
        Fields of :class:`~shearzone.experiment.Experiment` (``fps``, ``omega_drive``,
        ``center_px``, ``mm_per_px``, ``cell_radius_mm``, ...) override the TOML file; fields of
        :class:`~shearzone.piv.PivParams` (``ring_width_mm``, ...) set the method. None means
        "not given".

    Returns
    -------
    xarray.Dataset
        The ``piv.nc`` content.

    Raises
    ------
    FrameError, CalibrationError, InputError
        Bad input, with a message naming the file or option.

    Notes
    -----
    Runs called from several threads of one process wait for each other: a run sets the
    process's OpenCV and numba thread counts and catches warnings (both process-wide), and
    uses every core by itself.
    """
    # one run at a time in a process: a run sets what is the process's (the OpenCV and numba
    # thread counts, single_threaded; the warnings it catches), and uses every core itself
    with _RUN_LOCK:
        src = Path(frames_path)
        if not src.exists():
            raise InputError(f"{src}: no such frame folder or video")
        unknown = sorted(set(overrides) - _EXP_FIELDS - _PIV_FIELDS)
        if unknown:
            raise InputError(f"unknown option(s): {', '.join(unknown)}")
        if output is not None:
            check_output_file(output, force=overwrite)
        if experiment is not None:
            exp = read_experiment(experiment)
        elif src.is_dir():
            exp = read_experiment(src)
        else:
            toml = src.parent / "experiment.toml"
            exp = read_experiment(toml) if toml.exists() else Experiment()
        exp = merge_overrides(exp, **{k: v for k, v in overrides.items() if k in _EXP_FIELDS})
        params = PivParams().replace(**{k: v for k, v in overrides.items() if k in _PIV_FIELDS})
        # a video's frame times are read on the camera's period where its rate is given
        frames = FrameSequence(
            src, start=frame_start, stop=frame_stop, step=frame_step, fps=exp.fps
        )
        # the checks below read about 50 frames that the measurement reads again: decoded once
        frames.keep_decoded(KEEP_DECODED_BYTES)
        exp = _fps_from_video(exp, src, frames)
        missing = [
            f"{name} (--{name.replace('_', '-')})"
            for name in ("fps", "omega_drive")
            if getattr(exp, name) is None
        ]
        if missing:
            raise InputError(
                f"{src}: not given: {', '.join(missing)}; set "
                f"{'it' if len(missing) == 1 else 'them'} in experiment.toml or as options"
            )
        if len(frames) < MIN_FRAMES:
            raise InputError(
                f"{src}: {len(frames)} frame(s) selected; at least {MIN_FRAMES} are needed "
                "(two pairs at lag 1, one for each of the two blocks that give omega_err)"
            )
        if frames.numbering_note:
            warnings.warn(f"{src}: {frames.numbering_note}", stacklevel=2)
        if frames.clock_note:
            warnings.warn(f"{src}: {frames.clock_note}", stacklevel=2)
        if frames.n_missing:
            where = "video's frame times" if src.is_file() else "numbering"
            warnings.warn(
                f"{src}: {frames.n_missing} frame(s) missing from the {where}, the first "
                f"after {_first_gap(frames)}: each frame is measured at its time, and no pair "
                "is formed across a missing frame",
                stacklevel=2,
            )
        cal_frames = _calibration_frames(frames)
        cal_kw = dict(
            cell_radius_mm=exp.cell_radius_mm,
            center_px=exp.center_px,
            mm_per_px=exp.mm_per_px,
            grain_diameter_mm=exp.grain_diameter_mm,
        )
        pool = None
        if exp.center_px is not None and exp.mm_per_px is not None:
            # both given: the wall search only checks them (about 1 s at 1000 px), so it runs on
            # the other core while the frame order and the axis are checked with the given values
            shape = (int(cal_frames.shape[-2]), int(cal_frames.shape[-1]))
            cal = given_calibration(shape, exp.cell_radius_mm, exp.center_px, exp.mm_per_px)
            pool = ThreadPoolExecutor(1, thread_name_prefix="shearzone-wall-check")
            cal_later = pool.submit(calibrate, cal_frames, **cal_kw)
        else:
            cal = calibrate(cal_frames, **cal_kw)
        try:
            # the checks' warnings wait for the wall's verdict: a refused calibration is one error,
            # not a warning about the axis it refuses and then the error
            with warnings.catch_warnings(record=True) as said:
                warnings.simplefilter("always")
                cal, centre_attrs, spectrum = _checks(frames, exp, params, cal, cal_frames)
            if pool is not None:
                checked = cal_later.result()  # its CalibrationError, if any, is raised here
                cal = dataclasses.replace(
                    checked, center_px=cal.center_px, center_source=cal.center_source
                )
        finally:
            if pool is not None:
                pool.shutdown(wait=True, cancel_futures=True)
        for w in said:
            warnings.warn(w.message, stacklevel=2)
        attrs: dict[str, Any] = {
            "source": str(src),
            "fill_height_mm": np.nan if exp.fill_height_mm is None else float(exp.fill_height_mm),
            "pressure_ratio": float(exp.pressure_ratio),
            "split_radius_mm": float(exp.split_radius_mm),
            "grain_diameter_mm": float(exp.grain_diameter_mm),
            "center_source": cal.center_source,
            "scale_source": cal.scale_source,
            "wall_radius_px": float(cal.wall_radius_px),
            "wall_fit_rms_px": float(cal.wall_fit_rms_px),
            "frame_start": int(frame_start),
            "frame_stop": -1 if frame_stop is None else int(frame_stop),
            "omega0_radius_mm": float(params.omega0_radius_mm),
            **centre_attrs,
        }
        rel, rel_err = _given_scale_check(cal, exp.cell_radius_mm)
        if np.isfinite(rel):
            attrs.update(scale_check_rel=rel, scale_check_rel_err=rel_err)
            if abs(rel) > 3.0 * rel_err:
                warnings.warn(
                    f"the given scale puts the wall seen in the image at "
                    f"{cal.wall_radius_px * cal.mm_per_px:.3f} mm, {100 * rel:+.2f} % off the cell "
                    f"radius {exp.cell_radius_mm:g} mm (its error: {100 * rel_err:.2f} %); keeping "
                    "the given scale, with that disagreement in omega_err",
                    stacklevel=2,
                )
        scale_err, axis_err = _calibration_errors(
            cal, centre_attrs, (rel, rel_err), grain_diameter_mm=exp.grain_diameter_mm
        )
        attrs.update(calibration_scale_rel_err=scale_err, calibration_axis_err_px=axis_err)
        ds = measure_profile(
            frames,
            fps=exp.fps,
            omega_drive=exp.omega_drive,
            center_px=cal.center_px,
            mm_per_px=cal.mm_per_px,
            cell_radius_mm=exp.cell_radius_mm,
            grain_diameter_mm=exp.grain_diameter_mm,
            frame_step=frame_step,
            params=params,
            attrs=attrs,
            progress=progress,
            scale_rel_err=scale_err,
            axis_err_px=axis_err,
            spectrum=spectrum,
        )
        if output is not None:
            write_netcdf_atomic(ds, output, kind="piv")
        return ds

"""From grey frames to omega(r) and omega0: the stages of the measurement, in order.

:func:`measure_profile` reads as the data flows (docs/piv.md; paper: "the average angular
cross-correlation function is determined in terms of r for temporally separated frames"):

1. polar grid about the given axis (:func:`~shearzone.piv.polar.polar_grid`);
2. polar accumulation of the ensemble ring cross-spectra per lag and block of pairs
   (:func:`~shearzone.piv.accumulate.accumulate_rings`);
3. rings: lag and peak per ring (:func:`~shearzone.piv.rings.measure_rings`) and the rotation
   sense on screen;
4. uncertainty: the error terms the block scatter cannot see
   (:func:`~shearzone.piv.uncertainty.ring_errors`), and, for grains more than two rings
   wide, omega averaged over a grain (:func:`~shearzone.piv.grain_average.grain_average`);
5. omega0: the central disk as one rigid body, corrected to its area mean
   (:func:`~shearzone.piv.omega0.measure_omega0`);
6. the piv.nc dataset (:func:`~shearzone.piv.dataset.piv_dataset`).
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
import xarray as xr

from shearzone._progress import Progress
from shearzone.errors import FrameError, MeasurementError

from ._params import PivParams
from .accumulate import FrameSpectra, accumulate_rings, single_threaded
from .dataset import piv_dataset
from .frames import consecutive_run, frames_at
from .grain_average import grain_average
from .halves import sampling_scatter
from .omega0 import Omega0, measure_omega0
from .polar import polar_grid, ring_edges
from .quantised import (
    LOCK_SHIFT_PX,
    candidate_frames,
    lag_shift_px,
    peak_lock_error,
    quantisation_error,
    texture_jumps,
)
from .rings import RingProfile, block_halves, measure_rings, rotation_sense
from .spectrum import TextureSpectrum, texture_spectrum_or_none
from .timing import check_timing
from .uncertainty import RingErrors, ring_errors

__all__ = ["measure_profile"]

#: Fewest polar rows per ring: the even and the odd rows are what measures the error a ring's
#: pixels make where the texture hardly moves over the film (halves.py), and a ring of one row
#: has no such measurement. Rings of 1 mm are narrower than 2.25 row spacings (1.5 px) beyond
#: 0.44 mm/px; there the sampling scatter went unmeasured (survey seed 10411, 0.5 mm/px: the
#: slow core's rings 10-45 % off at z down to -7, omega0 z -6.4; 2026-12-24).
MIN_ROWS_PER_RING = 2


#: Share of the rings inside the frame that may lie under the contrast floor before a run says
#: so: a frame of grains has none there; faint real texture (a microscope frame of colloids at
#: 2-3 % contrast, 2026-12-24) has nearly all, and the run returned NaN rings in silence.
MAX_LOW_CONTRAST_SHARE = 0.25
#: omega0 is flagged where the central disk's texture moved less than this over the whole film
#: (px, at the disk's edge) while omega0 differs from 0 by more than ``FROZEN_DISK_SIGMA`` of its
#: errors: there even the even/odd rows cannot resolve the frozen error, a part of omega0 itself.
#: Measured on the independent renderer's slow smooth disks (fresh films, 2026-12-24): omega0
#: RMS z 1.34-1.65 under 0.1 px of motion (2 of 21 films beyond 3 sigma, 10-16 % off), 0.49-0.89
#: from 0.1 px on (none of 66); a disk at rest makes no such error (still films RMS z 1.0).
FROZEN_DISK_PX, FROZEN_DISK_SIGMA = 0.1, 2.0
#: In an inter-frame coded video the block errors are widened by sqrt(Q) where the halves test
#: (:func:`~shearzone.piv.rings.block_halves`) puts Q over 1 by more than this many of its
#: errors, over at least this many rings. Still mp4v films (OpenCV's writer) read ring RMS z up
#: to 1.44-1.47 without it; PNG and MJPG frames, coded one by one, 0.36-1.11, and are not
#: tested (``bench/measured/2026-12-24/gop_blocks_criteria.md``).
BLOCK_Q_SIGMA, BLOCK_Q_MIN_RINGS = 3.0, 20
#: In an inter-frame coded video a ring whose 16 x 16 blocks the encoder skipped (repeated bit
#: for bit) in more than ``CODEC_SKIP_SHARE`` of consecutive frames (of the first
#: ``CODEC_SKIP_FRAMES``) may have up to ``CODEC_HIDDEN_PX`` of its motion over the film hidden:
#: H.264 at CRF 23 carried 0.05-0.07 px short, and every wrong ring of four such films was
#: skipped over half the time (``bench/measured/2026-12-24/codec_hidden_criteria.md``).
CODEC_SKIP_SHARE, CODEC_HIDDEN_PX, CODEC_SKIP_FRAMES = 0.2, 0.07, 24


def measure_profile(
    frames: Sequence[np.ndarray] | Any,
    *,
    fps: float,
    omega_drive: float,
    center_px: tuple[float, float],
    mm_per_px: float,
    cell_radius_mm: float = 100.0,
    grain_diameter_mm: float = 2.0,
    frame_step: int = 1,
    params: PivParams | None = None,
    attrs: dict[str, Any] | None = None,
    progress: bool | None = None,
    scale_rel_err: float = 0.0,
    axis_err_px: float = 0.0,
    spectrum: TextureSpectrum | None = None,
    retime: bool = True,
) -> xr.Dataset:
    """Measure omega(r) and omega0 from a sequence of grey frames with a known axis and scale.

    Parameters
    ----------
    frames : sequence of ndarray, or FrameSequence
        Grey frames in time order; must support ``len()``. A
        :class:`~shearzone.piv.frames.FrameSequence` is read lazily with read-ahead.
    fps : float
        Camera frames per second (1/s).
    omega_drive : float
        Omega, the bottom disk's rate (rad/s); ``omega_norm = omega / |omega_drive|``.
    center_px : (float, float)
        Axis (x, y), pixel-centre coordinates (px).
    mm_per_px : float
        Scale (mm/px).
    cell_radius_mm : float
        R (mm); the last ring ends ``wall_margin_mm`` inside it unless ``r_max_mm`` is given.
    grain_diameter_mm : float
        Mean grain diameter (mm), for the grain-sampling part of ``omega_err``.
    frame_step : int
        Camera frames between consecutive frames of `frames` (the stride used to read them).
    params : PivParams, optional
    attrs : dict, optional
        Extra global attributes (experiment, calibration).
    progress : bool, optional
        Draw a progress bar (default: when stderr is a terminal).
    scale_rel_err : float
        Standard error of `mm_per_px`, relative (1): carried into ``omega_err``.
    axis_err_px : float
        Standard error of each component of `center_px` (px): carried into ``omega_err``.
    spectrum : TextureSpectrum, optional
        The texture's power spectrum (:func:`~shearzone.piv.spectrum.measure_texture_spectrum`);
        default: measured on the first frame. It sets the prefilter (unless
        ``params.prefilter_sigma_px`` is given) and the grain size in px of the texture error
        (the grain size that its texture scale corresponds to); it is recorded in the
        attributes ``texture_scale_px`` and ``texture_high_frequency_fraction`` (absent when
        the frame holds no square about the axis to measure it on), and the prefilter used in
        ``prefilter_sigma_used_px``. The grain diameter it implies is the width of the radial
        average over a grain (``params.grain_average``), recorded in ``grain_average_mm``
        (0: no average, grains at most two rings wide).
    retime : bool
        Where the motion of consecutive frames reads some frames off their time (a frame the
        camera lost, or repeated while it stalled: :mod:`~shearzone.piv.timing`), measure
        again with each frame at the time its motion reads, leaving repeats out (a
        :class:`~shearzone.piv.frames.FrameSequence` only; a warning says so, and
        ``frames_retimed`` counts the frames moved). Otherwise, or with False, warn.

    Returns
    -------
    xarray.Dataset
        The ``piv.nc`` content (interface.md), with per-ring ``lag_frames`` and
        ``peak_strength``.
    """
    p = params or PivParams()
    n_frames = len(frames)
    if n_frames < 3:
        raise FrameError(f"{n_frames} frame(s): at least 3 are needed (two pairs at lag 1)")
    first = frames[0]
    shape = (int(first.shape[0]), int(first.shape[1]))
    r_max = p.r_max_mm if p.r_max_mm is not None else cell_radius_mm - p.wall_margin_mm
    edges = ring_edges(r_max, p.ring_width_mm)
    if spectrum is None:
        spectrum = texture_spectrum_or_none(first, center_px, cell_radius_mm / mm_per_px)
    nominal_px = grain_diameter_mm / mm_per_px
    sigma = p.prefilter_for(nominal_px, spectrum)
    # the texture error grows for fine texture (class notes of PivParams): the grain size in px
    # that the measured texture scale corresponds to, not the nominal one, says how fine it is
    grain_px = spectrum.grain_px if spectrum is not None else nominal_px
    attrs = {**(attrs or {}), "prefilter_sigma_used_px": float(sigma)}
    if spectrum is not None:
        attrs["texture_scale_px"] = float(spectrum.scale_px)
        attrs["texture_high_frequency_fraction"] = float(spectrum.high_frequency_fraction)
    grid = polar_grid(
        center_px,
        mm_per_px,
        edges,
        shape,
        sample_spacing_px=p.sample_spacing_px,
        row_spacing_px=p.row_spacing_px,
        interpolation=p.interpolation,
        prefilter_sigma_px=sigma,
        min_wavelength_px=p.min_wavelength_px,
        min_rows=MIN_ROWS_PER_RING,
    )
    threaded = hasattr(frames, "iter_frames")
    if threaded:
        # the reading threads decode, unwrap and transform (all of it releases the GIL but the
        # per-ring FFT calls), so that work spreads over every core; this thread accumulates
        # as decoded (8-bit counts, say): the prefilter reads them directly
        it = frames.iter_frames(transform=FrameSpectra(grid), counts=True)
    else:
        it = iter(frames)
    # each frame's time (frames of the sequence): a numbered folder with a gap has frames
    # missing in time (FrameSequence.times); pairs are formed in time
    times = np.asarray(getattr(frames, "times", np.arange(n_frames)), dtype=np.int64)
    attrs["frames_missing"] = int(times[-1]) + 1 - n_frames
    # an inter-frame coded video's first consecutive frames, for the encoder's skipped blocks
    skip_idx = _skip_frames(frames, times, enabled=p.codec_hidden_check)
    if threaded and hasattr(frames, "retain"):
        # the frames the jump check and the skip check look at after the pass: kept as the
        # pass decodes them (a video sought frame by frame decodes from its key frame each time)
        frames.retain(sorted(set(candidate_frames(n_frames, times=times)) | set(skip_idx)))
    with single_threaded(), Progress(n_frames, "piv", enabled=progress) as bar:
        acc = accumulate_rings(
            it,
            grid,
            n_frames,
            params=p,
            progress=bar,
            spectra=threaded,
            times=times,
            probe_rings=(
                _probe_rings(grid, n_frames)
                if p.timing_check and not getattr(frames, "inter_frame", False)
                else ()
            ),
        )
    dt = frame_step / fps
    rings = measure_rings(acc, dt_s=dt, params=p)
    attrs.setdefault("frames_repeated", len(acc.repeats))  # a second pass keeps the first count
    names = getattr(frames, "names", None) or [f"frame {i}" for i in range(n_frames)]
    # the frames' timing, read from the motion (not in an inter-frame coded video: its key
    # frames carry motion the frames between them kept short, and read as a frame lost)
    timing = check_timing(
        acc,
        rings.omega_img,
        rings.valid,
        rings.texture.weights,
        dt_s=dt,
        times=times,
        mm_per_px=mm_per_px,
    )
    read = timing.read_steps
    off = np.cumsum(read - timing.expected)  # frames i + 1 off the time they were given
    attrs["timing_check_rings"] = int(timing.n_rings)
    if timing.out_of_step.size:
        j = int(timing.out_of_step[0])
        said = (
            f"the frames are not evenly spaced in time: from {names[j]} to {names[j + 1]} the "
            f"texture moved {read[j]} frames' worth, not {timing.expected[j]} "
            f"({timing.out_of_step.size} such pair(s); {np.count_nonzero(off)} frame(s) off "
            "their time): a frame lost (more) or repeated (none) there"
        )
        if retime and hasattr(frames, "subset") and np.any(off != 0):
            # each frame at the time its motion reads; a frame that did not move from the one
            # before it (a repeat) is left out
            keep = [0, *(int(i) + 1 for i in np.flatnonzero(read > 0))]
            t_read = np.concatenate(([0], np.cumsum(read)))[keep]
            warnings.warn(
                f"{said}; measured again with each frame at the time its motion reads "
                f"({np.count_nonzero(off)} frame(s) moved in time, {n_frames - len(keep)} "
                "repeat(s) left out)",
                stacklevel=2,
            )
            if hasattr(frames, "release"):
                frames.release()
            return measure_profile(
                frames.subset(keep, t_read),
                fps=fps,
                omega_drive=omega_drive,
                center_px=center_px,
                mm_per_px=mm_per_px,
                cell_radius_mm=cell_radius_mm,
                grain_diameter_mm=grain_diameter_mm,
                frame_step=frame_step,
                params=params,
                attrs={**attrs, "frames_retimed": int(np.count_nonzero(off))},
                progress=progress,
                scale_rel_err=scale_rel_err,
                axis_err_px=axis_err_px,
                spectrum=spectrum,
                retime=False,
            )
        warnings.warn(
            f"{said}; omega is biased where frames are off their time: measure the frames "
            "before and after it apart (--start/--stop)",
            stacklevel=2,
        )
    attrs["frames_off_time"] = int(np.count_nonzero(off))
    attrs.setdefault("frames_retimed", 0)
    _report(rings, inside=acc.grid.inside, min_contrast=p.min_contrast)
    rings, block_factor = _block_check(rings, frames, attrs, enabled=p.block_check)
    if acc.repeats and len(acc.repeats) < n_frames - 1 and timing.n_rings < 2:
        coder = (
            "; in this inter-frame coded video the encoder may also have repeated a frame "
            "that barely changed (a still or slow surface): no camera fault, but such an "
            "encoder can carry slow motion short"
            if getattr(frames, "inter_frame", False)
            else ""
        )
        warnings.warn(
            f"{len(acc.repeats)} frame(s) repeat the one before them exactly (the first: "
            f"{names[acc.repeats[0]]}), and the motion is too slow or faint to tell whether the "
            "frames after it are late: a camera that repeated a frame in place of a lost one "
            "kept the time, which costs little; if it stalled there, omega is biased: measure "
            "the frames before and after it apart (--start/--stop)" + coder,
            stacklevel=2,
        )
    err_kw = dict(
        grain_diameter_mm=grain_diameter_mm,
        texture_fraction=p.texture_error_for(grain_px),
        mm_per_px=mm_per_px,
        scale_rel_err=scale_rel_err,
        axis_err_px=axis_err_px,
        chord_kappa=p.texture_chord_error,
        texture_grain_mm=grain_px * mm_per_px,
        blur_mm=sigma * mm_per_px,
    )
    # point-sampled frames (grain edges that jump between pixels) hide a shift the blocks
    # cannot see where the texture moved a few px or less over the film (quantised.py)
    span = int(times[-1]) * dt
    r_c = 0.5 * (edges[:-1] + edges[1:])
    jumps = texture_jumps(
        frames,
        center_px=center_px,
        mm_per_px=mm_per_px,
        r_mm=r_c,
        omega_img=np.where(rings.valid == 1, rings.omega_img, np.nan),
        dt_s=dt,
        r_max_mm=r_max,
        times=times,
    )
    shares = (
        skip_shares(
            # one at a time: 24 float32 copies of a 2000 px frame would hold 384 MB
            (frames_at(frames, [i])[0] for i in skip_idx),
            center_px=center_px,
            mm_per_px=mm_per_px,
            edges_mm=edges,
            disk_mm=p.omega0_radius_mm,
        )
        if len(skip_idx) >= 2
        else None
    )
    if hasattr(frames, "release"):
        frames.release()
    attrs["texture_jump_agreement"] = float(jumps.agreement)
    attrs["texture_point_sampled"] = int(jumps.point_sampled)
    quant = binomial = None
    if jumps.point_sampled:
        binomial = quantisation_error(
            r_c, mm_per_px=mm_per_px, grain_px=grain_px, ring_width_mm=p.ring_width_mm, span_s=span
        )
        lock = peak_lock_error(rings.omega_img, r_c, rings.lag * dt, mm_per_px=mm_per_px)
        quant = np.hypot(binomial, lock)
        warnings.warn(
            f"the frames change in jumps ({jumps.n_jumps} of {jumps.n_checked} pixels where the "
            "texture moved 0.03-0.25 px): point-sampled grain edges; omega_err carries the shift "
            "they hide, large where the texture moved only a few px over the film (a longer film "
            "or a lens slightly out of focus makes it smaller)",
            stacklevel=2,
        )
    # the sense is voted by the significant rings: with their point-sampling error, so that a
    # ring near the axis whose block error is far too small cannot decide it alone
    if p.sampling_scatter:
        # where the texture hardly moves over the film, the error its pixels make is the same
        # in every block (halves.py): measured from the even and odd polar rows
        scatter = sampling_scatter(
            acc,
            rings.omega_img,
            rings.lag,
            rings.valid,
            rings.texture.weights,
            dt_s=dt,
        )
        frozen = np.where(np.isfinite(scatter.rings), scatter.rings, 0.0)
        attrs["sampling_scatter_rings"] = int(np.sum(frozen > 0))
    else:
        scatter = frozen = None
    vote_err = rings.omega_err if quant is None else np.hypot(rings.omega_err, quant)
    sense = rotation_sense(rings.omega_img, vote_err, rings.valid)
    omega = sense * rings.omega_img
    errors = _with_sampling(
        _plus_texture(ring_errors(edges, omega, rings.omega_err, rings.valid, **err_kw), quant),
        frozen,
    )
    # omega0's non-rigid correction fits the rings as independent: it gets them unaveraged
    omega_rings, errors_rings = omega, errors
    kernel_mm = 0.0
    if p.grain_average:
        ga = grain_average(
            edges, omega, rings.omega_err, rings.valid, grain_diameter_mm=grain_px * mm_per_px
        )
        if ga.kernel_mm > 0:
            omega, kernel_mm = ga.omega, ga.kernel_mm
            errors = _with_sampling(
                _plus_texture(
                    ring_errors(edges, omega, ga.err_blocks, rings.valid, **err_kw), quant
                ),
                # the pixels' scatter is independent from ring to ring: the average shrinks it
                None if frozen is None else frozen * ga.noise_gain,
            )
    attrs["grain_average_mm"] = float(kernel_mm)
    codec, codec_disk = _codec_hidden(
        shares, attrs, mm_per_px=mm_per_px, edges_mm=edges, span_s=span, disk_mm=p.omega0_radius_mm
    )
    errors, errors_rings = _plus_texture(errors, codec), _plus_texture(errors_rings, codec)
    om0 = measure_omega0(
        acc,
        rings.texture,
        dt_s=dt,
        sense=sense,
        omega=omega_rings,
        omega_err=errors_rings.total,
        valid=rings.valid,
        grain_diameter_mm=grain_diameter_mm,
        texture_fraction=p.texture_error_for(grain_px),
        texture_grain_mm=grain_px * mm_per_px,
        quantisation_err=binomial,
        sampling=scatter,
        calibration_err=errors_rings.calibration,
        block_factor=block_factor,
        codec_err=codec_disk,
        params=p,
    )
    attrs["omega0_peak_locked"] = int(om0.peak_locked)
    if om0.peak_locked:
        warnings.warn(
            f"omega0 is not measured (NaN): in these point-sampled frames the central disk's "
            f"texture moves under {LOCK_SHIFT_PX:g} px in its lag, where the peak locks towards "
            "zero shift; a longer film or a lens slightly out of focus measures it",
            stacklevel=2,
        )
    frozen_disk = _frozen_disk(om0, span_s=span, mm_per_px=mm_per_px, radius_mm=p.omega0_radius_mm)
    attrs["omega0_frozen"] = int(frozen_disk is not None)
    if frozen_disk is not None:
        warnings.warn(
            f"omega0 may be off by more than omega0_err: the central disk's texture moved only "
            f"{frozen_disk:.3f} px over the whole film (under {FROZEN_DISK_PX:g} px), where the "
            "error its grains' frozen texture makes, a part of omega0 itself (10-16 % measured), "
            "cannot be measured; a longer film or a faster disk measures it",
            stacklevel=2,
        )
    rings, omega, om0 = _finite_or_not_valid(rings, omega, errors, om0)
    return piv_dataset(
        edges,
        omega,
        rings,
        errors,
        om0,
        sense=sense,
        fps=fps,
        omega_drive=omega_drive,
        center_px=center_px,
        mm_per_px=mm_per_px,
        cell_radius_mm=cell_radius_mm,
        n_frames=n_frames,
        frame_step=frame_step,
        params=p,
        attrs=attrs,
    )


def skip_shares(
    images: Iterable[np.ndarray],
    *,
    center_px: tuple[float, float],
    mm_per_px: float,
    edges_mm: np.ndarray,
    disk_mm: float,
) -> tuple[np.ndarray, float]:
    """Per ring, and for the central disk, the share of pixels whose aligned 16 x 16 block
    repeats bit for bit from one of `images` (consecutive frames, read one at a time) to the
    next, averaged over the pairs: an inter-frame encoder's skipped blocks (sensor noise never
    repeats a block).

    Returns ``(rings, disk)``: an array over the rings of `edges_mm` (NaN where a ring holds no
    pixel) and the disk's share within `disk_mm`.
    """
    it = (np.asarray(im) for im in images)
    prev = next(it)
    h, w = prev.shape[0] // 16 * 16, prev.shape[1] // 16 * 16
    share = np.zeros((h // 16, w // 16))
    pairs = 0
    for cur in it:
        eq = prev[:h, :w] == cur[:h, :w]
        share += eq.reshape(h // 16, 16, w // 16, 16).all(axis=(1, 3))
        prev, pairs = cur, pairs + 1
    share /= max(pairs, 1)
    pix = np.repeat(np.repeat(share, 16, axis=0), 16, axis=1)
    yy, xx = np.mgrid[0:h, 0:w]
    r = np.hypot(xx - center_px[0], yy - center_px[1]) * mm_per_px
    ring = np.digitize(r, edges_mm) - 1
    n = len(edges_mm) - 1
    inside = (ring >= 0) & (ring < n)
    count = np.bincount(ring[inside], minlength=n)
    total = np.bincount(ring[inside], weights=pix[inside], minlength=n)
    with np.errstate(invalid="ignore"):
        rings = np.where(count > 0, total / np.maximum(count, 1), np.nan)
    disk = r < disk_mm
    return rings, float(pix[disk].mean()) if disk.any() else float("nan")


def _skip_frames(frames: Any, times: np.ndarray, *, enabled: bool) -> list[int]:
    """The frames the skip check reads: the first run of up to ``CODEC_SKIP_FRAMES``
    consecutive in time, in an inter-frame coded video (none elsewhere)."""
    if not (enabled and getattr(frames, "inter_frame", False)):
        return []
    i0, n = consecutive_run(times, CODEC_SKIP_FRAMES)
    return list(range(i0, i0 + n)) if n >= 2 else []


def _codec_hidden(
    shares: tuple[np.ndarray, float] | None,
    attrs: dict[str, Any],
    *,
    mm_per_px: float,
    edges_mm: np.ndarray,
    span_s: float,
    disk_mm: float,
) -> tuple[np.ndarray | None, float]:
    """From the skip shares (:func:`skip_shares`; None: not an inter-frame coded video, or the
    check is off), the error of the motion the encoder may have hidden in each ring (rad/s; 0
    where its blocks were not skipped) and in the central disk; records ``codec_hidden_rings``
    and ``codec_hidden_px``."""
    attrs["codec_hidden_rings"] = 0
    attrs["codec_hidden_px"] = 0.0
    if shares is None or not span_s > 0:
        return None, 0.0
    rings, disk = shares
    r_c = 0.5 * (edges_mm[:-1] + edges_mm[1:])
    skipped = np.nan_to_num(rings) > CODEC_SKIP_SHARE
    term = np.where(skipped, CODEC_HIDDEN_PX * mm_per_px / (span_s * r_c), 0.0)
    disk_term = (
        CODEC_HIDDEN_PX * mm_per_px / (span_s * 0.8 * disk_mm)
        if np.isfinite(disk) and disk > CODEC_SKIP_SHARE
        else 0.0
    )
    attrs["codec_hidden_rings"] = int(skipped.sum())
    attrs["codec_hidden_px"] = float(CODEC_HIDDEN_PX if skipped.any() or disk_term else 0.0)
    if skipped.any() or disk_term:
        where = r_c[skipped]
        span = f" at {where.min():.1f}-{where.max():.1f} mm" if where.size else ""
        warnings.warn(
            f"the encoder skipped (repeated bit for bit) the blocks of {int(skipped.sum())} "
            f"ring(s){span}{' and of the central disk' if disk_term else ''} in more than "
            f"{CODEC_SKIP_SHARE:.0%} of consecutive frames: up to {CODEC_HIDDEN_PX:g} px of "
            "their motion over the film may be hidden (H.264 at CRF 23 carried that much slow "
            "motion short), and omega_err carries it there; lossless or intra-frame frames, "
            "or a higher quality, measure it",
            stacklevel=3,
        )
    return term, disk_term


def _block_check(
    rings: RingProfile, frames: Any, attrs: dict[str, Any], *, enabled: bool
) -> tuple[RingProfile, float]:
    """`rings` with their block errors widened by sqrt(Q) where the frames come from an
    inter-frame coded video whose blocks of pairs share errors (:func:`block_halves`), and that
    factor (1 elsewhere); records ``block_correlation_q`` and ``block_error_factor``."""
    factor = 1.0
    attrs["block_correlation_q"] = np.nan
    if enabled and getattr(frames, "inter_frame", False) and rings.block_shifts is not None:
        halves = block_halves(rings.block_shifts[rings.valid == 1])
        attrs["block_correlation_q"] = float(halves.q)
        if halves.significant(sigma=BLOCK_Q_SIGMA, min_rings=BLOCK_Q_MIN_RINGS):
            factor = math.sqrt(halves.q)
            rings = dataclasses.replace(rings, omega_err=rings.omega_err * factor)
            warnings.warn(
                f"the blocks of pairs share errors (their halves' mean square ratio Q = "
                f"{halves.q:.2f} +- {halves.q_err:.2f} over {halves.n_rings} rings): in this "
                "inter-frame coded video a group of pictures carries its key frame's coding "
                "error on (or the motion changed during the film: frames lost, a drive not "
                f"steady); every block error is widened by sqrt(Q) = {factor:.2f} (frames "
                "coded one by one, as PNG or MJPG, are not tested)",
                stacklevel=3,
            )
    attrs["block_error_factor"] = float(factor)
    return rings, factor


def _finite_or_not_valid(
    rings: RingProfile, omega: np.ndarray, errors: RingErrors, om0: Omega0
) -> tuple[RingProfile, np.ndarray, Omega0]:
    """A valid ring, and omega0, must come with a finite, positive error; those without one
    are made not valid (NaN), with a warning. A ring without one is a fault upstream: before
    2026-12-24 a NaN axis error from the flow's check made every ring's omega_err NaN, and the
    run said nothing."""
    ok_err = np.isfinite(errors.total) & (errors.total > 0) & np.isfinite(omega)
    bad = (rings.valid == 1) & ~ok_err
    if bad.any():
        warnings.warn(
            f"{int(bad.sum())} ring(s) had no finite error and are marked not valid (NaN); "
            "this is a fault of the measurement, please report it with the footage",
            stacklevel=3,
        )
        rings = dataclasses.replace(rings, valid=np.where(bad, 0, rings.valid).astype(np.int8))
        omega = np.where(bad, np.nan, omega)
    e0 = om0.omega0_err
    if np.isfinite(om0.omega0) and not (np.isfinite(e0) and e0 > 0):
        warnings.warn(
            "omega0 had no finite error and is not reported (NaN); this is a fault of the "
            "measurement, please report it with the footage",
            stacklevel=3,
        )
        om0 = dataclasses.replace(om0, omega0=float("nan"))
    return rings, omega, om0


def _plus_texture(errors: RingErrors, quant: np.ndarray | None) -> RingErrors:
    """`errors` with `quant` (rad/s per ring) added in quadrature to its texture term and total:
    the point-sampling error, or the sampling scatter's excess (:func:`_with_sampling`)."""
    if quant is None:
        return errors
    return RingErrors(
        errors.blocks,
        errors.grains,
        np.hypot(errors.texture, quant),
        errors.calibration,
        np.hypot(errors.total, quant),
    )


def _with_sampling(errors: RingErrors, frozen: np.ndarray | None) -> RingErrors:
    """`errors` whose texture term is at least `frozen`, the measured sampling scatter (rad/s
    per ring, :func:`~shearzone.piv.halves.sampling_scatter`).

    The even and odd rows of a ring differ by every error that stays with the same grains and
    pixels through the film: the pixels' phases, and also the chords and highlights of grains
    the texture term models. So the measured scatter is not added to that term but replaces it
    where larger (a grain six rings wide: chords differ from row to row, and adding both would
    count them twice): only its excess over the term is added.
    """
    if frozen is None:
        return errors
    excess = np.sqrt(np.maximum(frozen**2 - np.nan_to_num(errors.texture) ** 2, 0.0))
    return _plus_texture(errors, excess)


def _frozen_disk(om0: Omega0, *, span_s: float, mm_per_px: float, radius_mm: float) -> float | None:
    """How far the central disk's texture moved over the film at its edge (px), where that is
    under ``FROZEN_DISK_PX`` and omega0 is clear of 0 (``FROZEN_DISK_SIGMA``); else None."""
    w, e = float(om0.omega0), float(om0.omega0_err)
    if not (np.isfinite(w) and np.isfinite(e) and abs(w) > FROZEN_DISK_SIGMA * e):
        return None
    moved = float(lag_shift_px(w, radius_mm, span_s, mm_per_px=mm_per_px))
    return moved if moved < FROZEN_DISK_PX else None


#: Rings that keep every frame's row-summed spectrum for the timing check, and the most memory
#: they may take.
TIMING_PROBE_RINGS = 8
TIMING_PROBE_BYTES = 256 * 2**20


def _probe_rings(grid, n_frames: int) -> tuple[int, ...]:
    """Rings for the timing check (:mod:`.timing`): up to ``TIMING_PROBE_RINGS`` rings inside
    the frame from 5 mm out, evenly spread over them, as many as ``TIMING_PROBE_BYTES``
    allow."""
    cand = np.flatnonzero(grid.inside & (grid.centers_mm >= 5.0))
    if cand.size == 0:
        return ()
    pick = np.unique(np.linspace(0, cand.size - 1, TIMING_PROBE_RINGS).round().astype(int))
    rings = [int(cand[i]) for i in pick]
    while rings and 8 * n_frames * sum(int(grid.n_k[r]) for r in rings) > TIMING_PROBE_BYTES:
        rings = rings[1::2] if len(rings) > 2 else []
    return tuple(rings)


def _report(rings: RingProfile, *, inside: np.ndarray, min_contrast: float) -> None:
    """Refuse a run where no ring is valid, saying why; warn when lags disagree in many rings,
    and when many rings inside the frame have a texture fainter than the contrast floor."""
    n_tex = int(rings.texture.measurable.sum())
    n_valid = int((rings.valid == 1).sum())
    n_dis = rings.n_disagreeing
    if n_valid == 0:
        if n_tex == 0:
            why = (
                "no ring holds grain texture above the camera's floor (a flat, blank or "
                "saturated image, a contrast under --min-contrast, or an axis or scale that puts "
                "the rings off the grains); check --center-px, --mm-per-px and --min-contrast"
            )
        elif n_dis:
            why = (
                f"in {n_dis} of {n_tex} textured rings the lags do not agree (motion beyond the "
                "search range between frames, or frames that do not follow each other); use a "
                "higher frame rate or a smaller --step"
            )
        else:
            why = (
                f"none of {n_tex} textured rings gives a strong, unambiguous correlation peak "
                "(noise, or grains that change between frames)"
            )
        raise MeasurementError(f"no ring could be measured: {why}")
    if n_dis >= max(3, 0.1 * n_tex):
        warnings.warn(
            f"{n_dis} of {n_tex} textured rings are not valid because their lags do not agree "
            "(motion beyond the search range between frames, or decorrelation)",
            stacklevel=3,
        )
    tex = rings.texture
    low = inside & tex.low_contrast
    n_in, n_low = int(inside.sum()), int(low.sum())
    if n_low >= max(3, MAX_LOW_CONTRAST_SHARE * n_in):
        warnings.warn(
            f"{n_low} of {n_in} rings inside the frame are not measured (NaN): their "
            f"texture's contrast (median {float(np.median(tex.contrast[low])):.3g} of the mean "
            f"intensity) is under the floor --min-contrast {min_contrast:g}, below which the "
            "camera's fixed pixel pattern could read as omega = 0; if the grains' texture is "
            "really this faint, a lower --min-contrast measures it",
            stacklevel=3,
        )

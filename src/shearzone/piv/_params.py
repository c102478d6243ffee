"""The parameter set of the PIV stage: one small frozen dataclass, units in the field names."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from shearzone.contract import OMEGA0_RADIUS_MM
from shearzone.errors import InputError

from .spectrum import TextureSpectrum, prefilter_from_spectrum


def _check(cond: bool, msg: str) -> None:
    if not cond:
        raise InputError(msg)


@dataclass(frozen=True)
class PivParams:
    """Options of the ring-correlation measurement (see :func:`shearzone.piv.measure_profile`).

    Attributes
    ----------
    ring_width_mm : float
        Radial width of each ring (mm). Rings tile ``[0, r_max]`` from the axis outwards.
    r_max_mm : float or None
        Outer edge of the last ring (mm); default: ``cell_radius_mm`` minus ``wall_margin_mm``.
    wall_margin_mm : float
        Distance kept from the wall when `r_max_mm` is not given (mm).
    sample_spacing_px : float
        Spacing of the polar samples along the angle at each ring's outer edge, and along the
        radius (px). 1 px samples the image at its own resolution.
    row_spacing_px : float
        Radial spacing of the polar rows within a ring (px). Rows closer than the grain size
        see overlapping texture; wider spacing trades a little precision for speed.
    min_wavelength_px : float
        Shortest texture wavelength used in the correlation (px along the ring). Shorter
        wavelengths carry mostly aliasing, noise and the error of bilinear interpolation, which is
        locked to the pixel grid and pulls peaks towards zero (measured: about 1e-3 of the shift
        with all wavelengths down to 3 px, 1e-4 from 5 px; ``tests/test_piv_polar.py``).
    interpolation : {"linear", "lanczos4", "cubic"}
        Kernel of the polar sampling. Bilinear is fast and unbiased on average; Lanczos-4 has
        about half its scatter at about ten times its cost (worth it for slow flows filmed
        long, where the unwrapping is not the bottleneck of accuracy per second); bicubic is
        biased towards zero shift and kept only for comparison.
    prefilter_sigma_px : float or None
        Gaussian prefilter of each frame before the polar sampling (px); a value given is used
        as it is. None (auto): chosen from the texture's power spectrum, measured on the first
        calibration frames (:mod:`shearzone.piv.spectrum`): the smallest sigma (0, or 0.6 to
        0.9 px) that leaves at most `prefilter_max_high_frequency` of the texture's power at
        wavelengths under 4 px. That is the content bilinear sampling misreads, locked to the
        pixel grid, and it lies beyond the band used (`min_wavelength_px`), so filtering it
        costs no signal. The nominal grain size does not tell how much of it there is: grains
        of 5-7 px carry it (independent footage at 0.3-0.4 mm/px: rigid region 1.3e-3 low,
        omega0 1.3 % low; with the prefilter 6e-4 and 0.1 %), and so does a sharp real
        photograph with 10 px grains (issue 9: gravel on a smooth bottom read 1-2 % low at
        3-10 mm, 3 sigma, with none; ``tests/test_piv_photos.py``), while smooth spheres of
        10 px do not.
    prefilter_max_high_frequency : float
        Largest fraction (0..1) of the texture's power at wavelengths under 4 px left after the
        automatic prefilter. Measured fractions with no prefilter: smooth synthetic spheres
        0.004-0.014 at 7-20 px, 0.06 at 5 px, 0.25 at 4.5 px; independent footage 0.02-0.05 at
        5-9 px; the gravel photograph 0.047 at 10 px grains, grass 0.12 (``spectrum.py``).
    prefilter_below_grain_px : float
        Grain size (px) under which a 0.9 px prefilter is used when the spectrum cannot be
        measured (no 32 px square about the axis inside the frame and the cell).
    max_wavelength_mm : float
        Longest texture wavelength used (mm along the ring). Longer ones carry illumination,
        vignetting and glare, which do not move with the grains.
    max_lag_frames : int or None
        Longest lag tried (frames); default: all lags that leave enough pairs.
    pair_step_fraction : float
        Pairs of lag L start every ``max(1, round(L * pair_step_fraction))`` frames. The sensor
        noise of two pairs is independent however much they overlap in time, so at the noise
        floor every pair counts (smooth bottom, 400 frames of 1000 px, 2 % noise: RMS 5.2e-5 with
        1/8, 2.9e-5 with 1/64, in the same time, issue 9); the step bounds the work only for lags
        of about 100 frames and more.
    n_blocks : int
        Number of consecutive blocks of pairs whose scatter gives ``omega_err``. A short video
        that cannot fill them uses fewer (down to 2, one pair each); the block error then has
        fewer degrees of freedom and is widened by the ratio of Student's t factors.
    min_pairs_per_block : int
        A lag is used only when every block holds at least this many pairs (relaxed to 1 for
        a short video).
    min_peak_strength : float
        Smallest normalized correlation peak (0..1) accepted.
    max_peak_ratio : float
        Largest ratio of the second to the first correlation peak accepted (ambiguity).
    max_lag_disagreement : float
        Two lags of a ring agree when their omegas differ by at most this many times the
        standard error of the difference. A ring is valid only when its shortest lag is valid,
        no lag used is an alias of the shorter ones (a whole turn off) and another lag agrees
        with the one chosen (see :mod:`shearzone.piv.rings`).
    max_shift_fraction : float
        Peaks farther than this fraction of the circumference (each way) count as at the edge of
        the search range; the ring is not valid at that lag.
    min_texture_fraction : float
        A ring whose texture (standard deviation of the intensity in the band used) is below
        this fraction of the median ring's is not measured (flat, blank or saturated).
    min_contrast : float
        Absolute floor of the texture: a ring whose band-passed RMS intensity is below this
        fraction of its mean intensity is not measured. Grains give 0.1-0.5; a texture-free
        surface shows only the camera's fixed pixel pattern (PRNU, ~0.01) and noise, whose
        zero-shift peak would otherwise read as omega = 0. With a prefilter the floor is
        lowered by the filter's RMS transfer over the band (it lowers both alike).
    min_band_modes : int
        Fewest angular wavenumbers a ring must hold in the band used: a ring a few pixels
        round (k_max = 2 pi r / min_wavelength_px) has one or two modes, whose peak is
        ambiguous and biased.
    texture_error : float
        Systematic error of a ring from the texture of its grains, as a fraction of omega times
        d / r (d the grain diameter): the grains a ring cuts at its edges are seen in part, and
        a grain's lamp-facing highlight translates with it instead of turning; the same grains
        are in every block of pairs, so the block scatter misses it. Calibrated on synthetic
        rigid rotation (1000 px frames, 0.22 mm/px, seeds 1-2: RMS relative error about
        7e-4 at r = 10 mm, falling as 1/r); added to ``omega_err`` in quadrature. For grains
        fewer than `texture_error_grain_px` pixels across it grows as ``(g0 / g)^3`` (g0 that
        size, g the grain size in px; capped at g = 5 px): measured on independent footage
        (tests/independent_footage.py, rigid region 5-40 mm, seeds 3 and 5) as 7-9e-3 at
        6.7 px and 2.3-2.7e-2 at 5 px, against 3.5e-3 at 9 px.
    texture_error_grain_px : float
        Grain size (px) at which `texture_error` was calibrated.
    texture_chord_error : float
        The same error for grains wider than a ring (1): each ring then samples chords of the
        ``2 pi r / d`` grains round it, and a chord offset from its grain's centre reads omega
        off by about this fraction times ``d / r``, so the ring is off by
        ``texture_chord_error * (d / r) * sqrt(d / (2 pi r))`` of omega
        (:func:`~shearzone.piv.uncertainty.chord_texture_error`; d from the measured texture
        scale). The larger of this and `texture_error` is used. Measured on the rigid region
        (5-40 mm) of 500 px footage from both renderers (``shearzone.data_synthetic`` and
        ``tests/independent_footage.py``), grains 10-20 px at 0.3 and 0.44 mm/px (d = 3-8.8
        mm), seeds 11-12, 1 mm rings: the mean-square excess of the error over the other terms
        gives 0.070 (the scatter falls as r^-1.4 and grows as d^1.5, as this law says; ring
        widths 0.5-2 mm at d = 6 mm give the same scatter). With it 0-1 % of the valid rings
        are beyond 3 sigma there (7-21 % with `texture_error` alone).
    grain_average : bool
        Average omega(r) over the rings one grain spans (:mod:`shearzone.piv.grain_average`):
        chord weights of a disc of the diameter the measured texture scale implies, the
        kernel's own slope and curvature bias removed. For grains more than two rings wide it
        cancels much of the sawtooth error of their chords (500 px footage, 14-20 px grains,
        both renderers, seeds 401-402: RMS 0.59-1.69e-2 -> 0.32-1.19e-2; 1000 px: 1.7-4.3e-3
        -> 0.9-1.6e-3; ``bench/measured/2026-12-18/chord_criteria.md``); the
        resolution of omega(r) is then a grain, and rings closer than a grain have correlated
        errors. The kernel is the identity when the grains are at most two rings wide.
    sampling_scatter : bool
        Add to omega_err the error a ring's pixels make it read where the texture hardly moves
        over the film, measured from its even and odd polar rows (:mod:`shearzone.piv.halves`).
    block_check : bool
        In frames of an inter-frame coded video (:attr:`FrameSequence.inter_frame`), test the
        blocks of pairs for shared errors (:func:`~shearzone.piv.rings.block_halves`) and, where
        their halves differ significantly, widen every block error by sqrt(Q). A group of
        pictures carries its key frame's coding error on, so neighbouring blocks share it.
        Folders and videos of key frames only are never touched.
    codec_hidden_check : bool
        In frames of an inter-frame coded video, give each ring (and the central disk) whose
        16 x 16 blocks the encoder skipped (repeated bit for bit) in more than
        ``CODEC_SKIP_SHARE`` of consecutive frames an error term for the motion it may have
        hidden, ``CODEC_HIDDEN_PX`` over the film (H.264 at CRF 23 carried up to 0.06-0.07 px
        of slow motion short, 2026-12-24).
    timing_check : bool
        Read from the motion whether frames are off their time (a frame the camera lost, a
        stall: :mod:`shearzone.piv.timing`), and where so measure again with each frame at
        the time its motion reads. Not in an inter-frame coded video (its key frames read as
        lost frames there).
    omega0_radius_mm : float
        Radius of the central disk that defines omega0 (mm); 5 mm as in the paper.
    omega0_taper_mm : float
        Width of the linear taper of the central disk's weight about `omega0_radius_mm` (mm); 0
        is a hard edge. Grains straddling a hard edge are seen only in part, and a grain's
        texture (its lamp-facing highlight) translates with it instead of turning, so each such
        grain biases the disk's rotation; a taper about a grain wide makes them count half.
    refine_center : bool
        Check the axis against the flow and refine it (see :func:`check_center`).
    """

    ring_width_mm: float = 1.0
    r_max_mm: float | None = None
    wall_margin_mm: float = 1.0
    sample_spacing_px: float = 1.0
    row_spacing_px: float = 1.5
    min_wavelength_px: float = 5.0
    interpolation: str = "linear"
    prefilter_sigma_px: float | None = None
    prefilter_max_high_frequency: float = 0.005
    prefilter_below_grain_px: float = 8.0
    max_wavelength_mm: float = 12.0
    max_lag_frames: int | None = None
    pair_step_fraction: float = 1.0 / 64.0
    n_blocks: int = 8
    min_pairs_per_block: int = 2
    min_peak_strength: float = 0.15
    max_peak_ratio: float = 0.8
    max_lag_disagreement: float = 4.0
    max_shift_fraction: float = 0.25
    min_texture_fraction: float = 0.03
    min_contrast: float = 0.03
    min_band_modes: int = 4
    texture_error: float = 3.5e-3
    texture_error_grain_px: float = 9.0
    texture_chord_error: float = 0.07
    grain_average: bool = True
    sampling_scatter: bool = True
    block_check: bool = True
    codec_hidden_check: bool = True
    timing_check: bool = True
    omega0_radius_mm: float = OMEGA0_RADIUS_MM
    omega0_taper_mm: float = 2.0
    refine_center: bool = True

    def __post_init__(self) -> None:
        def pos(name: str) -> None:
            v = getattr(self, name)
            _check(
                isinstance(v, int | float) and math.isfinite(v) and v > 0,
                f"{name} must be a positive number, got {v!r}",
            )

        for name in (
            "ring_width_mm",
            "sample_spacing_px",
            "row_spacing_px",
            "min_wavelength_px",
            "max_wavelength_mm",
            "omega0_radius_mm",
        ):
            pos(name)
        _check(
            isinstance(self.wall_margin_mm, int | float) and self.wall_margin_mm >= 0,
            f"wall_margin_mm must be >= 0, got {self.wall_margin_mm!r}",
        )
        if self.r_max_mm is not None:
            pos("r_max_mm")
        _check(self.min_wavelength_px >= 2.0, "min_wavelength_px must be >= 2 (Nyquist)")
        _check(
            self.interpolation in ("linear", "lanczos4", "cubic"),
            f"interpolation must be linear, lanczos4 or cubic, got {self.interpolation!r}",
        )
        if self.prefilter_sigma_px is not None:
            _check(
                isinstance(self.prefilter_sigma_px, int | float)
                and math.isfinite(self.prefilter_sigma_px)
                and 0 <= self.prefilter_sigma_px <= 5,
                f"prefilter_sigma_px must be in [0, 5], got {self.prefilter_sigma_px!r}",
            )
        _check(
            0 < self.prefilter_max_high_frequency < 1,
            "prefilter_max_high_frequency must be in (0, 1), got "
            f"{self.prefilter_max_high_frequency!r}",
        )
        pos("prefilter_below_grain_px")
        pos("texture_error_grain_px")
        if self.max_lag_frames is not None:
            _check(
                isinstance(self.max_lag_frames, int) and self.max_lag_frames >= 1,
                f"max_lag_frames must be an integer >= 1, got {self.max_lag_frames!r}",
            )
        _check(
            0 < self.pair_step_fraction <= 1,
            f"pair_step_fraction must be in (0, 1], got {self.pair_step_fraction!r}",
        )
        _check(
            isinstance(self.n_blocks, int) and self.n_blocks >= 2,
            f"n_blocks must be an integer >= 2, got {self.n_blocks!r}",
        )
        _check(
            isinstance(self.min_pairs_per_block, int) and self.min_pairs_per_block >= 1,
            f"min_pairs_per_block must be an integer >= 1, got {self.min_pairs_per_block!r}",
        )
        _check(0 <= self.min_peak_strength < 1, "min_peak_strength must be in [0, 1)")
        _check(0 < self.max_peak_ratio <= 1, "max_peak_ratio must be in (0, 1]")
        _check(self.max_lag_disagreement > 0, "max_lag_disagreement must be > 0")
        _check(0 < self.max_shift_fraction <= 0.5, "max_shift_fraction must be in (0, 0.5]")
        _check(0 <= self.min_texture_fraction < 1, "min_texture_fraction must be in [0, 1)")
        _check(0 <= self.min_contrast < 1, "min_contrast must be in [0, 1)")
        _check(
            isinstance(self.min_band_modes, int) and self.min_band_modes >= 1,
            f"min_band_modes must be an integer >= 1, got {self.min_band_modes!r}",
        )
        _check(self.texture_error >= 0, "texture_error must be >= 0")
        _check(
            isinstance(self.texture_chord_error, int | float) and self.texture_chord_error >= 0,
            "texture_chord_error must be >= 0",
        )
        _check(isinstance(self.grain_average, bool), "grain_average must be True or False")
        _check(isinstance(self.sampling_scatter, bool), "sampling_scatter must be True or False")
        _check(isinstance(self.block_check, bool), "block_check must be True or False")
        _check(
            isinstance(self.codec_hidden_check, bool), "codec_hidden_check must be True or False"
        )
        _check(isinstance(self.timing_check, bool), "timing_check must be True or False")
        _check(
            isinstance(self.omega0_taper_mm, int | float)
            and 0 <= self.omega0_taper_mm < 2 * self.omega0_radius_mm,
            "omega0_taper_mm must be >= 0 and below twice omega0_radius_mm",
        )

    def prefilter_for(self, grain_px: float, spectrum: TextureSpectrum | None = None) -> float:
        """The prefilter sigma (px): the one given, else from the measured `spectrum`, else
        (no spectrum) 0.9 px for grains under `prefilter_below_grain_px` pixels."""
        if self.prefilter_sigma_px is not None:
            return float(self.prefilter_sigma_px)
        if spectrum is not None:
            return prefilter_from_spectrum(spectrum, self.prefilter_max_high_frequency)
        return 0.9 if grain_px < self.prefilter_below_grain_px else 0.0

    def texture_error_for(self, grain_px: float) -> float:
        """`texture_error` for grains `grain_px` pixels across (see the class notes)."""
        g = max(float(grain_px), 5.0)
        return self.texture_error * max(1.0, (self.texture_error_grain_px / g) ** 3)

    def replace(self, **changes: Any) -> PivParams:
        """Return a copy with `changes` applied (None values are ignored)."""
        given = {k: v for k, v in changes.items() if v is not None}
        names = {f.name for f in dataclasses.fields(self)}
        unknown = sorted(set(given) - names)
        if unknown:
            raise InputError(f"unknown PIV parameter(s): {', '.join(unknown)}")
        return dataclasses.replace(self, **given)

    def as_attrs(self) -> dict[str, Any]:
        """The parameters as netCDF-friendly attributes (``piv_<name>``; None as 'auto')."""
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if v is None:
                v = "auto"
            elif isinstance(v, bool):
                v = int(v)
            out[f"piv_{f.name}"] = v
        return out

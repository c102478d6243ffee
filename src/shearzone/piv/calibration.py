"""Calibration from the image: the cell wall gives the axis (px) and the scale (mm/px).

The cell radius R is "where the grains end and the wall begins" (interface.md), whatever the
wall looks like: bright, dark, or about as bright as the grains. :func:`find_wall` chains

1. the coarse circle from the grain texture (:mod:`~shearzone.piv.wall_texture`): the grains
   are the textured region, good to a few px (more next to a dark ring, whose two sharp edges
   blur into the texture map);
2. where the grains' texture along circles ends (:func:`~shearzone.piv.wall_edge.texture_end`),
   good to about a px whatever the wall's brightness;
3. the fine edge (:func:`~shearzone.piv.wall_edge.step_edge`): the step of the image's RMS
   departure from the wall's level, fitted in sectors of rays, which is linear in the grains'
   share of a pixel and so unbiased on sharp, irregular texture cut by the wall.

The per-ray crossings of :mod:`~shearzone.piv.wall_rays` (the intensity step between the gaps
of whole grains and the wall) are a second estimate: where both succeed they must agree within
their measured biases. A fit is returned only when its edge lies where the texture ends (within
4 px, or 1 % of R) and, for the step, enough sectors show a significant step on one circle;
otherwise CalibrationError asks for --center-px and --mm-per-px. A rim cut by the frame edge
(non-square frames, an off-centre camera) leaves those rays out.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from shearzone.errors import CalibrationError, InputError

from ._circle import HINT, sample_rays
from .spectrum import texture_spectrum_or_none
from .wall_edge import Wall, inner_ring, step_edge, texture_end, wall_band_start_px
from .wall_rays import bright_surround_edge, bright_wall_edge, dark_wall_edge
from .wall_texture import texture_circle, texture_disk, texture_edge, texture_map

#: Largest bias of :func:`~shearzone.piv.wall_edge.step_edge`'s radius measured (px), a bound:
#: ``bench/bench_wall_bias.py`` (136 cases, held-out seeds 11-14, 2026-12-18) -0.10 to +0.26 on
#: ``shearzone.data_synthetic`` (3-12 px beads, 400-1000 px frames; outwards on beads of
#: 3.6-5 px: their dark limbs and gaps against the wall raise the step's level in its last
#: pixel inside, above the level fitted further in, likely), +0.09 to +0.24 on its scene
#: through a linear camera, -0.15 to +0.12 on ``tests/independent_footage`` (bright and
#: grain-grey walls, 3.6-10 px grains); within 0.16 on three photographs cut by bright, dark
#: and grain-grey walls at 500 and 1000 px (issue 9).
#: (Up to +0.58 on data_synthetic before its renderer stopped hiding the wall under the beads'
#: blurred edges.)
STEP_EDGE_BIAS_PX = 0.5
#: Largest bias of the per-ray crossings (:mod:`~shearzone.piv.wall_rays`) measured (px): grains
#: touching the wall, their dark blurred limbs against it, move the crossing outwards (+0.14 to
#: +0.21 px on data_synthetic at 400-1000 px, +0.17 through a linear camera; 0.3 before the
#: renderer's fix); a grain cut by the wall as bright as it moves the crossing inwards
#: (0.07-0.12 px on photographs here, 0.51 px reported on a gravel photograph at 1000 px,
#: issue 9).
RAY_EDGE_BIAS_PX = 0.5
#: Largest scatter of the per-ray crossings about their circle for one edge (px).
RAY_SCATTER_MAX_PX = 1.0
#: On a wall darker than the gaps between the grains the departure step measures where the
#: grains begin: whole grains leave a gap of floor at the wall, from none to under one grain
#: wide (else another grain would fit). Where the step alone finds such a wall, its bias is
#: the gap's mean, at most half of that range (this, in grains) and at most sqrt(3) times the
#: step's fitted width (a gap spread evenly widens it by its standard deviation); each centre
#: component gains half of the bias, in quadrature (measured: the step 0.3-0.52 grain inside,
#: its centre 0.1-0.25 grain off, on the independent renderer's dark walls, 2-11 px grains,
#: seeds 9101-9194 and 9300-9389; sqrt(3) times the width bounded all 17 step-alone cases).
#: The step is not moved: real beads touching the wall leave no gap.
DARK_WALL_GAP_GRAIN = 0.5
#: The coarse texture circle is fitted to where the grains end, which whole grains leave a gap
#: of floor inside the wall, anywhere from none to under one grain wide: a gap that varies
#: round the circle moves that circle's centre by the gap's first angular harmonic, at most
#: 2 / pi of a grain (a gap of one grain on one half of the circle, none on the other). The
#: per-ray edge's centre may lie this far (in grains) from the texture circle's, or the
#: earlier bound, whichever is larger.
TEXTURE_GAP_CENTRE = 2.0 / math.pi
#: A concentric dark ring this many robust standard deviations deep in the angular-median
#: profile, well inside the edge found (:func:`~shearzone.piv.wall_edge.inner_ring`), at least
#: ``INNER_RING_DEPTH_MIN`` of the profile's level deep, and in every eighth of the circle at
#: least a quarter as deep, is a ring of gaps at a wall: the edge found is then not the wall's
#: inner edge. Measured on 5-frame films of the hard survey's draws (seeds 9101-9194,
#: 9300-9489): at most 4.1 on the 153 walls found rightly that the band could check, 20-61 on
#: the 6 grain-grey walls whose outer edge was taken; on fresh seeds 9500-9679 all 4 outer
#: edges refused, none of 171 right walls (bench/measured/2026-12-23/outer_edge_criteria.md).
INNER_RING_Z_MIN = 10.0
INNER_RING_DEPTH_MIN = 0.03
#: The lamp's shading of the beads against the wall (lit limbs on one side of the cell,
#: shaded ones on the other) reads the edge a little differently on each side; the circle
#: takes that first harmonic as a shift of its centre, which no scatter about it shows. Its
#: size, as a standard error of each centre component, is this over the grain size in px
#: (px^2): fitted so that the centre's error over its stated error has RMS 1 on 80 components
#: of ``bench/bench_wall_bias.py`` (seeds 1-4: data_synthetic, its scene through a linear
#: camera, the independent renderer; 3-12 px grains), uniformly over grain size (RMS 0.83-1.05
#: per size class; a constant floor gave 1.13 at 3-4 px and 0.58 at 8-12 px). Errors were up to
#: 0.32 px at 3 px grains, 0.05 px at 12 px, against 0.02-0.07 px from the scatter alone.
AXIS_SHADING_PX2 = 0.4
#: The grain size (px) assumed when the texture's spectrum cannot be measured, and the least
#: one used (finer texture is not resolved anyway).
AXIS_SHADING_MIN_GRAIN_PX = 3.0

__all__ = [
    "Calibration",
    "Wall",
    "calibrate",
    "find_wall",
    "given_calibration",
    "wall_center_error",
]


@dataclass(frozen=True)
class Calibration:
    """Axis and scale of the frames.

    Attributes
    ----------
    center_px : (float, float)
        Axis (x = column, y = row), pixel-centre coordinates (px).
    mm_per_px : float
        Scale (mm/px).
    wall_radius_px : float
        Radius of the wall's inner edge (px); NaN when not measured.
    center_source : str
        ``"given"``, ``"wall"`` (the wall's centre), ``"wall+flow"`` or ``"given+flow"`` (that
        centre refined from the flow, :func:`~shearzone.piv.check_center`).
    scale_source : str
        ``"given"`` or ``"wall"``.
    wall_fit_rms_px : float
        RMS distance of the accepted edge points from the fitted circle (px).
    n_edge_points : int
        Edge points (sectors or rays) accepted by the fit.
    wall_edge_bias_px : float
        The largest bias measured for the method that found the wall's radius (px); NaN when
        the wall was not measured.
    wall_center_err_px : float
        Standard error of each component of the wall's centre (px): its edge points' scatter
        at low angular harmonics and the lamp's shading (:func:`wall_center_error`); NaN when
        the wall was not measured.
    """

    center_px: tuple[float, float]
    mm_per_px: float
    wall_radius_px: float = float("nan")
    center_source: str = "given"
    scale_source: str = "given"
    wall_fit_rms_px: float = float("nan")
    n_edge_points: int = 0
    wall_edge_bias_px: float = float("nan")
    wall_center_err_px: float = float("nan")


def wall_center_error(wall: Wall, frames: np.ndarray) -> float:
    """Standard error of each component of `wall`'s centre (px).

    The statistical part (the edge points' scatter at low angular harmonics,
    :func:`~shearzone.piv.wall_edge.harmonic_errors`; ``fit_rms_px / sqrt(n/2)`` when the method
    gives none) in quadrature with the lamp's shading, ``AXIS_SHADING_PX2`` over the grain
    size in px measured from the texture's spectrum about the centre
    (:func:`~shearzone.piv.spectrum.texture_spectrum_or_none`).

    Parameters
    ----------
    wall : Wall
        The fitted wall.
    frames : ndarray, shape (rows, columns) or (frames, rows, columns)
        The frames it was found on (the first is used for the spectrum).

    Returns
    -------
    float
        Standard error per component (px).
    """
    stat = wall.center_err_px
    if not np.isfinite(stat):
        stat = wall.fit_rms_px / math.sqrt(max(wall.n_points, 1) / 2)
    arr = np.asarray(frames, dtype=np.float32)
    first = arr if arr.ndim == 2 else arr[0]
    shading = AXIS_SHADING_PX2 / _spectrum_grain_px(first, wall)
    return float(math.hypot(stat, shading))


def find_wall(
    image: np.ndarray, *, n_rays: int = 1440, grain_to_radius: float | None = None
) -> Wall:
    """Find the inner edge of the cell wall: where the grain texture ends.

    Parameters
    ----------
    image : ndarray, shape (rows, columns) or (frames, rows, columns)
        A grey frame, the mean of a few, or a few frames (best: the texture is then measured
        on each frame, so moving grains keep theirs).
    n_rays : int
        Rays for the fine edge search.
    grain_to_radius : float, optional
        The grain diameter over the wall's radius (d / R, 1): the width of the gap whole
        grains can leave at a dark wall. When None, the grain size measured from the texture's
        spectrum (too large on grains of 2-3 px under a lens blur).

    Returns
    -------
    Wall
        Centre (px, pixel-centre coordinates), radius of the wall's inner edge (px), RMS
        scatter of the sectors' edges about it (px), and the number of sectors used.

    Raises
    ------
    CalibrationError
        No wall could be found, or the edge found is not where the grain texture ends; the
        message asks for ``--center-px`` and ``--mm-per-px``.

    Notes
    -----
    The grains are the textured region (:func:`~shearzone.piv.wall_texture.texture_map`),
    whatever the brightness of the wall: the textured component at the frame centre gives a
    coarse circle; the fall of the grains' texture along circles about it
    (:func:`~shearzone.piv.wall_edge.texture_end`) a seed good to about a pixel; the step of
    the image's departure from the wall's level (:func:`~shearzone.piv.wall_edge.step_edge`)
    the edge. The two last are independent estimates of the same edge, both linear in the
    grains' share of a pixel: the fit is accepted only within ``max(4 px, 1 %)`` of the seed.

    On a wall darker than the gaps, the step is where the grains begin, which can be a gap
    of up to a grain inside the wall: the per-ray crossings, which see the wall against that
    gap, are taken when they lie between the step and a grain beyond it; where the step alone
    finds such a wall, its bias is the gap's mean: at most half a grain
    (``DARK_WALL_GAP_GRAIN``) and at most sqrt(3) times the step's fitted width. An edge with
    a concentric ring of gaps well inside it (:func:`~shearzone.piv.wall_edge.inner_ring`) is
    refused: it may be the outer edge of a wall textured like the grains.
    """
    arr = np.asarray(image, dtype=np.float32)
    stack = arr if arr.ndim == 3 else arr[None]
    img = stack.mean(axis=0)
    tex = texture_map(stack)
    try:
        cx_d, cy_d, r_d = texture_disk(tex)
    except CalibrationError:
        # a lens blur of 1-2 px wipes out the grains' finest texture while the sensor's noise
        # stays: look at twice the scale (the texture map's contrast on blurred photographs
        # 1.2-1.9 at 1.5 px, issue 9)
        tex = texture_map(stack, scale_px=3.0)
        cx_d, cy_d, r_d = texture_disk(tex)
    cx_t, cy_t, r_t, rms_t = texture_circle(tex, cx_d, cy_d, r_d)
    r_s = texture_end(stack, cx_t, cy_t, r_t)
    if not np.isfinite(r_s):
        raise CalibrationError(f"no edge of the grain texture found; {HINT}")
    tol = max(4.0, 0.01 * r_s)

    def where_texture_ends(fit: Wall, what: str) -> Wall:
        # the texture's end again, about the fit's centre: an independent estimate of the edge
        (cx, cy), r = fit.center_px, fit.radius_px
        r_e = texture_end(stack, cx, cy, r)
        # (the centre is checked by the fit itself: its edges lie on one circle; the coarse
        # texture circle's centre is off by up to 5 px next to a dark ring)
        if not abs(r - r_e) <= tol:
            raise CalibrationError(
                f"{what}: edge at radius {r:.1f} px about ({cx:.1f}, {cy:.1f}), but the grain "
                f"texture ends at {r_e:.1f} px about that centre"
            )
        return fit

    def grain_px(wall: Wall) -> float:
        if grain_to_radius is not None:
            return float(grain_to_radius * wall.radius_px)
        return _spectrum_grain_px(img, wall)

    tried: list[str] = []
    step: Wall | None = None
    rays: Wall | None = None
    try:
        fit = step_edge(stack, cx_t, cy_t, r_s, slack_px=tol, n_rays=n_rays)
        step = dataclasses.replace(where_texture_ends(fit, "step"), bias_px=STEP_EDGE_BIAS_PX)
    except CalibrationError as exc:
        tried.append(str(exc).split(";")[0])
    try:
        # the grain size at the seed: how far a gap of whole grains can move the texture
        # circle's centre
        g_seed = grain_px(Wall((cx_t, cy_t), r_t, rms_t, 0))
        fit = _ray_edge(img, tex, (cx_t, cy_t, r_t, rms_t), n_rays, grain_px=g_seed)
        # crossings on one sharp edge scatter by its blur, well under a pixel (0.15-0.25 px
        # measured on both renderers and the photographs); rays scattering by more do not see
        # one edge (a brick wall's courses: 2.4 px, the radius 1.2 px out)
        if fit.fit_rms_px > RAY_SCATTER_MAX_PX:
            raise CalibrationError(
                f"the per-ray crossings scatter by {fit.fit_rms_px:.2f} px about their circle, "
                f"more than one edge's {RAY_SCATTER_MAX_PX:g} px"
            )
        rays = dataclasses.replace(where_texture_ends(fit, "rays"), bias_px=RAY_EDGE_BIAS_PX)
    except CalibrationError as exc:
        tried.append("rays: " + str(exc).split(";")[0])

    def choose() -> Wall:
        gap_hidden = step is not None and _gap_looks_like_wall(img, step)
        if step is not None and rays is not None:
            # two estimates of one edge, each within its bias of it, must agree within the sum
            # of their biases and three of their statistical errors
            stat = math.hypot(
                step.fit_rms_px / math.sqrt(step.n_points),
                rays.fit_rms_px / math.sqrt(rays.n_points),
            )
            agree = step.bias_px + rays.bias_px + 3 * stat
            d_r = step.radius_px - rays.radius_px
            d_c = math.hypot(
                step.center_px[0] - rays.center_px[0], step.center_px[1] - rays.center_px[1]
            )
            if gap_hidden and -d_r - d_c >= -agree and -d_r + d_c <= grain_px(rays) + agree:
                # on a wall darker than the gaps the step's departure starts where the
                # grains begin, a gap inside the wall (DARK_WALL_GAP_GRAIN); the rays' edge
                # lying, all round, between the step and one grain beyond it is the wall's
                # edge, seen against that gap (the rays were within -0.02..+0.45 px of the
                # wall where so taken)
                return rays
            if abs(d_r) > agree or d_c > agree:
                raise CalibrationError(
                    f"two estimates of the cell wall's edge disagree: the departure step at "
                    f"radius {step.radius_px:.2f} px, the per-ray crossings at "
                    f"{rays.radius_px:.2f} px "
                    f"({d_c:.2f} px apart in centre; they may differ by {agree:.2f} px); {HINT}"
                )
            return step
        if step is not None and gap_hidden:
            # the step alone where a gap would look like the wall: it may sit a gap inside
            # the wall, by the gap's mean, at most sqrt(3) times the spread that widens the
            # step (a gap even on [0, g): mean g / 2, sd g / sqrt(12)), and at most half a
            # grain (DARK_WALL_GAP_GRAIN)
            width = step.blur_px if np.isfinite(step.blur_px) else np.inf
            gap = min(math.sqrt(3.0) * width, DARK_WALL_GAP_GRAIN * grain_px(step))
            return dataclasses.replace(
                step,
                bias_px=max(STEP_EDGE_BIAS_PX, gap),
                center_err_px=math.hypot(
                    step.center_err_px if np.isfinite(step.center_err_px) else 0.0, 0.5 * gap
                ),
            )
        if step is not None:
            return step
        if rays is not None:
            return rays
        raise CalibrationError(
            f"the cell wall's edge could not be found where the grain texture ends "
            f"({'; '.join(tried)}); {HINT}"
        )

    wall = choose()
    ring = inner_ring(img, wall, grain_px=grain_px(wall))
    if (
        ring is not None
        and ring.z >= INNER_RING_Z_MIN
        and ring.depth_rel >= INNER_RING_DEPTH_MIN
        and ring.worst_eighth_rel >= 0.25 * ring.depth_rel
    ):
        raise CalibrationError(
            f"a concentric ring of gaps lies {wall.radius_px - ring.radius_px:.1f} px inside the "
            f"cell wall's edge found at radius {wall.radius_px:.1f} px: that edge may be the "
            f"outer edge of a wall textured like the grains, the inner edge near "
            f"{ring.radius_px:.0f} px; {HINT}"
        )
    return wall


def _spectrum_grain_px(img: np.ndarray, wall: Wall) -> float:
    """The grain size (px) from the texture's spectrum about `wall`'s centre (the least
    assumed, ``AXIS_SHADING_MIN_GRAIN_PX``, when it cannot be measured)."""
    spec = texture_spectrum_or_none(img, wall.center_px, wall.radius_px)
    grain = AXIS_SHADING_MIN_GRAIN_PX if spec is None else spec.grain_px
    return float(max(grain, AXIS_SHADING_MIN_GRAIN_PX))


def _gap_looks_like_wall(img: np.ndarray, step: Wall) -> bool:
    """Whether a gap of floor beyond the step would look like the wall to it: the level just
    beyond the step's edge (where it took the wall's, past the blur) lies nearer the gaps
    between the grains inside (their 10th percentile) than the grains (their median)."""
    (cx, cy), r = step.center_px, step.radius_px
    a = wall_band_start_px(step.blur_px)
    theta = 2 * np.pi * (np.arange(360) + 0.5) / 360
    rho = np.arange(r - a - 8.0, r + a + 4.0 + 1e-9, 0.5)
    prof, ok = sample_rays(img, cx, cy, rho, theta)
    if ok.sum() < 16:
        return False
    prof = prof[ok]
    beyond = float(np.median(prof[:, rho >= r + a]))
    inside = prof[:, rho <= r - a]
    gaps = float(np.median(np.percentile(inside, 10, axis=1)))
    grains = float(np.median(inside))
    return beyond < gaps + 0.5 * (grains - gaps)


def _ray_edge(
    img: np.ndarray,
    tex: np.ndarray,
    circle: tuple[float, float, float, float],
    n_rays: int,
    *,
    grain_px: float = 0.0,
) -> Wall:
    """The per-ray edge search (:mod:`~shearzone.piv.wall_rays`) seeded by the texture circle.

    First seeded by the bright cell on a dark surround; when that fails or disagrees with the
    texture, seeded by the texture circle with the polarity of the wall against the gaps. A fit
    is accepted only when its radius is within ``max(4 px, 1.5 %)`` of where the texture map
    ends and its centre within ``max(3 px, 1 %, (2 / pi) grain_px)`` of the texture circle's
    (``TEXTURE_GAP_CENTRE``: a gap of whole grains at the wall moves that circle's centre).
    """
    cx_t, cy_t, r_t, rms_t = circle
    _r, drop = texture_edge(tex, cx_t, cy_t, r_t)
    if not drop > 0.15:
        raise CalibrationError(f"no edge of the grain texture found; {HINT}")

    def consistent(fit: Wall) -> bool:
        (cx, cy), r = fit.center_px, fit.radius_px
        r_e, _ = texture_edge(tex, cx, cy, r)
        return (
            abs(r - r_e) <= max(4.0, 0.015 * r)
            and abs(r - r_t) <= max(6.0, 0.025 * r)
            and math.hypot(cx - cx_t, cy - cy_t)
            <= max(3.0, 0.01 * r, TEXTURE_GAP_CENTRE * grain_px)
        )

    tried = []
    try:
        fit = bright_surround_edge(img, n_rays)
        if consistent(fit):
            return fit
        tried.append("bright surround: edge not where the texture ends")
    except CalibrationError as exc:
        tried.append("bright surround: " + str(exc).split(";")[0])
    # seeded by the texture circle: polarity from the wall against the gaps
    theta = 2 * np.pi * (np.arange(360) + 0.5) / 360
    band = max(8.0, 0.02 * r_t, 3 * rms_t)  # wider when the texture circle is poor
    rho = np.arange(r_t - 2 * band, r_t + 1.5 * band, 0.5)
    prof, ok = sample_rays(img, cx_t, cy_t, rho, theta)
    if ok.sum() < 16:
        raise CalibrationError(f"too little of the cell wall is inside the frame; {HINT}")
    wall = np.median(prof[ok][:, rho > r_t + 0.5 * band], axis=1)
    gaps = np.percentile(prof[ok][:, rho < r_t - 0.5 * band], 10, axis=1)
    side = "dark" if np.median(wall - gaps) < 0 else "bright"
    try:
        if side == "dark":  # the wall is darker than the gaps between grains
            fit = dark_wall_edge(img, cx_t, cy_t, r_t, band, n_rays)
        else:
            fit = bright_wall_edge(img, cx_t, cy_t, r_t, band, n_rays)
        if consistent(fit):
            return fit
        tried.append(f"{side} wall seeded by the texture: edge not where the texture ends")
    except CalibrationError as exc:
        tried.append(f"{side} wall seeded by the texture: " + str(exc).split(";")[0])
    # one clause (find_wall keeps what comes before the first semicolon)
    raise CalibrationError(f"{', then '.join(tried)}; {HINT}")


def _check_given(
    wall: Wall | None,
    shape: tuple[int, int],
    cell_radius_mm: float,
    center_px: tuple[float, float] | None,
    mm_per_px: float | None,
    *,
    center_tol_px: float,
    scale_tol: float,
) -> None:
    """Refuse a given axis outside the frame, or a given axis or scale the visible wall denies."""
    h, w = shape
    if center_px is not None:
        x, y = center_px
        if not (0 <= x <= w - 1 and 0 <= y <= h - 1):
            raise CalibrationError(
                f"the given axis ({x:g}, {y:g}) px is outside the frame ({w} x {h} px; x is the "
                "column, y the row, from 0); give --center-px inside it, or omit it to find the "
                "axis from the wall"
            )
    if wall is None:
        return
    (wx, wy), r_px = wall.center_px, wall.radius_px
    if center_px is not None:
        d = math.hypot(center_px[0] - wx, center_px[1] - wy)
        if d > max(center_tol_px, 0.01 * r_px):
            raise CalibrationError(
                f"the given axis ({center_px[0]:g}, {center_px[1]:g}) px is {d:.1f} px from the "
                f"centre of the cell wall seen in the frames ({wx:.2f}, {wy:.2f}); give the "
                "wall's centre with --center-px, or omit it to use the wall"
            )
    if mm_per_px is not None:
        r_mm = r_px * mm_per_px
        if abs(r_mm / cell_radius_mm - 1) > scale_tol:
            raise CalibrationError(
                f"with --mm-per-px {mm_per_px:g} the cell wall seen in the frames (radius "
                f"{r_px:.1f} px) is at {r_mm:.1f} mm, but cell_radius_mm is {cell_radius_mm:g}; "
                f"the wall gives {cell_radius_mm / r_px:.5g} mm/px: fix --mm-per-px or "
                "--cell-radius-mm, or omit --mm-per-px to use the wall (if both are right, the "
                "edge found is not the wall's inner edge, as on a wall textured like small "
                "blurred grains, and omitting them would be wrong: measure the scale on a "
                "calibration image)"
            )


def given_calibration(
    shape: tuple[int, int],
    cell_radius_mm: float,
    center_px: tuple[float, float],
    mm_per_px: float,
) -> Calibration:
    """A given axis and scale, checked against the frame only (not yet against the wall).

    Parameters
    ----------
    shape : (int, int)
        Frame shape (rows, columns).
    cell_radius_mm : float
        R, the inner radius of the wall (mm).
    center_px : (float, float)
        Given axis (x, y) in px.
    mm_per_px : float
        Given scale (mm/px).

    Raises
    ------
    CalibrationError
        The axis lies outside the frame.
    """
    c = (float(center_px[0]), float(center_px[1]))
    _check_given(None, shape, cell_radius_mm, c, None, center_tol_px=0, scale_tol=0)
    return Calibration(c, float(mm_per_px))


def calibrate(
    image: np.ndarray,
    *,
    cell_radius_mm: float,
    center_px: tuple[float, float] | None = None,
    mm_per_px: float | None = None,
    center_tol_px: float = 2.0,
    scale_tol: float = 0.02,
    grain_diameter_mm: float | None = None,
) -> Calibration:
    """Axis and scale: the given values, checked against the wall, and what is missing from it.

    Parameters
    ----------
    image : ndarray, shape (rows, columns) or (frames, rows, columns)
        A grey frame, the mean of a few, or a few frames (see :func:`find_wall`).
    cell_radius_mm : float
        R, the inner radius of the wall (mm).
    center_px : (float, float), optional
        Given axis (x, y) in px; found from the wall when None.
    mm_per_px : float, optional
        Given scale; ``cell_radius_mm / R_px`` from the wall when None.
    center_tol_px : float
        A given axis farther than ``max(center_tol_px, 1 % of R)`` from the centre of a wall
        found in the image is refused (px).
    scale_tol : float
        A given scale that puts a wall found in the image more than this fraction away from
        `cell_radius_mm` is refused.
    grain_diameter_mm : float, optional
        Mean grain diameter (mm): sizes the gap whole grains can leave at a dark wall
        (:func:`find_wall`); measured from the texture when None.

    Returns
    -------
    Calibration

    Raises
    ------
    CalibrationError
        Something is missing and the wall cannot be found; or a given axis lies outside the
        frame; or the wall, where it is seen, contradicts the given axis or scale.
    InputError
        `grain_diameter_mm` is not a length between 0 and `cell_radius_mm`.

    Notes
    -----
    When both the axis and the scale are given, the wall is still searched for; where it is
    not in view (a zoomed camera) the given values stand, checked only against the frame.
    The wall's centre is good to 0.05-0.3 px (finer for larger grains, ``wall_center_err_px``)
    and its radius to about 0.2 %, so the tolerances (2 px or 1 % of R, 2 % of R) refuse only
    what is plainly wrong; the flow checks the axis more finely afterwards
    (:func:`~shearzone.piv.check_center`).
    """
    arr = np.asarray(image)
    shape = (int(arr.shape[-2]), int(arr.shape[-1]))
    given_c = None if center_px is None else (float(center_px[0]), float(center_px[1]))
    given_s = None if mm_per_px is None else float(mm_per_px)
    _check_given(None, shape, cell_radius_mm, given_c, None, center_tol_px=0, scale_tol=0)
    if grain_diameter_mm is not None and not (0 < grain_diameter_mm < cell_radius_mm):
        raise InputError(
            f"grain_diameter_mm must be between 0 and cell_radius_mm ({cell_radius_mm:g}), "
            f"got {grain_diameter_mm!r}"
        )
    g_to_r = None if grain_diameter_mm is None else float(grain_diameter_mm) / cell_radius_mm
    if given_c is not None and given_s is not None:
        # both given: the wall, where it is visible, must agree with them
        try:
            wall: Wall | None = find_wall(image, grain_to_radius=g_to_r)
        except CalibrationError:
            wall = None
    else:
        wall = find_wall(image, grain_to_radius=g_to_r)
    _check_given(
        wall,
        shape,
        cell_radius_mm,
        given_c,
        given_s,
        center_tol_px=center_tol_px,
        scale_tol=scale_tol,
    )
    if wall is None:
        assert given_c is not None and given_s is not None
        return Calibration(given_c, given_s)
    return Calibration(
        center_px=wall.center_px if given_c is None else given_c,
        mm_per_px=cell_radius_mm / wall.radius_px if given_s is None else given_s,
        wall_radius_px=wall.radius_px,
        center_source="given" if given_c is not None else "wall",
        scale_source="given" if given_s is not None else "wall",
        wall_fit_rms_px=wall.fit_rms_px,
        n_edge_points=wall.n_points,
        wall_edge_bias_px=wall.bias_px,
        wall_center_err_px=wall_center_error(wall, arr),
    )

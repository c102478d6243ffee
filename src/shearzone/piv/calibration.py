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

A fit is returned only when its edge lies where the texture ends (within 4 px, or 1 % of R) and
enough sectors show a significant step; otherwise CalibrationError asks for --center-px and
--mm-per-px. A rim cut by the frame edge (non-square frames, an off-centre camera) leaves
those rays out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from shearzone.errors import CalibrationError

from ._circle import HINT
from .wall_edge import Wall, step_edge, texture_end
from .wall_texture import texture_circle, texture_disk, texture_map

__all__ = ["Calibration", "Wall", "calibrate", "find_wall"]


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
        Edge points accepted by the fit.
    """

    center_px: tuple[float, float]
    mm_per_px: float
    wall_radius_px: float = float("nan")
    center_source: str = "given"
    scale_source: str = "given"
    wall_fit_rms_px: float = float("nan")
    n_edge_points: int = 0


def find_wall(image: np.ndarray, *, n_rays: int = 1440) -> Wall:
    """Find the inner edge of the cell wall: where the grain texture ends.

    Parameters
    ----------
    image : ndarray, shape (rows, columns) or (frames, rows, columns)
        A grey frame, the mean of a few, or a few frames (best: the texture is then measured
        on each frame, so moving grains keep theirs).
    n_rays : int
        Rays for the fine edge search.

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
    """
    arr = np.asarray(image, dtype=np.float32)
    stack = arr if arr.ndim == 3 else arr[None]
    tex = texture_map(stack)
    cx_d, cy_d, r_d = texture_disk(tex)
    cx_t, cy_t, r_t, _rms_t = texture_circle(tex, cx_d, cy_d, r_d)
    r_s = texture_end(stack, cx_t, cy_t, r_t)
    if not np.isfinite(r_s):
        raise CalibrationError(f"no edge of the grain texture found; {HINT}")
    tol = max(4.0, 0.01 * r_s)
    fit = step_edge(stack, cx_t, cy_t, r_s, slack_px=tol, n_rays=n_rays)
    # the texture's end again, about the fitted centre: an independent estimate of the same edge
    (cx, cy), r = fit.center_px, fit.radius_px
    r_e = texture_end(stack, cx, cy, r)
    if not (abs(r - r_e) <= tol and math.hypot(cx - cx_t, cy - cy_t) <= tol):
        raise CalibrationError(
            f"the cell wall's edge (radius {r:.1f} px about ({cx:.1f}, {cy:.1f})) is not where "
            f"the grain texture ends (radius {r_e:.1f} px; coarse circle about ({cx_t:.1f}, "
            f"{cy_t:.1f})); {HINT}"
        )
    return fit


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
                "--cell-radius-mm, or omit --mm-per-px to use the wall"
            )


def calibrate(
    image: np.ndarray,
    *,
    cell_radius_mm: float,
    center_px: tuple[float, float] | None = None,
    mm_per_px: float | None = None,
    center_tol_px: float = 2.0,
    scale_tol: float = 0.02,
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

    Returns
    -------
    Calibration

    Raises
    ------
    CalibrationError
        Something is missing and the wall cannot be found; or a given axis lies outside the
        frame; or the wall, where it is seen, contradicts the given axis or scale.

    Notes
    -----
    When both the axis and the scale are given, the wall is still searched for; where it is
    not in view (a zoomed camera) the given values stand, checked only against the frame.
    The wall's centre is good to a few hundredths of a pixel and its radius to about 0.2 %,
    so the tolerances (2 px or 1 % of R, 2 % of R) refuse only what is plainly wrong; the flow
    checks the axis more finely afterwards (:func:`~shearzone.piv.check_center`).
    """
    arr = np.asarray(image)
    shape = (int(arr.shape[-2]), int(arr.shape[-1]))
    given_c = None if center_px is None else (float(center_px[0]), float(center_px[1]))
    given_s = None if mm_per_px is None else float(mm_per_px)
    _check_given(None, shape, cell_radius_mm, given_c, None, center_tol_px=0, scale_tol=0)
    if given_c is not None and given_s is not None:
        # both given: the wall, where it is visible, must agree with them
        try:
            wall: Wall | None = find_wall(image)
        except CalibrationError:
            wall = None
    else:
        wall = find_wall(image)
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
    )

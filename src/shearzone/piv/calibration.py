"""Calibration from the image: the cell wall gives the axis (px) and the scale (mm/px).

The wall is seen from above as a uniform rim just outside the grains (interface.md: the cell
radius R is "where the grains end and the wall begins"). :func:`find_wall` works in two steps:

1. coarse: the textured disk of grains (local standard deviation above Otsu's threshold), its
   outline away from the frame border, and an algebraic circle fit;
2. fine: on 1440 rays from the coarse centre, the mean image is sampled every 0.1 px across the
   coarse edge; walking inwards from the rim, the edge is where the intensity first falls half way
   from the rim level to the level of the grains (linear sub-pixel crossing). A geometric circle
   fit with iterative 3-MAD outlier rejection gives the centre and R in px.

A rim cut by the frame edge (non-square frames, an off-centre camera) leaves those rays out.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import scipy.optimize

from shearzone.errors import CalibrationError

__all__ = ["Calibration", "calibrate", "find_wall"]

_HINT = "give the axis and the scale with --center-px X Y and --mm-per-px"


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
    center_source, scale_source : str
        ``"given"``, ``"wall"`` or ``"flow"`` (refined from the flow).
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


def _fit_circle_algebraic(x: np.ndarray, y: np.ndarray) -> tuple[float, float, float]:
    a = np.column_stack([x, y, np.ones_like(x)])
    b = x * x + y * y
    sol, *_ = np.linalg.lstsq(a, b, rcond=None)
    cx, cy = sol[0] / 2, sol[1] / 2
    r = np.sqrt(max(sol[2] + cx * cx + cy * cy, 0.0))
    return float(cx), float(cy), float(r)


def _fit_circle(x: np.ndarray, y: np.ndarray) -> tuple[float, float, float, np.ndarray]:
    """Geometric circle fit with iterative 3-MAD rejection; returns cx, cy, r, kept mask."""
    keep = np.ones(len(x), dtype=bool)
    cx, cy, r = _fit_circle_algebraic(x, y)
    for _ in range(5):

        def resid(p: np.ndarray, xx: np.ndarray, yy: np.ndarray) -> np.ndarray:
            return np.hypot(xx - p[0], yy - p[1]) - p[2]

        sol = scipy.optimize.least_squares(resid, [cx, cy, r], args=(x[keep], y[keep]))
        cx, cy, r = (float(v) for v in sol.x)
        d = np.hypot(x - cx, y - cy) - r
        mad = 1.4826 * np.median(np.abs(d[keep] - np.median(d[keep])))
        new = np.abs(d) <= max(3 * mad, 0.05)
        if np.array_equal(new, keep) or new.sum() < 20:
            break
        keep = new
    return cx, cy, r, keep


def _coarse_disk(image: np.ndarray) -> tuple[float, float, float]:
    h, w = image.shape
    win = max(5, min(h, w) // 60) | 1
    img = image.astype(np.float32)
    m = cv2.blur(img, (win, win))
    m2 = cv2.blur(img * img, (win, win))
    sd = np.sqrt(np.maximum(m2 - m * m, 0))
    sd8 = cv2.normalize(sd, None, 0, 255, cv2.NORM_MINMAX).astype(np.uint8)
    _, mask = cv2.threshold(sd8, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, np.ones((win, win), np.uint8))
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask)
    if n < 2:
        raise CalibrationError(f"no textured disk of grains found in the frame; {_HINT}")
    big = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    disk = (labels == big).astype(np.uint8)
    contours, _ = cv2.findContours(disk, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    pts = np.concatenate([c.reshape(-1, 2) for c in contours]).astype(float)
    border = 2 * win
    ok = (
        (pts[:, 0] > border)
        & (pts[:, 0] < w - 1 - border)
        & (pts[:, 1] > border)
        & (pts[:, 1] < h - 1 - border)
    )
    if ok.sum() < 50:
        raise CalibrationError(
            f"the cell wall is not visible (the grains reach the frame edge all round); {_HINT}"
        )
    cx, cy, r, keep = _fit_circle(pts[ok, 0], pts[ok, 1])
    if not (0.1 * min(h, w) < r < 2 * max(h, w)) or keep.sum() < 50:
        raise CalibrationError(f"no circular cell wall found; {_HINT}")
    return cx, cy, r


def find_wall(
    image: np.ndarray, *, n_rays: int = 1440, search_px: float | None = None
) -> tuple[float, float, float, float, int]:
    """Find the inner edge of the cell wall in a grey image.

    Parameters
    ----------
    image : ndarray, shape (rows, columns)
        Grey frame, or the mean of a few frames.
    n_rays : int
        Rays for the fine edge search.
    search_px : float, optional
        Half-width of the fine search band about the coarse edge (px); default 4 % of the
        coarse radius.

    Returns
    -------
    cx, cy, r, rms, n : float, float, float, float, int
        Centre (px, pixel-centre coordinates), radius (px), RMS fit residual (px), and the number
        of edge points used.

    Raises
    ------
    CalibrationError
        No wall could be found; the message asks for ``--center-px`` and ``--mm-per-px``.
    """
    img = np.asarray(image, dtype=np.float32)
    h, w = img.shape
    cx0, cy0, r0 = _coarse_disk(img)
    band = search_px if search_px is not None else max(8.0, 0.04 * r0)
    step = 0.1
    rho = r0 + np.arange(-band, band + step / 2, step)
    theta = 2 * np.pi * (np.arange(n_rays) + 0.5) / n_rays
    xs = cx0 + rho[None, :] * np.cos(theta)[:, None]
    ys = cy0 + rho[None, :] * np.sin(theta)[:, None]
    inside = (xs >= 0) & (ys >= 0) & (xs <= w - 1) & (ys <= h - 1)
    ray_ok = inside.all(axis=1)
    prof = cv2.remap(img, xs.astype(np.float32), ys.astype(np.float32), cv2.INTER_LINEAR)
    prof = prof[ray_ok]
    th = theta[ray_ok]
    if len(th) < n_rays // 8:
        raise CalibrationError(f"too little of the cell wall is inside the frame; {_HINT}")
    n_out = max(3, int(0.25 * band / step))
    rim = np.median(prof[:, -n_out:], axis=1)  # outermost part of the band: on the rim
    # grains: the inner part of the band
    grains = np.median(prof[:, : int(0.5 * band / step)], axis=1)
    rim_level = float(np.median(rim))
    grain_level = float(np.median(grains))
    if abs(rim_level - grain_level) < 1e-6 * max(abs(rim_level), 1.0):
        raise CalibrationError(f"no contrast between grains and the cell wall; {_HINT}")
    half = 0.5 * (rim_level + grain_level)
    sign = 1.0 if rim_level > grain_level else -1.0
    edge = np.full(len(th), np.nan)
    q = sign * (prof - half)  # > 0 on the rim side
    start = int(0.9 * (prof.shape[1] - 1))
    for j in range(len(th)):
        row = q[j]
        if row[start] <= 0:
            continue
        below = np.nonzero(row[:start] <= 0)[0]
        if below.size == 0:
            continue
        i = int(below[-1])  # last grain-side sample before the rim
        f = row[i] / (row[i] - row[i + 1])
        edge[j] = rho[i] + step * f
    ok = np.isfinite(edge)
    if ok.sum() < max(50, len(th) // 4):
        raise CalibrationError(f"the cell wall's edge could not be traced; {_HINT}")
    ex = cx0 + edge[ok] * np.cos(th[ok])
    ey = cy0 + edge[ok] * np.sin(th[ok])
    cx, cy, r, keep = _fit_circle(ex, ey)
    d = np.hypot(ex - cx, ey - cy) - r
    rms = float(np.sqrt(np.mean(d[keep] ** 2)))
    if keep.sum() < 50 or rms > 0.05 * r:
        raise CalibrationError(f"the cell wall's edge is not a circle; {_HINT}")
    return cx, cy, r, rms, int(keep.sum())


def calibrate(
    image: np.ndarray,
    *,
    cell_radius_mm: float,
    center_px: tuple[float, float] | None = None,
    mm_per_px: float | None = None,
) -> Calibration:
    """Axis and scale: the given values, and what is missing from the image of the wall.

    Parameters
    ----------
    image : ndarray
        A grey frame (or the mean of a few).
    cell_radius_mm : float
        R, the inner radius of the wall (mm).
    center_px : (float, float), optional
        Given axis (x, y) in px; found from the wall when None.
    mm_per_px : float, optional
        Given scale; ``cell_radius_mm / R_px`` from the wall when None.

    Returns
    -------
    Calibration

    Raises
    ------
    CalibrationError
        Something is missing and the wall cannot be found.
    """
    if center_px is not None and mm_per_px is not None:
        return Calibration((float(center_px[0]), float(center_px[1])), float(mm_per_px))
    cx, cy, r, rms, n = find_wall(image)
    center = (cx, cy) if center_px is None else (float(center_px[0]), float(center_px[1]))
    scale = cell_radius_mm / r if mm_per_px is None else float(mm_per_px)
    return Calibration(
        center_px=center,
        mm_per_px=scale,
        wall_radius_px=r,
        center_source="given" if center_px is not None else "wall",
        scale_source="given" if mm_per_px is not None else "wall",
        wall_fit_rms_px=rms,
        n_edge_points=n,
    )

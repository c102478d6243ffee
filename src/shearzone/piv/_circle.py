"""Geometry shared by the wall searches: circle fits, rays, and the half-way crossing."""

from __future__ import annotations

import cv2
import numpy as np
import scipy.optimize

from shearzone.errors import CalibrationError

#: What every calibration error asks the user for.
HINT = "give the axis and the scale with --center-px X Y and --mm-per-px"


def fit_circle_algebraic(x: np.ndarray, y: np.ndarray) -> tuple[float, float, float]:
    """Kasa's algebraic circle fit: (cx, cy, r), a start for :func:`fit_circle`."""
    a = np.column_stack([x, y, np.ones_like(x)])
    b = x * x + y * y
    sol, *_ = np.linalg.lstsq(a, b, rcond=None)
    cx, cy = sol[0] / 2, sol[1] / 2
    r = np.sqrt(max(sol[2] + cx * cx + cy * cy, 0.0))
    return float(cx), float(cy), float(r)


def fit_circle(x: np.ndarray, y: np.ndarray) -> tuple[float, float, float, np.ndarray]:
    """Geometric circle fit with iterative 3-MAD rejection; returns cx, cy, r, kept mask."""
    keep = np.ones(len(x), dtype=bool)
    cx, cy, r = fit_circle_algebraic(x, y)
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


def outline_circle(
    mask: np.ndarray, border: int, what: str
) -> tuple[np.ndarray, np.ndarray, tuple[float, float, float, np.ndarray]]:
    """Outline of a component, its points away from the frame edge, and a circle fitted to them.

    Returns the outline points (x, y), the mask of those at least `border` px from the frame
    edge, and :func:`fit_circle` of the latter. Raises when fewer than 50 points remain: the
    `what` (grains or surface) then reaches the frame edge all round and no wall is in view.
    """
    h, w = mask.shape
    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    pts = np.concatenate([c.reshape(-1, 2) for c in contours]).astype(float)
    ok = (
        (pts[:, 0] > border)
        & (pts[:, 0] < w - 1 - border)
        & (pts[:, 1] > border)
        & (pts[:, 1] < h - 1 - border)
    )
    if ok.sum() < 50:
        raise CalibrationError(
            f"the cell wall is not visible (the {what} reach the frame edge all round); {HINT}"
        )
    return pts, ok, fit_circle(pts[ok, 0], pts[ok, 1])


def ray_points(cx: float, cy: float, rho: np.ndarray, theta: np.ndarray):
    """Sample positions (x, y), shape (n_theta, n_rho), on rays from (cx, cy)."""
    xs = cx + rho[None, :] * np.cos(theta)[:, None]
    ys = cy + rho[None, :] * np.sin(theta)[:, None]
    return xs, ys


def in_frame(shape: tuple[int, int], xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """True where a sample position lies inside a frame of `shape` (rows, columns)."""
    h, w = shape
    return (xs >= 0) & (ys >= 0) & (xs <= w - 1) & (ys <= h - 1)


def sample_rays(img: np.ndarray, cx: float, cy: float, rho: np.ndarray, theta: np.ndarray):
    """Bilinear samples of `img` on rays: profiles (n_theta, n_rho) and rays wholly inside."""
    xs, ys = ray_points(cx, cy, rho, theta)
    ok = in_frame(img.shape, xs, ys).all(axis=1)
    prof = cv2.remap(img, xs.astype(np.float32), ys.astype(np.float32), cv2.INTER_LINEAR)
    return prof, ok


def half_way(x0, x1, a, b, level):
    """Where the segment from (x0, a) to (x1, b) crosses `level` (linear; its middle if a == b)."""
    f = (a - level) / (a - b) if a != b else 0.5
    return x0 + f * (x1 - x0)


def residual_rms(x: np.ndarray, y: np.ndarray, cx: float, cy: float, r: float, keep) -> float:
    """RMS distance of the kept points from the circle (px)."""
    d = np.hypot(x - cx, y - cy) - r
    return float(np.sqrt(np.mean(d[keep] ** 2)))


def nanmedian_columns(x: np.ndarray) -> np.ndarray:
    """``np.nanmedian(x, axis=0)`` of a 2-D array with at least one finite value a column.

    The same values (the middle one, or the mean of the two middle ones, of each column's
    finite values), by one sort of the whole array: numpy falls back to a Python loop over the
    columns when they are longer than 600 (720 rays: 0.19 s of a 1000 px wall search).
    """
    s = np.sort(x, axis=0)  # NaN sort last
    n = np.sum(~np.isnan(x), axis=0)
    lo = np.take_along_axis(s, ((n - 1) // 2)[None, :], axis=0)[0]
    hi = np.take_along_axis(s, (n // 2)[None, :], axis=0)[0]
    return (lo + hi) / 2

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


def _outer_disk(img: np.ndarray) -> tuple[float, float, float]:
    """Centre and radius of the bright cell (grains and rim) against a dark surround."""
    h, w = img.shape
    win = max(5, min(h, w) // 50) | 1
    sm = cv2.blur(img, (win, win))
    sm8 = cv2.normalize(sm, None, 0, 255, cv2.NORM_MINMAX).astype(np.uint8)
    _, mask = cv2.threshold(sm8, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask)
    if n < 2:
        raise CalibrationError(f"no cell found in the frame; {_HINT}")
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
            f"the cell wall is not visible (the surface reaches the frame edge all round); {_HINT}"
        )
    cx, cy, r, keep = _fit_circle(pts[ok, 0], pts[ok, 1])
    d = np.hypot(pts[ok, 0] - cx, pts[ok, 1] - cy) - r
    if (
        not (0.1 * min(h, w) < r < 2 * max(h, w))
        or keep.sum() < 50
        or np.median(np.abs(d)) > 0.02 * r
    ):
        raise CalibrationError(f"no circular cell wall found; {_HINT}")
    return cx, cy, r


def _sample_rays(img, cx, cy, rho, theta):
    h, w = img.shape
    xs = cx + rho[None, :] * np.cos(theta)[:, None]
    ys = cy + rho[None, :] * np.sin(theta)[:, None]
    ok = ((xs >= 0) & (ys >= 0) & (xs <= w - 1) & (ys <= h - 1)).all(axis=1)
    prof = cv2.remap(img, xs.astype(np.float32), ys.astype(np.float32), cv2.INTER_LINEAR)
    return prof, ok


def find_wall(image: np.ndarray, *, n_rays: int = 1440) -> tuple[float, float, float, float, int]:
    """Find the inner edge of the cell wall in a grey image.

    Parameters
    ----------
    image : ndarray, shape (rows, columns)
        Grey frame, or the mean of a few frames.
    n_rays : int
        Rays for the fine edge search.

    Returns
    -------
    cx, cy, r, rms, n : float, float, float, float, int
        Centre (px, pixel-centre coordinates), radius of the wall's inner edge (px), RMS fit
        residual (px), and the number of edge points used.

    Raises
    ------
    CalibrationError
        No wall could be found; the message asks for ``--center-px`` and ``--mm-per-px``.

    Notes
    -----
    1. The bright cell (grains and rim) against the dark surround: Otsu threshold of the smoothed
       image, outline away from the frame border, circle fit: centre c0 and outer radius R_out.
    2. The rim is the band inside R_out without the dark gaps between grains: the share of
       samples darker than half of each ray's bright level, as a function of radius, rises from
       the rim's to the grains' at the inner edge R_c (coarse, to the sample spacing).
    3. On each ray the edge is where the profile, walking inwards from the rim, first falls half
       way from that ray's rim level to the darkest value just inside (the gaps between the
       grains and the wall), with linear sub-pixel interpolation; a geometric circle fit with
       3-MAD rejection gives the centre and R. Per-ray levels make the half-way point the
       middle of the blurred step whatever the lamp's gradient or vignetting.
    If no rim is seen (a dark wall), the outer edge of the bright region is taken as R.
    """
    img = np.asarray(image, dtype=np.float32)
    cx0, cy0, r_out = _outer_disk(img)
    theta = 2 * np.pi * (np.arange(n_rays) + 0.5) / n_rays
    step = 0.25
    rho = np.arange(0.55 * r_out, 1.0 * r_out, step)
    prof, ok = _sample_rays(img, cx0, cy0, rho, theta[::2])
    if ok.sum() < 16:
        raise CalibrationError(f"too little of the cell wall is inside the frame; {_HINT}")
    prof = prof[ok]
    # per ray, the share of dark samples (the gaps between grains): none on the rim
    outer = (rho > 0.9 * r_out) & (rho < r_out - 2.0)
    bright = np.percentile(prof[:, outer], 95, axis=1)
    dark = (prof < 0.5 * bright[:, None]).mean(axis=0)
    f_in = float(np.median(dark[rho < 0.8 * r_out]))
    j0 = int(np.searchsorted(rho, r_out - max(3.0, 0.01 * r_out)))
    f_rim = float(np.median(dark[max(0, j0 - 4) : j0 + 1]))
    r_c = None
    if f_rim < 0.3 * f_in:
        thr = 0.5 * (f_rim + f_in)
        for j in range(j0, 0, -1):
            if dark[j] > thr:
                r_c = float(rho[j])
                break
    if r_c is None:
        r_c, rim_w = r_out, 0.0
    else:
        rim_w = r_out - r_c
    if rim_w < 2.0:
        # no rim: fit the outer edge itself more finely below
        r_c = r_out
    band = max(4.0, 0.35 * rim_w) if rim_w >= 2.0 else max(4.0, 0.02 * r_out)
    fine = 0.1
    rho_f = np.arange(r_c - 2 * band, r_c + band + fine / 2, fine)
    prof_f, ok_f = _sample_rays(img, cx0, cy0, rho_f, theta)
    prof_f = prof_f[ok_f]
    th = theta[ok_f]
    if len(th) < n_rays // 8:
        raise CalibrationError(f"too little of the cell wall is inside the frame; {_HINT}")
    if rim_w >= 2.0:
        rim_sel = (rho_f > r_c + 0.3 * band) & (rho_f <= r_c + band)
    else:  # bright grains inside, dark beyond: the "rim" is the inner side
        prof_f = prof_f[:, ::-1]
        rho_f = rho_f[::-1]
        rim_sel = (rho_f < r_c - 0.3 * band) & (rho_f >= r_c - band)
    rim_level = np.median(prof_f[:, rim_sel], axis=1)
    sel_idx = np.nonzero(rim_sel)[0]
    start = int(sel_idx.min()) if rim_w >= 2.0 else int(sel_idx.max())
    edge = np.full(len(th), np.nan)
    clear = np.zeros(len(th), dtype=bool)
    nwin = round(3.0 / fine)
    n_clear_lo, n_clear_hi = round(1.0 / fine), round(2.5 / fine)
    for j in range(len(th)):
        row = prof_f[j]
        if rim_w >= 2.0:
            idx = np.arange(start, 0, -1)  # inwards from the rim
        else:
            idx = np.arange(start, len(row) - 1)  # inwards = increasing index after reversal
        vals = row[idx]
        if not rim_level[j] > vals.min():
            continue
        lo_val = float(vals.min())
        m = -1
        for _ in range(2):  # the second pass uses the darkest value next to the crossing
            half = 0.5 * (rim_level[j] + lo_val)
            below = np.nonzero(vals < half)[0]
            if below.size == 0 or below[0] == 0:
                m = -1
                break
            m = int(below[0])
            lo_val = float(np.min(vals[m : m + nwin]))
        if m <= 0:
            continue
        i_rim, i_in = idx[m - 1], idx[m]
        a, b = row[i_rim], row[i_in]
        f = (a - half) / (a - b) if a != b else 0.5
        edge[j] = rho_f[i_rim] + f * (rho_f[i_in] - rho_f[i_rim])
        # keep rays where a clear gap (>= 2 px of dark) lies inside the edge: where a grain
        # touches the wall, its blurred dark rim spills over the edge and moves the crossing out
        plateau = vals[m + n_clear_lo : m + n_clear_hi]
        clear[j] = plateau.size > 0 and bool(np.all(plateau < lo_val + 0.25 * (half - lo_val) * 2))
    use_clear = clear & np.isfinite(edge)
    if use_clear.sum() >= max(50, len(th) // 8):
        edge = np.where(use_clear, edge, np.nan)
    good = np.isfinite(edge)
    if good.sum() < max(50, len(th) // 4):
        raise CalibrationError(f"the cell wall's edge could not be traced; {_HINT}")
    ex = cx0 + edge[good] * np.cos(th[good])
    ey = cy0 + edge[good] * np.sin(th[good])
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

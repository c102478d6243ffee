"""The wall's edge traced ray by ray: the intensity step between the grains' gaps and the wall.

The second, independent estimate of the edge (the first is :func:`~shearzone.piv.wall_edge.
step_edge`). Traced on many rays from a coarse centre with linear sub-pixel crossings
(:func:`half_way`), then fitted with a geometric circle and outlier rejection. Two polarities:

- a wall brighter than the gaps (:func:`bright_wall_edge`): walking inwards from the wall's
  level on each ray, the edge is where the intensity first falls half way to the level of the
  gaps; seeded either by the bright cell on a dark surround (:func:`bright_surround_edge`) or
  by the texture circle (:mod:`~shearzone.piv.wall_texture`);
- a wall darker than the gaps (:func:`dark_wall_edge`): the mirror search.

Where a grain touches the wall its blurred edge spills over the wall and moves the crossing;
only rays with a clear gap just inside the edge are kept. Made for whole grains with gaps
between them and the wall (a dark wall about as dark as those gaps included); on texture cut
sharply by the wall, where the grain at the cut can be as bright as the wall, the first
crossing lies inside the edge (issue 9: -0.07 to -0.12 px on photographs).
"""

from __future__ import annotations

import cv2
import numpy as np

from shearzone.errors import CalibrationError

from ._circle import HINT, fit_circle, half_way, outline_circle, residual_rms, sample_rays
from .wall_edge import Wall

__all__ = ["bright_surround_edge", "bright_wall_edge", "dark_wall_edge"]


def _rays(n_rays: int) -> np.ndarray:
    return 2 * np.pi * (np.arange(n_rays) + 0.5) / n_rays


def _accepted(ex, ey, cx, cy, r, keep) -> Wall:
    """The fitted circle as a Wall, refused when too few points or not round (rms > 5 % r)."""
    rms = residual_rms(ex, ey, cx, cy, r, keep)
    if keep.sum() < 50 or rms > 0.05 * r:
        raise CalibrationError(f"the cell wall's edge is not a circle; {HINT}")
    return Wall((cx, cy), r, rms, int(keep.sum()))


def _outer_disk(img: np.ndarray) -> tuple[float, float, float]:
    """Centre and radius of the bright cell (grains and rim) against a dark surround."""
    h, w = img.shape
    win = max(5, min(h, w) // 50) | 1
    sm = cv2.blur(img, (win, win))
    sm8 = cv2.normalize(sm, None, 0, 255, cv2.NORM_MINMAX).astype(np.uint8)
    _, mask = cv2.threshold(sm8, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask)
    if n < 2:
        raise CalibrationError(f"no cell found in the frame; {HINT}")
    big = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    pts, ok, (cx, cy, r, keep) = outline_circle(labels == big, 2 * win, "surface")
    d = np.hypot(pts[ok, 0] - cx, pts[ok, 1] - cy) - r
    if (
        not (0.1 * min(h, w) < r < 2 * max(h, w))
        or keep.sum() < 50
        or np.median(np.abs(d)) > 0.02 * r
    ):
        raise CalibrationError(f"no circular cell wall found; {HINT}")
    return cx, cy, r


def bright_surround_edge(img: np.ndarray, n_rays: int) -> Wall:
    """The bright-wall edge search seeded by the bright cell on a dark surround.

    The rim (a bright band without gaps between grains) is found on rays from the cell's
    centre as the radius where the share of dark samples falls; without a visible rim the
    outer edge of the bright cell itself is traced.
    """
    cx0, cy0, r_out = _outer_disk(img)
    theta = _rays(n_rays)
    step = 0.25
    rho = np.arange(0.55 * r_out, 1.0 * r_out, step)
    prof, ok = sample_rays(img, cx0, cy0, rho, theta[::2])
    if ok.sum() < 16:
        raise CalibrationError(f"too little of the cell wall is inside the frame; {HINT}")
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
    return bright_wall_edge(img, cx0, cy0, r_c, band, n_rays, rim=rim_w >= 2.0)


def bright_wall_edge(
    img: np.ndarray,
    cx0: float,
    cy0: float,
    r_c: float,
    band: float,
    n_rays: int,
    *,
    rim: bool = True,
) -> Wall:
    """Edge of a wall brighter than the gaps, traced on rays about (cx0, cy0) near r_c.

    With ``rim`` the wall lies in ``(r_c + 0.3 band, r_c + band]``; without, the bright
    region is inside r_c (no rim seen) and its outer edge is traced. Walking inwards from the
    rim, the edge is where the intensity first falls half way from the rim level to the
    darkest value next to the crossing (the gap).
    """
    theta = _rays(n_rays)
    fine = 0.1
    rho_f = np.arange(r_c - 2 * band, r_c + band + fine / 2, fine)
    prof_f, ok_f = sample_rays(img, cx0, cy0, rho_f, theta)
    prof_f = prof_f[ok_f]
    th = theta[ok_f]
    if len(th) < n_rays // 8:
        raise CalibrationError(f"too little of the cell wall is inside the frame; {HINT}")
    if rim:
        rim_sel = (rho_f > r_c + 0.3 * band) & (rho_f <= r_c + band)
    else:  # bright grains inside, dark beyond: the "rim" is the inner side
        prof_f = prof_f[:, ::-1]
        rho_f = rho_f[::-1]
        rim_sel = (rho_f < r_c - 0.3 * band) & (rho_f >= r_c - band)
    rim_level = np.median(prof_f[:, rim_sel], axis=1)
    sel_idx = np.nonzero(rim_sel)[0]
    start = int(sel_idx.min()) if rim else int(sel_idx.max())
    edge = np.full(len(th), np.nan)
    clear = np.zeros(len(th), dtype=bool)
    nwin = round(3.0 / fine)
    n_clear_lo, n_clear_hi = round(1.0 / fine), round(2.5 / fine)
    for j in range(len(th)):
        row = prof_f[j]
        if rim:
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
        edge[j] = half_way(rho_f[i_rim], rho_f[i_in], row[i_rim], row[i_in], half)
        # keep rays where a clear gap (>= 2 px of dark) lies inside the edge: where a grain
        # touches the wall, its blurred dark rim spills over the edge and moves the crossing out
        plateau = vals[m + n_clear_lo : m + n_clear_hi]
        clear[j] = plateau.size > 0 and bool(np.all(plateau < lo_val + 0.25 * (half - lo_val) * 2))
    use_clear = clear & np.isfinite(edge)
    if use_clear.sum() >= max(50, len(th) // 8):
        edge = np.where(use_clear, edge, np.nan)
    good = np.isfinite(edge)
    if good.sum() < max(50, len(th) // 4):
        raise CalibrationError(f"the cell wall's edge could not be traced; {HINT}")
    ex = cx0 + edge[good] * np.cos(th[good])
    ey = cy0 + edge[good] * np.sin(th[good])
    return _accepted(ex, ey, *fit_circle(ex, ey))


def dark_wall_edge(
    img: np.ndarray, cx0: float, cy0: float, r_c: float, band: float, n_rays: int
) -> Wall:
    """Edge of a wall darker than the gaps between the grains, traced on rays about r_c.

    Walking inwards from the wall, the edge is where the intensity first rises half way from
    the wall's level (median of the ray beyond r_c + band / 2) to the level of the gaps just
    inside (the median 1-2.5 px past the first rise); rays where a grain, not a flat gap,
    lies just inside are dropped (its blurred edge would spill over the wall).
    """
    theta = _rays(n_rays)
    fine = 0.1
    rho = np.arange(r_c - 2 * band, r_c + 1.5 * band + fine / 2, fine)
    prof, ok = sample_rays(img, cx0, cy0, rho, theta)
    prof, th = prof[ok], theta[ok]
    if len(th) < n_rays // 8:
        raise CalibrationError(f"too little of the cell wall is inside the frame; {HINT}")
    wall_sel = rho > r_c + 0.5 * band
    inner_sel = rho < r_c - 0.5 * band
    wall = np.median(prof[:, wall_sel], axis=1)
    noise = 1.4826 * np.median(np.abs(prof[:, wall_sel] - wall[:, None]), axis=1)
    gaps = np.percentile(prof[:, inner_sel], 10, axis=1)
    n_lo, n_hi = round(1.0 / fine), round(2.5 / fine)
    start = int(np.searchsorted(rho, r_c + 0.5 * band))
    edge = np.full(len(th), np.nan)
    for j in range(len(th)):
        step = gaps[j] - wall[j]
        if not step > max(6 * noise[j], 1e-6):
            continue
        vals = prof[j, start::-1]  # inwards
        r_in = rho[start::-1]
        # first pass: the first clear departure from the wall's level (the gaps' level
        # itself is not known yet: most of the band inside is covered by grains)
        lvl = wall[j] + 2 * max(6 * noise[j], 0.1 * step)
        m = -1
        for _ in range(3):  # later passes use the level of the gap next to the crossing
            half = wall[j] + 0.5 * (lvl - wall[j])
            above = np.nonzero(vals > half)[0]
            if above.size == 0 or above[0] == 0:
                m = -1
                break
            m = int(above[0])
            plateau = vals[m + n_lo : m + n_hi]
            if plateau.size == 0:
                m = -1
                break
            lvl = float(np.median(plateau))
            # a gap, not a grain, right inside the edge: a flat plateau a little above the wall
            if not (
                lvl > wall[j] + 3 * noise[j]
                and np.ptp(plateau) < 0.5 * (lvl - wall[j]) + 3 * noise[j]
                and lvl < wall[j] + 1.5 * step
            ):
                m = -1
                break
        if m <= 0:
            continue
        edge[j] = half_way(r_in[m - 1], r_in[m], vals[m - 1], vals[m], half)
    good = np.isfinite(edge)
    if good.sum() < max(50, len(th) // 8):
        raise CalibrationError(f"the cell wall's edge could not be traced; {HINT}")
    ex = cx0 + edge[good] * np.cos(th[good])
    ey = cy0 + edge[good] * np.sin(th[good])
    cx, cy, r, keep = fit_circle(ex, ey)
    # a grain's dark limb against the wall moves the crossing inwards, never outwards: keep
    # the cluster about the mode of the residuals (the rays with a gap at the wall)
    for _ in range(2):
        d = np.hypot(ex - cx, ey - cy) - r
        hist, bins = np.histogram(d, bins=np.arange(-6.0, 6.01, 0.25))
        hist = np.convolve(hist, [1, 2, 1], mode="same")
        mode = float(bins[int(np.argmax(hist))] + 0.125)
        sel = np.abs(d - mode) < 1.0
        if sel.sum() < 50:
            break
        cx, cy, r, keep1 = fit_circle(ex[sel], ey[sel])
        keep = np.zeros(len(ex), dtype=bool)
        keep[np.nonzero(sel)[0][keep1]] = True
    return _accepted(ex, ey, cx, cy, r, keep)

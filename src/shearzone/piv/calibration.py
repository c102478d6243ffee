"""Calibration from the image: the cell wall gives the axis (px) and the scale (mm/px).

The cell radius R is "where the grains end and the wall begins" (interface.md), whatever the
wall looks like: bright, dark, or about as bright as the grains. :func:`find_wall`:

1. the grains are the *textured* region: :func:`texture_map` (local RMS of the high-passed
   intensity at grain scale, relative to the local brightness with a floor) on each of a few
   frames; the component at the frame centre gives a rough disk, and per-ray ends of the
   texture a circle good to 1-3 px (:func:`_texture_circle`);
2. fine: the intensity step between the gaps of the grains and the wall, traced on 1440 rays
   with linear sub-pixel crossings, and a geometric circle fit with outlier rejection. For a
   wall brighter than the gaps the rim-level search below (seeded by the bright cell on a
   dark surround, as before, or by the texture circle); for a wall darker than the gaps its
   mirror (:func:`_fine_edge_dark_wall`).

A fit is returned only when its edge is where the texture ends (within max(4 px, 1.5 %)) and
its centre near the texture circle's; otherwise CalibrationError asks for --center-px and
--mm-per-px. A rim cut by the frame edge (non-square frames, an off-centre camera) leaves
those rays out.

The rim-level search (bright wall): on rays from the coarse centre, the mean image is sampled
every 0.1 px across the coarse edge; walking inwards from the rim, the edge is where the
intensity first falls half way from the rim level to the level of the grains' gaps.
"""

from __future__ import annotations

import math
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


def _outline_circle(
    mask: np.ndarray, border: int, what: str
) -> tuple[np.ndarray, np.ndarray, tuple[float, float, float, np.ndarray]]:
    """Outline of a component, its points away from the frame edge, and a circle fitted to them.

    Returns the outline points (x, y), the mask of those at least `border` px from the frame
    edge, and :func:`_fit_circle` of the latter. Raises when fewer than 50 points remain: the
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
            f"the cell wall is not visible (the {what} reach the frame edge all round); {_HINT}"
        )
    return pts, ok, _fit_circle(pts[ok, 0], pts[ok, 1])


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
    pts, ok, (cx, cy, r, keep) = _outline_circle(labels == big, 2 * win, "surface")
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


def _wall_bright_surround(img: np.ndarray, n_rays: int) -> tuple[float, float, float, float, int]:
    """The rim-level edge search seeded by the bright cell on a dark surround (see find_wall)."""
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
    return _wall_levels(img, cx0, cy0, r_c, band, n_rays, rim=rim_w >= 2.0)


def _wall_levels(
    img: np.ndarray,
    cx0: float,
    cy0: float,
    r_c: float,
    band: float,
    n_rays: int,
    *,
    rim: bool = True,
) -> tuple[float, float, float, float, int]:
    """Edge of a wall brighter than the gaps, traced on rays about (cx0, cy0) near r_c.

    With ``rim`` the wall lies in ``(r_c + 0.3 band, r_c + band]``; without, the bright
    region is inside r_c (no rim seen) and its outer edge is traced.
    """
    theta = 2 * np.pi * (np.arange(n_rays) + 0.5) / n_rays
    rim_w = 2.0 if rim else 0.0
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


def texture_map(frames: np.ndarray) -> np.ndarray:
    """Local RMS of the high-passed intensity at grain scale, averaged over frames.

    ``sqrt(mean_t G_3 * (f_t - G_1.5 * f_t)^2)`` with G_s a Gaussian of sigma s px: large on
    the grains (and their gaps) whatever their brightness, small on a uniform wall or table
    of either polarity. Computed on single frames so that moving grains keep their texture.
    """
    acc = None
    mean = None
    for f in frames:
        f = np.asarray(f, dtype=np.float32)
        hp = f - cv2.GaussianBlur(f, (0, 0), 1.5)
        e = cv2.GaussianBlur(hp * hp, (0, 0), 3.0)
        acc = e if acc is None else acc + e
        mean = f if mean is None else mean + f
    assert acc is not None and mean is not None
    loc = cv2.GaussianBlur(mean / len(frames), (0, 0), 3.0)
    h, w = loc.shape
    yy, xx = np.mgrid[0:h, 0:w]
    central = np.hypot(xx - (w - 1) / 2, yy - (h - 1) / 2) < min(h, w) / 6
    floor = max(0.5 * float(np.median(loc[central])), 1e-6)
    # relative to the local brightness (a bright wall's own fine texture is small beside the
    # grains'), but never to less than half the grains' brightness (a dark wall's noise)
    return np.sqrt(acc / len(frames)) / np.maximum(loc, floor)


def _texture_profile(tex: np.ndarray, cx: float, cy: float, r_max: float, step: float = 0.5):
    """Median over angle of the texture map on circles about (cx, cy): radii and levels."""
    rho = np.arange(0.3 * r_max, r_max, step)
    theta = 2 * np.pi * (np.arange(720) + 0.5) / 720
    prof, _ = _sample_rays(tex, cx, cy, rho, theta)
    h, w = tex.shape
    xs = cx + rho[None, :] * np.cos(theta)[:, None]
    ys = cy + rho[None, :] * np.sin(theta)[:, None]
    inside = (xs >= 0) & (ys >= 0) & (xs <= w - 1) & (ys <= h - 1)
    prof = np.where(inside, prof, np.nan)
    n_in = inside.sum(axis=0)
    med = np.full(len(rho), np.nan)
    some = n_in > 0
    med[some] = np.nanmedian(prof[:, some], axis=0)
    return rho, med


def texture_edge(tex: np.ndarray, cx: float, cy: float, r_guess: float) -> tuple[float, float]:
    """Where the grain texture ends about (cx, cy), from the angular median of the texture.

    Walking outwards from ``0.8 r_guess``, the first half-way crossing from the level of the
    grains (median over ``0.5-0.8 r_guess``) to the lowest level within ``1.25 r_guess`` (the
    wall; beyond it the wall's own outer edge may be textured again). Returns
    ``(r_edge, drop)``: the radius (px) and the fall, as a fraction of the grains' level.
    """
    rho, med = _texture_profile(tex, cx, cy, 1.25 * r_guess)
    good = np.isfinite(med)
    if good.sum() < 20:
        return float("nan"), 0.0
    med = np.interp(rho, rho[good], med[good])
    sm = np.convolve(np.pad(med, 2, mode="edge"), np.ones(5) / 5, mode="same")[2:-2]
    lvl_in = float(np.median(sm[(rho > 0.5 * r_guess) & (rho < 0.8 * r_guess)]))
    out = rho >= 0.8 * r_guess
    lvl_out = float(np.min(sm[out]))
    drop = (lvl_in - lvl_out) / lvl_in if lvl_in > 0 else 0.0
    half = 0.5 * (lvl_in + lvl_out)
    idx = np.nonzero(out)[0]
    below = idx[sm[idx] < half]
    if below.size == 0 or below[0] == idx[0]:
        return float("nan"), float(drop)
    k = int(below[0])
    a, b = sm[k - 1], sm[k]
    r_e = float(rho[k - 1] + (a - half) / (a - b) * (rho[k] - rho[k - 1]))
    return r_e, float(drop)


def _texture_circle(
    tex: np.ndarray, cx: float, cy: float, r_guess: float, n_rays: int = 360
) -> tuple[float, float, float, float]:
    """Circle fitted to the per-ray ends of the grain texture; (cx, cy, r, rms) in px."""
    r_e, _ = texture_edge(tex, cx, cy, r_guess)
    if not np.isfinite(r_e):
        raise CalibrationError(f"no edge of the grain texture found; {_HINT}")
    theta = 2 * np.pi * (np.arange(n_rays) + 0.5) / n_rays
    rho = np.arange(0.6 * r_e, 1.25 * r_e, 0.5)
    prof, _ = _sample_rays(tex, cx, cy, rho, theta)
    h, w = tex.shape
    xs = cx + rho[None, :] * np.cos(theta)[:, None]
    ys = cy + rho[None, :] * np.sin(theta)[:, None]
    inside = (xs >= 0) & (ys >= 0) & (xs <= w - 1) & (ys <= h - 1)
    lvl_in = np.median(prof[:, rho < 0.85 * r_e], axis=1)
    sel = rho > 0.9 * r_e
    ex, ey = [], []
    for j in range(n_rays):
        row = np.convolve(np.pad(prof[j], 2, mode="edge"), np.ones(5) / 5, mode="same")[2:-2]
        lo = float(np.min(row[sel & inside[j]])) if (sel & inside[j]).any() else np.nan
        if not np.isfinite(lo):
            continue
        half = 0.5 * (lvl_in[j] + lo)
        idx = np.nonzero((rho > 0.85 * r_e) & inside[j])[0]
        below = idx[row[idx] < half]
        if below.size == 0 or below[0] == idx[0] or not inside[j, below[0]]:
            continue
        k = int(below[0])
        a, b = row[k - 1], row[k]
        rr = rho[k - 1] + (a - half) / (a - b) * (rho[k] - rho[k - 1])
        if rr > 1.15 * r_e or rr < 0.9 * r_e:
            continue
        ex.append(cx + rr * math.cos(theta[j]))
        ey.append(cy + rr * math.sin(theta[j]))
    if len(ex) < 40:
        raise CalibrationError(f"too little of the grain texture's edge is in the frame; {_HINT}")
    fx, fy, fr, keep = _fit_circle(np.array(ex), np.array(ey))
    d = np.hypot(np.array(ex) - fx, np.array(ey) - fy) - fr
    return fx, fy, fr, float(np.sqrt(np.mean(d[keep] ** 2)))


def _texture_disk(tex: np.ndarray) -> tuple[float, float, float]:
    """Centre and radius of the textured disk of grains that contains the image centre."""
    h, w = tex.shape
    yy, xx = np.mgrid[0:h, 0:w]
    central = np.hypot(xx - (w - 1) / 2, yy - (h - 1) / 2) < min(h, w) / 6
    lvl_in = float(np.median(tex[central]))
    lvl_out = float(np.percentile(tex, 5))
    if not lvl_in > 2 * lvl_out:
        raise CalibrationError(
            f"no textured grain surface stands out from the wall in the frame; {_HINT}"
        )
    thr = 0.5 * (lvl_in + lvl_out)
    k = max(3, min(h, w) // 100) | 1
    mask = (cv2.GaussianBlur(tex, (0, 0), k) > thr).astype(np.uint8)
    mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, np.ones((k, k), np.uint8))
    _n, labels = cv2.connectedComponents(mask)
    lab = labels[central & (mask > 0)]
    if lab.size == 0:
        raise CalibrationError(f"no textured grain surface at the frame centre; {_HINT}")
    big = int(np.bincount(lab).argmax())
    _, _, (cx, cy, r, keep) = _outline_circle(labels == big, 3 * k, "grains")
    if not (0.1 * min(h, w) < r < 2 * max(h, w)) or keep.sum() < 50:
        raise CalibrationError(f"no circular edge of the grain surface found; {_HINT}")
    return cx, cy, r


def _fine_edge_dark_wall(
    img: np.ndarray, cx0: float, cy0: float, r_c: float, band: float, n_rays: int
) -> tuple[float, float, float, float, int]:
    """Edge of a wall darker than the gaps between the grains, traced on rays about r_c.

    Walking inwards from the wall, the edge is where the intensity first rises half way from
    the wall's level (median of the ray beyond r_c + band / 2) to the level of the gaps just
    inside (the median 1-2.5 px past the first rise); rays where a grain, not a flat gap,
    lies just inside are dropped (its blurred edge would spill over the wall).
    """
    theta = 2 * np.pi * (np.arange(n_rays) + 0.5) / n_rays
    fine = 0.1
    rho = np.arange(r_c - 2 * band, r_c + 1.5 * band + fine / 2, fine)
    prof, ok = _sample_rays(img, cx0, cy0, rho, theta)
    prof, th = prof[ok], theta[ok]
    if len(th) < n_rays // 8:
        raise CalibrationError(f"too little of the cell wall is inside the frame; {_HINT}")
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
        a, b = vals[m - 1], vals[m]
        f = (half - a) / (b - a) if a != b else 0.5
        edge[j] = r_in[m - 1] + f * (r_in[m] - r_in[m - 1])
    good = np.isfinite(edge)
    if good.sum() < max(50, len(th) // 8):
        raise CalibrationError(f"the cell wall's edge could not be traced; {_HINT}")
    ex = cx0 + edge[good] * np.cos(th[good])
    ey = cy0 + edge[good] * np.sin(th[good])
    cx, cy, r, keep = _fit_circle(ex, ey)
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
        cx, cy, r, keep1 = _fit_circle(ex[sel], ey[sel])
        keep = np.zeros(len(ex), dtype=bool)
        keep[np.nonzero(sel)[0][keep1]] = True
    d = np.hypot(ex - cx, ey - cy) - r
    rms = float(np.sqrt(np.mean(d[keep] ** 2)))
    if keep.sum() < 50 or rms > 0.05 * r:
        raise CalibrationError(f"the cell wall's edge is not a circle; {_HINT}")
    return cx, cy, r, rms, int(keep.sum())


def find_wall(image: np.ndarray, *, n_rays: int = 1440) -> tuple[float, float, float, float, int]:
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
    cx, cy, r, rms, n : float, float, float, float, int
        Centre (px, pixel-centre coordinates), radius of the wall's inner edge (px), RMS fit
        residual (px), and the number of edge points used.

    Raises
    ------
    CalibrationError
        No wall could be found, or the edge found is not where the grain texture ends; the
        message asks for ``--center-px`` and ``--mm-per-px``.

    Notes
    -----
    The grains are the textured region (:func:`texture_map`), whatever the brightness of the
    wall: bright, dark, or about that of the grains. The texture gives a coarse circle (the
    textured component at the frame centre, then the fall of the angular median of the
    texture about its centre, good to a few px); the intensity step between the gaps of the
    grains and the wall gives the fine edge, traced on rays with sub-pixel crossings:

    - a wall brighter than the gaps: the rim-level search (the wall's level per ray, walking
      inwards to the first half-way fall to the gaps, rays with a clear gap kept), seeded by
      the bright cell on a dark surround, or by the texture circle when that seed is not
      consistent with it;
    - a wall darker than the gaps: the mirror search (:func:`_fine_edge_dark_wall`).

    Any fit is accepted only when its radius is within ``max(4 px, 1.5 %)`` of where the
    texture ends and its centre within ``max(3 px, 1 %)`` of the texture circle's.
    """
    arr = np.asarray(image, dtype=np.float32)
    stack = arr if arr.ndim == 3 else arr[None]
    img = stack.mean(axis=0) if arr.ndim == 3 else arr
    tex = texture_map(stack)
    cx_d, cy_d, r_d = _texture_disk(tex)
    cx_t, cy_t, r_t, rms_t = _texture_circle(tex, cx_d, cy_d, r_d)
    _r, drop = texture_edge(tex, cx_t, cy_t, r_t)
    if not drop > 0.15:
        raise CalibrationError(f"no edge of the grain texture found; {_HINT}")

    def consistent(fit) -> bool:
        cx, cy, r = fit[:3]
        r_e, _ = texture_edge(tex, cx, cy, r)
        return (
            abs(r - r_e) <= max(4.0, 0.015 * r)
            and abs(r - r_t) <= max(6.0, 0.025 * r)
            and math.hypot(cx - cx_t, cy - cy_t) <= max(3.0, 0.01 * r)
        )

    tried = []
    try:
        fit = _wall_bright_surround(img, n_rays)
        if consistent(fit):
            return fit
        tried.append("bright surround: edge not where the texture ends")
    except CalibrationError as exc:
        tried.append(str(exc).split(";")[0])
    # seeded by the texture circle: polarity from the wall against the gaps
    theta = 2 * np.pi * (np.arange(360) + 0.5) / 360
    band = max(8.0, 0.02 * r_t, 3 * rms_t)  # wider when the texture circle is poor
    rho = np.arange(r_t - 2 * band, r_t + 1.5 * band, 0.5)
    prof, ok = _sample_rays(img, cx_t, cy_t, rho, theta)
    if ok.sum() < 16:
        raise CalibrationError(f"too little of the cell wall is inside the frame; {_HINT}")
    wall = np.median(prof[ok][:, rho > r_t + 0.5 * band], axis=1)
    gaps = np.percentile(prof[ok][:, rho < r_t - 0.5 * band], 10, axis=1)
    try:
        if np.median(wall - gaps) < 0:  # the wall is darker than the gaps between grains
            fit = _fine_edge_dark_wall(img, cx_t, cy_t, r_t, band, n_rays)
        else:
            fit = _wall_levels(img, cx_t, cy_t, r_t, band, n_rays)
        if consistent(fit):
            return fit
        tried.append("texture-seeded edge not where the texture ends")
    except CalibrationError as exc:
        tried.append(str(exc).split(";")[0])
    raise CalibrationError(
        f"the cell wall's edge could not be found where the grain texture ends "
        f"({'; '.join(tried)}); {_HINT}"
    )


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
    image : ndarray, shape (rows, columns) or (frames, rows, columns)
        A grey frame, the mean of a few, or a few frames (see :func:`find_wall`).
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

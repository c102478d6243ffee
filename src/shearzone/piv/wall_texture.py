"""The grains are the textured region: where their texture ends gives a coarse wall circle.

:func:`texture_map` measures the local grain-scale texture whatever the wall's brightness;
:func:`texture_disk` finds the textured component at the frame centre (a rough disk);
:func:`texture_edge` the radius where the angular median of the texture falls half way to the
wall's level; :func:`texture_circle` a circle through the per-ray ends of the texture, good to
1-3 px. The fine edge (:mod:`~shearzone.piv.wall_edge`) starts from it and is accepted only
where it agrees with :func:`texture_edge`.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from shearzone.errors import CalibrationError

from ._circle import (
    HINT,
    fit_circle,
    half_way,
    in_frame,
    nanmedian_columns,
    outline_circle,
    ray_points,
    sample_rays,
)

__all__ = [
    "TEXTURE_SEPARATION_MIN",
    "texture_circle",
    "texture_disk",
    "texture_edge",
    "texture_map",
    "texture_separation",
]


def _central(shape: tuple[int, int]) -> np.ndarray:
    """Pixels within a sixth of the frame's smaller side of its centre."""
    h, w = shape
    yy, xx = np.mgrid[0:h, 0:w]
    return np.hypot(xx - (w - 1) / 2, yy - (h - 1) / 2) < min(h, w) / 6


def _smooth5(a: np.ndarray) -> np.ndarray:
    """Running mean over 5 samples, edges padded."""
    return np.convolve(np.pad(a, 2, mode="edge"), np.ones(5) / 5, mode="same")[2:-2]


def texture_map(frames: np.ndarray, scale_px: float = 1.5) -> np.ndarray:
    """Local RMS of the high-passed intensity at grain scale, averaged over frames.

    ``sqrt(mean_t G_2s * (f_t - G_s * f_t)^2)`` with G_s a Gaussian of sigma s px (``s =
    scale_px``, 1.5 by default): large on the grains (and their gaps) whatever their
    brightness, small on a uniform wall or table of either polarity. Computed on single frames
    so that moving grains keep their texture. A lens blur of 1-2 px removes the grains'
    texture at the default scale while the sensor's noise stays; a coarser `scale_px` sees it.
    """
    acc = None
    mean = None
    for f in frames:
        f = np.asarray(f, dtype=np.float32)
        hp = f - cv2.GaussianBlur(f, (0, 0), scale_px)
        e = cv2.GaussianBlur(hp * hp, (0, 0), 2 * scale_px)
        acc = e if acc is None else acc + e
        mean = f if mean is None else mean + f
    assert acc is not None and mean is not None
    loc = cv2.GaussianBlur(mean / len(frames), (0, 0), 2 * scale_px)
    floor = max(0.5 * float(np.median(loc[_central(loc.shape)])), 1e-6)
    # relative to the local brightness (a bright wall's own fine texture is small beside the
    # grains'), but never to less than half the grains' brightness (a dark wall's noise)
    return np.sqrt(acc / len(frames)) / np.maximum(loc, floor)


def _texture_profile(tex: np.ndarray, cx: float, cy: float, r_max: float, step: float = 0.5):
    """Median over angle of the texture map on circles about (cx, cy): radii and levels."""
    rho = np.arange(0.3 * r_max, r_max, step)
    theta = 2 * np.pi * (np.arange(720) + 0.5) / 720
    prof, _ = sample_rays(tex, cx, cy, rho, theta)
    inside = in_frame(tex.shape, *ray_points(cx, cy, rho, theta))
    prof = np.where(inside, prof, np.nan)
    n_in = inside.sum(axis=0)
    med = np.full(len(rho), np.nan)
    some = n_in > 0
    med[some] = nanmedian_columns(prof[:, some])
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
    sm = _smooth5(np.interp(rho, rho[good], med[good]))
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
    return float(half_way(rho[k - 1], rho[k], sm[k - 1], sm[k], half)), float(drop)


def texture_circle(
    tex: np.ndarray, cx: float, cy: float, r_guess: float, n_rays: int = 360
) -> tuple[float, float, float, float]:
    """Circle fitted to the per-ray ends of the grain texture; (cx, cy, r, rms) in px."""
    r_e, _ = texture_edge(tex, cx, cy, r_guess)
    if not np.isfinite(r_e):
        raise CalibrationError(f"no edge of the grain texture found; {HINT}")
    theta = 2 * np.pi * (np.arange(n_rays) + 0.5) / n_rays
    rho = np.arange(0.6 * r_e, 1.25 * r_e, 0.5)
    prof, _ = sample_rays(tex, cx, cy, rho, theta)
    inside = in_frame(tex.shape, *ray_points(cx, cy, rho, theta))
    lvl_in = np.median(prof[:, rho < 0.85 * r_e], axis=1)
    sel = rho > 0.9 * r_e
    ex, ey = [], []
    for j in range(n_rays):
        row = _smooth5(prof[j])
        lo = float(np.min(row[sel & inside[j]])) if (sel & inside[j]).any() else np.nan
        if not np.isfinite(lo):
            continue
        half = 0.5 * (lvl_in[j] + lo)
        idx = np.nonzero((rho > 0.85 * r_e) & inside[j])[0]
        below = idx[row[idx] < half]
        if below.size == 0 or below[0] == idx[0] or not inside[j, below[0]]:
            continue
        k = int(below[0])
        rr = half_way(rho[k - 1], rho[k], row[k - 1], row[k], half)
        if rr > 1.15 * r_e or rr < 0.9 * r_e:
            continue
        ex.append(cx + rr * math.cos(theta[j]))
        ey.append(cy + rr * math.sin(theta[j]))
    if len(ex) < 40:
        raise CalibrationError(f"too little of the grain texture's edge is in the frame; {HINT}")
    fx, fy, fr, keep = fit_circle(np.array(ex), np.array(ey))
    d = np.hypot(np.array(ex) - fx, np.array(ey) - fy) - fr
    return fx, fy, fr, float(np.sqrt(np.mean(d[keep] ** 2)))


#: Fewest standard deviations between the grains' and the wall's levels of the smoothed texture
#: map (:func:`texture_separation`). A frame of grains alone, with no wall, split in two by the
#: same rule scores what a unimodal distribution cut near its middle does (a normal one 2.7;
#: measured 2.2-2.85 on the three photographs and the independent renderer's grains); 3.3 puts
#: a threshold half way between the two levels at 1.65 standard deviations from each, so at most
#: 5 % of either side is misclassified. Only the coarse disk depends on it: the edge itself must
#: pass the step's significance, the sectors' circle and the texture's end (calibration.py).
TEXTURE_SEPARATION_MIN = 3.3


def texture_separation(tex: np.ndarray) -> tuple[float, float, float]:
    """How well the smoothed texture map splits into grains and wall, and the split.

    The map smoothed over ``k = max(3, min(h, w) / 100)`` px is split by Otsu's threshold; each
    side's level and spread are its median and 1.4826 MAD. Returns ``(separation, lvl_in,
    lvl_out)``: ``(lvl_in - lvl_out) / sqrt((s_in^2 + s_out^2) / 2)`` (standard deviations) and
    the two levels. Unlike the ratio of the levels, which a lens blur and sensor noise squeeze
    towards 1 (the grains' fine texture is blurred away, the wall's noise is not), the
    separation grows with the number of pixels the smoothing averages.
    """
    h, w = tex.shape
    k = max(3, min(h, w) // 100) | 1
    sm = cv2.GaussianBlur(tex, (0, 0), k)
    lo, hi = float(np.percentile(sm, 0.5)), float(np.percentile(sm, 99.5))
    if not hi > lo:
        return 0.0, hi, lo
    sm8 = np.clip((sm - lo) / (hi - lo) * 255, 0, 255).astype(np.uint8)
    t8, _ = cv2.threshold(sm8, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    thr = lo + (t8 + 0.5) / 255 * (hi - lo)
    a, b = sm[sm > thr], sm[sm <= thr]
    if a.size < 50 or b.size < 50:
        return 0.0, hi, lo

    def level(x: np.ndarray) -> tuple[float, float]:
        m = float(np.median(x))
        return m, 1.4826 * float(np.median(np.abs(x - m)))

    (m_in, s_in), (m_out, s_out) = level(a), level(b)
    spread = math.sqrt(0.5 * (s_in**2 + s_out**2))
    return (m_in - m_out) / max(spread, 1e-12), m_in, m_out


def texture_disk(tex: np.ndarray) -> tuple[float, float, float]:
    """Centre and radius of the textured disk of grains that contains the image centre.

    Refused when the smoothed texture map does not split into grains and wall
    (:func:`texture_separation` under :data:`TEXTURE_SEPARATION_MIN`) or the frame centre is
    not on the grains' side.
    """
    h, w = tex.shape
    central = _central(tex.shape)
    sep, lvl_in, lvl_out = texture_separation(tex)
    k = max(3, min(h, w) // 100) | 1
    sm = cv2.GaussianBlur(tex, (0, 0), k)
    thr = 0.5 * (lvl_in + lvl_out)
    if not sep >= TEXTURE_SEPARATION_MIN:
        raise CalibrationError(
            f"no textured grain surface stands out from the wall in the frame (texture map "
            f"levels {lvl_in:.3g} and {lvl_out:.3g}, {sep:.1f} standard deviations apart, "
            f"needed {TEXTURE_SEPARATION_MIN:g}); {HINT}"
        )
    centre_level = float(np.median(sm[central]))
    if not centre_level > thr:
        # two levels, but the frame's centre is on the smooth side: what is textured lies
        # around it (sensor noise on a dark table is "texture" to a map of relative contrast)
        raise CalibrationError(
            f"no textured grain surface at the frame centre: the texture map splits into "
            f"levels {lvl_in:.3g} and {lvl_out:.3g}, but the centre reads {centre_level:.3g}, "
            f"the smoother of the two, so the grains are less textured than what surrounds "
            f"them (a noisy dark background beyond the wall?) or the cell is not in the middle "
            f"of the frame; {HINT}"
        )
    mask = (sm > thr).astype(np.uint8)
    mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, np.ones((k, k), np.uint8))
    _n, labels = cv2.connectedComponents(mask)
    lab = labels[central & (mask > 0)]
    if lab.size == 0:
        raise CalibrationError(f"no textured grain surface at the frame centre; {HINT}")
    big = int(np.bincount(lab).argmax())
    _, _, (cx, cy, r, keep) = outline_circle(labels == big, 3 * k, "grains")
    if not (0.1 * min(h, w) < r < 2 * max(h, w)) or keep.sum() < 50:
        raise CalibrationError(f"no circular edge of the grain surface found; {HINT}")
    return cx, cy, r

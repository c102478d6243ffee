"""The wall's edge as the step in how far the image departs from the wall's own level.

Whatever the wall's brightness, the wall is uniform (its level L plus noise and a fine static
texture) and the grains are not: inside R the image departs from L by the grains' texture.
On a ray, a pixel straddling the edge sees the share F of its area (blurred by the lens)
inside R, so its value is ``F p + (1 - F) L`` with p the grains' value there, and its
departure from L is ``F (p - L)``. Squared and averaged over many rays and frames,

    M2(rho) = F(rho)^2 E[(p - L)^2] + E[noise^2],

so ``S(rho) = sqrt(M2(rho) - M2_wall)``, with ``M2_wall`` the level measured on the wall, is
``F(rho)`` times the grains' RMS departure: linear in the share of grains. Its half-way point is
where F = 1/2, the edge, for any symmetric blur; a per-ray crossing is not (where the grain cut
by the wall is about as bright as the wall, the first departure lies inside it, issue 9).

:func:`step_edge` fits ``S`` in sectors of rays with an error-function step (``R_k``, the blur,
the level inside and its slope), then a circle through the sectors' edges, re-sampled about
the new centre until it settles. The sectors' scatter about the circle is the radius's
statistical error; the step's significance in each sector (against the ray-to-ray scatter) says
whether there is an edge to measure at all.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.optimize
from scipy import ndimage, special

from shearzone.errors import CalibrationError

from ._circle import HINT, fit_circle, sample_rays

__all__ = [
    "InnerRing",
    "Wall",
    "angular_texture",
    "harmonic_errors",
    "inner_ring",
    "step_edge",
    "texture_end",
    "wall_band_start_px",
]

#: How far inside the edge (px, beyond three blur widths) the step fit looks at the grains.
INNER_FIT_PX = 2.0

#: A sector's step must stand this many of its standard errors above zero to be an edge: at
#: 5 standard errors a sector of pure wall (no step) passes by chance with probability 3e-7,
#: so among the 72 sectors no false edge is expected.
STEP_Z_MIN = 5.0


@dataclass(frozen=True)
class Wall:
    """The inner edge of the cell wall as a fitted circle.

    Attributes
    ----------
    center_px : (float, float)
        Centre (x = column, y = row), pixel-centre coordinates (px).
    radius_px : float
        Radius of the wall's inner edge (px): where the grains' share of a pixel is one half
        (:func:`step_edge`), or the per-ray crossings' circle (:mod:`~shearzone.piv.wall_rays`).
    fit_rms_px : float
        RMS distance of the accepted edge points (sectors' edges or rays' crossings) from the
        circle (px).
    n_points : int
        Edge points (sectors or rays) the circle was fitted to.
    blur_px : float
        Median fitted width (Gaussian sigma) of the step: pixel area and lens blur (px).
    step_z : float
        Median over the sectors in the frame of the step's height in its standard errors (1).
    bias_px : float
        The largest bias of the method that found it, measured (px); carried into the scale's
        error (:mod:`~shearzone.piv.calibration`).
    center_err_px : float
        Statistical standard error of each centre component (px) from the edge points' scatter
        about the circle at low angular harmonics (:func:`harmonic_errors`); NaN when the
        method does not give one.
    radius_err_px : float
        The same for the radius (px).
    """

    center_px: tuple[float, float]
    radius_px: float
    fit_rms_px: float
    n_points: int
    blur_px: float = float("nan")
    step_z: float = float("nan")
    bias_px: float = float("nan")
    center_err_px: float = float("nan")
    radius_err_px: float = float("nan")


#: Angular harmonics of the edge points' residuals that stand in for the first (the centre) and
#: the zeroth (the radius), which the circle absorbs: the lowest the fit leaves, 8 degrees of
#: freedom.
ERROR_HARMONICS = (2, 3, 4, 5)


def harmonic_errors(theta: np.ndarray, resid: np.ndarray) -> tuple[float, float]:
    """Standard errors (px) of a fitted circle's centre (each component) and of its radius.

    The circle absorbs the residuals' zeroth and first angular harmonics (radius and centre);
    their power is read from the next ones (`ERROR_HARMONICS`), which the circle leaves. For
    independent edge points of scatter s this is the usual ``s / sqrt(n/2)`` and ``s / sqrt(n)``;
    when neighbouring points share their errors (a grain cut by two sectors, a stretch of wall
    where the beads lie in a row) the low harmonics carry more power than the scatter says,
    and so do the centre and the radius. Never less than the independent points' value.

    Parameters
    ----------
    theta : ndarray
        Angles of the edge points (rad).
    resid : ndarray
        Their radial distances from the circle (px).

    Returns
    -------
    (float, float)
        Centre (per component) and radius standard errors (px).
    """
    th = np.asarray(theta, dtype=float)
    d = np.asarray(resid, dtype=float)
    n = d.size
    # |c_m|^2 with c_m = (2/n) sum d e^{-i m theta}: 4 s^2 / n for independent points of scatter
    # s, of which each centre component's variance is half, the radius's a quarter
    power = float(
        np.mean([abs(2 * np.mean(d * np.exp(-1j * m * th))) ** 2 for m in ERROR_HARMONICS])
    )
    s2 = float(np.mean(d * d))
    center = math.sqrt(max(power / 2, s2 / (n / 2)))
    radius = math.sqrt(max(power / 4, s2 / n))
    return center, radius


def wall_band_start_px(blur_px: float) -> float:
    """How far beyond an edge of width `blur_px` (px; 0.7 when NaN) :func:`step_edge` takes
    the wall's level: past three blur widths, at least 2 px, plus half a pixel (px)."""
    blur = blur_px if np.isfinite(blur_px) else 0.7
    return max(2.0, 3.0 * blur) + 0.5


def _step_terms(p: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The step ``lo + (h + s (R - x)+) Phi((R - x) / sigma)`` and its analytic Jacobian.

    `p` holds (R, sigma, h, s, lo), shape (5,) or (n, 5) (one row per sector); the model has
    shape (len(x),) or (n, len(x)), the Jacobian one more axis of 5. Analytic, so that a fit
    costs one evaluation a step instead of six with finite differences (the wall search took
    2.3 s of a 1 s PIV run with them).
    """
    r, sig, h, sl, lo = (p[..., i, None] for i in range(5))
    t = r - x
    u = t / sig
    big = 0.5 * special.erfc(-u / math.sqrt(2))
    small = np.exp(-0.5 * u * u) / math.sqrt(2 * math.pi)
    c = np.clip(t, 0, None)
    amp = h + sl * c
    jac = np.stack(
        [
            sl * (t > 0) * big + amp * small / sig,
            -amp * small * u / sig,
            big,
            c * big,
            np.ones_like(big),
        ],
        axis=-1,
    )
    return lo + amp * big, jac


def _step_model(p: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The step of :func:`_step_terms` alone; p = (R, sigma, h, s, lo)."""
    return _step_terms(np.asarray(p, dtype=float), x)[0]


def _step_start(
    x: np.ndarray, y: np.ndarray, r0: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Start (shape (n, 5)) and bounds (shape (5,) each) of the step fit of every row of `y`."""
    n = y.shape[0]
    inside = x < r0 - 2
    outside = x > r0 + 2
    h0 = y[:, inside].mean(axis=1) if inside.any() else y.max(axis=1)
    lo0 = np.median(y[:, outside], axis=1) if outside.any() else np.zeros(n)
    lb = np.array([x.min() + 1, 0.15, 0.0, -np.inf, -np.inf])
    ub = np.array([x.max() - 1, 4.0, np.inf, np.inf, np.inf])
    p0 = np.column_stack(
        [
            np.full(n, min(max(r0, lb[0] + 1e-3), ub[0] - 1e-3)),
            np.full(n, 0.7),
            np.maximum(h0 - lo0, 1e-6),
            np.zeros(n),
            lo0,
        ]
    )
    return p0, lb, ub


def _fit_step(x: np.ndarray, y: np.ndarray, r0: float) -> tuple[float, float, float]:
    """Fit the step to one sector's S(rho): (R, sigma, h) in px, px and the level's units.

    The reference fit (scipy's bounded least squares, one sector at a time); the search itself
    uses :func:`_fit_steps`, which ``tests/test_piv_wall_step.py`` checks against it.
    """
    p0, lb, ub = _step_start(x, y[None, :], r0)
    sol = scipy.optimize.least_squares(
        lambda p: _step_terms(p, x)[0] - y,
        p0[0],
        jac=lambda p: _step_terms(p, x)[1],
        bounds=(lb, ub),
        x_scale="jac",
    )
    return float(sol.x[0]), float(sol.x[1]), float(sol.x[2])


def _fit_steps(x: np.ndarray, y: np.ndarray, r0: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_fit_step` for every row of `y` (shape (n, len(x))) at once: (R, sigma) per row.

    A Levenberg-Marquardt iteration run on all sectors together (they share the radii `x`),
    each step projected onto the bounds of :func:`_fit_step`; the same least-squares minimum
    as ``scipy.optimize.least_squares`` there (``tests/test_piv_wall_step.py``: to 1e-4 px), in ms
    instead of about a second of its per-fit Python overhead for 72 sectors x 4 passes.
    """
    n = y.shape[0]
    p, lb, ub = _step_start(x, y, r0)
    f, jac = _step_terms(p, x)
    res = f - y
    cost = np.sum(res * res, axis=1)
    lam = np.full(n, 1e-3)
    done = np.zeros(n, dtype=bool)
    # 60 steps: a few slow sectors take longer, but the circle then moves by 2e-4 px at most
    # against 200 steps (demo footage; 30 steps: 6e-3 px)
    for _ in range(60):
        jt = jac.transpose(0, 2, 1)
        a = jt @ jac  # batched J^T J (matmul: ten times np.einsum's speed here)
        g = (jt @ res[..., None])[..., 0]
        d = np.maximum(np.diagonal(a, axis1=1, axis2=2), 1e-300)
        step = -np.linalg.solve(a + lam[:, None, None] * d[:, :, None] * np.eye(5), g[..., None])
        trial = np.clip(p + step[..., 0], lb, ub)
        f_t, jac_t = _step_terms(trial, x)
        res_t = f_t - y
        cost_t = np.sum(res_t * res_t, axis=1)
        better = (cost_t < cost) & ~done
        moved = np.abs(trial[:, :2] - p[:, :2]).max(axis=1)  # R and sigma (px)
        gain = (cost - cost_t) / np.maximum(cost, 1e-300)
        p[better], res[better], jac[better], cost[better] = (
            trial[better],
            res_t[better],
            jac_t[better],
            cost_t[better],
        )
        lam = np.where(better, lam / 3.0, lam * 4.0)
        done |= (better & ((moved < 1e-7) | (gain < 1e-12))) | (lam > 1e12)
        if done.all():
            break
    return p[:, 0], p[:, 1]


def _sector_profiles(
    stack: np.ndarray,
    cx: float,
    cy: float,
    rho: np.ndarray,
    theta: np.ndarray,
    wall_sel: np.ndarray,
    inside_sel: np.ndarray,
    n_sectors: int,
):
    """Per sector: S(rho), the step's z and the sector's mean angle; rays cut by the frame out."""
    m2 = None
    ok_all = np.ones(len(theta), dtype=bool)
    for f in stack:
        prof, ok = sample_rays(f, cx, cy, rho, theta)
        lvl = np.median(prof[:, wall_sel], axis=1, keepdims=True)
        d2 = (prof - lvl) ** 2
        m2 = d2 if m2 is None else m2 + d2
        ok_all &= ok
    assert m2 is not None
    m2 /= len(stack)
    floor = m2[:, wall_sel].mean(axis=1)  # noise and the wall's own texture, per ray
    # rays whose wall band is not uniform wall (a bolt head, a scratch, a reflection): their
    # departure there exceeds the typical ray's by more than 3 times in amplitude
    ok_all &= floor <= 9.0 * np.median(floor[ok_all]) if ok_all.any() else ok_all
    per_ray_step = m2[:, inside_sel].mean(axis=1) - floor
    sector = (np.arange(len(theta)) * n_sectors) // len(theta)
    out = []
    for k in range(n_sectors):
        sel = ok_all & (sector == k)
        if sel.sum() < 4:
            continue
        s2 = m2[sel].mean(axis=0) - floor[sel].mean()
        z = float(per_ray_step[sel].mean() / (per_ray_step[sel].std(ddof=1) / math.sqrt(sel.sum())))
        th = float(np.angle(np.exp(1j * theta[sel]).mean()))
        out.append((th, np.sqrt(np.clip(s2, 0, None)), z))
    return out


def step_edge(
    frames: np.ndarray,
    cx0: float,
    cy0: float,
    r0: float,
    *,
    slack_px: float = 5.0,
    n_rays: int = 1440,
    n_sectors: int = 72,
) -> Wall:
    """Fit the wall's edge as the step of the RMS departure from the wall's level.

    Parameters
    ----------
    frames : ndarray, shape (frames, rows, columns)
        A few frames (the departures are averaged over them; moving grains keep their texture).
    cx0, cy0, r0 : float
        A coarse circle (px), good to about `slack_px`.
    slack_px : float
        How far the coarse circle may be off (px): the first pass looks that much wider.
    n_rays, n_sectors : int
        Rays sampled, and the sectors they are pooled in (each sector's S is fitted).

    Returns
    -------
    Wall

    Raises
    ------
    CalibrationError
        Too few sectors with a significant step (< 12, or < a quarter of those in the frame),
        or the sectors' edges not on a circle.
    """
    stack = np.asarray(frames, dtype=np.float32)
    if stack.ndim == 2:
        stack = stack[None]
    if not (np.isfinite(r0) and r0 > 20 + slack_px):
        raise CalibrationError(f"no edge of the grain texture found; {HINT}")
    theta = 2 * np.pi * (np.arange(n_rays) + 0.5) / n_rays
    cx, cy, r = float(cx0), float(cy0), float(r0)
    blur, z_med, rms, n_used = 0.7, 0.0, float("nan"), 0
    for it in range(4):
        slack = slack_px if it == 0 else 0.0
        # the wall's level from a 5 px band just beyond the edge (past the blur): a narrow rim
        # is still wall there; the grains' step significance from 6 px inside. The fit sees the
        # wall band and, inside, INNER_FIT_PX plus the blur: the grains' departure is not flat
        # over more (whole grains against a wall leave a ring of gaps, then a row of tops)
        a = wall_band_start_px(blur)
        w_in = slack + INNER_FIT_PX + 3.0 * blur
        rho = np.arange(r - max(w_in, 8.0 + slack), r + a + 5.0 + 1e-9, 0.25)
        wall_sel = (rho >= r + a) & (rho <= r + a + 5.0)
        inside_sel = (rho <= r - slack - 2.0) & (rho >= r - slack - 8.0)
        sectors = _sector_profiles(stack, cx, cy, rho, theta, wall_sel, inside_sel, n_sectors)
        th_k, r_k, sig_k, z_k = [], [], [], []
        fit_sel = rho >= r - w_in
        z_k = [z for _, _, z in sectors]
        sig_sectors = [(th, prof) for th, prof, z in sectors if z >= STEP_Z_MIN]
        if sig_sectors:
            rr, sg = _fit_steps(rho[fit_sel], np.array([p[fit_sel] for _, p in sig_sectors]), r)
            th_k, r_k, sig_k = [th for th, _ in sig_sectors], list(rr), list(sg)
        n_in = len(sectors)
        if len(r_k) < max(12, n_in // 4):
            raise CalibrationError(
                f"no clear edge of the grain surface against the wall: {len(r_k)} of {n_in} "
                f"sectors show a step in the image's departure from the wall's level (median "
                f"significance {np.median(z_k) if z_k else 0:.1f} standard errors, needed "
                f"{STEP_Z_MIN:g}); {HINT}"
            )
        th_a, r_a = np.array(th_k), np.array(r_k)
        ex, ey = cx + r_a * np.cos(th_a), cy + r_a * np.sin(th_a)
        ncx, ncy, nr, keep = fit_circle(ex, ey)
        d = np.hypot(ex - ncx, ey - ncy) - nr
        rms = float(np.sqrt(np.mean(d[keep] ** 2)))
        n_used = int(keep.sum())
        blur = float(np.median(np.array(sig_k)[keep]))
        z_med = float(np.median(z_k))
        moved = math.hypot(ncx - cx, ncy - cy) + abs(nr - r)
        cx, cy, r = ncx, ncy, nr
        if it > 0 and moved < 0.01:
            break
    # on one circle every sector sees the same step, whose width is the blur: sectors whose
    # edges scatter by more than that do not see one edge (a texture with its own steps, such
    # as a brick wall's courses, caught instead of the wall)
    if n_used < 12 or rms > blur:
        raise CalibrationError(
            f"the cell wall's edge is not a circle: its {n_used} sectors scatter by "
            f"{rms:.2f} px about it, more than the edge's own width ({blur:.2f} px); {HINT}"
        )
    c_err, r_err = harmonic_errors(th_a[keep], d[keep])
    return Wall((cx, cy), r, rms, n_used, blur, z_med, center_err_px=c_err, radius_err_px=r_err)


def angular_texture(
    frames: np.ndarray, cx: float, cy: float, rho: np.ndarray, *, n_rays: int = 1440
) -> tuple[np.ndarray, np.ndarray]:
    """RMS texture along circles about (cx, cy), and the mean level there (both grey).

    The texture is ``sqrt(mean (I_j - I_{j+k})^2 / 2)``: differences between rays about 3 px
    apart on the circle of radius `rho`, averaged over rays and frames, the grains' texture at
    about their own scale, blind to smooth lamp gradients. Where a pixel straddles the wall's
    edge only its share F of grains is textured, so (noise apart) the value is F times the
    grains': linear in F like :func:`step_edge`'s departure, with no wall level needed. Rays
    leaving the frame are left out.
    """
    stack = np.asarray(frames, dtype=np.float32)
    if stack.ndim == 2:
        stack = stack[None]
    theta = 2 * np.pi * (np.arange(n_rays) + 0.5) / n_rays
    k = max(1, round(3.0 / (2 * np.pi * float(np.median(rho)) / n_rays)))
    acc = np.zeros(len(rho))
    cnt = np.zeros(len(rho))
    tot = np.zeros(len(rho))
    n_in = np.zeros(len(rho))
    for f in stack:
        prof, _ = sample_rays(f, cx, cy, rho, theta)
        xs = cx + rho[None, :] * np.cos(theta)[:, None]
        ys = cy + rho[None, :] * np.sin(theta)[:, None]
        h, w = f.shape
        inside = (xs >= 0) & (ys >= 0) & (xs <= w - 1) & (ys <= h - 1)
        d = prof - np.roll(prof, -k, axis=0)
        both = inside & np.roll(inside, -k, axis=0)
        acc += np.where(both, d * d, 0.0).sum(axis=0)
        cnt += both.sum(axis=0)
        tot += np.where(inside, prof, 0.0).sum(axis=0)
        n_in += inside.sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.sqrt(acc / cnt / 2), tot / n_in


def texture_end(frames: np.ndarray, cx: float, cy: float, r_guess: float) -> float:
    """Where the grains' angular texture ends about (cx, cy): a seed for :func:`step_edge` (px).

    The texture of :func:`angular_texture` relative to the local level (never to less than
    half the grains' median level, so that a dark wall's noise stays small), as
    :func:`~shearzone.piv.wall_texture.texture_map` does: a bright rim with its own fine
    texture is smooth relative to its brightness, grains with dark gaps between them are not.
    Walking outwards from ``0.9 r_guess``, the first half-way crossing from the grains' level
    (its median over ``0.8-0.9 r_guess``) to the lowest level within ``1.2 r_guess``; NaN when
    it never falls half way. Unlike the blurred texture map, this profile has no peak at a
    sharp step (a step is smooth along the circle), so a dark ring between the grains and a
    bright table does not hide the edge.
    """
    rho = np.arange(0.8 * r_guess, 1.2 * r_guess, 0.5)
    t_abs, level = angular_texture(frames, cx, cy, rho)
    floor = 0.5 * float(np.nanmedian(level[rho < 0.9 * r_guess]))
    t = t_abs / np.maximum(level, max(floor, 1e-6))
    good = np.isfinite(t)
    if good.sum() < 20:
        return float("nan")
    t = np.interp(rho, rho[good], t[good])
    lvl_in = float(np.median(t[rho < 0.9 * r_guess]))
    out = rho >= 0.9 * r_guess
    lvl_out = float(np.min(t[out]))
    half = 0.5 * (lvl_in + lvl_out)
    idx = np.nonzero(out)[0]
    below = idx[t[idx] < half]
    if below.size == 0 or below[0] == idx[0] or not lvl_in > lvl_out:
        return float("nan")
    j = int(below[0])
    return float(rho[j - 1] + (t[j - 1] - half) / (t[j - 1] - t[j]) * (rho[j] - rho[j - 1]))


@dataclass(frozen=True)
class InnerRing:
    """The deepest concentric dark ring inside a wall's edge (:func:`inner_ring`).

    Attributes
    ----------
    radius_px : float
        Its radius (px).
    z : float
        Its depth below the running median of the angular-median profile, over that
        profile's own robust scatter (1).
    depth_rel : float
        Its depth over the profile's level (1).
    worst_eighth_rel : float
        The least depth over the eight eighths of the circle, over the profile's level (1).
    """

    radius_px: float
    z: float
    depth_rel: float
    worst_eighth_rel: float


def inner_ring(
    image: np.ndarray, wall: Wall, *, grain_px: float, n_rays: int = 1440
) -> InnerRing | None:
    """The deepest concentric dark ring well inside `wall`'s edge: a ring of gaps at a wall.

    The angular median of the image along circles about the wall's centre, from
    ``max(0.6 R, R - max(40 px, 0.2 R))`` to ``R - (1.5 grain + 3 blur + 2 px)`` (clear of
    the gaps and the next row of grains at the edge found), less its running median over
    ``4 grain + 6 px``. A granular surface has no concentric ring: the profile's dips are
    its packing's noise (up to 4.1 times its robust scatter on 153 rightly found walls of the
    independent renderer, 2-16 px grains, seeds 9101-9489). Whole grains against a wall
    leave a ring of gaps, 20-60 times the scatter where the edge found was the outer edge of
    a grain-textured wall.

    Parameters
    ----------
    image : ndarray, shape (rows, columns)
        A grey frame or the mean of a few.
    wall : Wall
        The edge found.
    grain_px : float
        Grain diameter (px).
    n_rays : int
        Rays sampled.

    Returns
    -------
    InnerRing or None
        None when the band is too narrow or too little of it is in the frame.
    """
    (cx, cy), r0 = wall.center_px, wall.radius_px
    blur = wall.blur_px if np.isfinite(wall.blur_px) else 0.7
    lo = max(0.6 * r0, r0 - max(40.0, 0.2 * r0))
    rho = np.arange(lo, r0 - (1.5 * grain_px + 3 * blur + 2.0), 0.5)
    win = round((4 * grain_px + 6.0) / 0.5) | 1
    if len(rho) < win:
        return None
    theta = 2 * np.pi * (np.arange(n_rays) + 0.5) / n_rays
    prof, ok = sample_rays(np.asarray(image, dtype=np.float32), cx, cy, rho, theta)
    if ok.sum() < n_rays // 4:
        return None
    prof = prof[ok]

    def dips(rows: np.ndarray) -> tuple[np.ndarray, float]:
        med = np.median(rows, axis=0)
        base = ndimage.median_filter(med, size=win, mode="nearest")
        return med - base, float(np.median(base))

    resid, level = dips(prof)
    noise = 1.4826 * float(np.median(np.abs(resid - np.median(resid))))
    k = int(np.argmin(resid))
    depth = -float(resid[k])
    eighths = []
    for part in np.array_split(prof, 8):
        res_p, _ = dips(part)
        eighths.append(-float(res_p[max(0, k - 2) : k + 3].min()))
    return InnerRing(
        radius_px=float(rho[k]),
        z=depth / max(noise, 1e-6 * max(abs(level), 1.0)),
        depth_rel=depth / max(abs(level), 1e-6),
        worst_eighth_rel=min(eighths) / max(abs(level), 1e-6),
    )

"""Point-sampled texture: frames that change in jumps, and the error that sets on slow rings.

A camera whose pixels sample the scene at points (hard-edged grains, no optical blur, a sensor
of small fill factor) records a grain edge only as the pixel centre it has crossed: the
frames then change in jumps, not smoothly. Between two frames the texture moved by D px, a
sub-pixel shift is seen only through the edges that crossed a pixel centre, and the edges of a
ring, each at its own sub-pixel offset, are crossed by a binomial count: the film's shift is
known to about ``sqrt(f (1 - f) / N)`` px (f the fraction of a pixel beyond whole pixels, N
the edge crossings the ring holds, one per edge and pixel row), at most ``0.5 / sqrt(N)`` px
whatever the motion. Every pair of a film shorter than a few pixels of motion sees the same
few crossings, so the block scatter cannot see this error (issue 9: sharp grains on a smooth
bottom read omega0 80-180 % off at 5-8 sigma, rings at RMS z 3.7; quick 'sharp aliased
grains' omega0 z -3.6). Area-sampled or blurred frames change smoothly and have no such
error.

Where a pair's shift is a fraction of a pixel the frames hardly change, and the pixels that
did not pull the correlation peak towards zero shift (peak locking): measured on point-sampled
3.6 px grains, rings whose lag moves them 0.2-0.4 px read 11 % low on average (RMS 23 %), the
5 mm disk at 0.25 px 4-62 % low; from 0.4 px on, -0.5 % (RMS 5 %).

:func:`texture_jumps` tells point-sampled from smooth frames: where the measured profile moves
the texture 0.03-0.25 px within a pair, a smooth image changes by at most about twice the shift
times the step across an edge, and a point-sampled one has pixels that jump by the whole step,
in the sense the motion moves the texture (noise, flicker and rearranging grains change pixels
either way). :func:`quantisation_error` (the binomial bound) and :func:`peak_lock_error` are
the errors above as omega, per ring; they are added only to footage found point-sampled, and
omega0 is not measured where the disk's lag moves it under ``LOCK_SHIFT_PX``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from .frames import frames_at

__all__ = [
    "TextureJumps",
    "candidate_frames",
    "lag_shift_px",
    "peak_lock_error",
    "quantisation_error",
    "texture_jumps",
]

#: Shift (px) between the two frames of a pair of the pixels the jump check looks at: above,
#: a smooth image changes by a sizeable part of an edge's step too; below, jumps are too rare.
MIN_SHIFT_PX, MAX_SHIFT_PX = 0.03, 0.25
#: A jump: beyond this many noise sigmas, and beyond this share of the step across the steepest
#: edge of its 3 x 3 neighbourhood (twice its central difference). A smooth image moved by s
#: changes by at most about 2 s of that step (0.5 here); a point-sampled edge that crossed the
#: pixel centre changes by the whole step (about 1).
JUMP_SIGMA, JUMP_STEP = 6.0, 0.6
#: Point-sampled when at least this many pixels jump, and this share of them in the sense the
#: motion moves the texture (an edge that crossed a pixel centre): noise, flicker and grains
#: that rearrange change pixels in either sense (about half).
MIN_JUMPS, MIN_AGREEMENT = 10, 0.8
#: Pixels enough to decide (the check stops there): point-sampled 3.6 px grains jump in about
#: 5e-4 of the pixels checked, so this many show about 100 jumps.
ENOUGH_CHECKED = 200_000
#: The check looks within this radius of the axis (px): enough pixels, a quarter of the work
#: of a 1000 px frame.
CHECK_RADIUS_PX = 300.0
#: At most this many pairs (those with the most pixels in the window).
MAX_PAIRS = 6
#: Peak locking: where a pair's shift is under ``LOCK_SHIFT_PX`` the frozen pixels pull the
#: peak towards zero shift by a part of omega up to ``LOCK_FRACTION``. Measured on
#: point-sampled 3.6 px grains (``shearzone.data_synthetic``, sharp, seeds 706-746 and
#: 801-806): rings at 0.2-0.4 px a lag read 11 % low on average (RMS 23 %), at 0.1-0.2 px 44 %
#: (RMS 69 %, where the binomial term is larger still), at 0.4-0.7 px -0.5 % (RMS 5 %).
LOCK_SHIFT_PX, LOCK_FRACTION = 0.4, 0.3


@dataclass(frozen=True)
class TextureJumps:
    """What the jump check saw.

    Attributes
    ----------
    n_checked : int
        Pixels looked at, over all pairs (those the profile moves 0.03-0.25 px in a pair).
    n_jumps : int
        Of those, the pixels whose change no smooth shift explains.
    agreement : float
        Share of the jumps in the sense of the motion (1); NaN without jumps.
    point_sampled : bool
        The frames change in jumps (``MIN_JUMPS`` jumps, ``MIN_AGREEMENT`` of them with the
        motion).
    """

    n_checked: int
    n_jumps: int
    agreement: float
    point_sampled: bool


def _pairs(n_frames: int, times: np.ndarray | None = None) -> list[tuple[int, int, int]]:
    """The pairs ``(base, lag, partner)`` the jump check may look at: the first and the middle
    frame (indices), each with the frames 1, 2, 4, ... later in time (`lag`) that are present
    (`partner`: their index). `times`: each frame's time (default: consecutive)."""
    if times is None:
        times = np.arange(n_frames)
    index = {int(t): i for i, t in enumerate(times)}
    out = []
    for base in dict.fromkeys((0, n_frames // 2)):
        k = 1
        while int(times[base]) + k <= int(times[-1]):
            partner = index.get(int(times[base]) + k)
            if partner is not None:
                out.append((base, k, partner))
            k *= 2
    return out


def candidate_frames(n_frames: int, *, times: np.ndarray | None = None) -> list[int]:
    """The frames :func:`texture_jumps` may look at in a film of `n_frames` (its pairs');
    `times`: each frame's time (default: consecutive)."""
    return sorted({i for base, _, j in _pairs(n_frames, times) for i in (base, j)} | {0})


def texture_jumps(
    frames,
    *,
    center_px: tuple[float, float],
    mm_per_px: float,
    r_mm: np.ndarray,
    omega_img: np.ndarray,
    dt_s: float,
    r_max_mm: float,
    times: np.ndarray | None = None,
) -> TextureJumps:
    """Do the frames change in jumps where the texture moved a small fraction of a pixel?

    The first and the middle frame are each paired with frames 1, 2, 4, ... later (at most
    ``MAX_PAIRS`` pairs, those with the most pixels to look at); in each pair the pixels within
    ``CHECK_RADIUS_PX`` of the axis that the measured profile moves 0.03-0.25 px are looked
    at. A jump is a change beyond the noise and beyond ``JUMP_STEP`` of the step across the
    nearby edge; point-sampled frames have jumps, nearly all in the sense in which the motion
    moves the texture there.

    Parameters
    ----------
    frames : sequence of ndarray, shape (H, W)
        Grey frames in time order (indexable; a FrameSequence decodes the few it needs).
    center_px : (float, float)
        Axis (x, y), pixel-centre coordinates (px).
    mm_per_px : float
        Scale (mm/px).
    r_mm, omega_img : ndarray, shape (n,)
        Ring centres (mm) and the measured angular velocity there (rad/s, image sense: +
        turns with increasing image angle; NaN: not measured).
    dt_s : float
        Time between consecutive frames (s).
    r_max_mm : float
        Outermost radius looked at (mm).
    times : ndarray of int, shape (n_frames,), optional
        Each frame's time (frames of the sequence; default: consecutive): pairs are in time.

    Returns
    -------
    TextureJumps
    """
    ok = np.isfinite(omega_img)
    none = TextureJumps(0, 0, float("nan"), False)
    n = len(frames)
    if ok.sum() < 2 or n < 2:
        return none
    h, w = np.asarray(frames[0]).shape
    reach = min(r_max_mm / mm_per_px, CHECK_RADIUS_PX)
    x0, x1 = max(int(center_px[0] - reach), 0), min(int(center_px[0] + reach) + 2, w)
    y0, y1 = max(int(center_px[1] - reach), 0), min(int(center_px[1] + reach) + 2, h)
    if x1 - x0 < 8 or y1 - y0 < 8:
        return none
    yy, xx = np.mgrid[y0:y1, x0:x1].astype(np.float32)
    dx, dy = xx - np.float32(center_px[0]), yy - np.float32(center_px[1])
    r_px = np.hypot(dx, dy)
    om = np.interp(r_px * mm_per_px, r_mm[ok], omega_img[ok]).astype(np.float32)
    inside = (r_px > 3.0) & (r_px <= reach)
    speed = np.abs(om) * r_px
    # the pairs: the first and the middle frame, each with frames 1, 2, 4, ... later; those with
    # the most pixels in the window first, until enough are planned (the frames they need are
    # then decoded at once, in parallel threads for a FrameSequence)
    window: dict[int, np.ndarray] = {}  # the pixels a lag moves into the window: per lag
    plan = []
    for base, k, partner in _pairs(n, times):
        if k not in window:
            t = k * dt_s
            window[k] = inside & (speed * t >= MIN_SHIFT_PX) & (speed * t <= MAX_SHIFT_PX)
        size = int(window[k].sum())
        if size >= 100:
            plan.append((size, base, k, partner))
    plan.sort(reverse=True)
    cum = np.cumsum([size for size, _, _, _ in plan])
    plan = plan[: min(MAX_PAIRS, int(np.searchsorted(cum, ENOUGH_CHECKED)) + 1)]
    if not plan:
        return none
    need = sorted({i for _, base, _, j in plan for i in (base, j)})
    got = dict(zip(need, frames_at(frames, need), strict=True))
    checked = jumps = agree = 0
    for base in sorted({base for _, base, _, _ in plan}):
        a = np.asarray(got[base], dtype=np.float32)[y0:y1, x0:x1]
        gx = cv2.Sobel(a, cv2.CV_32F, 1, 0, ksize=1, scale=0.5)
        gy = cv2.Sobel(a, cv2.CV_32F, 0, 1, ksize=1, scale=0.5)
        step = 2.0 * cv2.dilate(np.hypot(gx, gy), np.ones((3, 3), np.uint8))
        # the smooth change's sense: b(x) = a(x - v t), v = omega (-dy, dx) (image sense)
        rate = -om * (-dy * gx + dx * gy)
        for _, b0, k, partner in plan:
            if b0 != base:
                continue
            region = window[k]
            b = np.asarray(got[partner], dtype=np.float32)[y0:y1, x0:x1]
            d = b[region] - a[region]
            d -= np.median(d)
            sigma = 1.4826 * float(np.median(np.abs(d)))
            jump = (np.abs(d) > JUMP_SIGMA * sigma) & (np.abs(d) > JUMP_STEP * step[region])
            checked += int(region.sum())
            jumps += int(jump.sum())
            agree += int((np.sign(d[jump]) == np.sign(rate[region][jump])).sum())
    if checked == 0:
        return none
    agreement = agree / jumps if jumps else float("nan")
    return TextureJumps(
        checked, jumps, agreement, jumps >= MIN_JUMPS and agreement >= MIN_AGREEMENT
    )


def _edges(r_px: np.ndarray, grain_px: float, ring_width_px: float) -> np.ndarray:
    """Independent edge crossings a ring holds: two edges per grain round it, each crossing
    every pixel row of the ring's width (each pixel centre on an edge is crossed at its own
    sub-pixel offset; grains smaller than the ring stack ``w / d`` rows of grains, each edge
    crossing ``d`` pixel rows: ``w`` again)."""
    return 2.0 * (2.0 * math.pi * r_px / grain_px) * max(1.0, ring_width_px)


def quantisation_error(
    r_mm: np.ndarray,
    *,
    mm_per_px: float,
    grain_px: float,
    ring_width_mm: float,
    span_s: float,
) -> np.ndarray:
    """Error of omega (rad/s) per ring of point-sampled footage: ``0.5 / sqrt(N)`` px of shift
    over the film, N the edge crossings of the ring (per pixel row), as an angle over `span_s`
    (module notes).

    Parameters
    ----------
    r_mm : ndarray
        Ring centres (mm).
    mm_per_px : float
        Scale (mm/px).
    grain_px : float
        Grain diameter (px), the one the texture's measured scale implies.
    ring_width_mm : float
        Ring width (mm).
    span_s : float
        Time from the film's first frame to its last (s).

    Returns
    -------
    ndarray
        Standard error of omega per ring (rad/s).
    """
    r_px = np.asarray(r_mm, dtype=float) / mm_per_px
    n_e = _edges(r_px, grain_px, ring_width_mm / mm_per_px)
    return 0.5 / np.sqrt(n_e) / (r_px * span_s)


def lag_shift_px(omega, r_mm, lag_s, *, mm_per_px: float):
    """How far (px) the texture at `r_mm` moves in the lag `lag_s` (s) at `omega` (rad/s);
    0 where omega is NaN."""
    omega = np.abs(np.nan_to_num(np.asarray(omega, dtype=float)))
    return omega * np.asarray(lag_s, dtype=float) * np.asarray(r_mm, dtype=float) / mm_per_px


def peak_lock_error(omega, r_mm, lag_s, *, mm_per_px: float):
    """The peak-locking error of point-sampled footage (units of `omega`): ``LOCK_FRACTION``
    of omega where the texture at `r_mm` moves under ``LOCK_SHIFT_PX`` in the lag `lag_s` (s),
    else 0 (and 0 where omega is NaN)."""
    shift = lag_shift_px(omega, r_mm, lag_s, mm_per_px=mm_per_px)
    omega = np.abs(np.nan_to_num(np.asarray(omega, dtype=float)))
    return np.where(shift < LOCK_SHIFT_PX, LOCK_FRACTION * omega, 0.0)

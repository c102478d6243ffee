"""Point-sampled texture: frames that change in jumps, and the error that sets on slow rings.

A camera whose pixels sample the scene at points (hard-edged grains, no optical blur, a sensor
of small fill factor) records a grain edge only as the pixel centre it has crossed: the
frames then change in jumps, not smoothly. Between two frames the texture moved by D px, a
sub-pixel shift is seen only through the edges that crossed a pixel centre, and the edges of a
ring, each at its own sub-pixel offset, are crossed by a binomial count: the film's shift is
known to about ``sqrt(f (1 - f) / N)`` px (f the fraction of a pixel beyond whole pixels, N
the edges the ring holds), at most ``0.5 / sqrt(N)`` px whatever the motion. Every pair of a
film shorter than a few pixels of motion sees the same few crossings, so the block scatter
cannot see this error (issue 9: sharp grains on a smooth bottom read omega0 80-180 % off at
5-8 sigma, rings at RMS z 3.7; quick 'sharp aliased grains' omega0 z -3.6). Area-sampled or
blurred frames change smoothly and have no such error.

:func:`texture_jumps` tells the two apart on the first and the last frame: where the measured
profile moves the texture by 0.05-0.5 px between them, a smooth image changes by at most the
shift times its gradient (plus noise), and a point-sampled one has pixels that jump by a good
part of the grain contrast. :func:`quantisation_error` is the error above as omega, per ring;
it is added only to footage found point-sampled.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

__all__ = ["TextureJumps", "disk_quantisation_error", "quantisation_error", "texture_jumps"]

#: Shift between the two frames (px) of the pixels the jump check looks at: above, a jump is
#: too rare to count; below, smooth motion changes a pixel by less than its gradient.
MIN_SHIFT_PX, MAX_SHIFT_PX = 0.05, 0.5
#: A jump: a change beyond this many noise sigmas plus ``SMOOTH_MARGIN`` times what the shift
#: can do to a smooth image (shift times the largest gradient of the 3 x 3 neighbourhood).
JUMP_SIGMA, SMOOTH_MARGIN = 6.0, 1.5
#: ... and at most ``STEP`` times that gradient: a whole pixel's step across an edge.
STEP = 2.5
#: Point-sampled when at least this many pixels, and this share of those checked, jump. Smooth
#: footage gives none: 0 of 7652-23908 pixels checked on blurred (0.3-0.8 px) and unblurred
#: area-sampled frames of both renderers; point-sampled 4 px grains 17-60 (1.0-7.8e-3).
MIN_JUMPS, MIN_JUMP_FRACTION = 8, 3e-4
#: ... and most of the jumps are single pixels (isolated in their 3 x 3 neighbourhood).
MIN_ISOLATED = 0.6


@dataclass(frozen=True)
class TextureJumps:
    """What the jump check saw.

    Attributes
    ----------
    n_checked : int
        Pixels the check looked at (those the profile moves 0.05-0.5 px between the frames).
    n_jumps : int
        Of those, the pixels whose change no smooth shift explains, alone among their
        neighbours (an edge that crossed a pixel centre).
    fraction : float
        ``n_jumps / n_checked`` (1); NaN when nothing was checked.
    point_sampled : bool
        The frames change in jumps (``MIN_JUMPS`` and ``MIN_JUMP_FRACTION`` reached).
    """

    n_checked: int
    n_jumps: int
    fraction: float
    point_sampled: bool


def texture_jumps(
    frame_a: np.ndarray,
    frame_b: np.ndarray,
    *,
    center_px: tuple[float, float],
    mm_per_px: float,
    r_mm: np.ndarray,
    omega_img: np.ndarray,
    span_s: float,
    r_max_mm: float,
) -> TextureJumps:
    """Do two frames `span_s` apart change in jumps where the texture moved a fraction of a px?

    Parameters
    ----------
    frame_a, frame_b : ndarray, shape (H, W)
        Grey frames, `frame_b` `span_s` later.
    center_px : (float, float)
        Axis (x, y), pixel-centre coordinates (px).
    mm_per_px : float
        Scale (mm/px).
    r_mm, omega_img : ndarray, shape (n,)
        Ring centres (mm) and the measured angular velocity there (rad/s; NaN: not measured).
    span_s : float
        Time from `frame_a` to `frame_b` (s).
    r_max_mm : float
        Outermost radius looked at (mm).

    Returns
    -------
    TextureJumps
    """
    a = np.asarray(frame_a, dtype=np.float32)
    b = np.asarray(frame_b, dtype=np.float32)
    ok = np.isfinite(omega_img)
    none = TextureJumps(0, 0, float("nan"), False)
    if ok.sum() < 2 or a.shape != b.shape:
        return none
    h, w = a.shape
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    r_px = np.hypot(xx - np.float32(center_px[0]), yy - np.float32(center_px[1]))
    om = np.interp(r_px * mm_per_px, r_mm[ok], np.abs(omega_img[ok])).astype(np.float32)
    shift = om * np.float32(span_s) * r_px
    region = (
        (r_px > 3.0)
        & (r_px * mm_per_px <= r_max_mm)
        & (shift >= MIN_SHIFT_PX)
        & (shift <= MAX_SHIFT_PX)
    )
    n = int(region.sum())
    if n < 100:
        return none
    diff = b - a
    d = diff[region]
    med = float(np.median(d))
    sigma = 1.4826 * float(np.median(np.abs(d - med)))
    gx = cv2.Sobel(a, cv2.CV_32F, 1, 0, ksize=1, scale=0.5)
    gy = cv2.Sobel(a, cv2.CV_32F, 0, 1, ksize=1, scale=0.5)
    grad = cv2.dilate(np.hypot(gx, gy), np.ones((3, 3), np.uint8))
    g = grad[region]
    change = np.abs(d - med)
    floor = JUMP_SIGMA * sigma
    # a jump beyond what the shift does to a smooth image, but no more than a whole pixel's
    # step across the edge there (central differences read half that step): an edge that
    # crossed a pixel centre; a grain that rearranged changes by more, inside grains too
    jump = (change > floor + SMOOTH_MARGIN * shift[region] * g) & (change <= floor + STEP * g)
    # an edge moved under half a pixel crosses single pixel centres: isolated jumps; a grain
    # that rearranged changes a patch of neighbouring pixels (measured: 29 of 29 and 40 of 41
    # jumps isolated on point-sampled 4 px grains, 14 of 58 where grains rearranged)
    mask = np.zeros(a.shape, np.float32)
    mask[region] = jump
    neighbours = cv2.boxFilter(mask, -1, (3, 3), normalize=False, borderType=cv2.BORDER_CONSTANT)
    isolated = jump & (neighbours[region] < 1.5)
    n_jumps = int(isolated.sum())
    frac = n_jumps / n
    point = (
        n_jumps >= MIN_JUMPS
        and frac >= MIN_JUMP_FRACTION
        and n_jumps >= MIN_ISOLATED * max(int(jump.sum()), 1)
    )
    return TextureJumps(n, n_jumps, frac, point)


def _edges(r_px: np.ndarray, grain_px: float, ring_width_px: float) -> np.ndarray:
    """Grain edges a ring holds: two per grain round it, per row of grains across it."""
    return 2.0 * (2.0 * math.pi * r_px / grain_px) * max(1.0, ring_width_px / grain_px)


def quantisation_error(
    r_mm: np.ndarray,
    *,
    mm_per_px: float,
    grain_px: float,
    ring_width_mm: float,
    span_s: float,
) -> np.ndarray:
    """Error of omega (rad/s) per ring of point-sampled footage: ``0.5 / sqrt(N)`` px of shift
    over the film, N the grain edges of the ring, as an angle over `span_s` (module notes).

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


def disk_quantisation_error(ring_err: np.ndarray, kappa: np.ndarray) -> float:
    """The same error of the central disk's rigid peak, whose rings weigh by `kappa`: the
    weighted mean of independent ring errors `ring_err` (rad/s); 0 without weights."""
    k = np.where(np.isfinite(ring_err), np.asarray(kappa, dtype=float), 0.0)
    if k.sum() <= 0:
        return 0.0
    wts = k / k.sum()
    return float(np.sqrt(np.sum((wts * np.where(np.isfinite(ring_err), ring_err, 0.0)) ** 2)))

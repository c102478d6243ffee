"""The sampling scatter of a ring: what its pixels, not its grains or the noise, make it read.

A ring's shift is measured through the pixels its polar rows sample. Where the texture hardly
moves over the film (a slow core on a smooth bottom), every block of pairs sees the same grains
at the same sub-pixel phases, so the error those phases make (interpolation, the lamp's fixed
pattern on the grains) is the same in every block and the block scatter cannot see it. Measured
on the independent renderer's smooth bottom (800 x 600 px, 5 px grains, 150 frames; issue 9):
moving the axis by 0.35 px changes the rigid core's rings by 1.0-1.2 of their omega_err, and
3.3-7.8 % of the rings lay beyond 3 stated sigma.

The even and the odd polar rows of a ring see the same grains through different pixels. Their
shifts, ``e`` and ``o``, differ by ``D = e - o``: the noise of both halves plus their sampling
errors. Over the blocks of pairs, the noise of D scatters from block to block and its sampling
part does not, so ``D^2 - var_blocks(D) / n_blocks`` estimates the square of the sampling part.
Adjacent rows share pixels (bilinear sampling), so the halves' errors are correlated; the ratio
``q`` of D's block variance to that of the whole ring's shift measures how the noise maps from
the halves to the ring, and the sampling part is mapped the same way: the ring's sampling
variance is ``(D^2 - var_blocks(D) / n_blocks) / q`` (q = 4 for independent halves of equal
weight). One ring's estimate is a single draw; it is averaged over neighbouring rings and kept
only where it stands clear of its own noise.
"""

from __future__ import annotations

import numpy as np

from .accumulate import RingAccumulator
from .correlation import refine_peaks_grid

__all__ = ["sampling_scatter"]

#: Rings on each side whose estimates are averaged (the sampling scatter changes slowly with r).
POOL_RINGS = 3
#: An averaged estimate is kept when it exceeds this many of its own standard errors.
MIN_SIGNIFICANCE = 2.0


def _ring_halves(acc: RingAccumulator, i: int, li: int, weights: np.ndarray, phi0: float):
    """Per block and in total: the shifts of the whole ring, its even rows and its odd rows."""
    g = acc.grid
    o0, o1 = int(g.ring_offset[i]), int(g.ring_offset[i + 1])
    full = acc.cross[li, :, o0:o1]
    odd = acc.cross_odd[li, :, o0:o1]
    used = acc.n_pairs[li] != 0
    full, odd = full[used], odd[used]
    nb = full.shape[0]
    if nb < 2:
        return None
    even = full - odd
    stack = np.stack([np.vstack([x, x.sum(axis=0)]) for x in (full, even, odd)])
    nk = stack.shape[2]
    dphi = 2 * np.pi / max(64, 8 * nk)
    phis, oks = refine_peaks_grid(
        stack, weights, np.full(3, phi0), np.ones(stack.shape[:2], dtype=bool), dphi
    )
    if not np.all(oks):
        return None
    return phis, nb


def sampling_scatter(
    acc: RingAccumulator,
    omega_img: np.ndarray,
    lag: np.ndarray,
    valid: np.ndarray,
    weights: list[np.ndarray],
    *,
    dt_s: float,
) -> np.ndarray:
    """Standard error of each ring's omega from its pixels' sampling (see the module notes).

    Parameters
    ----------
    acc : RingAccumulator
        The accumulated spectra, with the odd rows' own (``cross_odd``).
    omega_img : ndarray, shape (n_rings,)
        Measured angular velocity per ring, image sense (rad/s).
    lag : ndarray of int, shape (n_rings,)
        Lag each ring was measured at (frames of the sequence).
    valid : ndarray, shape (n_rings,)
        1 where the ring was measured.
    weights : list of ndarray
        Each ring's spectral band weights (those of the measurement).
    dt_s : float
        Time between consecutive frames of the sequence (s).

    Returns
    -------
    ndarray, shape (n_rings,)
        The error (rad/s), 0 where it is not clear of its noise or a ring has one polar row,
        NaN where not valid.
    """
    g = acc.grid
    n = g.n_rings
    if acc.cross_odd.size == 0:  # accumulated without its odd rows
        return np.where(valid == 1, 0.0, np.nan)
    lag_index = {int(v): k for k, v in enumerate(acc.lags)}
    est = np.full(n, np.nan)  # sampling variance of omega (rad/s)^2, one draw per ring
    est_sd = np.full(n, np.nan)
    q = np.full(n, np.nan)
    raw: dict[int, tuple[float, float, float, float]] = {}
    for i in range(n):
        if valid[i] != 1 or int(g.row_start[i + 1] - g.row_start[i]) < 2:
            continue
        li = lag_index.get(int(lag[i]))
        if li is None:
            continue
        t = float(lag[i]) * dt_s
        got = _ring_halves(acc, i, li, weights[i], float(omega_img[i]) * t)
        if got is None:
            continue
        phis, nb = got
        f_b, e_b, o_b = phis[0, :nb], phis[1, :nb], phis[2, :nb]
        d_b = e_b - o_b
        s_f = float(np.var(f_b, ddof=1))
        v_d = float(np.var(d_b, ddof=1))
        if not (s_f > 0 and v_d > 0):
            continue
        d = float(phis[1, nb] - phis[2, nb])
        q[i] = v_d / s_f
        raw[i] = (d, v_d, float(nb), t)
    if not raw:
        return np.where(valid == 1, 0.0, np.nan)
    q_all = float(np.nanmedian(q))
    # the even rows lie a fraction of a pixel further in or out than the odd ones: where omega
    # changes with r they differ by d omega / dr times that, the same in every block; it is the
    # profile, not an error, and is taken off D (the slope from the measured rings)
    r_px = np.array(
        [np.mean(g.row_radius_px[g.row_start[i] : g.row_start[i + 1]]) for i in range(n)]
    )
    ok = valid == 1
    slope = np.zeros(n)
    if ok.sum() >= 3:
        slope[ok] = np.gradient(omega_img[ok], r_px[ok])
    for i, (d, v_d, nb, t) in raw.items():
        rows = g.row_radius_px[g.row_start[i] : g.row_start[i + 1]]
        d -= slope[i] * (float(np.mean(rows[0::2])) - float(np.mean(rows[1::2]))) * t
        est[i] = (d * d - v_d / nb) / q_all / (t * t)
        est_sd[i] = np.sqrt(2.0) * (v_d / nb) / q_all / (t * t)
    out = np.where(valid == 1, 0.0, np.nan)
    have = np.flatnonzero(np.isfinite(est))
    for i in np.flatnonzero(valid == 1):
        near = have[np.abs(have - i) <= POOL_RINGS]
        if near.size == 0:
            continue
        mean = float(np.mean(est[near]))
        sd = float(np.sqrt(np.sum(est_sd[near] ** 2))) / near.size
        if mean > MIN_SIGNIFICANCE * sd:
            out[i] = np.sqrt(mean)
    return out

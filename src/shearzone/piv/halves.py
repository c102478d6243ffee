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

The central disk (omega0) is one peak over its rings, weighed by their texture energy. Its
sampling error is the weighted mean of its rings' errors, taken as one error they share, not
as independent ones (:meth:`SamplingScatter.disk`): the grains' frozen texture makes the
disk's rings err together (on 5 px grains the rings at 2.5-5.5 mm all read 3-6 % high).
There the rings' estimates are pooled in the pixels' units, not in omega's: a ring's shift
error from the pixels' phases falls as one over the square root of the pixels it samples
(``N``), so ``var(omega) N r^2`` is the same for every ring and its mean over the disk's rings is
a far steadier draw than any one ring; pooled in omega's units (as for the rings, whose radius
changes little over +-3 rings) the innermost ring of 25 px would set the whole disk's error.
Measured on the independent renderer's smooth bottom (800 x 600 px, 0.4 mm/px, 150 frames;
26 films): without this term omega0 read 3 % RMS off against a stated 1.3 %, 4 of 26 beyond 3
sigma (z to 5.1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .accumulate import RingAccumulator
from .correlation import refine_peaks_grid
from .uncertainty import shared_disk_error

__all__ = ["SamplingScatter", "sampling_scatter"]

#: Rings on each side whose estimates are averaged (the sampling scatter changes slowly with r).
POOL_RINGS = 3
#: An averaged estimate is kept when it exceeds this many of its own standard errors.
MIN_SIGNIFICANCE = 2.0


@dataclass(frozen=True)
class SamplingScatter:
    """The sampling scatter of the rings, and what it makes of the central disk.

    Attributes
    ----------
    rings : ndarray, shape (n_rings,)
        Per ring the standard error of omega from its pixels' sampling (rad/s): averaged over
        +-:data:`POOL_RINGS` rings, 0 where not clear of its noise, NaN where not valid.
    variance, variance_sd : ndarray, shape (n_rings,)
        Per ring one draw of that error's square and the draw's standard error ((rad/s)^2);
        NaN where none.
    pixels_r2 : ndarray, shape (n_rings,)
        Per ring its polar samples times its mean radius squared (px^2): the sampling variance
        of omega times this is the same for every ring.
    """

    rings: np.ndarray
    variance: np.ndarray
    variance_sd: np.ndarray
    pixels_r2: np.ndarray

    def disk_ring_errors(self, kappa: np.ndarray) -> np.ndarray | None:
        """Each ring's sampling error (rad/s) as the central disk's pool maps it back.

        The draws of the disk's rings (``kappa > 0``) and of :data:`POOL_RINGS` rings beyond it
        are pooled as ``variance * pixels_r2`` (module notes) and mapped back to each ring.
        None where there is no pool or it is not clear of its noise.
        """
        kappa = np.asarray(kappa, dtype=float)
        inner = np.flatnonzero(kappa > 0)
        if inner.size == 0 or kappa.sum() <= 0:
            return None
        pool = np.arange(min(int(inner.max()) + POOL_RINGS + 1, len(self.variance)))
        pool = pool[np.isfinite(self.variance[pool])]
        if pool.size == 0:
            return None
        k_b = self.variance[pool] * self.pixels_r2[pool]
        k_mean = float(np.mean(k_b))
        k_sd = float(np.sqrt(np.sum((self.variance_sd[pool] * self.pixels_r2[pool]) ** 2)))
        if not k_mean > MIN_SIGNIFICANCE * k_sd / pool.size:
            return None
        return np.sqrt(k_mean / self.pixels_r2)

    def disk(self, kappa: np.ndarray) -> float:
        """Sampling error of the central disk's rigid peak (rad/s), whose rings weigh by `kappa`:
        the weighted mean of :meth:`disk_ring_errors`, as one error its rings share. 0 where
        the pool is not clear of its noise.
        """
        e = self.disk_ring_errors(kappa)
        # one error shared by the disk's rings: the grains' frozen texture (the lamp's shading
        # is the same on every grain) makes them err together, so the peak's weighted mean of
        # their errors is not averaged down (measured: on 5 px grains the rings at 2.5-5.5 mm
        # all read 3-6 % high, where combining them as independent stated 1.6 % for the disk;
        # bench/measured/2026-12-24/disk_frozen_criteria.md)
        return 0.0 if e is None else shared_disk_error(e, kappa)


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
) -> SamplingScatter:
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
    SamplingScatter
        Its ``rings``: the error (rad/s), 0 where it is not clear of its noise or a ring has one
        polar row, NaN where not valid.
    """
    g = acc.grid
    n = g.n_rings
    r_px = np.array(
        [np.mean(g.row_radius_px[g.row_start[i] : g.row_start[i + 1]]) for i in range(n)]
    )
    pixels_r2 = np.asarray(g.n_rows, dtype=float) * np.asarray(g.n_theta, dtype=float) * r_px**2
    none = SamplingScatter(
        np.where(valid == 1, 0.0, np.nan), np.full(n, np.nan), np.full(n, np.nan), pixels_r2
    )
    if acc.cross_odd.size == 0:  # accumulated without its odd rows
        return none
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
        return none
    q_all = float(np.nanmedian(q))
    # the even rows lie a fraction of a pixel further in or out than the odd ones: where omega
    # changes with r they differ by d omega / dr times that, the same in every block; it is the
    # profile, not an error, and is taken off D (the slope from the measured rings)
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
    return SamplingScatter(out, est, est_sd, pixels_r2)

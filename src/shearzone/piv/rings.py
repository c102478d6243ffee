"""Rings: per ring, the lag and the peak of the ensemble correlation that give omega.

Per ring and lag the peak of the ensemble correlation is found on a grid and refined by Newton's
method on the correlation polynomial (no peak-shape bias; see :mod:`~shearzone.piv.correlation`).
The same refinement started at that peak gives one shift per block of pairs; their scatter gives
the error (:func:`lag_estimate`).

A ring's answer must be consistent across lags (:func:`consistent_lag`). Walking up the ladder
from the shortest lag, which must be valid, a lag whose shift differs by a whole turn from the
one the shorter lags predict is an alias (at a lag of 16 frames a core turning 7.2 rad looks
like one turning 0.92 rad, with a strong, clean peak): it and all longer lags are dropped
(:func:`agreeing_lags`). A shortest lag that is not valid while longer ones are means the motion
at short lags is beyond the search range: the ring is not valid. The lag chosen among the rest
must be backed by another lag within ``max_lag_disagreement`` standard errors
(:func:`confirmed`); where none agrees (decorrelation, or a systematic that changes with the
lag) the ring is not valid.

The lag is chosen per ring (:func:`choose_lag`): among the agreeing lags where the peak is valid
(strong, unambiguous, not at the edge of the search range, enough blocks), the one with the
smallest error of omega. A longer lag divides a given shift error by more frames; grain
rearrangement in
the shear zone weakens and scatters the peak at long lags, which the block scatter sees. So the
rule picks long lags where the surface turns rigidly or slowly and short ones in the shear zone.

A ring is measured at all only when it holds texture
(:func:`~shearzone.piv.texture.ring_texture`).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.special

from ._params import PivParams
from .accumulate import RingAccumulator
from .correlation import correlation_peaks, refine_peaks_grid
from .texture import RingTexture, ring_texture

__all__ = [
    "BlockHalves",
    "LagEstimate",
    "RingProfile",
    "agreeing_lags",
    "block_halves",
    "choose_lag",
    "confirmed",
    "consistent_lag",
    "lag_estimate",
    "lag_estimates",
    "measure_rings",
    "rotation_sense",
]


@functools.lru_cache(maxsize=256)
def _dof_factor(n_used: int, n_nominal: int) -> float:
    """Ratio of Student's t one-sigma factors for n_used blocks against the nominal number."""
    if n_used >= n_nominal:
        return 1.0
    # scipy.special's ufuncs are what scipy.stats's norm.cdf and t.ppf call (the same bits),
    # without importing scipy.stats (0.6 s of every run's start-up)
    q = scipy.special.ndtr(1.0)
    return float(
        scipy.special.stdtrit(max(n_used - 1, 1), q)
        / scipy.special.stdtrit(max(n_nominal - 1, 1), q)
    )


@dataclass(frozen=True)
class LagEstimate:
    """The peak of one ring (or disk) at one lag.

    Attributes
    ----------
    shift : float
        Angular shift per lag (rad, image sense); NaN when no peak.
    err : float
        Standard error of `shift` from the scatter of the blocks (rad).
    strength, ratio : float
        Normalized peak height and second-over-first peak ratio.
    ok : bool
        The peak is valid (strong, unambiguous, inside the search range, enough blocks).
    blocks : tuple of float
        Each block's shift (rad), in time order, NaN for a block not used; empty where some
        block holds no pair (:func:`block_halves` reads them).
    """

    shift: float
    err: float
    strength: float
    ratio: float
    ok: bool
    blocks: tuple[float, ...] = ()


def lag_estimate(
    cross_blocks: np.ndarray,
    npairs: np.ndarray,
    weights: np.ndarray,
    power: float,
    p: PivParams,
) -> LagEstimate:
    """Peak of the full ensemble and scatter of the blocks for one ring (or disk) and lag.

    Parameters
    ----------
    cross_blocks : ndarray of complex, shape (n_blocks, n_k)
        Ensemble cross-spectra per block.
    npairs : ndarray of int, shape (n_blocks,)
        Pairs summed in each block.
    weights : ndarray, shape (n_k,)
        Spectral weights of the band.
    power : float
        ``sum_k w(k) P(k)`` of one frame.
    p : PivParams
    """
    return lag_estimates(cross_blocks[None], npairs[None], weights, power, p)[0]


def lag_estimates(
    cross: np.ndarray,
    npairs: np.ndarray,
    weights: np.ndarray,
    power: float,
    p: PivParams,
) -> list[LagEstimate]:
    """:func:`lag_estimate` at every lag of one ring at once (one inverse FFT for all lags).

    `cross` has shape (n_lags, n_blocks, n_k) and `npairs` (n_lags, n_blocks); the same numbers
    as lag by lag.
    """
    n_lags = cross.shape[0]
    total = cross.sum(axis=1)
    npt = npairs.sum(axis=1)
    none = LagEstimate(np.nan, np.nan, np.nan, np.nan, False)
    out = [none] * n_lags
    live = [li for li in range(n_lags) if npt[li] != 0 and power > 0]
    if not live:
        return out
    norms = np.array([float(npt[li]) * power for li in live])
    peaks = correlation_peaks(total[live], weights, norms, max_shift_fraction=p.max_shift_fraction)
    # every block of every lag with a peak, refined in one call
    nk = cross.shape[2]
    dphi = 2 * np.pi / max(64, 8 * nk)
    phi0 = np.zeros(n_lags)
    use = np.zeros(npairs.shape, dtype=bool)
    for li, pk in zip(live, peaks, strict=True):
        if pk.converged and np.isfinite(pk.shift_rad):
            phi0[li] = pk.shift_rad
            use[li] = npairs[li] != 0
    phis, oks = refine_peaks_grid(cross, weights, phi0, use, dphi)
    for li, pk in zip(live, peaks, strict=True):
        out[li] = _block_scatter(phis[li][use[li]], oks[li][use[li]], cross.shape[1], nk, pk, p)
    return out


def _block_scatter(
    phis: np.ndarray, oks: np.ndarray, n_blocks: int, nk: int, pk, p: PivParams
) -> LagEstimate:
    """The blocks' shifts refined from the ensemble peak `pk` (`phis`, converged `oks`), their
    scatter and the validity."""
    if not (pk.converged and np.isfinite(pk.shift_rad)):
        return LagEstimate(np.nan, np.nan, pk.strength, pk.ratio, False)
    # each block's shift in time order, NaN for one not used (:func:`block_halves`)
    blocks = [
        phi if ok and abs(phi - pk.shift_rad) < np.pi / max(nk, 1) else math.nan
        for phi, ok in zip(phis.tolist(), oks.tolist(), strict=True)
    ]
    shifts = [phi for phi in blocks if not math.isnan(phi)]
    nbk = len(shifts)
    if nbk >= 2:
        mean = math.fsum(shifts) / nbk
        sd = math.sqrt(math.fsum((x - mean) ** 2 for x in shifts) / (nbk - 1))
        err = sd / math.sqrt(nbk) * _dof_factor(nbk, p.n_blocks)
    else:
        err = np.nan
    ok = (
        not pk.at_edge
        and pk.strength >= p.min_peak_strength
        and pk.ratio <= p.max_peak_ratio
        and nbk >= max(2, (n_blocks + 1) // 2)
        and np.isfinite(err)
        and err > 0
    )
    every = tuple(blocks) if len(blocks) == n_blocks else ()
    return LagEstimate(pk.shift_rad, err, pk.strength, pk.ratio, bool(ok), every)


@dataclass(frozen=True)
class BlockHalves:
    """Are the blocks of pairs independent? The halves test of :func:`block_halves`.

    Attributes
    ----------
    q : float
        Between-halves over within-halves mean square of the blocks' shifts, pooled over the
        rings: 1 for independent blocks; about the factor by which their scatter understates
        the variance of their mean where neighbouring blocks share errors. NaN: no ring.
    q_err : float
        Its standard error were the blocks independent.
    n_rings : int
        Rings that took part.
    """

    q: float
    q_err: float
    n_rings: int

    def significant(self, *, sigma: float = 3.0, min_rings: int = 20) -> bool:
        """Q exceeds 1 by more than `sigma` standard errors, with at least `min_rings`."""
        return bool(
            self.n_rings >= min_rings and np.isfinite(self.q) and self.q > 1.0 + sigma * self.q_err
        )


def block_halves(block_shifts: np.ndarray) -> BlockHalves:
    """The halves test of the blocks of pairs, pooled over rings.

    Each row of `block_shifts` (rings x blocks, in time order; an even number of blocks) whose
    blocks are all finite gives ``beta = B / (B + W)``, with ``B = h D^2 / 2`` the between-halves
    sum of squares (``D`` the difference of the means of the first and last ``h`` blocks) and
    ``W`` the within-halves one. Under independent blocks ``beta ~ Beta(1/2, h - 1)``, bounded,
    so its mean over rings is steady; ``Q = (2h - 2) mean(beta) / (1 - mean(beta))`` is the
    between-halves over within-halves mean square, 1 for independent blocks. An inter-frame
    codec carries a key frame's coding error through its group of pictures, so neighbouring
    blocks share errors: Q > 1, about the needed inflation of the blocks' variance (for blocks
    correlated as MA(1) with rho = 0.5: Q 2.17 against 2.14 needed).

    Parameters
    ----------
    block_shifts : ndarray, shape (n_rings, n_blocks)
        Each ring's block shifts at its chosen lag (rad), NaN where not used.

    Returns
    -------
    BlockHalves
    """
    b = np.asarray(block_shifts, dtype=np.float64)
    if b.ndim != 2 or b.shape[1] < 4 or b.shape[1] % 2:
        return BlockHalves(np.nan, np.nan, 0)
    b = b[np.all(np.isfinite(b), axis=1)]
    n, h = b.shape[0], b.shape[1] // 2
    if n == 0:
        return BlockHalves(np.nan, np.nan, 0)
    first, last = b[:, :h], b[:, h:]
    d = first.mean(axis=1) - last.mean(axis=1)
    between = h * d**2 / 2.0
    within = ((first - first.mean(axis=1, keepdims=True)) ** 2).sum(axis=1) + (
        (last - last.mean(axis=1, keepdims=True)) ** 2
    ).sum(axis=1)
    total = between + within
    ok = total > 0
    if not ok.any():
        return BlockHalves(np.nan, np.nan, 0)
    beta = between[ok] / total[ok]
    n = int(beta.size)
    m = float(beta.mean())
    q = (2 * h - 2) * m / (1.0 - m)
    # Beta(a, b) with a = 1/2, b = h - 1: variance a b / ((a + b)^2 (a + b + 1)); Q's error by
    # the delta method at the mean under independence, 1 / (2h - 1)
    a, bb = 0.5, h - 1.0
    var = a * bb / ((a + bb) ** 2 * (a + bb + 1.0))
    m0 = a / (a + bb)
    q_err = (2 * h - 2) / (1.0 - m0) ** 2 * math.sqrt(var / n)
    return BlockHalves(float(q), float(q_err), n)


_RESOLVE_SIGMA = 4.0  # a predicted shift must be known to a whole turn at this many sigma


def agreeing_lags(ests: Sequence[LagEstimate], lags: np.ndarray, dt: float) -> np.ndarray:
    """Which lags may be used: the valid lags free of aliasing (see the module notes).

    Walking up the ladder from the shortest lag (which must be valid), each valid lag's shift
    is compared with the shift predicted from the shorter lags kept so far (their weighted
    omega times the lag). A difference of a whole turn or more (rounded, in units of 2 pi) is an
    alias: that lag and all longer ones are dropped. A smaller disagreement is kept (a
    systematic such as peak locking, which shrinks relative to the shift at longer lags);
    :func:`confirmed` decides whether the chosen lag is backed by another. Returns a boolean
    mask over `ests`; all False when the shortest lag is not valid.
    """
    n = len(ests)
    use = np.zeros(n, dtype=bool)
    if n == 0 or not ests[0].ok:
        return use
    use[0] = True
    om0, er0 = _omega(ests[0], lags[0], dt)
    w_sum, wm_sum = 1.0 / er0**2, om0 / er0**2
    for i in range(1, n):
        if not ests[i].ok:
            continue
        om, er = _omega(ests[i], lags[i], dt)
        mean, sd = wm_sum / w_sum, math.sqrt(1.0 / w_sum)
        pred_shift = mean * lags[i] * dt
        # the prediction must resolve a whole turn, else an alias could not be told apart
        if _RESOLVE_SIGMA * sd * lags[i] * dt > math.pi:
            break
        if abs(round((pred_shift - ests[i].shift) / (2 * math.pi))) >= 1:
            break
        use[i] = True
        w_sum += 1.0 / er**2
        wm_sum += om / er**2
    return use


def confirmed(
    ests: Sequence[LagEstimate],
    lags: np.ndarray,
    dt: float,
    chosen: int,
    use: np.ndarray,
    max_disagreement: float,
) -> bool:
    """Whether another usable lag gives the chosen lag's omega within `max_disagreement` sigma.

    With a single lag on the ladder there is nothing to compare and the answer is True.
    """
    if len(ests) == 1:
        return bool(use[0])
    om_c, er_c = _omega(ests[chosen], lags[chosen], dt)
    for j in np.nonzero(use)[0]:
        if j == chosen:
            continue
        om, er = _omega(ests[j], lags[j], dt)
        if abs(om - om_c) <= max_disagreement * math.sqrt(er**2 + er_c**2):
            return True
    return False


def _omega(e: LagEstimate, lag: int, dt: float) -> tuple[float, float]:
    return e.shift / (lag * dt), e.err / (lag * dt)


def consistent_lag(
    ests: Sequence[LagEstimate], lags: np.ndarray, dt: float, max_disagreement: float
) -> tuple[int, float] | None:
    """The lag to use and the error of omega there, or None when the lags do not agree.

    :func:`agreeing_lags` drops aliases; of the rest, in the order of :func:`choose_lag` (the
    smallest error first), the first lag that another backs (:func:`confirmed`) is used.
    """
    use = agreeing_lags(ests, lags, dt)
    for i, err in ranked_lags(ests, lags, dt, use):
        if confirmed(ests, lags, dt, i, use, max_disagreement):
            return i, err
    return None


def choose_lag(
    ests: Sequence[LagEstimate], lags: np.ndarray, dt: float, use: np.ndarray | None = None
) -> tuple[int, float] | None:
    """The lag with the smallest error of omega among the valid ones: (index, error of omega).

    The block errors are noisy (n_blocks samples each); the choice uses each lag's error
    smoothed over its neighbours on the lag ladder (geometric mean of up to three), and reports
    the larger of the raw and smoothed error at the chosen lag, so that picking the luckiest lag
    does not make the error estimate optimistic. `use` restricts the choice (default: every
    valid lag). None when no lag can be used.
    """
    ranked = ranked_lags(ests, lags, dt, use)
    return ranked[0] if ranked else None


def ranked_lags(
    ests: Sequence[LagEstimate], lags: np.ndarray, dt: float, use: np.ndarray | None = None
) -> list[tuple[int, float]]:
    """The usable lags as (index, error of omega), smallest smoothed error first (see
    :func:`choose_lag`)."""
    n = len(ests)
    if use is None:
        use = np.array([e.ok for e in ests], dtype=bool)
    e_om = np.array(
        [
            e.err / (lag * dt) if e.ok and u else np.nan
            for e, lag, u in zip(ests, lags, use, strict=True)
        ]
    )
    smooth = np.full(n, np.nan)
    for i in range(n):
        if not np.isfinite(e_om[i]):
            continue
        nb = [e_om[j] for j in (i - 1, i, i + 1) if 0 <= j < n and np.isfinite(e_om[j])]
        smooth[i] = float(np.exp(np.mean(np.log(nb))))
    order = [
        int(i) for i in np.argsort(np.where(np.isfinite(smooth), smooth, np.inf), kind="stable")
    ]
    return [(i, float(max(e_om[i], smooth[i]))) for i in order if np.isfinite(smooth[i])]


@dataclass(frozen=True)
class RingProfile:
    """Per-ring angular velocity in the image sense, before the error terms are added.

    Attributes
    ----------
    omega_img : ndarray
        Angular velocity, image sense (rad/s; + turns clockwise on screen); NaN where invalid.
    omega_err : ndarray
        Its standard error from the scatter of the blocks (rad/s).
    lag : ndarray of int
        Lag used (frames of the sequence; 0: none).
    strength, ratio : ndarray
        Peak height and ambiguity at the lag used (strength: the strongest seen where none
        was valid, for diagnosis).
    valid : ndarray of int8
        1 where measured.
    texture : RingTexture
    n_disagreeing : int
        Rings with valid peaks at some lag whose lags do not agree (so not valid).
    block_shifts : ndarray, shape (n_rings, n_blocks), or None
        Each valid ring's block shifts at its lag (rad), NaN elsewhere (:func:`block_halves`).
    """

    omega_img: np.ndarray
    omega_err: np.ndarray
    lag: np.ndarray
    strength: np.ndarray
    ratio: np.ndarray
    valid: np.ndarray
    texture: RingTexture
    n_disagreeing: int = 0
    block_shifts: np.ndarray | None = None


def measure_rings(acc: RingAccumulator, *, dt_s: float, params: PivParams | None = None):
    """Angular velocity of every ring (image sense) from the accumulated spectra.

    Parameters
    ----------
    acc : RingAccumulator
    dt_s : float
        Time between consecutive frames of the sequence (s).
    params : PivParams, optional

    Returns
    -------
    RingProfile
    """
    p = params or PivParams()
    g = acc.grid
    n = g.n_rings
    tex = ring_texture(acc, p)
    omega_img = np.full(n, np.nan)
    omega_err = np.full(n, np.nan)
    lag = np.zeros(n, dtype=np.int64)
    strength = np.full(n, np.nan)
    ratio = np.full(n, np.nan)
    valid = np.zeros(n, dtype=np.int8)
    blocks = np.full((n, acc.cross.shape[1]), np.nan)
    n_disagree = 0
    for i in range(n):
        if not tex.measurable[i]:
            continue
        o0, o1 = int(g.ring_offset[i]), int(g.ring_offset[i + 1])
        w = tex.weights[i]
        pw = float(np.dot(w, acc.power[o0:o1]))
        ests = lag_estimates(acc.cross[:, :, o0:o1], acc.n_pairs, w, pw, p)
        ch = consistent_lag(ests, acc.lags, dt_s, p.max_lag_disagreement)
        if ch is None:
            if any(e.ok for e in ests):
                n_disagree += 1
            st = [e.strength for e in ests if np.isfinite(e.strength)]
            strength[i] = max(st) if st else np.nan
            continue
        li, err = ch
        e = ests[li]
        omega_img[i] = e.shift / (acc.lags[li] * dt_s)
        omega_err[i] = err
        lag[i] = acc.lags[li]
        strength[i] = e.strength
        ratio[i] = e.ratio
        valid[i] = 1
        if len(e.blocks) == blocks.shape[1]:
            blocks[i] = e.blocks
    return RingProfile(omega_img, omega_err, lag, strength, ratio, valid, tex, n_disagree, blocks)


def rotation_sense(omega_img: np.ndarray, omega_err: np.ndarray, valid: np.ndarray) -> int:
    """+1 when the fastest-turning rings turn with increasing image angle (cw on screen).

    Only rings whose motion is significant (|omega| > 3 omega_err) vote, so that a noisy ring
    near the axis cannot decide; among them those turning at least half as fast as the fastest,
    weighted by 1/omega_err^2. Without any significant ring (still frames) the sense is +1.
    """
    ok = (valid == 1) & np.isfinite(omega_img) & np.isfinite(omega_err) & (omega_err > 0)
    sig = ok & (np.abs(np.where(ok, omega_img, 0.0)) > 3 * np.where(ok, omega_err, np.inf))
    if not sig.any():
        return 1
    a = np.abs(omega_img[sig])
    fast = a >= 0.5 * a.max()
    w = 1.0 / omega_err[sig][fast] ** 2
    return 1 if np.sum(w * omega_img[sig][fast]) >= 0 else -1

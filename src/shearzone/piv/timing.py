"""Did every frame come when its place in the film says? The motion of its pairs says.

A camera that loses a frame, or stalls and repeats one, leaves a film whose frames are not
evenly spaced in time. A numbered folder shows a lost frame as a gap in its numbers
(:attr:`~shearzone.piv.frames.FrameSequence.times`); a folder numbered afresh, or a video written
at a constant rate, shows nothing, and every frame after the loss is read a frame late: on the
independent renderer's moving films one lost frame put 0-60 % of rings beyond 3 sigma, with no
warning (2026-12-24). The motion tells: where the texture turns by s per frame, a pair of frames
``(t, t + L)`` that spans a lost frame shows ``(L + 1) s``, and one that spans a stall's repeat
``(L - 1) s``.

How it is read. A few rings (:func:`~shearzone.piv.accumulate.accumulate_rings`,
``probe_rings``) keep every frame's angular spectrum, summed over the ring's polar rows. Once
the profile is measured (s per ring), every pair at lags 1, 2, 4, ... is correlated and its
correlation evaluated at ``m s`` for whole m about the time its frames' times say (E): the best
m, refined by a parabola through its neighbours, is the time that pair spans, in frames, and
``e = that - E`` its excess. A fast ring reads each pair's e as a whole number; a slow one
reads it with noise, so one pair cannot show a lost frame, but every pair that spans the loss
carries it. So the time each boundary g between two frames adds beyond the expected is fitted
by weighted least squares to every pair's excess (a pair spans the boundaries between its two
frames; the normal matrix is banded, its width the longest lag), each (ring, lag) series
weighted by its robust scatter. A change of the drive's speed adds a little at every boundary
after it, not a whole frame at one. The fit's noise is read off the boundaries themselves:
each boundary's step over its nominal error, scaled by their robust scatter (pairs that share
frames are not independent, so the nominal errors are not trusted alone). A step is a frame
lost (or, negative, a stall's repeat) where it stands ``MIN_STEP_Z`` of that error clear and
lies within ``INTEGER_TOL`` of a whole, non-zero number of frames, over the boundaries' median:
a lost frame makes the measured motion fast by the share lost, so every pair reads short by
that share of its lag, a small uniform step at every boundary.

A still film, one too slow for a one-frame step to stand ``MIN_STEP_Z + 2`` errors clear, or
one shorter than ``MIN_FRAMES``, is not checked (``n_rings`` 0). Not for inter-frame coded
video: there a key frame carries motion the frames before it kept short, and reads as a lost
frame (2026-12-24, mp4v). Measured on fresh films of the independent renderer (2026-12-24,
``bench/measured/2026-12-24/timing_steps_criteria.md`` and ``timing_baseline_criteria.md``):
of 200 damaged moving films (a frame lost, three, a repeat, a stall; numbered and not), 191
resolved and read at most 1.1 % of rings beyond 3 sigma; not resolved, the slowest smooth
bottoms (a 39-frame film of amplitude 0.016: up to 43 % beyond with three frames lost).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .accumulate import RingAccumulator

__all__ = ["INTEGER_TOL", "MIN_STEP_Z", "TimingCheck", "check_timing"]

#: Least motion (px per frame at the ring's radius) for a ring to take part (a guard against
#: dividing by a motion of nothing; the weights decide what a slow ring is worth).
MIN_SHIFT_PX = 1e-3
#: A series (one ring, one lag) takes part where its pairs' median excess is within this
#: (frames) of 0, where its robust scatter is at least ``MIN_SCATTER`` (frames: the scatter of
#: a fast ring that reads whole frames exactly is no better than this), and where at most
#: ``MAX_OUTLIER_SHARE`` of its pairs read over 4 scatters (and half a frame) off.
MAX_MEDIAN_EXCESS = 0.25
MIN_SCATTER = 0.01
MAX_OUTLIER_SHARE = 0.25
#: Films shorter than this (frames) are not checked: too few boundaries to know their scatter.
MIN_FRAMES = 20
#: How far clear of the boundaries' robust scatter a step must stand.
MIN_STEP_Z = 6.0
#: How close to a whole number of frames a step must read.
INTEGER_TOL = 0.35
#: Whole frames tried about the expected time of a pair: from one less to this many more.
MAX_EXTRA = 3
#: Longest lag (frames of the sequence); lags also stay within a quarter of the film.
MAX_LAG = 16
#: Least noise of a step (frames), where the rings read whole frames exactly.
FLOOR_FRAMES = 0.02


@dataclass(frozen=True)
class TimingCheck:
    """Result of :func:`check_timing`.

    Attributes
    ----------
    n_rings : int
        Rings whose motion took part (0 where the check could not resolve a one-frame step).
    steps : dict of int to int
        Steps found: boundary g (between frames g - 1 and g) to the frames of time it adds.
    expected : ndarray of int, shape (n_frames - 1,)
        Frames of time from frame i to frame i + 1, as the frames' times say.
    resolution : float
        Noise of a step at a boundary (frames): the median over the boundaries of their
        nominal errors scaled to the boundaries' robust scatter (NaN: not checked).
    """

    n_rings: int
    steps: dict[int, int]
    expected: np.ndarray
    resolution: float

    @property
    def read_steps(self) -> np.ndarray:
        """Frames of time from frame i to frame i + 1, as the motion reads them."""
        read = self.expected.copy()
        for g, k in self.steps.items():
            read[g - 1] += k
        return read

    @property
    def out_of_step(self) -> np.ndarray:
        """Indices i of the pairs (i, i + 1) whose motion reads another time than expected."""
        return np.array(sorted(g - 1 for g in self.steps), dtype=np.int64)


def _boundary_steps(series, n_frames: int) -> tuple[np.ndarray, np.ndarray]:
    """The time each boundary g (1 .. n_frames - 1) adds beyond the expected, fitted by least
    squares to every pair's excess (a pair (t, t + lag) spans the boundaries t + 1 .. t + lag),
    and each one's conditional weight (the normal matrix's diagonal)."""
    nb = n_frames - 1
    band = max(lag for lag, _, _ in series)
    ab = np.zeros((band, nb))  # upper banded normal matrix: ab[band - 1 - d, g + d] = M[g, g + d]
    rhs = np.zeros(nb)
    for lag, e, sig in series:
        w = 1.0 / (sig * sig)
        n_p = e.size  # pairs t = 0 .. n_p - 1, spanning boundaries (0-based) t .. t + lag - 1
        cw = np.concatenate(([0.0], np.cumsum(np.full(n_p, w))))
        ce = np.concatenate(([0.0], np.cumsum(w * e)))
        g = np.arange(nb)
        lo = np.clip(g - lag + 1, 0, n_p)
        hi = np.clip(g + 1, 0, n_p)
        rhs += ce[hi] - ce[lo]
        for d in range(lag):
            # pairs spanning both g and g + d: t from g + d - lag + 1 to g
            lo_d = np.clip(g + d - lag + 1, 0, n_p)
            hi_d = np.clip(g + 1, 0, n_p)
            ab[band - 1 - d, d:] += np.maximum(cw[hi_d] - cw[lo_d], 0.0)[: nb - d]
    diag = ab[band - 1].copy()
    if not np.all(diag > 0):
        return np.full(nb, np.nan), diag
    ab[band - 1] += 1e-9 * float(np.median(diag))  # a whisper of ridge: the fit stays defined
    try:
        d_hat = scipy.linalg.solveh_banded(ab, rhs)
    except (np.linalg.LinAlgError, ValueError):
        return np.full(nb, np.nan), diag
    return d_hat, diag


def check_timing(
    acc: RingAccumulator,
    omega_img: np.ndarray,
    valid: np.ndarray,
    weights: list[np.ndarray],
    *,
    dt_s: float,
    times: np.ndarray,
    mm_per_px: float,
) -> TimingCheck:
    """Read from the motion of the frames' pairs whether any frame is off its time.

    Parameters
    ----------
    acc : RingAccumulator
        With ``probe_spectra`` (``probe_rings`` given to the accumulation).
    omega_img : ndarray, shape (n_rings,)
        Measured angular velocity per ring (rad/s, image sense).
    valid : ndarray, shape (n_rings,)
        1 where the ring was measured.
    weights : list of ndarray
        Band weights per ring (:class:`~shearzone.piv.texture.RingTexture`).
    dt_s : float
        Time between consecutive frames of the sequence (s).
    times : ndarray of int, shape (n_frames,)
        Each frame's time (frames of the sequence).
    mm_per_px : float
        Scale (mm/px).

    Returns
    -------
    TimingCheck
    """
    times = np.asarray(times, dtype=np.int64)
    n = times.size
    expected = np.diff(times)
    none = TimingCheck(0, {}, expected, float("nan"))
    if acc.probe_spectra is None or n < MIN_FRAMES:
        return none
    r_px = acc.grid.centers_mm / mm_per_px
    lags = [2**j for j in range(8) if 2**j <= min(MAX_LAG, (n - 1) // 4)]
    series = []
    rings = set()
    offset = 0
    for ring in acc.probe_rings:
        nk = int(acc.grid.n_k[ring])
        spec = acc.probe_spectra[:, offset : offset + nk]
        offset += nk
        s = omega_img[ring] * dt_s  # rad per frame of time
        if not (valid[ring] == 1 and np.isfinite(s) and abs(s) * r_px[ring] >= MIN_SHIFT_PX):
            continue
        w = np.asarray(weights[ring], dtype=float)
        band = w > 0
        if not band.any():
            continue
        # only the band's modes: each mode keeps its own k in the phase
        k_band = np.flatnonzero(band)
        sub = spec[:, k_band]
        for lag in lags:
            got = _series(sub, w[k_band], k_band, s, times, lag)
            if got is not None:
                series.append((lag, *got))
                rings.add(ring)
    if not series:
        return none
    found: dict[int, int] = {}
    est, info = _boundary_steps(series, n)
    fin = np.isfinite(est) & (info > 0)
    if fin.sum() < 8:
        return none
    # a frame lost makes the motion measured too fast by the share lost, so every pair reads
    # short by that share of its lag: a uniform step at every boundary, which is not a frame
    # off its time (measured: -0.1 frame a boundary with 3 of 38 frames lost). Steps are
    # read over the boundaries' median
    est = est - float(np.median(est[fin]))
    # each boundary's step over its nominal error, scaled to the scatter the boundaries show
    # (pairs that share frames are not independent); a floor of 0.02 frame where the rings
    # read whole frames exactly
    r = est * np.sqrt(np.where(fin, info, 0.0))
    c = 1.4826 * float(np.median(np.abs(r[fin])))
    se_eff = np.maximum(c / np.sqrt(np.where(fin, info, np.inf)), FLOOR_FRAMES)
    resolution = float(np.median(se_eff[fin]))
    if not 1.0 / resolution >= MIN_STEP_Z + 2:
        return TimingCheck(0, {}, expected, resolution)
    for j in np.flatnonzero(fin):
        k = int(np.round(est[j]))
        if k == 0 or abs(est[j]) / se_eff[j] < MIN_STEP_Z or abs(est[j] - k) > INTEGER_TOL:
            continue
        if expected[j] + k < 0:
            continue
        found[int(j) + 1] = k
    return TimingCheck(len(rings), found, expected, resolution)


def _series(sub, w, k, s, times, lag):
    """Each pair (t, t + lag)'s excess time e (frames) in one ring, less its median, and the
    robust scatter of e; `sub` holds the band's modes only (`k` their indices, `w` weights)."""
    x = np.conj(sub[:-lag]) * sub[lag:]
    e_exp = times[lag:] - times[:-lag]
    m = np.arange(int(e_exp.min()) - 2, int(e_exp.max()) + MAX_EXTRA + 2)
    phase = np.exp(1j * np.outer(m * s, k)) * w
    score = (x.astype(np.complex128) @ phase.T).real
    rows = np.arange(len(e_exp))
    base = e_exp - m[0]
    cand = base[:, None] + np.arange(-1, MAX_EXTRA + 1)[None, :]
    best = cand[rows, np.argmax(score[rows[:, None], cand], axis=1)]
    f0 = score[rows, best]
    fm = score[rows, best - 1]
    fp = score[rows, best + 1]
    den = fm - 2 * f0 + fp
    with np.errstate(divide="ignore", invalid="ignore"):
        v = np.where(den < 0, 0.5 * (fm - fp) / den, 0.0)
    e = (m[best] + np.clip(v, -1.0, 1.0)) - e_exp
    if not np.median(score[rows, base]) > 0:  # the texture no longer correlates over this lag
        return None
    med = float(np.median(e))
    if not abs(med) <= MAX_MEDIAN_EXCESS:  # its pairs do not read the motion measured
        return None
    sig = max(1.4826 * float(np.median(np.abs(e - med))), MIN_SCATTER)
    if np.mean(np.abs(e - med) > max(4 * sig, 0.5)) > MAX_OUTLIER_SHARE:
        return None  # many pairs read far off: an aliased or changing texture, not a clock
    return e - med, sig

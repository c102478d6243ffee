"""Did every frame come one frame after the one before? The motion of each pair says.

A camera that loses a frame, or stalls and repeats one, leaves a film whose frames are not
evenly spaced in time. A numbered folder shows a lost frame as a gap in its numbers
(:attr:`~shearzone.piv.frames.FrameSequence.times`); a video shows nothing, and a repeat in
place of a lost frame (harmless) looks, frame by frame, like a stall that makes every later
frame late (not harmless: 0-59 % of rings beyond 3 sigma on the independent renderer's films,
2026-12-24). The motion tells them apart. A few rings keep the cross-spectrum of every pair of
consecutive frames (:func:`~shearzone.piv.accumulate.accumulate_rings`, ``probe_rings``); once
the profile is measured, each pair's correlation is evaluated at the shifts of 0, 1, 2, ...
frames of the measured motion, and the best one is the time that passed between the two
frames, in frames. Where the rings that move enough agree that it is not the time the names
say (1, or the gap in a numbered folder), the frames are out of step there.

A ring is asked where its pairs read the expected time clearly: each pair's margin (its
correlation at the expected time less the best other) is, at its median over the pairs, at
least ``MIN_SEPARATION`` times its robust scatter. A pair reads another time in that ring where
its margin is negative and ``OUT_OF_STEP_Z`` scatters below the median. A pair is out of step
where at least two thirds of the asked rings, and two, read it so, and read the same time.
Where noise, a changing texture or too little motion make a ring's pairs unclear, it is not
asked; a still film asks none. Measured on data_synthetic's 400 px rough film (48 frames, one
frame taken out): rings moving 0.15-0.37 px a frame read normal pairs with a margin 3.9-11.5
scatters above 0 and the pair across the lost frame 8-20 scatters below its median.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .accumulate import RingAccumulator

__all__ = ["MIN_SEPARATION", "MIN_SHIFT_PX", "OUT_OF_STEP_Z", "TimingCheck", "check_timing"]

#: Least motion (px per frame at the ring's radius) for a ring to be asked.
MIN_SHIFT_PX = 0.05
#: Least median margin of a ring's pairs, in robust scatters of the margin, for it to be asked.
MIN_SEPARATION = 3.0
#: How far below the median margin (in robust scatters) a pair must lie to read another time.
OUT_OF_STEP_Z = 6.0
#: Times tried beyond the expected one (in frames).
EXTRA_STEPS = 2


@dataclass(frozen=True)
class TimingCheck:
    """Result of :func:`check_timing`.

    Attributes
    ----------
    n_rings : int
        Rings trusted (moving enough, readable).
    steps : ndarray of int, shape (n_frames - 1,)
        Frames of time that passed from frame i to frame i + 1, as the motion reads it: the
        expected time unless the asked rings read another clearly (-1 everywhere when fewer
        than two rings are asked).
    expected : ndarray of int, shape (n_frames - 1,)
        The same, as the frames' times say.
    """

    n_rings: int
    steps: np.ndarray
    expected: np.ndarray

    @property
    def out_of_step(self) -> np.ndarray:
        """Indices i of the pairs (i, i + 1) whose motion reads another time than expected."""
        return np.flatnonzero((self.steps >= 0) & (self.steps != self.expected))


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
    """Read from each pair's motion how many frames of time passed between consecutive frames.

    Parameters
    ----------
    acc : RingAccumulator
        With ``pair_cross`` (``probe_rings`` given to the accumulation).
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
    expected = np.diff(times)
    none = TimingCheck(0, np.full(expected.shape, -1, dtype=np.int64), expected)
    if acc.pair_cross is None or len(expected) == 0:
        return none
    r_px = acc.grid.centers_mm / mm_per_px
    reads = []
    offset = 0
    top = int(expected.max()) + EXTRA_STEPS
    m = np.arange(top + 1)
    for ring in acc.probe_rings:
        nk = int(acc.grid.n_k[ring])
        cross = acc.pair_cross[:, offset : offset + nk]
        offset += nk
        s = omega_img[ring] * dt_s  # rad per frame
        if not (valid[ring] == 1 and np.isfinite(s) and abs(s) * r_px[ring] >= MIN_SHIFT_PX):
            continue
        w = weights[ring]
        k = np.arange(nk)
        # f(phi) = sum_k w_k Re(c_k exp(i k phi)) (correlation.py's convention), at phi = m s
        phase = np.exp(1j * np.outer(m * s, k)) * w  # (steps, nk)
        score = (cross.astype(np.complex128) @ phase.T).real  # (pairs, steps)
        at_e = score[np.arange(len(expected)), expected]
        other = score.copy()
        other[np.arange(len(expected)), expected] = -np.inf
        margin = at_e - other.max(axis=1)
        med = float(np.median(margin))
        scatter = 1.4826 * float(np.median(np.abs(margin - med)))
        if not (scatter > 0 and med >= MIN_SEPARATION * scatter):
            continue
        # the time this ring reads for each pair: another than expected only where clearly so
        clear = (margin < 0) & (margin < med - OUT_OF_STEP_Z * scatter)
        reads.append(np.where(clear, np.argmax(score, axis=1), expected))
    if len(reads) < 2:
        return TimingCheck(len(reads), none.steps, expected)
    reads_a = np.array(reads)
    steps = expected.copy()
    need = max(2, (2 * len(reads) + 2) // 3)  # two thirds, at least two
    for j in np.flatnonzero(np.any(reads_a != expected, axis=0)):
        vals, counts = np.unique(reads_a[:, j], return_counts=True)
        top_i = int(np.argmax(counts))
        if vals[top_i] != expected[j] and counts[top_i] >= need:
            steps[j] = vals[top_i]
    return TimingCheck(len(reads), steps, expected)

"""Polar accumulation: each frame's ring spectra, and the ensemble cross-spectra of its pairs.

Every frame is unwrapped once about the axis (:func:`~shearzone.piv.polar.ring_spectra`) and
turned into angular spectra of its polar rows. For each lag L of a doubling ladder (1, 2, 4, ...,
:func:`lag_schedule`) pairs (t, t + L) are formed (all t for short lags; every
``round(L * pair_step_fraction)``-th t for very long ones: the sensor noise of two pairs is
independent however much they overlap in time, so every pair counts at the noise floor) and
their row-summed cross-power spectra are *accumulated* per ring and per block of consecutive
pairs (:func:`block_plan`): the ensemble correlation. Only the spectra of frames still needed as
the first frame of a future pair are kept, so memory does not grow with the video.
"""

from __future__ import annotations

import threading
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass

import cv2
import numba
import numpy as np

from shearzone._progress import Progress
from shearzone.errors import FrameError, InputError

from ._params import PivParams
from .polar import RingGrid, ring_spectra

__all__ = [
    "FrameSpectra",
    "RingAccumulator",
    "accumulate_pairs",
    "accumulate_rings",
    "block_plan",
    "lag_schedule",
    "single_threaded",
]

MAX_STORE_BYTES = 3 * 2**30  # frames' spectra kept for long lags
PROBE = 256  # about this many spectrum values are compared first, looking for a repeated frame


@contextmanager
def single_threaded() -> Iterator[None]:
    """OpenCV and numba on one thread each while accumulating (restored afterwards).

    The frame reader decodes in its own thread; OpenCV's and numba's worker threads would only
    fight it and each other (numba's OpenMP workers spin between calls): measured 31 frames/s
    with them, 47 without, and the axis check twice as fast.
    """
    threads, nthreads = cv2.getNumThreads(), numba.get_num_threads()
    cv2.setNumThreads(1)
    numba.set_num_threads(1)
    try:
        yield
    finally:
        cv2.setNumThreads(threads)
        numba.set_num_threads(nthreads)


class FrameSpectra:
    """A grey frame to its ring spectra (:func:`~shearzone.piv.polar.ring_spectra`), thread-safe.

    Given as the ``transform`` of :meth:`~shearzone.piv.frames.FrameSequence.iter_frames`, the
    frame-reading threads unwrap and transform each frame right after decoding it (the
    prefilter, ``cv2.remap`` and pocketfft release the GIL), and :func:`accumulate_rings` (with
    ``spectra=True``) only accumulates. Each thread keeps its own sampling buffer.

    Parameters
    ----------
    grid : RingGrid
    """

    def __init__(self, grid: RingGrid) -> None:
        self.grid = grid
        self._local = threading.local()

    def __call__(self, frame: np.ndarray) -> np.ndarray:
        """The ring spectra of `frame`: complex64, shape ``(grid.n_spec,)``."""
        work = getattr(self._local, "work", None)
        if work is None:
            work = self._local.work = np.empty(self.grid.map_x.shape, dtype=np.float32)
        return ring_spectra(frame, self.grid, work=work)


@numba.njit(cache=True, fastmath=True, nogil=True)
def _mac_multi(
    cross, cross_odd, power, store, slot_a, target, slot_b, row_start, spec_offset, ring_offset, n_k
):  # pragma: no cover - numba
    """For every pair j: cross[target[j]] += sum_rows conj(store[slot_a[j]]) store[slot_b];
    the same over the odd rows of each ring into cross_odd (when it has rows); and power +=
    sum_rows |store[slot_b]|^2 (one pass over the current frame's spectrum).

    Serial: it always runs under :func:`single_threaded`, and compiled with ``parallel=True``
    its cached machine code gave other results than a fresh compile (up to 1.8e-5 relative
    in omega, 2026-12-24), so a rerun after the first one changed the last digits; as fast
    (medians 2.1-3.0 ms a 1000 px frame of 7 pairs, against 2.0-2.4 with parallel=True, six
    alternated processes each)."""
    n_rings = len(n_k)
    n_p = len(slot_a)
    halves = cross_odd.shape[0] > 0
    for i in range(n_rings):
        nk = n_k[i]
        o = ring_offset[i]
        for row in range(row_start[i], row_start[i + 1]):
            s = spec_offset[row]
            odd = halves and (row - row_start[i]) % 2 == 1
            yb = store[slot_b, s : s + nk]
            for k in range(nk):
                y = yb[k]
                power[o + k] += y.real * y.real + y.imag * y.imag
            for j in range(n_p):
                xa = store[slot_a[j], s : s + nk]
                cj = cross[target[j], o : o + nk]
                if odd:
                    cq = cross_odd[target[j], o : o + nk]
                    for k in range(nk):
                        x = xa[k]
                        y = yb[k]
                        c = complex(
                            x.real * y.real + x.imag * y.imag, x.real * y.imag - x.imag * y.real
                        )
                        cj[k] += c
                        cq[k] += c
                else:
                    for k in range(nk):
                        x = xa[k]
                        y = yb[k]
                        cj[k] += complex(
                            x.real * y.real + x.imag * y.imag, x.real * y.imag - x.imag * y.real
                        )


def accumulate_pairs(
    cross: np.ndarray,
    power: np.ndarray,
    store: np.ndarray,
    slot_a: np.ndarray,
    target: np.ndarray,
    slot_b: int,
    grid,
    cross_odd: np.ndarray | None = None,
) -> None:
    """Accumulate several pairs that share their later frame, and that frame's power, at once.

    Parameters
    ----------
    cross : ndarray of complex64 or complex128, shape (n_targets, grid.ring_offset[-1])
        Accumulators; pair j adds to row ``target[j]``.
    power : ndarray of float64, shape (grid.ring_offset[-1],)
        Power accumulator of the later frames.
    store : ndarray of complex64, shape (n_slots, grid.n_spec)
        Row spectra of the frames kept.
    slot_a : ndarray of int
        Store slot of each pair's earlier frame.
    target : ndarray of int
        Accumulator row of each pair.
    slot_b : int
        Store slot of the later (current) frame.
    grid : RingGrid
    cross_odd : ndarray, shape of `cross`, optional
        Accumulators of the odd polar rows of each ring alone (the second of every two rows).
    """
    if cross_odd is None:
        cross_odd = np.zeros((0, cross.shape[1]), dtype=cross.dtype)
    _mac_multi(
        cross,
        cross_odd,
        power,
        store,
        np.asarray(slot_a, dtype=np.int64),
        np.asarray(target, dtype=np.int64),
        int(slot_b),
        grid.row_start,
        grid.spec_offset,
        grid.ring_offset,
        grid.n_k,
    )


def lag_schedule(
    n_frames: int,
    *,
    max_lag: int | None = None,
    pair_step_fraction: float = PivParams.pair_step_fraction,
    n_blocks: int = PivParams.n_blocks,
    min_pairs_per_block: int = PivParams.min_pairs_per_block,
) -> list[tuple[int, int, int]]:
    """The lags tried and their pairs: ``(lag, step, n_pairs)`` for each lag.

    Lags double (1, 2, 4, 8, ...). Pairs of lag L are
    ``(t, t + L)`` for ``t = 0, step, 2 step, ...`` with ``step = max(1, round(L *
    pair_step_fraction))`` (smaller when that would leave too few pairs; defaults: those of
    :class:`~shearzone.piv.PivParams`); a lag is kept only when its pairs fill every block with
    at least `min_pairs_per_block`.
    """
    out = []
    top = n_frames - 1 if max_lag is None else min(n_frames - 1, max_lag)
    cand = [2**e for e in range(40)]
    for lag in cand:
        if lag > top:
            break
        need = n_blocks * min_pairs_per_block
        step = max(
            1, min(round(lag * pair_step_fraction), (n_frames - 1 - lag) // max(need - 1, 1))
        )
        n_pairs = (n_frames - 1 - lag) // step + 1
        if n_pairs >= n_blocks * min_pairs_per_block:
            out.append((lag, step, n_pairs))
    return out


def block_plan(n_frames: int, p: PivParams) -> tuple[int, list[tuple[int, int, int]]]:
    """Number of blocks and lag schedule: ``p.n_blocks`` when the video fills them, else fewer.

    A short video (fewer than ``n_blocks * min_pairs_per_block + 1`` frames) first relaxes the
    pairs per block to one, then lowers the number of blocks (down to 2) until lag 1 fits.
    """
    for mpb in dict.fromkeys((p.min_pairs_per_block, 1)):
        for nb in range(p.n_blocks, 1, -1):
            sched = lag_schedule(
                n_frames,
                max_lag=p.max_lag_frames,
                pair_step_fraction=p.pair_step_fraction,
                n_blocks=nb,
                min_pairs_per_block=mpb,
            )
            if sched and (nb == p.n_blocks or mpb == 1):
                return nb, sched
    return p.n_blocks, []


@dataclass
class RingAccumulator:
    """Ensemble cross-power spectra of every ring, per lag and block of pairs.

    Attributes
    ----------
    grid : RingGrid
    lags : ndarray of int, shape (n_lags,)
        Lags (frames of the sequence).
    cross : ndarray of complex128, shape (n_lags, n_blocks, n_ring_spec)
        Summed ``conj(A) B`` per ring (flat, offsets ``grid.ring_offset``).
    cross_odd : ndarray of complex64, shape of `cross` (empty when not accumulated)
        The same over the odd polar rows of each ring alone (the second of every two): with
        the even rows (``cross - cross_odd``) two measurements of the same grains through
        different pixels.
    n_pairs : ndarray of int, shape (n_lags, n_blocks)
    power : ndarray of float64, shape (n_ring_spec,)
        Mean power spectrum of one frame per ring.
    n_frames : int
    repeats : tuple of int
        Frames (indices) whose ring spectra are exactly those of the frame before them: a
        frame the camera repeated (the cell's image bit for bit the same).
    probe_rings : tuple of int
        Rings whose spectrum is kept for every frame (``probe_rings`` of
        :func:`accumulate_rings`).
    probe_spectra : ndarray of complex64, shape (n_frames, sum of n_k over probe_rings)
        Each frame's angular spectrum of each probe ring, summed over the ring's polar rows
        (flat, ring after ring): any pair's own correlation, for :mod:`~shearzone.piv.timing`.
    """

    grid: RingGrid
    lags: np.ndarray
    cross: np.ndarray
    cross_odd: np.ndarray
    n_pairs: np.ndarray
    power: np.ndarray
    n_frames: int
    repeats: tuple[int, ...] = ()
    probe_rings: tuple[int, ...] = ()
    probe_spectra: np.ndarray | None = None


def accumulate_rings(
    frames: Iterable[np.ndarray],
    grid: RingGrid,
    n_frames: int,
    *,
    params: PivParams | None = None,
    progress: Progress | None = None,
    spectra: bool = False,
    odd_rows: bool = True,
    times: np.ndarray | None = None,
    probe_rings: Sequence[int] = (),
) -> RingAccumulator:
    """Accumulate the ensemble ring cross-spectra of a frame sequence (one pass, lazily).

    Parameters
    ----------
    frames : iterable of ndarray (or of lists of strips from :func:`unwrap_polar`)
        Grey frames in time order (exactly `n_frames` of them); with `spectra`, their ring
        spectra instead (:class:`FrameSpectra`).
    grid : RingGrid
        The polar sampling (:func:`~shearzone.piv.polar.polar_grid`).
    n_frames : int
        Number of frames the iterable yields.
    params : PivParams, optional
    progress : Progress, optional
        Advanced by one per frame.
    spectra : bool
        `frames` yields each frame's ring spectra (complex64, shape ``(grid.n_spec,)``), made
        elsewhere, e.g. in the frame-reading threads.
    odd_rows : bool
        Also accumulate each ring's odd polar rows alone (``cross_odd``, for
        :mod:`~shearzone.piv.halves`); without it ``cross_odd`` is empty.
    times : ndarray of int, shape (n_frames,), optional
        Each frame's time (frames of the sequence: 0, then increasing;
        :attr:`~shearzone.piv.frames.FrameSequence.times`). Lags and pairs are in time: a pair
        whose earlier frame is missing (a gap in the times) is not formed. Default:
        consecutive.
    probe_rings : sequence of int
        Rings whose row-summed spectrum is also kept for every frame (``probe_spectra``): a
        few, for the timing check (:mod:`~shearzone.piv.timing`).

    Returns
    -------
    RingAccumulator
    """
    p = params or PivParams()
    if times is None:
        times = np.arange(n_frames, dtype=np.int64)
    times = np.asarray(times, dtype=np.int64)
    if times.shape != (n_frames,) or times[0] != 0 or np.any(np.diff(times) <= 0):
        raise InputError(
            f"internal: frame times must be {n_frames} increasing integers from 0, got "
            f"{times[:5]}..."
        )
    # the frames' span in time: lags and pairs are planned over it, and formed where both
    # frames of a pair are present
    span = int(times[-1]) + 1
    present = np.zeros(span, dtype=bool)
    present[times] = True
    nb, sched = block_plan(span, p)
    if not sched:
        raise FrameError(
            f"{n_frames} frame(s) are too few: at least 3 (two pairs at lag 1, one for each of "
            "two blocks whose scatter gives the error) are needed"
        )
    nrs = int(grid.ring_offset[-1])
    # accumulated in complex64 (the products are of complex64 spectra; a sum of a few hundred
    # rounds at ~1e-7 of itself, far below the noise of any peak), returned as complex128: the
    # per-frame pass reads and writes half the bytes (measured 3.4 -> 2.3 ms a 2000 px frame)
    cross = np.zeros((len(sched), nb, nrs), dtype=np.complex64)
    cross_odd = np.zeros_like(cross) if odd_rows else np.zeros((0, 0, nrs), dtype=cross.dtype)
    n_pairs = np.zeros((len(sched), nb), dtype=np.int64)
    power = np.zeros(nrs, dtype=np.float64)

    def last_use(t: int) -> int:
        best = -1
        for lag, step, _ in sched:
            if t % step == 0 and t + lag <= span - 1 and present[t + lag]:
                best = max(best, t + lag)
        return best

    # how many frames must be kept at once (simulated; cheap)
    until_all = [last_use(t) if present[t] else -1 for t in range(span)]
    alive = np.zeros(span + 1, dtype=np.int64)
    for t0, u in enumerate(until_all):
        if u > t0:
            alive[t0] += 1
            alive[u] -= 1
    n_slots = int(np.cumsum(alive).max()) + 1
    need = n_slots * grid.n_spec * 8
    if need > MAX_STORE_BYTES:
        raise InputError(
            f"keeping {n_slots} frames' spectra needs {need / 2**30:.1f} GiB; "
            "lower --max-lag-frames or use a coarser --ring-width-mm/--step"
        )
    store = np.empty((n_slots, grid.n_spec), dtype=np.complex64)
    free = list(range(n_slots))
    slot_of: dict[int, int] = {}
    until: dict[int, int] = {}
    flat_cross = cross.reshape(len(sched) * nb, nrs)
    flat_odd = cross_odd.reshape(-1, nrs)
    work = np.empty(grid.map_x.shape, dtype=np.float32)
    repeats: list[int] = []
    probe = max(1, grid.n_spec // PROBE)
    # the probe rings' rows in the spectra (contiguous per ring), and each ring's place in
    # probe_spectra
    probe_rings = tuple(int(r) for r in probe_rings)
    spans = [
        (
            int(grid.spec_offset[grid.row_start[r]]),
            int(grid.row_start[r + 1] - grid.row_start[r]),
            int(grid.n_k[r]),
        )
        for r in probe_rings
    ]
    probe_spectra = np.zeros((n_frames, sum(nk for _, _, nk in spans)), np.complex64)
    i = -1
    for i, frame in enumerate(frames):
        if i >= n_frames:
            raise InputError("internal: more frames than announced")
        t = int(times[i])
        sb = free.pop()
        if spectra:
            if frame.shape != (grid.n_spec,):
                raise InputError(f"internal: spectra of shape {frame.shape}, not {grid.n_spec}")
            store[sb] = frame
        else:
            ring_spectra(frame, grid, out=store[sb], work=work)
        # a repeated frame: its spectra those of the frame before, bit for bit (a probe spread
        # over every ring first, the whole only when the probe matches)
        prev = slot_of.get(int(times[i - 1])) if i > 0 else None
        if prev is not None and np.array_equal(store[sb, ::probe], store[prev, ::probe]):
            if np.array_equal(store[sb], store[prev]):
                repeats.append(i)
        if spans:
            probe_spectra[i] = np.concatenate(
                [store[sb, o : o + nr * nk].reshape(nr, nk).sum(axis=0) for o, nr, nk in spans]
            )
        slots, targets = [], []
        for li, (lag, step, npl) in enumerate(sched):
            tp = t - lag
            if tp >= 0 and tp % step == 0 and present[tp]:
                b = (tp // step) * nb // npl
                slots.append(slot_of[tp])
                targets.append(li * nb + b)
                n_pairs[li, b] += 1
        accumulate_pairs(flat_cross, power, store, slots, targets, sb, grid, cross_odd=flat_odd)
        if until_all[t] > t:
            slot_of[t] = sb
            until[t] = until_all[t]
        else:
            free.append(sb)
        for old in [k for k, v in until.items() if v <= t]:
            free.append(slot_of.pop(old))
            del until[old]
        if progress is not None:
            progress.update()
    if i + 1 != n_frames:
        raise InputError(f"internal: {i + 1} frames read, {n_frames} announced")
    return RingAccumulator(
        grid=grid,
        lags=np.array([s[0] for s in sched], dtype=np.int64),
        cross=cross.astype(np.complex128),
        cross_odd=cross_odd,  # read at one lag per ring only (halves.py): kept complex64
        n_pairs=n_pairs,
        power=power / n_frames,
        n_frames=n_frames,
        repeats=tuple(repeats),
        probe_rings=probe_rings,
        probe_spectra=probe_spectra if spans else None,
    )

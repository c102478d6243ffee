"""Are the frames in time order of a steady flow? Checked before the measurement.

In a time-ordered video of a steady flow the shift of a ring between consecutive frames is the
same for every pair, up to noise. In a shuffled folder it is the ring's motion times a random
frame difference, and the ensemble correlation then averages shifts of every size: rings that
move read a wrong omega, and slow rings read zero with a small error, so no per-ring test can
see it. :func:`check_order` measures, on a few runs of consecutive frames spread over the
video, each ring's shift between consecutive frames, and compares its scatter over the pairs
with the noise of one pair (from two interleaved halves of the ring's polar rows, which see the
same grains through independent pixels). Where the motion is seen, a scatter far above the noise
in most rings means the frames are out of order (or the drive was not steady).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from shearzone.errors import FrameError

from ._params import PivParams
from .correlation import correlation_peak, refine_peak
from .frames import frames_at
from .polar import polar_grid, ring_edges, ring_spectra
from .texture import band_weights

__all__ = ["OrderCheck", "check_order"]


@dataclass(frozen=True)
class OrderCheck:
    """Result of :func:`check_order`.

    Attributes
    ----------
    n_rings : int
        Rings whose consecutive-frame shifts could be compared.
    n_unsteady : int
        Of those, rings whose shifts scatter far beyond their noise.
    pairs : int
        Consecutive pairs used.
    """

    n_rings: int
    n_unsteady: int
    pairs: int


def _pairs(n_frames: int, n_runs: int, run_length: int) -> list[tuple[int, int]]:
    if n_frames <= n_runs * run_length:
        return [(t, t + 1) for t in range(n_frames - 1)]
    starts = np.linspace(0, n_frames - run_length, n_runs).round().astype(int)
    return [(int(s) + j, int(s) + j + 1) for s in starts for j in range(run_length - 1)]


def check_order(
    frames,
    center_px: tuple[float, float],
    mm_per_px: float,
    *,
    cell_radius_mm: float = 100.0,
    prefilter_sigma_px: float = 0.0,
    n_runs: int = 4,
    run_length: int = 5,
    max_scatter_ratio: float = 5.0,
    raise_on_failure: bool = True,
) -> OrderCheck:
    """Check that consecutive frames show the same shift, ring by ring (see module notes).

    Parameters
    ----------
    frames : sequence of ndarray
        Grey frames (random access); a ``times`` attribute
        (:attr:`~shearzone.piv.frames.FrameSequence.times`) gives each frame's time, and pairs
        across a missing frame are left out.
    center_px : (float, float)
        Axis (x, y) (px).
    mm_per_px : float
        Scale (mm/px).
    cell_radius_mm : float
        R (mm); rings up to 0.9 R are used.
    prefilter_sigma_px : float
        Gaussian prefilter before the polar sampling (px), as in the measurement.
    n_runs, run_length : int
        Runs of consecutive frames spread over the video, and frames per run.
    max_scatter_ratio : float
        A ring is unsteady when the scatter of its shifts over the pairs exceeds this many
        times the noise of one pair (and 0.1 px).
    raise_on_failure : bool
        Raise FrameError when most rings that could be compared are unsteady.

    Returns
    -------
    OrderCheck

    Raises
    ------
    FrameError
        The frames are not in time order of a steady flow (one line, with what to do).
    """
    n = len(frames)
    pairs = _pairs(n, n_runs, run_length)
    times = getattr(frames, "times", None)
    if times is not None:  # consecutive in time: a pair across a missing frame is left out
        pairs = [(a, b) for a, b in pairs if times[b] - times[a] == 1]
    if len(pairs) < 6:
        return OrderCheck(0, 0, len(pairs))
    edges = ring_edges(0.9 * cell_radius_mm, 3.0)
    edges = edges[edges >= 3.0]
    first = np.asarray(frames[0])
    grid = polar_grid(
        center_px,
        mm_per_px,
        edges,
        first.shape[:2],
        row_spacing_px=2.0,
        prefilter_sigma_px=prefilter_sigma_px,
    )
    need = sorted({t for pr in pairs for t in pr})
    spec = {t: ring_spectra(f, grid) for t, f in zip(need, frames_at(frames, need), strict=True)}
    p = PivParams()
    n_rings = n_unsteady = 0
    r_px = grid.centers_mm / mm_per_px
    for i in range(grid.n_rings):
        nk = int(grid.n_k[i])
        w = band_weights(nk, float(grid.centers_mm[i]), mm_per_px, p)
        rows = range(int(grid.row_start[i]), int(grid.row_start[i + 1]))
        if not grid.inside[i] or w.sum() < p.min_band_modes or len(rows) < 2:
            continue
        o0 = int(grid.spec_offset[rows[0]])
        # the ring's rows (contiguous in the spectra) of every frame used, and their band power
        ring = {
            t: sp[o0 : o0 + len(rows) * nk].reshape(len(rows), nk).astype(complex)
            for t, sp in spec.items()
        }
        pw_rows = {t: (np.abs(x) ** 2) @ w for t, x in ring.items()}
        # grains, not the camera's pattern or noise (as texture.ring_texture): contrast floor
        pw_ring = np.sum(np.abs(ring[pairs[0][0]]) ** 2, axis=0)
        if not pw_ring[0] > 0 or math.sqrt(2 * np.dot(w, pw_ring) / pw_ring[0]) < p.min_contrast:
            continue
        shifts, noise = [], []
        for a, b in pairs:
            # two interleaved halves of the rows: the same grains through independent pixels
            prod = np.conj(ring[a]) * ring[b]
            pw = np.sqrt(pw_rows[a] * pw_rows[b])
            halves = [(prod[par::2].sum(axis=0), float(pw[par::2].sum())) for par in (0, 1)]
            total = halves[0][0] + halves[1][0]
            pk = correlation_peak(total, w, halves[0][1] + halves[1][1])
            if not (pk.converged and not pk.at_edge and pk.strength >= 0.5):
                continue
            dphi = 2 * np.pi / max(64, 8 * nk)
            h = [refine_peak(c, w, pk.shift_rad, dphi) for c, _ in halves]
            if not all(ok for _, ok in h):
                continue
            shifts.append(pk.shift_rad * r_px[i])
            noise.append((h[0][0] - h[1][0]) * r_px[i])
        if len(shifts) < max(6, len(pairs) // 2):
            continue
        n_rings += 1
        scatter = float(np.std(shifts, ddof=1))
        sigma = 0.5 * float(np.sqrt(np.mean(np.square(noise))))  # one pair, both halves
        if scatter > max(max_scatter_ratio * sigma, 0.1):
            n_unsteady += 1
    out = OrderCheck(n_rings, n_unsteady, len(pairs))
    if raise_on_failure and n_rings >= 3 and n_unsteady > n_rings / 2:
        # where the frames' times were not read (numbers that skip too much, a video's
        # irregular clock), that is the likelier cause: said with the refusal
        notes = [getattr(frames, a, "") for a in ("numbering_note", "clock_note")]
        why = "".join(f"; note: {n}" for n in notes if n)
        raise FrameError(
            f"the frames are not in time order of a steady flow: in {n_unsteady} of {n_rings} "
            f"rings the shift between consecutive frames changes from pair to pair far beyond "
            f"its noise (shuffled or misnamed frames, or a drive that was not steady); check the "
            f"frame names and order, or select a steady part with --start/--stop{why}"
        )
    return out

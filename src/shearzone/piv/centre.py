"""Check the axis against the flow, and refine it.

If the polar grid is centred at c' = c + e instead of the true axis c, a ring of radius r turning
by phi between two frames shows, at angle theta, the shift

    delta(theta) = phi + (phi / r + dphi/dr) (e_x cos theta + e_y sin theta)

(first order in |e|/r): an off-centre axis is a first angular harmonic of the shift around each
ring. :func:`check_center` measures that harmonic on a few frame pairs: each ring's strip of the
later frame is shifted back by the ring's mean shift (exactly, in Fourier space), and the
remaining shift is fitted, by linear least squares on the intensity differences (a gradient
method, exact to first order for small residual shifts), as ``a + b cos theta + c sin theta``.
Rings where the shift is large enough to see and ``dphi/dr`` small against ``phi / r`` (the rigid
inner region) each give ``e = (b, c) / (phi / r + dphi/dr)``; their weighted mean and its
scatter give the offset and its error.

Limitation, measured on synthetic footage: grains lit from one side carry highlights that stay
towards the lamp while the grains move, so the texture of each grain is displaced slightly off
its centre; that alone makes a first harmonic equivalent to an axis offset of a fraction of a
pixel (0.17-0.25 px on 400 px frames of ``shearzone.data_synthetic``), about as much as the
wall's centre is off (0.05-0.3 px, from the same lamp's shading of the beads against the wall;
its stated error is :func:`~shearzone.piv.calibration.wall_center_error`). The flow therefore
only corrects gross errors: the axis
is moved when the flow's offset exceeds `min_offset_px` (default 1.5 px) and is well measured;
smaller offsets are reported in the output (``center_check_offset_px_*``) and not applied.
``run_piv`` asks more of a found axis: three standard errors of the difference of the wall's
centre and the flow's axis, whose systematic it takes as 0.1 grain a component (on the
independent renderer the flow sat 0.14-0.17 grain off with grains of 12-19 px, and moved
six found axes 1.9-3.4 px off, 2026-12-24).
Measured: an axis 3 px off is brought back to within 0.13 px (``tests/test_piv_centre.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.fft

from ._params import PivParams
from .accumulate import accumulate_rings, single_threaded
from .frames import consecutive_run, frames_at
from .polar import polar_grid, ring_edges, unwrap_polar
from .rings import measure_rings

__all__ = ["CenterCheck", "check_center"]


@dataclass(frozen=True)
class CenterCheck:
    """Result of :func:`check_center`.

    Attributes
    ----------
    center_px : (float, float)
        The refined axis (x, y) (px) when `refined`, else the input axis.
    offset_px : (float, float)
        Measured offset of the input axis from the flow's axis (px), NaN if not measurable.
    err_px : float
        Standard error of each offset component (px).
    n_rings : int
        Rings that took part.
    significant : bool
        The offset exceeds three times its error and `min_offset_px`.
    refined : bool
        The axis was moved.
    """

    center_px: tuple[float, float]
    offset_px: tuple[float, float]
    err_px: float
    n_rings: int
    significant: bool
    refined: bool


def _offset_once(frames, center, mm_per_px, *, fps, cell_radius_mm, n_check, ring_mm):
    # the first run of frames consecutive in time (a numbered folder can have frames missing)
    times = getattr(frames, "times", None)
    i0, n = (0, min(len(frames), n_check)) if times is None else consecutive_run(times, n_check)
    if n < 3:
        return None
    sub = frames_at(frames, range(i0, i0 + n))
    r_max = 0.8 * cell_radius_mm
    edges = ring_edges(r_max, ring_mm)
    edges = edges[edges >= 2.0]
    shape = sub[0].shape
    grid = polar_grid(center, mm_per_px, edges, shape)
    # an off-centre axis makes the lags of a ring disagree: that is what is measured here, so
    # the rings are not asked to agree (aliases are still dropped)
    p = PivParams(
        ring_width_mm=ring_mm,
        n_blocks=4,
        min_pairs_per_block=1,
        pair_step_fraction=1 / 64,
        max_lag_disagreement=1e6,
    )
    strips = [unwrap_polar(f, grid) for f in sub]  # each frame sampled once, for both uses
    with single_threaded():
        acc = accumulate_rings(iter(strips), grid, n, params=p, odd_rows=False)
    res = measure_rings(acc, dt_s=1.0, params=p)
    r_px = grid.centers_mm / mm_per_px
    # one lag for all: the longest one that most valid rings chose
    lags = res.lag[res.valid == 1]
    if lags.size < 3:
        return None
    lag = int(np.max(lags))
    phi = res.omega_img * lag  # rad per `lag` frames
    dphi = np.gradient(phi, r_px)
    est, wts = [], []
    for i in range(grid.n_rings):
        if not (res.valid[i] and grid.inside[i] and np.isfinite(phi[i])):
            continue
        gain = phi[i] / r_px[i] + dphi[i]
        # dphi is NaN next to a ring that is not valid: a comparison with NaN is False, so it
        # must be tested as such, or one NaN estimate makes the whole offset and its error NaN
        if not np.isfinite(dphi[i]):
            continue
        if abs(phi[i] * r_px[i]) < 0.5 or abs(dphi[i]) > 0.3 * abs(phi[i] / r_px[i]):
            continue
        nt = int(grid.n_theta[i])
        k = np.arange(nt // 2 + 1)
        theta = 2 * np.pi * np.arange(nt) / nt
        klo = max(1, int(np.ceil(2 * np.pi * grid.centers_mm[i] / 12.0)))
        khi = int(2 * np.pi * r_px[i] / 5.0)
        band = (k >= klo) & (k <= khi)
        # every frame's strip transformed once; pairs (t, t + lag) for all t at once
        f = scipy.fft.rfft(np.stack([st[i] for st in strips]).astype(float), axis=-1) * band
        fa = f[: n - lag]
        fb = f[lag:] * np.exp(1j * k * phi[i])
        a2 = scipy.fft.irfft(fa, n=nt, axis=-1)
        b2 = scipy.fft.irfft(fb, n=nt, axis=-1)
        da = scipy.fft.irfft(1j * k * (fa + fb) / 2, n=nt, axis=-1)  # d/dtheta
        # b2(theta) = a2(theta - delta) ~ a2 - delta * da  ->  (a2 - b2) = delta * da
        diff = a2 - b2
        cols = [da, da * np.cos(theta), da * np.sin(theta)]
        atb = np.array([np.sum(c * diff) for c in cols])
        ata = np.array([[np.sum(cu * cv) for cv in cols] for cu in cols])
        try:
            sol = np.linalg.solve(ata, atb)
            cov = np.linalg.inv(ata)
        except np.linalg.LinAlgError:
            continue
        e = sol[1:] / gain
        est.append(e)
        # crude weight: gain^2 times the information of the fit
        wts.append(gain * gain / max(cov[1, 1] + cov[2, 2], 1e-30))
    if len(est) < 3:
        return None
    est_a = np.array(est)
    w = np.array(wts)
    w /= w.sum()
    mean = (w[:, None] * est_a).sum(axis=0)
    var = (w[:, None] * (est_a - mean) ** 2).sum(axis=0) / max(len(est) - 1, 1)
    neff = 1.0 / np.sum(w * w)
    err = float(np.sqrt(var.mean() * len(est) / neff))
    return (float(mean[0]), float(mean[1])), err, len(est)


def check_center(
    frames,
    center_px: tuple[float, float],
    mm_per_px: float,
    *,
    fps: float,
    cell_radius_mm: float = 100.0,
    n_check: int = 24,
    ring_width_mm: float = 2.0,
    max_iter: int = 3,
    refine: bool = True,
    min_offset_px: float = 1.5,
) -> CenterCheck:
    """Measure how far `center_px` is from the axis of the flow, and refine it.

    Parameters
    ----------
    frames : sequence of ndarray
        Grey frames; the first `n_check` are used (the first `n_check` consecutive in time,
        when a ``times`` attribute says some are missing: the longest run if none is so long).
    center_px : (float, float)
        Axis to check (x, y) (px).
    mm_per_px : float
        Scale (mm/px).
    fps : float
        Frames per second (only for the record; the check works in frames).
    cell_radius_mm : float
        R (mm); rings up to 0.8 R are used.
    n_check : int
        Frames used.
    ring_width_mm : float
        Ring width of the check (mm).
    max_iter : int
        Refinement passes (each re-unwraps about the corrected axis).
    refine : bool
        Move the axis when the offset is significant and well measured.
    min_offset_px : float
        Smallest offset acted upon (px); see the limitation in the module notes.

    Returns
    -------
    CenterCheck
    """
    cx, cy = float(center_px[0]), float(center_px[1])
    total = np.zeros(2)
    first = None
    err = np.nan
    nr = 0
    total_moved = 0
    for _ in range(max_iter if refine else 1):
        out = _offset_once(
            frames,
            (cx, cy),
            mm_per_px,
            fps=fps,
            cell_radius_mm=cell_radius_mm,
            n_check=n_check,
            ring_mm=ring_width_mm,
        )
        if out is None or not np.isfinite(out[1]):
            break
        (ex, ey), err, nr = out
        if first is None:
            first = (ex, ey, err)
        sig = np.hypot(ex, ey) > max(3 * err, min_offset_px if total_moved == 0 else 0.2)
        if not (refine and sig and err < 0.25):
            break
        cx, cy = cx - ex, cy - ey
        total += (ex, ey)
        total_moved += 1
        if np.hypot(ex, ey) < 0.05:
            break
    if first is None:
        return CenterCheck(
            (float(center_px[0]), float(center_px[1])), (np.nan, np.nan), np.nan, 0, False, False
        )
    refined = bool(np.any(total != 0))
    offset = (float(total[0]), float(total[1])) if refined else (first[0], first[1])
    significant = bool(np.hypot(*offset) > max(3 * first[2], min_offset_px))
    return CenterCheck((cx, cy), offset, float(err), nr, significant, refined)

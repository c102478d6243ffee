"""Peer benchmark: OpenPIV against :func:`shearzone.piv.run_piv` on the same footage, same run.

OpenPIV (GPL-3.0, the ``peers`` extra) is only *called* here, never copied. Each case is one
synthetic frame folder from :mod:`shearzone.data_synthetic` (rough bottom, smooth bottom); on it

- ours: :func:`~shearzone.piv.run_piv` with its defaults (and one knob, ``ring_width_mm``),
  timed as the median of repeats;
- OpenPIV: single-pass FFT window correlation (``openpiv.pyprocess.extended_search_area_piv``)
  and multi-pass window deformation (the passes of ``openpiv.windef.simple_multipass``), at
  settings from fast to best, on a few frame pairs at each lag (chosen so the true motion at R_s
  is about each of ``TARGET_PX_AT_RS`` px, inside the 1-10 px of ``spec/piv.md``), timed as the
  median time of a pair. Each vector's tangential component about the axis over r gives omega;
  vectors are binned in the rings (``r_bounds``) of our ``piv.nc`` and averaged over all pairs;
  omega0 is the least-squares rigid rotation of the vectors within 5 mm
  (``sum(r x d) / sum(r^2)``); the plain mean of omega over those vectors, which divides by the
  small r of the vectors next to the axis, is reported beside it (``omega0_mean_rel_error``).

Accuracy for both, from ``truth.nc``: RMS of omega/Omega minus the ring-averaged truth over
rings with centres in 5..95 mm that are valid (ours: ``valid == 1``; OpenPIV: at least one
finite vector in the ring), also over the profile's amplitude A (``rms_over_A``: the smooth
bottom turns at only 0.03 Omega), the fraction of those rings that are valid, and the relative
error of omega0. Rows carry ``method, seconds, rms_error, valid_fraction, omega0_rel_error, case``
and a few more; one speed/accuracy chart per case goes to
``bench/results/tradeoff_piv_peer_<case>.png``. Both run on this machine's cores as they come
(ours reads frames in a thread; OpenPIV is one process).

Coordinates: OpenPIV puts a window's centre at ``first pixel + window/2`` (pixel-edge
convention; :func:`openpiv.pyprocess.get_rect_coordinates` with ``center_on_field=False``, which
is how its windows are cut), ours (and the synthesizer's) at pixel centres, so a single-pass
vector sits at ``x - 0.5``. Window deformation (``windef``) interpolates its predictor treating
those same ``x`` as pixel-centre positions, and adds it, sampled at ``x``, to a residual measured
over the window centred at ``x - 0.5``: to first order its vectors sit at ``x`` (measured on a
rigid rotation, the zero-velocity point of an affine fit lies within 0.3 px of the axis with these
positions, for every setting below). OpenPIV's raw ``v`` is along the image rows (downwards),
and is kept so (``windef.simple_multipass`` would turn it to the "physical" frame with
``tools.transform_coordinates``: rows of y reversed, ``v`` negated).
:func:`omega_from_vectors` and :func:`openpiv_field` are checked on rigid rotation in
``tests/test_bench_peer.py``.
"""

from __future__ import annotations

import contextlib
import io
import statistics
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

sys.path.insert(0, str(Path(__file__).parent))

from _timing import RESULTS, markdown, save
from bench_piv import _ring_truth

from shearzone.compare.figures import plot_speed_accuracy, save_figure
from shearzone.data_synthetic import Camera, ErfProfile, synthesize
from shearzone.experiment import read_experiment
from shearzone.piv import FrameSequence, run_piv

ROUGH = ErfProfile(R_s_mm=60.0, delta_mm=8.0)
SMOOTH = ErfProfile(R_s_mm=60.0, delta_mm=8.0, amplitude=0.03)
TARGET_PX_AT_RS = (3.0, 8.0)  # true displacements at R_s of OpenPIV's pairs (px), 1-10 as piv.md
OMEGA0_RADIUS_MM = 5.0


@dataclass(frozen=True)
class PeerSetting:
    """An OpenPIV setting: one pass (``extended_search_area_piv``) or window deformation."""

    name: str
    windows: tuple[int, ...]
    overlaps: tuple[int, ...]


SETTINGS = [
    PeerSetting("openpiv 1-pass 64px 50%", (64,), (32,)),
    PeerSetting("openpiv 1-pass 32px 50%", (32,), (16,)),
    PeerSetting("openpiv 1-pass 32px 75%", (32,), (24,)),
    PeerSetting("openpiv windef 64-32 50%", (64, 32), (32, 16)),
    PeerSetting("openpiv windef 64-32-16 50%", (64, 32, 16), (32, 16, 8)),
    PeerSetting("openpiv windef 64-32-16 75%", (64, 32, 16), (48, 24, 12)),
]


def openpiv_field(
    a: np.ndarray, b: np.ndarray, setting: PeerSetting
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """OpenPIV displacement field of the pair (a, b) in *image* coordinates.

    Returns
    -------
    x, y : arrays
        Window centres in pixel-centre coordinates (x = column, y = row, pixel (0, 0) at 0, 0).
    u, v : arrays
        Displacement from a to b (px) along x (columns) and y (rows, downwards); NaN where
        OpenPIV found no peak.
    """
    from openpiv import filters, pyprocess, validation, windef

    with contextlib.redirect_stdout(io.StringIO()):  # OpenPIV prints per call
        if len(setting.windows) == 1:
            ws, ov = setting.windows[0], setting.overlaps[0]
            u, v, _ = pyprocess.extended_search_area_piv(
                a, b, window_size=ws, overlap=ov, search_area_size=ws, sig2noise_method=None
            )
            x, y = pyprocess.get_rect_coordinates(a.shape, ws, ov, center_on_field=False)
            return x - 0.5, y - 0.5, u, v  # window centre in pixel-centre coordinates
        s = windef.PIVSettings(
            windowsizes=setting.windows,
            overlap=setting.overlaps,
            num_iterations=len(setting.windows),  # not derived from windowsizes
        )
        # The passes of windef.simple_multipass, called one by one so that the NaNs its outlier
        # replacement can leave (clusters in the dark, textureless corners) are masked between
        # passes: unmasked, one NaN spreads through the spline of the deformation field to every
        # window ("Something happened in the validation"; 1 of 4 rough pairs at 1000 px).
        x, y, u, v, s2n = windef.first_pass(a, b, s)
        flags = validation.typical_validation(np.ma.array(u), np.ma.array(v), s2n, s)
        u, v = filters.replace_outliers(np.ma.array(u), np.ma.array(v), flags)
        for i in range(1, s.num_iterations):
            u, v = np.ma.fix_invalid(u), np.ma.fix_invalid(v)
            x, y, u, v, _, _ = windef.multipass_img_deform(a, b, i, x, y, u, v, s)
    # image axes (no tools.transform_coordinates); vectors sit at x, y themselves (docstring)
    return x, y, np.ma.filled(u, np.nan), np.ma.filled(v, np.nan)


def omega_from_vectors(
    x: np.ndarray,
    y: np.ndarray,
    u: np.ndarray,
    v: np.ndarray,
    *,
    center_px: tuple[float, float],
    mm_per_px: float,
    dt_s: float,
    omega_drive: float,
    rotation_sense: str = "ccw",
) -> tuple[np.ndarray, np.ndarray]:
    """Per-vector radius (mm) and omega/Omega from a displacement field in image coordinates.

    omega is the tangential displacement about the axis over r, per `dt_s`; positive in the
    drive's sense on screen (`rotation_sense` "ccw" or "cw", frames shown first row on top, so
    counter-clockwise on screen is a *decreasing* image angle atan2(y, x)).
    """
    dx = np.ravel(x) - center_px[0]
    dy = np.ravel(y) - center_px[1]
    r2 = dx * dx + dy * dy
    with np.errstate(divide="ignore", invalid="ignore"):
        dtheta = (dx * np.ravel(v) - dy * np.ravel(u)) / r2  # image angle, rad
    sign = -1.0 if rotation_sense == "ccw" else 1.0
    return np.sqrt(r2) * mm_per_px, sign * dtheta / dt_s / abs(omega_drive)


def ring_average(
    r_mm: np.ndarray, w: np.ndarray, r_bounds: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Mean of finite `w` per ring [a, b) of `r_bounds` (n x 2, mm) and the count used."""
    ok = np.isfinite(w)
    r, w = r_mm[ok], w[ok]
    edges = np.append(r_bounds[:, 0], r_bounds[-1, 1])
    idx = np.searchsorted(edges, r, side="right") - 1
    inside = (idx >= 0) & (idx < len(r_bounds))
    n = np.bincount(idx[inside], minlength=len(r_bounds)).astype(float)
    s = np.bincount(idx[inside], weights=w[inside], minlength=len(r_bounds))
    with np.errstate(divide="ignore", invalid="ignore"):
        return s / n, n


def rigid_fit_omega(
    x: np.ndarray,
    y: np.ndarray,
    u: np.ndarray,
    v: np.ndarray,
    *,
    center_px: tuple[float, float],
    mm_per_px: float,
    dt_s: float,
    omega_drive: float,
    rotation_sense: str = "ccw",
    radius_mm: float = OMEGA0_RADIUS_MM,
) -> float:
    """omega0/Omega: least-squares rigid rotation of the finite vectors within `radius_mm`."""
    dx = np.ravel(x) - center_px[0]
    dy = np.ravel(y) - center_px[1]
    cross = dx * np.ravel(v) - dy * np.ravel(u)
    m = np.isfinite(cross) & (np.hypot(dx, dy) * mm_per_px < radius_mm)
    if not m.any():
        return float("nan")
    sign = -1.0 if rotation_sense == "ccw" else 1.0
    r2 = dx[m] ** 2 + dy[m] ** 2
    return float(sign * cross[m].sum() / r2.sum() / dt_s / abs(omega_drive))


@dataclass(frozen=True)
class Footage:
    """What OpenPIV is given about a frame folder: its calibration and drive."""

    folder: Path
    center_px: tuple[float, float]
    mm_per_px: float
    fps: float
    omega_drive: float
    rotation_sense: str


def footage(folder: Path) -> Footage:
    truth = xr.open_dataset(folder / "truth.nc")
    exp = read_experiment(folder / "experiment.toml")
    return Footage(
        folder,
        (float(truth.center_px_x), float(truth.center_px_y)),
        float(truth.mm_per_px),
        float(exp.fps),
        float(exp.omega_drive),
        str(truth.attrs["rotation_sense_on_screen"]),
    )


def choose_lag(truth: xr.Dataset, n_frames: int, n_pairs: int, target_px: float) -> int:
    """Lag (frames) giving about `target_px` of true motion at R_s (at most 2/3 of the frames)."""
    r_s = float(truth.R_s_mm)
    w_rs = float(truth.omega_norm.interp(r=r_s))
    px_per_frame = abs(float(truth.attrs["omega_drive"])) * w_rs * r_s / float(truth.mm_per_px)
    px_per_frame /= float(truth.attrs["fps"])
    lag = max(1, round(target_px / px_per_frame))
    return int(min(lag, n_frames - n_pairs, (2 * (n_frames - 1)) // 3))


def openpiv_profile(
    f: Footage, setting: PeerSetting, pairs: Sequence[tuple[int, int]], r_bounds: np.ndarray
) -> dict[str, Any]:
    """Ring omega/Omega and omega0/Omega of OpenPIV over `pairs`, and its time.

    ``seconds`` is the number of pairs times the median time of one pair (reading its two
    frames included): a median over the pairs stands in for repeats, which the slow settings
    cannot afford. ``omega0_mean_norm`` is the plain mean of omega over the vectors within 5 mm,
    for comparison with the rigid fit ``omega0_norm``.
    """
    frames = FrameSequence(f.folder)
    rs, ws, fit, plain, times = [], [], [], [], []
    for i, j in pairs:
        t0 = time.perf_counter()
        x, y, u, v = openpiv_field(frames[i], frames[j], setting)
        times.append(time.perf_counter() - t0)
        kw = dict(
            center_px=f.center_px,
            mm_per_px=f.mm_per_px,
            dt_s=(j - i) / f.fps,
            omega_drive=f.omega_drive,
            rotation_sense=f.rotation_sense,
        )
        r, w = omega_from_vectors(x, y, u, v, **kw)
        rs.append(r)
        ws.append(w)
        fit.append(rigid_fit_omega(x, y, u, v, **kw))
        inner = (r < OMEGA0_RADIUS_MM) & np.isfinite(w)
        plain.append(float(w[inner].mean()) if inner.any() else np.nan)
    omega, _count = ring_average(np.concatenate(rs), np.concatenate(ws), r_bounds)
    return {
        "seconds": len(pairs) * statistics.median(times),
        "omega_norm": omega,
        "omega0_norm": float(np.mean(fit)),
        "omega0_mean_norm": float(np.mean(plain)),
    }


def _row(
    case,
    method,
    seconds,
    processed,
    unit,
    omega,
    valid,
    truth_rings,
    r,
    omega0,
    t0,
    amplitude,
    omega0_mean=np.nan,
) -> dict[str, Any]:
    sel = (r >= 5) & (r <= 95)
    ok = valid & np.isfinite(omega)
    err = omega - truth_rings
    rms = float(np.sqrt(np.mean(err[sel & ok] ** 2))) if (sel & ok).any() else np.nan
    return {
        "case": case,
        "method": method,
        "seconds": seconds,
        "processed": f"{processed} {unit}",
        "per_second": processed / seconds,
        "rms_error": rms,
        "rms_over_A": rms / amplitude,
        "valid_fraction": float(ok[sel].mean()),
        "omega0_rel_error": (omega0 - t0) / t0,
        "omega0_mean_rel_error": (omega0_mean - t0) / t0,
    }


def run_case(
    case: str,
    folder: Path,
    n_frames: int,
    *,
    n_pairs: int,
    repeats: int,
    targets_px: Sequence[float] = TARGET_PX_AT_RS,
) -> list[dict[str, Any]]:
    truth = xr.open_dataset(folder / "truth.nc")
    t0 = float(truth.omega0_norm)
    amplitude = float(truth.attrs["profile_amplitude"])
    rows = []
    ours_ds = None
    run_piv(folder, progress=False)  # warm-up: numba compilation is not what is timed
    for label, kw in [
        ("ours run_piv (default)", {}),
        ("ours ring_width 2 mm", {"ring_width_mm": 2}),
    ]:
        times = []
        for _ in range(repeats):
            t = time.perf_counter()
            ds = run_piv(folder, progress=False, **kw)
            times.append(time.perf_counter() - t)
        ours_ds = ours_ds if ours_ds is not None else ds
        sec = statistics.median(times)
        rows.append(
            _row(
                case,
                label,
                sec,
                n_frames,
                "frames",
                ds.omega_norm.values,
                ds.valid.values == 1,
                _ring_truth(ds, truth),
                ds.r.values,
                float(ds.omega0_norm),
                t0,
                amplitude,
            )
        )
        print(rows[-1], file=sys.stderr, flush=True)
    assert ours_ds is not None
    r_bounds = ours_ds.r_bounds.values
    f = footage(folder)
    frames = FrameSequence(folder)
    openpiv_field(frames[0], frames[1], SETTINGS[-1])  # warm-up, as for ours
    truth_rings = _ring_truth(ours_ds, truth)
    lags = sorted({choose_lag(truth, n_frames, n_pairs, t) for t in targets_px})
    for lag in lags:
        starts = np.unique(np.linspace(0, n_frames - 1 - lag, n_pairs).round().astype(int))
        pairs = [(int(s), int(s) + lag) for s in starts]
        for setting in SETTINGS:
            res = openpiv_profile(f, setting, pairs, r_bounds)
            omega = res["omega_norm"]
            rows.append(
                _row(
                    case,
                    f"{setting.name} lag {lag}",
                    res["seconds"],
                    len(pairs),
                    "pairs",
                    omega,
                    np.isfinite(omega),
                    truth_rings,
                    ours_ds.r.values,
                    res["omega0_norm"],
                    t0,
                    amplitude,
                    res["omega0_mean_norm"],
                )
            )
            print(rows[-1], file=sys.stderr, flush=True)
    return rows


def _cases(quick: bool) -> list[tuple[str, ErfProfile, int]]:
    return [
        ("rough", ROUGH, 30 if quick else 60),
        ("smooth", SMOOTH, 120 if quick else 400),
    ]


def main(quick: bool) -> str:
    """Run ours and OpenPIV on each case; save rows and one chart per case; return the table."""
    try:
        import openpiv  # noqa: F401
    except ImportError:
        return "skipped: OpenPIV is not installed (pip install -e '.[peers]')"
    size = (500, 500) if quick else (1000, 1000)
    rows: list[dict[str, Any]] = []
    RESULTS.mkdir(exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="bench_piv_peer_") as tmp:
        for i, (case, profile, n) in enumerate(_cases(quick)):
            folder = Path(tmp) / case
            synthesize(
                folder,
                profile,
                n_frames=n,
                camera=Camera(size_px=size),
                seed=200 + i,
                progress=False,
            )
            case_rows = run_case(
                case,
                folder,
                n,
                n_pairs=2 if quick else 4,
                repeats=2 if quick else 3,
                targets_px=TARGET_PX_AT_RS[:1] if quick else TARGET_PX_AT_RS,
            )
            fig = plot_speed_accuracy(
                case_rows,
                speed_key="seconds",
                error_key="rms_error",
                title=f"{case}: {n} frames {size[0]}x{size[1]} px",
            )
            save_figure(fig, RESULTS / f"tradeoff_piv_peer_{case}.png")
            rows += case_rows
    save("piv_peer", rows)
    return markdown(rows)


if __name__ == "__main__":
    print(main(quick="--quick" in sys.argv))

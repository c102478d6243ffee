"""Peer benchmark: OpenPIV and trackpy against :func:`shearzone.piv.run_piv` on the same footage.

The peers (the ``peers`` extra: OpenPIV GPL-3.0, trackpy BSD-3-Clause) are only *called*, never
copied, through the adapters in ``tests/peer_methods.py`` (checked there on rigid rotation); a
peer that is not installed is skipped. Each case is one synthetic frame folder from
:mod:`shearzone.data_synthetic` (rough bottom, smooth bottom); on it

- ours: :func:`~shearzone.piv.run_piv` with its defaults, with ``ring_width_mm = 2``, on the
  first quarter of the frames, and on every 4th / 16th frame (its speed knobs: the last two are
  what trackpy's stride does), timed as the median of repeats;
- OpenPIV: single-pass FFT window correlation and multi-pass window deformation, at settings from
  fast to best, on a few frame pairs at each lag (chosen so the true motion at R_s is about each
  of ``TARGET_PX_AT_RS`` px, inside the 1-10 px of ``docs/piv.md``), timed as the median time of
  a pair times the pairs; vectors binned in the rings of our ``piv.nc``, omega0 the rigid
  rotation of the vectors within 5 mm (``omega0_mean_rel_error``: the plain mean instead);
- trackpy: locate, link, each bead's angular velocity about the known axis, ring means, on
  ``TRACK_FRAMES`` frames spread over the footage (stride: at most a quarter grain of true motion
  per step, so linking stays unambiguous), timed once (reading included; one run takes 8-30 s).

Accuracy for all, from ``truth.nc``: RMS of omega/Omega minus the ring-averaged truth over
rings with centres in 5..95 mm that are valid (ours: ``valid == 1``; peers: a finite value),
also over the profile's amplitude A (``rms_over_A``), the fraction of those rings that are valid,
and the relative error of omega0. One speed/accuracy chart per case goes to
``bench/results/tradeoff_piv_peer_<case>.png``; :func:`verdict` says, for every peer setting,
whether a run of ours was at most as slow and at most as wrong (``piv_peer_verdict.json``).
"""

from __future__ import annotations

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
# the peer adapters live with the tests that check them (tests never import bench)
sys.path.insert(0, str(Path(__file__).parents[1] / "tests"))

from _timing import RESULTS, markdown, save
from bench_piv import _ring_truth
from peer_methods import (
    SETTINGS,
    PeerSetting,
    omega_from_vectors,
    openpiv_field,
    rigid_fit_omega,
    ring_average,
    trackpy_profile,
)

from shearzone.compare.figures import plot_speed_accuracy, save_figure
from shearzone.data_synthetic import Camera, ErfProfile, synthesize
from shearzone.experiment import read_experiment
from shearzone.piv import FrameSequence, run_piv

ROUGH = ErfProfile(R_s_mm=60.0, delta_mm=8.0)
SMOOTH = ErfProfile(R_s_mm=60.0, delta_mm=8.0, amplitude=0.03)
TARGET_PX_AT_RS = (3.0, 8.0)  # true motion at R_s of OpenPIV's pairs (px): 1-10, docs/piv.md
OMEGA0_RADIUS_MM = 5.0
TRACK_FRAMES = (5, 10, 20)  # frames trackpy tracks (about 1.6 s each at 1000 x 1000 px here)


@dataclass(frozen=True)
class Footage:
    """What OpenPIV is given about a frame folder: its calibration and drive."""

    folder: Path
    center_px: tuple[float, float]
    mm_per_px: float
    fps: float
    omega_drive: float
    rotation_sense: str
    grain_diameter_mm: float = 2.0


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
        float(exp.grain_diameter_mm),
    )


def have(module: str) -> bool:
    """Whether an optional peer is installed."""
    try:
        __import__(module)
    except ImportError:
        return False
    return True


def stride_for_motion(px_per_frame: float, grain_px: float, n_frames: int, k: int) -> int:
    """Camera frames between the `k` tracked frames: spread over the footage, but never more
    than a quarter grain of true motion per step anywhere (linking stays unambiguous), for the
    fastest true motion `px_per_frame` (px a frame) and grains of `grain_px`."""
    safe = max(1, int(0.25 * grain_px / px_per_frame)) if px_per_frame > 0 else n_frames
    spread = max(1, (n_frames - 1) // max(1, k - 1))
    return int(min(safe, spread))


def track_stride(truth: xr.Dataset, n_frames: int, k: int) -> int:
    """:func:`stride_for_motion` of a ``truth.nc``."""
    r = truth.r.values
    px = abs(float(truth.attrs["omega_drive"])) * np.abs(truth.omega_norm.values) * r
    px_per_frame = float(px.max()) / float(truth.mm_per_px) / float(truth.attrs["fps"])
    grain_px = float(truth.attrs.get("grain_diameter_mm", 2.0)) / float(truth.mm_per_px)
    return stride_for_motion(px_per_frame, grain_px, n_frames, k)


def trackpy_run(
    f: Footage, frames: FrameSequence, idx: Sequence[int], stride: int, r_bounds: np.ndarray
) -> dict[str, Any]:
    """trackpy on the frames `idx` (`stride` camera frames apart); its time includes reading."""
    t = time.perf_counter()
    imgs = [frames[i] for i in idx]
    t_read = time.perf_counter() - t
    res = trackpy_profile(
        imgs,
        center_px=f.center_px,
        mm_per_px=f.mm_per_px,
        dt_s=stride / f.fps,
        omega_drive=f.omega_drive,
        grain_diameter_mm=f.grain_diameter_mm,
        r_bounds=r_bounds,
        rotation_sense=f.rotation_sense,
    )
    res["seconds"] += t_read
    return res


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
    track_frames: Sequence[int] = (),
) -> list[dict[str, Any]]:
    truth = xr.open_dataset(folder / "truth.nc")
    t0 = float(truth.omega0_norm)
    amplitude = float(truth.attrs["profile_amplitude"])
    rows = []
    ours_ds = None
    run_piv(folder, progress=False)  # warm-up: numba compilation is not what is timed
    for label, kw, used in [
        ("ours run_piv (default)", {}, n_frames),
        ("ours ring_width 2 mm", {"ring_width_mm": 2}, n_frames),
        (f"ours first {n_frames // 4} frames", {"frame_stop": n_frames // 4}, n_frames // 4),
        # the analogue of trackpy's stride: fewer frames spread over the whole footage
        *[
            (f"ours every {k}th frame", {"frame_step": k}, len(range(0, n_frames, k)))
            for k in (4, 16)
            if n_frames // k >= 10
        ],
    ]:
        times = []
        for _ in range(repeats):
            t = time.perf_counter()
            ds = run_piv(folder, progress=False, **kw)
            times.append(time.perf_counter() - t)
        ours_ds = ours_ds if ours_ds is not None else ds  # the default run's rings
        sec = statistics.median(times)
        rows.append(
            _row(
                case,
                label,
                sec,
                used,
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
    truth_rings = _ring_truth(ours_ds, truth)
    if have("openpiv"):
        openpiv_field(frames[0], frames[1], SETTINGS[-1])  # warm-up, as for ours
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
    if have("trackpy"):
        for k in track_frames:
            stride = track_stride(truth, n_frames, k)
            idx = list(range(0, n_frames, stride))[:k]
            res = trackpy_run(f, frames, idx, stride, r_bounds)
            omega = res["omega_norm"]
            rows.append(
                _row(
                    case,
                    f"trackpy {len(idx)} frames stride {stride}",
                    res["seconds"],
                    len(idx),
                    "frames",
                    omega,
                    np.isfinite(omega),
                    truth_rings,
                    ours_ds.r.values,
                    res["omega0_norm"],
                    t0,
                    amplitude,
                )
            )
            print(rows[-1], file=sys.stderr, flush=True)
    return rows


def _cases(quick: bool) -> list[tuple[str, ErfProfile, int]]:
    return [
        ("rough", ROUGH, 30 if quick else 60),
        ("smooth", SMOOTH, 120 if quick else 400),
    ]


def verdict(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """For each peer row: is one of ours at most as slow *and* at most as wrong?

    ``ours ahead``: some row of ours took no longer and erred no more; otherwise ``peer ahead``
    when the peer took no longer than some row of ours and erred less, else the peer is faster
    than all of ours but erred more (``peer faster, worse``). Per case; the error is
    ``rms_error``.
    """
    out = []
    for case in dict.fromkeys(r["case"] for r in rows):
        ours = [r for r in rows if r["case"] == case and r["method"].startswith("ours")]
        for p in rows:
            if p["case"] != case or p["method"].startswith("ours"):
                continue
            e_p = p["rms_error"] if np.isfinite(p["rms_error"]) else np.inf
            ahead = [o for o in ours if o["seconds"] <= p["seconds"] and o["rms_error"] <= e_p]
            behind = [o for o in ours if p["seconds"] <= o["seconds"] and e_p < o["rms_error"]]
            best = min(ours, key=lambda o: o["rms_error"])
            out.append(
                {
                    "case": case,
                    "peer": p["method"],
                    "peer_seconds": p["seconds"],
                    "peer_rms": p["rms_error"],
                    "best_ours_rms": best["rms_error"],
                    "best_ours_seconds": best["seconds"],
                    "verdict": "ours ahead"
                    if ahead
                    else ("peer ahead" if behind else "peer faster, worse"),
                }
            )
    return out


def main(quick: bool) -> str:
    """Run ours, OpenPIV and trackpy on each case; save rows and a chart per case; the tables."""
    if not (have("openpiv") or have("trackpy")):
        return "skipped: no peer installed (pip install -e '.[peers]': OpenPIV, trackpy)"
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
                track_frames=TRACK_FRAMES[:2] if quick else TRACK_FRAMES,
            )
            fig = plot_speed_accuracy(
                case_rows,
                speed_key="seconds",
                error_key="rms_error",
                title=f"{case}: {n} frames {size[0]}x{size[1]} px",
            )
            save_figure(fig, RESULTS / f"tradeoff_piv_peer_{case}.png")
            rows += case_rows
    ver = verdict(rows)
    save("piv_peer", rows)
    save("piv_peer_verdict", ver)
    return markdown(rows) + "\n\n" + markdown(ver)


if __name__ == "__main__":
    print(main(quick="--quick" in sys.argv))

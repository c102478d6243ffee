"""Benchmark of ``shearzone.piv``: accuracy on synthetic footage, and speed against reading.

Accuracy: synthetic videos from :mod:`shearzone.data_synthetic` (each case below), measured
with :func:`shearzone.piv.run_piv` and compared with ``truth.nc``: RMS error of omega/Omega over
5..95 mm (ring-averaged truth), share of valid rings there, omega0 error, RMS of the normalized
error (measured - true)/omega_err, and the calibration error when the axis and scale were found
from the wall.

Speed: frames per second of :func:`shearzone.piv.measure_profile` (axis and scale given) on a
folder of 8-bit PNG frames (clean, and with 2 % sensor noise), against the time one thread needs
to only decode the same frames (``cv2.imread`` + grey float32), in the same run, interleaved;
medians over repeats; and against a 30 fps camera (``piv_fps_over_30`` >= 1 keeps pace).
"""

from __future__ import annotations

import statistics
import sys
import tempfile
import threading
import time
import warnings
from functools import partial
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import xarray as xr

sys.path.insert(0, str(Path(__file__).parent))

from _timing import markdown, save

from shearzone.data_synthetic import Camera, ErfProfile, Look, Scene, synthesize
from shearzone.piv import FrameSequence, measure_profile, run_piv, to_gray
from shearzone.piv.frames import default_workers

ROUGH = ErfProfile(R_s_mm=60.0, delta_mm=8.0)
SMOOTH = ErfProfile(R_s_mm=30.0, delta_mm=15.0, amplitude=0.03)


def _ring_truth(ds: xr.Dataset, truth: xr.Dataset) -> np.ndarray:
    rt, wt = truth.r.values, truth.omega_norm.values
    out = []
    for a, b in ds.r_bounds.values:
        m = (rt >= a) & (rt <= b)
        out.append(np.sum(wt[m] * rt[m]) / np.sum(rt[m]))
    return np.array(out)


def _evaluate(name: str, ds: xr.Dataset, truth: xr.Dataset, n: int, size) -> dict[str, Any]:
    sel = ((ds.r >= 5) & (ds.r <= 95)).values
    ok = ds.valid.values == 1
    om = abs(float(ds.attrs["omega_drive"]))
    err = ds.omega_norm.values - _ring_truth(ds, truth)
    z = err / (ds.omega_err.values / om)
    t0 = float(truth.omega0_norm)
    d0 = float(ds.omega0_norm) - t0
    auto = ds.attrs.get("center_source", "given") != "given"
    return {
        "case": name,
        "frames": f"{n} x {size[0]}x{size[1]}",
        "rms_omega_norm": float(np.sqrt(np.nanmean(err[sel & ok] ** 2))),
        "valid_5_95": float(ok[sel].mean()),
        "omega0_err_rel": d0 / t0 if t0 else float("nan"),
        "omega0_err_abs": d0,
        "omega0_z": d0 / (float(ds.omega0_err) / om),
        "rms_z": float(np.sqrt(np.nanmean(z[sel & ok] ** 2))),
        "axis_err_px": float(
            np.hypot(
                ds.attrs["center_px_x"] - float(truth.center_px_x),
                ds.attrs["center_px_y"] - float(truth.center_px_y),
            )
        )
        if auto
        else float("nan"),
        "scale_err_pct": 100 * (ds.attrs["mm_per_px"] / float(truth.mm_per_px) - 1)
        if auto
        else float("nan"),
        "sense_ok": ds.attrs["rotation_sense_on_screen"] == truth.attrs["rotation_sense_on_screen"],
    }


def _cases(quick: bool) -> list[tuple[str, dict[str, Any]]]:
    s = (400, 400) if quick else (1000, 1000)
    n = 30 if quick else 60
    cam = Camera(size_px=s)
    off = (
        Camera(size_px=(480, 400), center_px=(250.3, 190.7))
        if quick
        else Camera(size_px=(1100, 1000), center_px=(575.3, 488.6))
    )
    return [
        ("rough", dict(profile=ROUGH, n_frames=n, camera=cam)),
        (
            "rough, axis not given, off centre, non-square",
            dict(profile=ROUGH, n_frames=n, camera=off, calibration=False),
        ),
        ("smooth bottom", dict(profile=SMOOTH, n_frames=100 if quick else 400, camera=cam)),
        ("still frames", dict(profile=ErfProfile(amplitude=0.0), n_frames=n, camera=cam)),
        (
            "16-bit TIFF",
            dict(
                profile=ROUGH,
                n_frames=n,
                camera=Camera(size_px=s, bit_depth=16),
                image_format="tif",
            ),
        ),
        ("JPEG colour", dict(profile=ROUGH, n_frames=n, camera=cam, image_format="jpg")),
        (
            "sharp aliased grains",
            dict(profile=ROUGH, n_frames=n, camera=cam, look=Look(sharp=True)),
        ),
        (
            "low contrast (0.3)",
            dict(profile=ROUGH, n_frames=n, camera=cam, look=Look(contrast=0.3)),
        ),
        (
            "grain rearrangement (1.0)",
            dict(profile=ROUGH, n_frames=n, camera=cam, scene=Scene(rearrangement=1.0)),
        ),
        (
            "clockwise on screen",
            dict(profile=ROUGH, n_frames=n, camera=Camera(size_px=s, rotation_sense="cw")),
        ),
    ]


def accuracy(quick: bool, tmp: Path) -> list[dict[str, Any]]:
    rows = []
    for i, (name, kw) in enumerate(_cases(quick)):
        out = tmp / f"case{i}"
        kw = dict(kw)
        profile = kw.pop("profile")
        n = kw["n_frames"]
        size = kw["camera"].size_px
        synthesize(out, profile, seed=100 + i, **kw)
        ds = run_piv(out, progress=False)
        rows.append(_evaluate(name, ds, xr.open_dataset(out / "truth.nc"), n, size))
        print(rows[-1], file=sys.stderr, flush=True)
    return rows


def _read_floor(frames: FrameSequence) -> None:
    """The baseline: decode every frame to grey float32 in one thread, nothing else."""
    for path in frames.files:
        to_gray(cv2.imread(str(path), cv2.IMREAD_UNCHANGED))


def _two_core_efficiency(repeats: int = 3) -> float:
    """How much of a second core this machine gives now: the time of one thread's fixed OpenCV
    work over that of two threads doing it each at once (1: two full cores; less on a virtual
    machine whose host is busy). The PIV's ratios to the one-thread decode rest on two cores,
    so they are only comparable between runs at similar values."""
    img = np.random.default_rng(0).random((1500, 1500)).astype(np.float32)
    threads = cv2.getNumThreads()
    cv2.setNumThreads(1)

    def work() -> None:
        for _ in range(40):
            cv2.GaussianBlur(img, (9, 9), 1.5)

    try:
        one, two = [], []
        for _ in range(repeats):
            t0 = time.perf_counter()
            work()
            one.append(time.perf_counter() - t0)
            pair = [threading.Thread(target=work) for _ in range(2)]
            t0 = time.perf_counter()
            for t in pair:
                t.start()
            for t in pair:
                t.join()
            two.append(time.perf_counter() - t0)
    finally:
        cv2.setNumThreads(threads)
    return statistics.median(one) / statistics.median(two)


def _pace_from(checks_s: float, piv_fps: float, camera_fps: float = 30.0) -> float:
    """Frames n from which a run of fixed cost `checks_s` (s) plus n frames at `piv_fps` takes
    no longer than the camera took to film them: ``checks_s + n / piv_fps <= n / camera_fps``.
    Infinite where the measurement alone is slower than the camera."""
    gain = 1.0 / camera_fps - 1.0 / piv_fps
    return max(checks_s, 0.0) / gain if gain > 0 else float("inf")


def speed(quick: bool, tmp: Path) -> list[dict[str, Any]]:
    """PIV wall time against one thread decoding the same PNG folder, and against 30 fps.

    Clean footage (the default look) and noisy footage (2 % sensor noise, which PNG compresses
    worse and so decodes slower). Also the CPU seconds of each (``time.process_time``, every
    thread): with C the CPU time of the PIV's own work and D that of decoding, two cores cannot
    do better than ``(C + D) / 2`` wall time, so the PIV beats the one-thread floor D only if
    C < D; ``cpu_piv_over_read`` = (C + D) / D says how much room there is, and
    ``piv_fps_bound_2_cores`` (two frames per CPU second of the PIV) is the most two idle cores
    can give, whatever else runs on the machine during the measurement.
    """
    rows = []
    plan = [((1000, 1000), 60 if quick else 200, None), ((1000, 1000), 60 if quick else 200, 0.02)]
    if not quick:
        plan.append(((2000, 2000), 60, None))
    repeats = 2 if quick else 5
    for size, n, noise in plan:
        out = tmp / f"speed{size[0]}_{noise}"
        cam = Camera(size_px=size)
        look = Look() if noise is None else Look(read_noise=noise)
        if not (out / "truth.nc").exists():  # made before (``--footage DIR``): the same seed
            synthesize(out, ROUGH, n_frames=n, camera=cam, look=look, seed=7, progress=False)
        truth = xr.open_dataset(out / "truth.nc")
        center = (float(truth.center_px_x), float(truth.center_px_y))
        mmpp = float(truth.mm_per_px)
        frames = FrameSequence(out)

        def piv(frames=frames, center=center, mmpp=mmpp) -> None:
            measure_profile(
                frames, fps=30.0, omega_drive=0.13, center_px=center, mm_per_px=mmpp, progress=False
            )

        def whole(out=out, center=center, mmpp=mmpp) -> None:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # e.g. the axis check's suggestions
                run_piv(
                    out,
                    fps=30.0,
                    omega_drive=0.13,
                    center_px=center,
                    mm_per_px=mmpp,
                    progress=False,
                )

        piv()  # warm-up (numba compilation, page cache)
        whole()
        efficiency = _two_core_efficiency()
        t_read, t_piv, c_read, c_piv, t_run, c_run = [], [], [], [], [], []
        for _ in range(repeats):  # interleaved, so both see the same load
            for fn, wall, cpu in (
                (partial(_read_floor, frames), t_read, c_read),
                (piv, t_piv, c_piv),
                (whole, t_run, c_run),
            ):
                c0, t0 = time.process_time(), time.perf_counter()
                fn()
                wall.append(time.perf_counter() - t0)
                cpu.append(time.process_time() - c0)
        tr, tp = statistics.median(t_read), statistics.median(t_piv)
        rows.append(
            {
                "frame_size": f"{size[0]}x{size[1]}",
                "footage": "clean" if noise is None else f"noise {100 * noise:g} %",
                "frames": n,
                "read_only_fps": n / tr,
                "piv_fps": n / tp,
                "piv_over_read": tp / tr,
                "piv_fps_over_30": n / tp / 30.0,
                "cpu_piv_over_read": statistics.median(c_piv) / statistics.median(c_read),
                "read_cpu_ms_per_frame": 1e3 * statistics.median(c_read) / n,
                "piv_cpu_ms_per_frame": 1e3 * statistics.median(c_piv) / n,
                # what two otherwise idle cores allow at best: the PIV's CPU time spread on both
                "piv_fps_bound_2_cores": 2 * n / statistics.median(c_piv),
                # end to end: run_piv with the axis and scale given (its checks of the frame
                # order, the axis against the flow and the scale against the wall included)
                "run_piv_over_read": statistics.median(t_run) / tr,
                "run_piv_s": statistics.median(t_run),
                # what run_piv adds to the measurement: its start-up checks, a cost per run, not
                # per frame (they read about 50 frames, which the measurement then reuses)
                "run_piv_checks_s": statistics.median(t_run) - tp,
                # the film length from which run_piv, checks included, keeps pace with 30 fps
                "run_piv_30fps_from_frames": _pace_from(statistics.median(t_run) - tp, n / tp),
                "two_core_efficiency": efficiency,
                "decode_threads": default_workers(),
                "repeats": repeats,
            }
        )
        print(rows[-1], file=sys.stderr, flush=True)
    return rows


def main(quick: bool) -> str:
    """Run the accuracy and speed benchmarks; return their Markdown tables."""
    with tempfile.TemporaryDirectory(prefix="bench_piv_") as tmp:
        acc = accuracy(quick, Path(tmp))
        spd = speed(quick, Path(tmp))
    save("piv_accuracy", acc)
    save("piv_speed", spd)
    return markdown(acc) + "\n\n" + markdown(spd)


if __name__ == "__main__":
    if "--speed" in sys.argv:  # the speed part alone
        # --footage DIR keeps the footage there and reuses it (make it once, time it often)
        keep = sys.argv[sys.argv.index("--footage") + 1] if "--footage" in sys.argv else None
        if keep is not None:
            Path(keep).mkdir(parents=True, exist_ok=True)
            rows = speed("--quick" in sys.argv, Path(keep))
        else:
            with tempfile.TemporaryDirectory(prefix="bench_piv_") as tmp:
                rows = speed("--quick" in sys.argv, Path(tmp))
        save("piv_speed", rows)
        print(markdown(rows))
    else:
        print(main(quick="--quick" in sys.argv))

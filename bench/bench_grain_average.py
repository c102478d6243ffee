"""Averaging over a grain (``PivParams.grain_average``) before/after, trackpy beside.

Renders one footage (``syn``: shearzone.data_synthetic, the bench_stability base case with the
given grain size; ``ind``: tests/independent_footage.py, the case of
tests/test_piv_large_grains.py), at 500 px (0.44 mm/px) or 1000 px (0.22 mm/px), 30 frames;
runs ``run_piv`` with the axis and scale given, with ``grain_average`` off and on, and trackpy
as in bench_stability (8 frames, same axis and scale). Prints one JSON row (RMS of omega/Omega
minus the ring-averaged truth over 5..95 mm, each over its own rings and over the common rings;
fraction beyond 3 sigma; RMS z; omega0 z; seconds). The acceptance criteria are in
``bench/measured/2026-12-18/chord_criteria.md``.

Usage: ``python bench/bench_grain_average.py syn|ind GRAIN_PX SEED [SIZE_PX] [--no-peer]``
"""

from __future__ import annotations

import json
import shutil
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
import xarray as xr

sys.path.insert(0, str(Path(__file__).parent))
sys.path.insert(0, str(Path(__file__).parents[1] / "tests"))

import independent_footage as F
import peer_methods as pm
from bench_piv_peer import stride_for_motion
from bench_stability import MM_PER_PX, Point, render

from shearzone.piv import FrameSequence, run_piv

OUT = Path(tempfile.gettempdir()) / "bench_grain_average"


def ring_truth_fn(fn, r_bounds):
    out = []
    for a, b in r_bounds:
        rr = np.linspace(a, b, 41)
        out.append(np.sum(fn(rr) * rr) / np.sum(rr))
    return np.array(out)


def one(
    kind: str, grain_px: float, seed: int, size: int = 500, frames: int = 30, tp: bool = True
) -> dict:
    """Render one footage, measure it both ways (and with trackpy); the JSON row."""
    OUT.mkdir(parents=True, exist_ok=True)
    folder = OUT / f"{kind}_{size}_{grain_px:g}_{seed}"
    shutil.rmtree(folder, ignore_errors=True)
    if kind == "syn":
        mmpp = MM_PER_PX * 500 / size
        p = Point(grain_px=grain_px)
        if size != 500:
            from bench_stability import FPS, PROFILE, omega_for

            from shearzone.data_synthetic import Camera, Look, Scene, synthesize

            synthesize(
                folder,
                PROFILE,
                n_frames=frames,
                scene=Scene(
                    omega_drive=omega_for(0.5) * 500 / size, grain_diameter_mm=grain_px * mmpp
                ),
                camera=Camera(size_px=(size, size), mm_per_px=mmpp, fps=FPS),
                look=Look(read_noise=0.008),
                seed=seed,
                progress=False,
            )
        else:
            render(p, folder, frames, seed)
        truth = xr.open_dataset(folder / "truth.nc")
        center = (float(truth.center_px_x), float(truth.center_px_y))
        om = float(truth.attrs["omega_drive"])
        fps = float(truth.attrs["fps"])
        rt, wt = truth.r.values, truth.omega_norm.values
        fn = lambda rr: np.interp(rr, rt, wt)  # noqa: E731
        sense = truth.attrs["rotation_sense_on_screen"]
        omega0_true = float(truth.omega0_norm)
        dmm = grain_px * mmpp
    else:
        mmpp = 0.44 * 500 / size
        case = F.Case(
            size_px=(size, size),
            mm_per_px=mmpp,
            center_offset_px=(9.3, -6.6),
            wall="bright",
            wall_width_mm=6.0,
            n_frames=frames,
            fps=25.0,
            omega_drive=0.5 * mmpp * 25 / 50,
            grain_diameter_mm=grain_px * mmpp,
            seed=seed,
        )
        tr = F.render_case(case, folder)
        center = tr.center_px
        om = tr.omega_drive
        fps = 25.0
        fn = tr.omega_norm
        sense = tr.sense
        omega0_true = tr.omega0_norm
        dmm = grain_px * mmpp
    rb = None
    row: dict = {"renderer": kind, "grain_px": grain_px, "seed": seed, "size_px": size}
    for setting in (False, True):
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ds = run_piv(
                folder, progress=False, center_px=center, mm_per_px=mmpp, grain_average=setting
            )
        sec = time.perf_counter() - t0
        rb = ds.r_bounds.values
        truth = ring_truth_fn(fn, rb)
        r = ds.r.values
        sel = (r >= 5) & (r <= 95)
        ok = (ds.valid.values == 1) & sel
        e = ds.omega_norm.values - truth
        z = e / (ds.omega_err.values / abs(om))
        z0 = (float(ds.omega0_norm) - omega0_true) / (float(ds.omega0_err) / abs(om))
        key = "after" if setting else "before"
        row[key] = {
            "rms_error": float(np.sqrt(np.mean(e[ok] ** 2))),
            "rms_error_rigid_5_40": float(np.sqrt(np.mean(e[ok & (r <= 40)] ** 2))),
            "rms_error_zone_45_95": float(np.sqrt(np.mean(e[ok & (r >= 45)] ** 2))),
            "valid_fraction": float(ok.sum() / sel.sum()),
            "beyond_3sigma": float(np.mean(np.abs(z[ok]) > 3)),
            "rms_z": float(np.sqrt(np.mean(z[ok] ** 2))),
            "omega0_z": float(z0),
            "grain_average_mm": float(ds.attrs["grain_average_mm"]),
            "texture_grain_px": float(ds.attrs.get("texture_scale_px", np.nan)),
            "seconds": sec,
        }
        row[key + "_err"] = e
        row[key + "_ok"] = ok
    if tp:
        seq = FrameSequence(folder)
        n = len(seq)
        k = min(8, n)
        rr = np.linspace(0, 100, 1001)
        px = abs(om) * np.abs(fn(rr)) * rr
        stride = stride_for_motion(float(px.max()) / mmpp / fps, grain_px, n, k)
        t0 = time.perf_counter()
        out = pm.trackpy_profile(
            [seq[i] for i in range(0, n, stride)][:k],
            center_px=center,
            mm_per_px=mmpp,
            dt_s=stride / fps,
            omega_drive=om,
            grain_diameter_mm=dmm,
            r_bounds=rb,
            rotation_sense=sense,
        )
        et = out["omega_norm"] - truth
        okt = np.isfinite(et) & sel
        zt = et / out["omega_err_norm"]
        both = okt & row["after_ok"]
        row["trackpy"] = {
            "rms_error": float(np.sqrt(np.mean(et[okt] ** 2))),
            "valid_fraction": float(okt.sum() / sel.sum()),
            "beyond_3sigma": float(np.mean(np.abs(zt[okt]) > 3)),
            "seconds": time.perf_counter() - t0,
        }
        row["common_rings"] = {
            "n": int(both.sum()),
            "before": float(np.sqrt(np.mean(row["before_err"][both] ** 2))),
            "after": float(np.sqrt(np.mean(row["after_err"][both] ** 2))),
            "trackpy": float(np.sqrt(np.mean(et[both] ** 2))),
        }
    for key in ("before_err", "before_ok", "after_err", "after_ok"):
        row.pop(key)
    shutil.rmtree(folder, ignore_errors=True)
    return row


if __name__ == "__main__":
    kind, g, seed = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
    args = [a for a in sys.argv[4:] if not a.startswith("--")]
    size = int(args[0]) if args else 500
    print(json.dumps(one(kind, g, seed, size, tp="--no-peer" not in sys.argv)), flush=True)

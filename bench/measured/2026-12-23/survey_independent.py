"""Random films of the independent renderer: is any of them quietly wrong?

    python survey_independent.py [--hard] [--fmt FMT] SEED0 N [FOLDER]

One JSON row per film on stdout: what was drawn, then `bench_piv_independent.evaluate`'s
numbers (RMS of omega/Omega in 5-95 mm, z_rms, omega0's z, axis and scale errors, the rotation
sense), the share of valid rings beyond 3 stated sigma and their radii, or the refusal. Each
film is deleted after it is read.

- default: calibration given; 0.2-0.45 mm/px, grains 1.5-3 mm, 20-120 frames, Omega 0.05-0.5
  rad/s, lamp, exposure 0.1-0.9, blur 0.3-1 px, read noise 5-30 e. Run 2026-12-23 on seeds
  9000-9039 (branch omega0s at version 2; its rings are version 3's):
  `survey_independent_rows.jsonl`.
- ``--fmt mp4`` (or png, tif, jpg): every film in that format; an mp4 film (OpenCV's mp4v,
  colour) is read from the video.
- ``--auto`` (with ``--hard``): every film auto-calibrated, framed for it; ``--max-side``
  skips draws whose frame is wider than that (a faster, coarser sample).
- ``--hard``: 0.18-0.5 mm/px, grains 1-4 mm, 8-200 frames, Omega 0.02-1.5 rad/s, blur 0-1.5 px,
  exposure 0.05-1, read noise 5-60 e, drift, polydispersity, vacancies, PNG/TIFF/JPEG, and the
  calibration found from the wall on half of the films. Run on seeds 9100-9140 (main f74c280):
  `survey_independent_hard_rows.jsonl`.

The rows on file were written by the two scripts this one replaced (the same draws, their own
copy of the evaluation: `rms_z` for `z_rms`, warnings cut at 80 or 100 characters).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import shutil
import sys
import time
import warnings
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve()
sys.path.insert(0, str(HERE.parents[2]))  # bench/
import numpy as np  # noqa: E402
from bench_piv_independent import F, evaluate  # noqa: E402

from shearzone.piv import run_piv  # noqa: E402


def auto_frame_px(mm_per_px: float, aspect: float) -> tuple[int, int]:
    """Frame (columns, rows) that holds the whole cell and its wall at `mm_per_px`, as for
    auto-calibration: ``min(1300, 232 / mm_per_px)`` rows, `aspect` times as many columns."""
    side = int(min(1300, 232 / mm_per_px))
    return int(side * aspect) // 2 * 2, side // 2 * 2


def easy_case(seed: int) -> tuple[Any, bool, dict[str, Any]]:
    """The default survey's film for `seed`: the case, whether calibrated, what was drawn."""
    rng = np.random.default_rng(seed)
    mmpp = float(rng.uniform(0.2, 0.45))
    kind = str(rng.choice(["rough", "smooth", "smooth", "still"]))
    amp = {"rough": 1.0, "smooth": float(rng.uniform(0.01, 0.06)), "still": 0.0}[kind]
    side = int(min(1100, 215 / mmpp))
    c = F.Case(
        size_px=(int(side * rng.uniform(1.0, 1.3)) // 2 * 2, side // 2 * 2),
        mm_per_px=mmpp,
        center_offset_px=(float(rng.uniform(-20, 20)), float(rng.uniform(-20, 20))),
        n_frames=int(rng.integers(20, 121)),
        omega_drive=float(rng.uniform(0.05, 0.5)),
        amplitude=amp,
        R_s_mm=float(rng.uniform(45, 70)),
        delta_mm=float(rng.uniform(5, 12)),
        sense=str(rng.choice(["cw", "ccw"])),
        grain_diameter_mm=float(rng.uniform(1.5, 3.0)),
        wall=str(rng.choice(["dark", "bright", "similar"])),
        lamp_azimuth_deg=float(rng.uniform(0, 360)),
        lamp_elevation_deg=float(rng.uniform(35, 70)),
        specular=float(rng.uniform(0, 0.8)),
        exposure_frac=float(rng.uniform(0.1, 0.9)),
        psf_sigma_px=float(rng.uniform(0.3, 1.0)),
        read_noise_e=float(rng.uniform(5, 30)),
        seed=seed,
    )
    return c, False, dict(kind=kind, amp=amp, Rs=c.R_s_mm, dl=c.delta_mm, specular=c.specular)


def hard_case(seed: int) -> tuple[Any, bool, dict[str, Any]]:
    """The ``--hard`` survey's film for `seed` (see the module notes)."""
    rng = np.random.default_rng(seed)
    mmpp = float(rng.uniform(0.18, 0.5))
    kind = str(rng.choice(["rough", "smooth", "smooth", "still"]))
    amp = {"rough": 1.0, "smooth": float(rng.uniform(0.005, 0.1)), "still": 0.0}[kind]
    auto = bool(rng.random() < 0.5)
    side = auto_frame_px(mmpp, 1.0)[1] if auto else int(min(1100, rng.uniform(160, 232) / mmpp))
    c = F.Case(
        size_px=(int(side * rng.uniform(1.0, 1.3)) // 2 * 2, side // 2 * 2),
        mm_per_px=mmpp,
        center_offset_px=(float(rng.uniform(-10, 10)), float(rng.uniform(-10, 10))),
        n_frames=int(rng.integers(8, 201)),
        omega_drive=float(np.exp(rng.uniform(np.log(0.02), np.log(1.5)))),
        amplitude=amp,
        R_s_mm=float(rng.uniform(30, 72)),
        delta_mm=float(rng.uniform(4, 14)),
        sense=str(rng.choice(["cw", "ccw"])),
        grain_diameter_mm=float(np.exp(rng.uniform(np.log(1.0), np.log(4.0)))),
        polydispersity=float(rng.uniform(0.0, 0.3)),
        vacancy=float(rng.uniform(0.0, 0.1)),
        wall=str(rng.choice(["dark", "bright", "similar"])),
        lamp_azimuth_deg=float(rng.uniform(0, 360)),
        lamp_elevation_deg=float(rng.uniform(25, 80)),
        specular=float(rng.uniform(0, 1.0)),
        exposure_frac=float(rng.uniform(0.05, 1.0)),
        psf_sigma_px=float(rng.uniform(0.0, 1.5)),
        read_noise_e=float(rng.uniform(5, 60)),
        drift=float(rng.uniform(0, 0.2)),
        fmt=str(rng.choice(["png", "png", "tif", "jpg"])),
        seed=seed,
    )
    # px per frame at the split radius
    disp = c.omega_drive / c.fps * c.split_radius_mm / mmpp
    return c, auto, dict(kind=kind, amp=amp, wall=c.wall, fmt=c.fmt, disp_px_frame=disp)


def read(folder: Path, truth, *, auto: bool) -> dict[str, Any]:
    """Run the PIV on one film (the axis and scale given unless `auto`) and judge it."""
    kw = {} if auto else dict(center_px=truth.center_px, mm_per_px=truth.mm_per_px)
    videos = [folder / "footage.mp4", folder / "footage.mov"]
    src = next((v for v in videos if v.exists()), folder)
    t0 = time.time()
    with warnings.catch_warnings(record=True) as wl:
        warnings.simplefilter("always")
        ds = run_piv(src, progress=False, **kw)
    row: dict[str, Any] = dict(t_piv=time.time() - t0)
    row["warnings"] = sorted({str(w.message)[:100] for w in wl})
    row.update(evaluate(ds, truth, {"rms": 0.0}))  # n_valid_bad: valid rings beyond 5 sigma
    r = ds.r.values
    band = (r >= 5) & (r <= 95)
    sel = (ds.valid.values == 1) & band
    z = (ds.omega_norm.values - truth.omega_norm(r)) * abs(ds.attrs["omega_drive"])
    z = z / ds.omega_err.values
    row.update(
        center_source=ds.attrs.get("center_source"),
        axis_err_stated_px=ds.attrs.get("calibration_axis_err_px"),
        valid=int(sel.sum()),
        n_rings=int(band.sum()),
        beyond3=float(np.mean(np.abs(z[sel]) > 3)) if sel.any() else None,
        beyond_r=[float(x) for x in r[sel & (np.abs(z) > 3)]],
    )
    for key in ("timing_check_rings", "frames_retimed", "frames_missing", "frames_repeated"):
        if key in ds.attrs:  # attributes of the code that wrote them (absent from older code)
            row[key] = int(ds.attrs[key])
    return row


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hard", action="store_true", help="the harder draws (module notes)")
    ap.add_argument("--fmt", help="write every film in this format (png, tif, jpg, mp4)")
    ap.add_argument(
        "--auto",
        action="store_true",
        help="--hard draws all auto-calibrated, framed as such (side min(1300, 232 / mm_per_px))",
    )
    ap.add_argument("--max-side", type=int, help="skip draws whose frame is wider (px)")
    ap.add_argument("seed0", type=int)
    ap.add_argument("n", type=int)
    ap.add_argument("folder", nargs="?", default="survey_films", type=Path)
    a = ap.parse_args(argv)
    draw = hard_case if a.hard else easy_case
    for seed in range(a.seed0, a.seed0 + a.n):
        c, auto, drawn = draw(seed)
        if a.fmt:
            c = dataclasses.replace(c, fmt=a.fmt)
            drawn["fmt"] = a.fmt
        if a.auto and not auto:
            size = auto_frame_px(c.mm_per_px, c.size_px[0] / c.size_px[1])
            c, auto = dataclasses.replace(c, size_px=size), True
        if a.max_side and max(c.size_px) > a.max_side:
            print(json.dumps(dict(seed=seed, skipped=f"frame {c.size_px} over --max-side")))
            continue
        row: dict[str, Any] = dict(seed=seed, auto=auto, mmpp=c.mm_per_px, **drawn)
        row.update(
            grain_px=c.grain_diameter_mm / c.mm_per_px,
            frames=c.n_frames,
            size=list(c.size_px),
            omega_drive=c.omega_drive,
            psf=c.psf_sigma_px,
            exposure=c.exposure_frac,
            read_noise=c.read_noise_e,
        )
        folder = a.folder / f"f{seed}"
        t0 = time.time()
        try:
            truth = F.render_case(c, folder)
            row["t_render"] = time.time() - t0
            row.update(read(folder, truth, auto=auto))
        except Exception as e:  # refusals are outcomes
            row["error"] = f"{type(e).__name__}: {str(e)[:200]}"
        print(json.dumps(row, default=float), flush=True)
        shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()

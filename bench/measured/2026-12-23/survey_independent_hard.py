"""Harder random films of the independent renderer: any quiet failure?

python survey_independent_hard.py SEED0 N [FOLDER]: as survey_independent.py, with wider
ranges (0.18-0.5 mm/px, grains 1-4 mm, 8-200 frames, Omega 0.02-1.5 rad/s, blur 0-1.5 px,
exposure 0.05-1, read noise 5-60 e, drift, PNG/TIFF/JPEG) and the calibration found from the wall
on half of the films. Run 2026-12-23 on seeds 9100-, main at f74c280.
"""

import json
import shutil
import sys
import time
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "tests"))
import independent_footage as F
import numpy as np

from shearzone.piv import run_piv

s0, n = int(sys.argv[1]), int(sys.argv[2])
OUT = Path(sys.argv[3]) if len(sys.argv) > 3 else Path("survey_films")
for seed in range(s0, s0 + n):
    rng = np.random.default_rng(seed)
    mmpp = float(rng.uniform(0.18, 0.5))
    kind = str(rng.choice(["rough", "smooth", "smooth", "still"]))
    amp = {"rough": 1.0, "smooth": float(rng.uniform(0.005, 0.1)), "still": 0.0}[kind]
    auto = bool(rng.random() < 0.5)
    side = int(min(1300, 232 / mmpp)) if auto else int(min(1100, rng.uniform(160, 232) / mmpp))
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
    folder = OUT / f"f{seed}"
    t0 = time.time()
    try:
        truth = F.render_case(c, folder)
    except Exception as e:
        print(json.dumps(dict(seed=seed, render_error=str(e)[:200])), flush=True)
        continue
    row = dict(
        seed=seed,
        kind=kind,
        auto=auto,
        mmpp=mmpp,
        grain_px=c.grain_diameter_mm / mmpp,
        frames=c.n_frames,
        size=list(c.size_px),
        omega_drive=c.omega_drive,
        amp=amp,
        psf=c.psf_sigma_px,
        exposure=c.exposure_frac,
        read_noise=c.read_noise_e,
        fmt=c.fmt,
        t_render=time.time() - t0,
    )
    # px per frame at the split radius, and how far the disk moves over the film
    row["disp_px_frame"] = c.omega_drive / c.fps * c.split_radius_mm / mmpp
    try:
        t0 = time.time()
        kw = {} if auto else dict(center_px=truth.center_px, mm_per_px=truth.mm_per_px)
        with warnings.catch_warnings(record=True) as wl:
            warnings.simplefilter("always")
            ds = run_piv(folder, progress=False, **kw)
        row["t_piv"] = time.time() - t0
        row["warnings"] = sorted({str(w.message)[:100] for w in wl})
        om = abs(ds.attrs["omega_drive"])
        r = ds.r.values
        tr = truth.omega_norm(r)
        z = (ds.omega_norm.values - tr) / (ds.omega_err.values / om)
        sel = (ds.valid.values == 1) & (r >= 5) & (r <= 95)
        row.update(
            valid=int(sel.sum()),
            n_rings=int(((r >= 5) & (r <= 95)).sum()),
            rms=float(np.sqrt(np.mean((ds.omega_norm.values - tr)[sel] ** 2)))
            if sel.any()
            else None,
            rms_z=float(np.sqrt(np.mean(z[sel] ** 2))) if sel.any() else None,
            beyond3=float(np.mean(np.abs(z[sel]) > 3)) if sel.any() else None,
            beyond_r=[float(x) for x in r[sel & (np.abs(z) > 3)]],
            omega0=float(ds.omega0_norm),
            omega0_true=truth.omega0_norm,
            omega0_z=float((float(ds.omega0_norm) - truth.omega0_norm) * om / float(ds.omega0_err)),
            sense_ok=bool(np.sign(ds.attrs.get("omega_drive", 1)) != 0),
        )
        if auto:
            row["axis_err_px"] = (
                float(
                    np.hypot(
                        ds.attrs["center_px_x"] - truth.center_px[0],
                        ds.attrs["center_px_y"] - truth.center_px[1],
                    )
                )
                if "center_px_x" in ds.attrs
                else None
            )
            row["scale_err_pct"] = (
                float(100 * (ds.attrs["mm_per_px"] / truth.mm_per_px - 1))
                if "mm_per_px" in ds.attrs
                else None
            )
    except Exception as e:  # refusals are outcomes
        row["error"] = f"{type(e).__name__}: {str(e)[:200]}"
    print(json.dumps(row), flush=True)
    shutil.rmtree(folder, ignore_errors=True)

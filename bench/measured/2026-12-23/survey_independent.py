"""Random footage of the independent renderer, calibration given: any quiet failure?

python survey_independent.py SEED0 N [FOLDER]: one JSON row per film on stdout (rings beyond 3
sigma in 5-95 mm, omega0 z, refusals); each film is deleted after it is read. Run 2026-12-23 on
seeds 9000-9039 (branch omega0s at version 2; the rings are the same in version 3).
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
    mmpp = float(rng.uniform(0.2, 0.45))
    kind = rng.choice(["rough", "smooth", "smooth", "still"])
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
    folder = OUT / f"f{seed}"
    t0 = time.time()
    truth = F.render_case(c, folder)
    t_render = time.time() - t0
    row = dict(
        seed=seed,
        kind=str(kind),
        mmpp=mmpp,
        grain_px=c.grain_diameter_mm / mmpp,
        frames=c.n_frames,
        size=list(c.size_px),
        omega_drive=c.omega_drive,
        amp=amp,
        Rs=c.R_s_mm,
        dl=c.delta_mm,
        exposure=c.exposure_frac,
        psf=c.psf_sigma_px,
        read_noise=c.read_noise_e,
        specular=c.specular,
    )
    try:
        t0 = time.time()
        with warnings.catch_warnings(record=True) as wl:
            warnings.simplefilter("always")
            ds = run_piv(
                folder, center_px=truth.center_px, mm_per_px=truth.mm_per_px, progress=False
            )
        row["t_piv"] = time.time() - t0
        row["warnings"] = sorted({str(w.message)[:80] for w in wl})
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
        )
    except Exception as e:  # refusals are outcomes
        row["error"] = f"{type(e).__name__}: {str(e)[:150]}"
    row["t_render"] = t_render
    print(json.dumps(row), flush=True)
    shutil.rmtree(folder)

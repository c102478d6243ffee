"""omega0 where the central disk moves 0.08-0.4 px over the film, over the hard survey's camera
ranges (diagnostic).

    python slow_disk_wide.py SEED0 SEED1

`slow_disk.drawn_case`'s smooth-bottom PNG films, but with the hard survey's scale, grain and
blur ranges (0.2-0.5 mm/px, grains 1-4 mm, lens blur 0.3-1.5 px, where the frozen-flag study
drew 0.2-0.45, 1.5-3 and 0.3-1.0), the disk's motion at 5 mm log-uniform in 0.08-0.4 px. The
calibration is given. One JSON row per film. Run 2026-12-24 19:10 UTC on main (346e1fe), seeds
12400-12439 (`slow_disk_wide_rows.jsonl`): prompted by film 10307 (0.17 px, blur 1.15 px,
0.46 mm/px), whose packing redrawn six times read omega0 at z -2.8..+1.9 with 4 x 4 and with
8 x 8 supersampling alike.
"""

from __future__ import annotations

import json
import shutil
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve()
sys.path.insert(0, str(HERE.parents[1] / "2026-12-23"))
sys.path.insert(0, str(HERE.parents[2]))  # bench/
import numpy as np  # noqa: E402
import survey_independent as S  # noqa: E402
from bench_piv_independent import F  # noqa: E402

KEEP = ("omega0_err_pct", "omega0_z", "rms", "z_rms", "beyond3", "warnings", "error")


def wide_case(seed: int, lo: float = 0.08, hi: float = 0.4):
    rng = np.random.default_rng(seed)
    mmpp = float(rng.uniform(0.2, 0.5))
    n = int(rng.integers(20, 151))
    w = float(rng.uniform(0.05, 0.5))
    move = float(np.exp(rng.uniform(np.log(lo), np.log(hi))))
    side = int(min(700, 160 / mmpp)) // 2 * 2
    c = F.Case(
        size_px=(side, side),
        mm_per_px=mmpp,
        center_offset_px=(float(rng.uniform(-5, 5)), float(rng.uniform(-5, 5))),
        n_frames=n,
        omega_drive=w,
        amplitude=move / (w * n / 25.0 * 5.0 / mmpp),
        R_s_mm=float(rng.uniform(45, 70)),
        delta_mm=float(rng.uniform(5, 12)),
        grain_diameter_mm=float(np.exp(rng.uniform(np.log(1.0), np.log(4.0)))),
        lamp_azimuth_deg=float(rng.uniform(0, 360)),
        lamp_elevation_deg=float(rng.uniform(35, 70)),
        specular=float(rng.uniform(0, 0.8)),
        exposure_frac=float(rng.uniform(0.1, 0.9)),
        psf_sigma_px=float(rng.uniform(0.3, 1.5)),
        read_noise_e=float(rng.uniform(5, 30)),
        fmt="png",
        seed=seed,
    )
    return c, move


def main() -> None:
    s0, s1 = int(sys.argv[1]), int(sys.argv[2])
    tmp = Path(tempfile.mkdtemp(prefix="slow_disk_wide_"))
    for seed in range(s0, s1):
        c, move = wide_case(seed)
        folder = tmp / f"d{seed}"
        row = dict(seed=seed, mmpp=c.mm_per_px, grain_px=c.grain_diameter_mm / c.mm_per_px)
        row.update(frames=c.n_frames, disk_move_px=move, psf=c.psf_sigma_px)
        try:
            truth = F.render_case(c, folder)
            got = S.read(folder, truth, auto=False)
            row.update({k: got.get(k) for k in KEEP})
        except Exception as e:  # a refusal is an outcome
            row["error"] = f"{type(e).__name__}: {str(e)[:200]}"
        print(json.dumps(row, default=float), flush=True)
        shutil.rmtree(folder, ignore_errors=True)
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()

"""A slowly turning central disk: omega0 against the disk's motion over the film (diagnostic).

    python slow_disk.py draws SEED0 SEED1 [--nosig]
    python slow_disk.py jpg-png SEED0 SEED1 AMPS

``draws``: smooth-bottom PNG films of the default survey's camera and lamp ranges, the disk's
motion over the film at 5 mm drawn log-uniform in 0.02-1 px (``--nosig``: 0.04-0.4 px, each
film also read with the disk's sampling term kept whatever its significance:
``halves.MIN_SIGNIFICANCE`` off in ``SamplingScatter.disk``). ``jpg-png``: one 520 px camera
(0.3 mm/px, 40 frames), the axis amplitude from AMPS (comma-separated), every film as JPEG and
as PNG. The calibration is given. One JSON row per film. Run 2026-12-24 with main at 9a2b10d:
``draws 11200 11240`` (`slow_disk_png_rows.jsonl`), ``draws 11240 11269 --nosig``
(`slow_disk_nosig_rows.jsonl`), ``jpg-png 1 3 0.005,0.01,0.02,0.05,0.1,0.2,0.5``
(`slow_disk_jpg_png_rows.jsonl`).
"""

from __future__ import annotations

import json
import shutil
import sys
import tempfile
import warnings
from pathlib import Path

HERE = Path(__file__).resolve()
sys.path.insert(0, str(HERE.parents[1] / "2026-12-23"))
sys.path.insert(0, str(HERE.parents[2]))  # bench/
import numpy as np  # noqa: E402
import survey_independent as S  # noqa: E402
from bench_piv_independent import F  # noqa: E402

import shearzone.piv.halves as H  # noqa: E402
from shearzone.piv import run_piv  # noqa: E402

KEEP = ("omega0_err_pct", "omega0_z", "rms", "z_rms", "beyond3", "warnings", "error")


def drawn_case(seed: int, lo: float, hi: float):
    rng = np.random.default_rng(seed)
    mmpp = float(rng.uniform(0.2, 0.45))
    n = int(rng.integers(20, 121))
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
        grain_diameter_mm=float(rng.uniform(1.5, 3.0)),
        lamp_azimuth_deg=float(rng.uniform(0, 360)),
        lamp_elevation_deg=float(rng.uniform(35, 70)),
        specular=float(rng.uniform(0, 0.8)),
        exposure_frac=float(rng.uniform(0.1, 0.9)),
        psf_sigma_px=float(rng.uniform(0.3, 1.0)),
        read_noise_e=float(rng.uniform(5, 30)),
        fmt="png",
        seed=seed,
    )
    return c, move


def omega0_row(folder: Path, truth) -> dict:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = run_piv(folder, center_px=truth.center_px, mm_per_px=truth.mm_per_px, progress=False)
    w = abs(ds.attrs["omega_drive"])
    true0 = truth.omega0_norm * w
    o0, e = float(ds.omega0_norm.item()) * w, float(ds.omega0_err.item())
    return dict(o0_rel=(o0 - true0) / true0, err_rel=e / true0, z=(o0 - true0) / e)


def main() -> None:
    mode, s0, s1 = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    tmp = Path(tempfile.mkdtemp(prefix="slow_disk_"))
    for seed in range(s0, s1):
        if mode == "jpg-png":
            for amp in (float(a) for a in sys.argv[4].split(",")):
                for fmt in ("jpg", "png"):
                    c = F.Case(
                        size_px=(520, 520),
                        mm_per_px=0.3,
                        center_offset_px=(3.3, -2.1),
                        n_frames=40,
                        omega_drive=0.15,
                        amplitude=amp,
                        R_s_mm=55.0,
                        delta_mm=8.0,
                        grain_diameter_mm=2.0,
                        fmt=fmt,
                        seed=seed,
                    )
                    folder = tmp / f"j{seed}_{amp}_{fmt}"
                    truth = F.render_case(c, folder)
                    got = S.read(folder, truth, auto=False)
                    move = amp * c.omega_drive * c.n_frames / c.fps * 5.0 / c.mm_per_px
                    row = dict(seed=seed, fmt=fmt, amp=amp, disk_move_px=move)
                    row.update({k: got.get(k) for k in KEEP})
                    print(json.dumps(row, default=float), flush=True)
                    shutil.rmtree(folder, ignore_errors=True)
            continue
        nosig = "--nosig" in sys.argv
        c, move = drawn_case(seed, *((0.04, 0.4) if nosig else (0.02, 1.0)))
        folder = tmp / f"d{seed}"
        truth = F.render_case(c, folder)
        row = dict(seed=seed, mmpp=c.mm_per_px, grain_px=c.grain_diameter_mm / c.mm_per_px)
        row.update(frames=c.n_frames, disk_move_px=move)
        if nosig:
            row["main"] = omega0_row(folder, truth)
            disk = H.SamplingScatter.disk

            def disk_nosig(self, kappa, _disk=disk):
                # the disk's sampling term kept whatever its significance (the rings' as is)
                old = H.MIN_SIGNIFICANCE
                H.MIN_SIGNIFICANCE = -np.inf
                try:
                    return _disk(self, kappa)
                finally:
                    H.MIN_SIGNIFICANCE = old

            H.SamplingScatter.disk = disk_nosig
            try:
                row["nosig"] = omega0_row(folder, truth)
            finally:
                H.SamplingScatter.disk = disk
        else:
            row["amp"] = c.amplitude
            got = S.read(folder, truth, auto=False)
            row.update({k: got.get(k) for k in KEEP})
        print(json.dumps(row, default=float), flush=True)
        shutil.rmtree(folder, ignore_errors=True)
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()

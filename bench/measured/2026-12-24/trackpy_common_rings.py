"""Ours against trackpy on the stability map's large-grain footage, ring band by ring band.

    python trackpy_common_rings.py GRAIN_PX SEED

The footage is `bench_stability.py`'s grain-size point (500 px, 0.44 mm/px, the rough bottom,
30 frames), rendered with `seed` (the map's footage seeds: 32 for 14 px, 33 for 20 px). Prints
ours and trackpy's RMS error of omega/Omega in radial bands, and over the rings both measure
(the map compares each method over its own valid rings; trackpy measures none inside 15 mm at
20 px). Run 2026-12-24 16:25 UTC on main (916b98a), with the `peers` extra installed.
"""

from __future__ import annotations

import sys
import tempfile
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import xarray as xr

HERE = Path(__file__).resolve()
sys.path.insert(0, str(HERE.parents[2]))  # bench/
sys.path.insert(0, str(HERE.parents[3] / "tests"))  # peer_methods
import bench_stability as B  # noqa: E402
import peer_methods as pm  # noqa: E402
from bench_piv import _ring_truth  # noqa: E402
from bench_piv_peer import track_stride  # noqa: E402

from shearzone.piv import FrameSequence, run_piv  # noqa: E402


def main(grain_px: float, seed: int) -> None:
    p = replace(B.Point(), grain_px=grain_px)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "f"
        B.render(p, folder, p.frames, seed=seed)
        truth = xr.open_dataset(folder / "truth.nc")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ds = run_piv(folder, progress=False, frame_stop=p.frames)
        err = ds.omega_norm.values - _ring_truth(ds, truth)
        om = abs(float(ds.attrs["omega_drive"]))
        rb = B._r_bounds()
        frames = FrameSequence(folder, stop=p.frames)
        n = len(frames)
        k = min(8, n)
        stride = track_stride(truth, n, k)
        res = pm.trackpy_profile(
            [frames[i] for i in range(0, n, stride)][:k],
            center_px=(float(truth.center_px_x), float(truth.center_px_y)),
            mm_per_px=float(truth.mm_per_px),
            dt_s=stride / B.FPS,
            omega_drive=float(truth.attrs["omega_drive"]),
            grain_diameter_mm=p.grain_px * B.MM_PER_PX,
            r_bounds=rb,
        )
    ring_true = _ring_truth(xr.Dataset({"r_bounds": (("r", "nv"), rb)}), truth)
    et = res["omega_norm"] - ring_true
    r = ds.r.values
    sel = (r >= 5) & (r <= 95)
    ours_ok = sel & (ds.valid.values == 1)
    theirs_ok = sel & np.isfinite(et)
    for lo, hi in [(5, 15), (15, 30), (30, 50), (50, 70), (70, 95)]:
        m = (r >= lo) & (r < hi)
        a, b = m & ours_ok, m & theirs_ok
        ours = np.sqrt(np.mean(err[a] ** 2)) if a.any() else np.nan
        peer = np.sqrt(np.mean(et[b] ** 2)) if b.any() else np.nan
        stated = np.median(ds.omega_err.values[a] / om) if a.any() else np.nan
        print(
            f"{lo}-{hi} mm: ours {ours:.2e} ({a.sum()}/{m.sum()} rings, stated error median "
            f"{stated:.1e}); trackpy {peer:.2e} ({b.sum()} rings)"
        )
    both = ours_ok & theirs_ok
    print(
        f"each over its own rings: ours {np.sqrt(np.mean(err[ours_ok] ** 2)):.2e} "
        f"({ours_ok.sum()}), trackpy {np.sqrt(np.mean(et[theirs_ok] ** 2)):.2e} "
        f"({theirs_ok.sum()}); over the {both.sum()} rings both measure: ours "
        f"{np.sqrt(np.mean(err[both] ** 2)):.2e}, trackpy {np.sqrt(np.mean(et[both] ** 2)):.2e}"
    )


if __name__ == "__main__":
    main(float(sys.argv[1]), int(sys.argv[2]))

"""Deciding runs of `frozen_flag_criteria.md`: does the flag fall where omega0's error is short?

    python frozen_flag_decide.py M SEED0 SEED1    (slow smooth disks, 0.01-0.3 px of motion)
    python frozen_flag_decide.py Z SEED0 SEED1    (still films of the default survey)

Each film is read once (calibration given) with the code of branch ``frozen-flag``. One JSON
row per film: the true motion of the disk over the film at 5 mm (px), omega0's deviation, error
and z, and ``omega0_frozen``.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import sys
import tempfile
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import slow_disk as SD

from shearzone.piv import run_piv


def main() -> None:
    kind, s0, s1 = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    tmp = Path(tempfile.mkdtemp(prefix="frozen_flag_"))
    for seed in range(s0, s1):
        if kind == "M":
            c, move = SD.drawn_case(seed, 0.01, 0.3)
        else:
            c, _, _ = SD.S.easy_case(seed)
            c, move = dataclasses.replace(c, amplitude=0.0, fmt="png"), 0.0
        folder = tmp / f"f{seed}"
        truth = SD.F.render_case(c, folder)
        row: dict = dict(seed=seed, set=kind, grain_px=c.grain_diameter_mm / c.mm_per_px)
        row.update(frames=c.n_frames, disk_move_px=move)
        with warnings.catch_warnings(record=True) as wl:
            warnings.simplefilter("always")
            kw = dict(center_px=truth.center_px, mm_per_px=truth.mm_per_px, progress=False)
            ds = run_piv(folder, **kw)
        w = abs(ds.attrs["omega_drive"])
        dev = (float(ds.omega0_norm.item()) - truth.omega0_norm) * w
        err = float(ds.omega0_err.item())
        row.update(dev=dev, err=err, z=dev / err, frozen=int(ds.attrs["omega0_frozen"]))
        row["warned"] = any("moved only" in str(x.message) for x in wl)
        print(json.dumps(row, default=float), flush=True)
        shutil.rmtree(folder, ignore_errors=True)
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()

"""The shared disk term on the default survey's films as drawn (mostly moving disks): a report.

    python disk_frozen_moving.py SEED0 SEED1

``survey_independent.easy_case(seed)`` films (PNG, calibration given), each read with main's
disk term and the shared one, as in `disk_frozen_decide.py`. One JSON row per film: the kind,
the disk's motion over the film at 5 mm (px), and omega0's error and z both ways. Run
2026-12-24 on seeds 11700-11739 (`disk_frozen_moving_rows.jsonl`), after the merge, because
`make demo` showed omega0_err growing 1.19-1.68 times on three moving-disk runs.
"""

from __future__ import annotations

import json
import shutil
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import disk_frozen_decide as D

import shearzone.piv.halves as H
from shearzone.piv import run_piv


def omega0_row(folder: Path, truth) -> dict:
    """omega0's error (rad/s), its deviation from the truth (rad/s) and z; a still film's truth
    is 0, so no relative figures."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = run_piv(folder, center_px=truth.center_px, mm_per_px=truth.mm_per_px, progress=False)
    w = abs(ds.attrs["omega_drive"])
    dev = (float(ds.omega0_norm.item()) - truth.omega0_norm) * w
    err = float(ds.omega0_err.item())
    return dict(dev=dev, err=err, z=dev / err)


def main() -> None:
    tmp = Path(tempfile.mkdtemp(prefix="disk_moving_"))
    for seed in range(int(sys.argv[1]), int(sys.argv[2])):
        c, _, drawn = D.SD.S.easy_case(seed)
        folder = tmp / f"m{seed}"
        truth = D.F.render_case(c, folder)
        move = truth.omega0_norm * c.omega_drive * (c.n_frames - 1) / c.fps * 5.0 / c.mm_per_px
        row: dict = dict(seed=seed, kind=drawn["kind"], grain_px=c.grain_diameter_mm / c.mm_per_px)
        row.update(frames=c.n_frames, disk_move_px=move)
        shared = H.SamplingScatter.disk
        for name, disk in (("main", D.main_disk), ("shared", shared)):
            H.SamplingScatter.disk = disk
            try:
                row[name] = omega0_row(folder, truth)
            except Exception as e:  # a refusal is an outcome
                row[name] = {"error": f"{type(e).__name__}: {str(e)[:160]}"}
        H.SamplingScatter.disk = shared
        print(json.dumps(row, default=float), flush=True)
        shutil.rmtree(folder, ignore_errors=True)
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()

"""The disk term on 1000 px smooth films whose disk hardly moves (a report, not a decision).

    python disk_frozen_s1000.py SEED0 SEED1

The independent renderer's smooth bottom at 1000 x 1000 px, 0.2 mm/px, 40 frames, amplitude
0.03: the footage on which a 2026-12-23 version of the disk term grew omega0_err 1.36-2.06
times (`../2026-12-23/omega0_sampling_criteria.md`). Each film is read with main's disk term
and the branch's, as in `disk_frozen_decide.py`. Run on seeds 11600-11603
(`disk_frozen_s1000_rows.jsonl`).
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


def main() -> None:
    tmp = Path(tempfile.mkdtemp(prefix="disk_s1000_"))
    for seed in range(int(sys.argv[1]), int(sys.argv[2])):
        c = D.F.Case(size_px=(1000, 1000), mm_per_px=0.2, n_frames=40, amplitude=0.03, seed=seed)
        folder = tmp / f"s{seed}"
        truth = D.F.render_case(c, folder)
        row: dict = dict(seed=seed)
        branch = H.SamplingScatter.disk
        for name, disk in (("main", D.main_disk), ("branch", branch)):
            H.SamplingScatter.disk = disk
            row[name] = D.SD.omega0_row(folder, truth)
        H.SamplingScatter.disk = branch
        print(json.dumps(row), flush=True)
        shutil.rmtree(folder, ignore_errors=True)
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()

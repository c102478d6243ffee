"""A slowly turning central disk in mp4 video and in PNG frames: does the codec freeze it?

    python slow_disk_mp4.py SEED0 SEED1

Each draw is ``slow_disk.drawn_case(seed, 0.02, 2.0)`` (a smooth bottom whose 5 mm disk moves
0.02-2 px over the film, log-uniform), rendered twice from the same seed: as one colour mp4v
video and as grey PNG frames. Both are read with the calibration given. One JSON row per film.
A video encoder may skip macroblocks that hardly change between frames, which would freeze a
disk that moves a fraction of a pixel and read omega0 low: this is a diagnostic of that, not a
decision. Run 2026-12-24 on seeds 12100-12129 with main at 22cfb22
(`slow_disk_mp4_rows.jsonl`).
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve()
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE.parents[1] / "2026-12-23"))
sys.path.insert(0, str(HERE.parents[2]))  # bench/
import slow_disk as D  # noqa: E402
import survey_independent as S  # noqa: E402
from bench_piv_independent import F  # noqa: E402

KEEP = ("omega0_err_pct", "omega0_z", "rms", "z_rms", "beyond3", "warnings", "error")


def main() -> None:
    s0, s1 = int(sys.argv[1]), int(sys.argv[2])
    tmp = Path(tempfile.mkdtemp(prefix="slow_disk_mp4_"))
    for seed in range(s0, s1):
        c, move = D.drawn_case(seed, 0.02, 2.0)
        for fmt in ("mp4", "png"):
            cf = dataclasses.replace(c, fmt=fmt)
            folder = tmp / f"d{seed}_{fmt}"
            row = dict(
                seed=seed, fmt=fmt, mmpp=c.mm_per_px, grain_px=c.grain_diameter_mm / c.mm_per_px
            )
            row.update(frames=c.n_frames, disk_move_px=move, amp=c.amplitude)
            try:
                truth = F.render_case(cf, folder)
                got = S.read(folder, truth, auto=False)
                row.update({k: got.get(k) for k in KEEP})
            except Exception as e:  # a refusal is an outcome
                row["error"] = f"{type(e).__name__}: {str(e)[:200]}"
            print(json.dumps(row, default=float), flush=True)
            shutil.rmtree(folder, ignore_errors=True)
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()

"""The default survey's films as H.264 video: are the errors honest? (a probe, not a decision)

    python h264_probe.py still|moving SEED0 SEED1 CRF AVPYTHON

`survey_independent.easy_case(seed)`, at rest or as drawn, rendered as PNG frames, encoded by
`h264_encode.py` (run with AVPYTHON, a Python with PyAV) and read from the video with the true
axis and scale given, with the blocks' test off and on (`gop_blocks_decide.reading`). One JSON
row per film. Run 2026-12-24 ~19:45 UTC on main (f596a33), CRF 18, seeds 12700-12719
(`h264_probe_rows.jsonl`).
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve()
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE.parents[1] / "2026-12-23"))
sys.path.insert(0, str(HERE.parents[2]))  # bench/
import survey_independent as S  # noqa: E402
from bench_piv_independent import F  # noqa: E402
from gop_blocks_decide import reading  # noqa: E402


def main() -> None:
    mode, s0, s1, crf, avpy = (
        sys.argv[1],
        int(sys.argv[2]),
        int(sys.argv[3]),
        sys.argv[4],
        sys.argv[5],
    )
    tmp = Path(tempfile.mkdtemp(prefix="h264_probe_"))
    for seed in range(s0, s1):
        c, _, drawn = S.easy_case(seed)
        c = dataclasses.replace(c, fmt="png", **({"amplitude": 0.0} if mode == "still" else {}))
        folder = tmp / f"f{seed}"
        row = dict(
            seed=seed, mode=mode, kind=drawn["kind"] if mode == "moving" else "still", crf=crf
        )
        row.update(mmpp=c.mm_per_px, grain_px=c.grain_diameter_mm / c.mm_per_px, frames=c.n_frames)
        try:
            truth = F.render_case(c, folder)
            video = folder / "footage.mp4"
            subprocess.run(
                [
                    avpy,
                    str(HERE.parent / "h264_encode.py"),
                    str(folder),
                    str(video),
                    str(c.fps),
                    crf,
                ],
                check=True,
            )
            row["png"] = reading(folder, truth, block_check=True)
            row["h264_off"] = reading(video, truth, block_check=False)
            row["h264_on"] = reading(video, truth, block_check=True)
        except Exception as e:  # a refusal is an outcome
            row["error"] = f"{type(e).__name__}: {str(e)[:200]}"
        print(json.dumps(row, default=float), flush=True)
        shutil.rmtree(folder, ignore_errors=True)
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()

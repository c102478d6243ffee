"""Still films as an intra-frame video (MJPG in AVI): do they keep PNG's honest errors?

    python still_mjpg.py SEED0 SEED1

The draws of ``still_codec_survey.py`` (the default survey's, at rest), rendered as PNG
frames, then written frame by frame into one MJPG video (OpenCV's writer, colour); both read
with the calibration given. One JSON row per film (``png`` and ``mjpg`` judgements). Run
2026-12-24 on seeds 11000-11014 (`still_mjpg_rows.jsonl`), beside the mp4 rows of the same
draws in `still_codec_mp4_rows.jsonl`.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve()
sys.path.insert(0, str(HERE.parents[1] / "2026-12-23"))
sys.path.insert(0, str(HERE.parents[2]))  # bench/
import cv2  # noqa: E402
import survey_independent as S  # noqa: E402
from bench_piv_independent import F  # noqa: E402

from shearzone.piv import run_piv  # noqa: E402

KEEP = ("omega0_z", "rms", "z_rms", "beyond3", "warnings")


def main() -> None:
    s0, s1 = int(sys.argv[1]), int(sys.argv[2])
    tmp = Path(tempfile.mkdtemp(prefix="still_mjpg_"))
    for seed in range(s0, s1):
        c, _, _ = S.easy_case(seed)
        c = dataclasses.replace(c, fmt="png", amplitude=0.0)
        folder = tmp / f"f{seed}"
        truth = F.render_case(c, folder)
        row: dict = dict(seed=seed, mmpp=c.mm_per_px, grain_px=c.grain_diameter_mm / c.mm_per_px)
        row["frames"] = c.n_frames
        row["png"] = {k: v for k, v in S.read(folder, truth, auto=False).items() if k in KEEP}
        video = tmp / f"v{seed}"
        video.mkdir()
        frames = sorted(folder.glob("frame*.png"), key=lambda p: int(p.stem[5:]))  # unpadded
        first = cv2.imread(str(frames[0]), cv2.IMREAD_GRAYSCALE)
        h, w = first.shape
        writer = cv2.VideoWriter(
            str(video / "footage.avi"), cv2.VideoWriter_fourcc(*"MJPG"), c.fps, (w, h)
        )
        for f in frames:
            writer.write(cv2.cvtColor(cv2.imread(str(f), cv2.IMREAD_GRAYSCALE), cv2.COLOR_GRAY2BGR))
        writer.release()
        exp = folder / "experiment.toml"  # fps, omega_drive, the cell: the frames' own

        def piv(src, _v=video / "footage.avi", _e=exp, **kw):
            return run_piv(_v, experiment=_e, **kw)

        S.run_piv = piv
        row["mjpg"] = {k: v for k, v in S.read(video, truth, auto=False).items() if k in KEEP}
        S.run_piv = run_piv
        print(json.dumps(row, default=float), flush=True)
        shutil.rmtree(folder, ignore_errors=True)
        shutil.rmtree(video, ignore_errors=True)
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()

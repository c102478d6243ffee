"""Videos whose container records a camera's lost frames: are they measured in time?

    python video_times.py make [--codec png-mov] SEED0 N ROOT   # render, write the videos
    python video_times.py read ROOT [NCDIR]      # read every video: one JSON row per video
    python video_times.py --compare DIR_A DIR_B  # the whole films' piv.nc, two codes

``make``: each film is the default survey's draw (`survey_independent.easy_case`, calibration
given), written as three OpenCV mp4v videos, each with the film's `experiment.toml`:

- ``full``: every frame, at the constant rate OpenCV's writer gives;
- ``drop1``: the middle frame left out, and the container's frame times those of a camera
  that lost it (``tests/video_gaps.lose_frames``: the frame before it lasts two periods);
- ``drop3``: three frames left out, at a quarter, a half and three quarters.

``--codec png-mov``: the videos' images written losslessly instead (PNG images in a QuickTime
``footage.mov``, OpenCV fourcc ``png ``), so that only the frames' times are judged.

``read``: `survey_independent.read` on each video (its numbers, warnings and refusals), and,
with NCDIR, the whole film's piv.nc written there for ``--compare``
(`dropped_frames_identical.compare`: every variable identical, every attribute of the older
file equal in the newer). Run with the code to judge on the path (``PYTHONPATH=.../src``).
Criteria and outcome: `video_times_criteria.md`.
"""

from __future__ import annotations

import json
import pickle
import shutil
import sys
import time
import warnings
from pathlib import Path
from typing import Any

import cv2

HERE = Path(__file__).resolve()
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE.parents[1] / "2026-12-23"))
sys.path.insert(0, str(HERE.parents[2]))  # bench/
sys.path.insert(0, str(HERE.parents[3] / "tests"))  # video_gaps
import survey_independent as S  # noqa: E402
from bench_piv_independent import F  # noqa: E402
from video_gaps import lose_frames  # noqa: E402

KINDS = ("full", "drop1", "drop3")


def lost_frames(kind: str, n: int) -> list[int]:
    return {"full": [], "drop1": [n // 2], "drop3": [n // 4, n // 2, 3 * n // 4]}[kind]


CODECS = {"mp4v": ("footage.mp4", "mp4v"), "png-mov": ("footage.mov", "png ")}


def make(seed0: int, n: int, root: Path, codec: str = "mp4v") -> None:
    name, fourcc = CODECS[codec]
    for seed in range(seed0, seed0 + n):
        c, _auto, drawn = S.easy_case(seed)
        base = root / f"png{seed}"
        truth = F.render_case(c, base)
        frames = sorted(base.glob("frame*.*"), key=lambda p: int(p.stem[5:]))
        for kind in KINDS:
            lost = lost_frames(kind, len(frames))
            folder = root / f"f{seed}_{kind}"
            folder.mkdir(parents=True, exist_ok=True)
            shutil.copy(base / "experiment.toml", folder / "experiment.toml")
            first = cv2.imread(str(frames[0]), cv2.IMREAD_GRAYSCALE)
            h, w = first.shape
            video = folder / name
            out = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*fourcc), c.fps, (w, h))
            if not out.isOpened():
                raise OSError("cannot open an mp4 writer")
            for i, f in enumerate(frames):
                if i not in lost:
                    grey = cv2.imread(str(f), cv2.IMREAD_GRAYSCALE)
                    out.write(cv2.cvtColor(grey, cv2.COLOR_GRAY2BGR))
            out.release()
            if lost:
                lose_frames(video, len(frames), lost)
            meta = dict(
                seed=seed, variant=kind, frames=len(frames), lost=lost, codec=codec, **drawn
            )
            (folder / "meta.json").write_text(json.dumps(meta, default=float))
            with open(folder / "truth.pkl", "wb") as fh:
                pickle.dump(truth, fh)
        shutil.rmtree(base)
        print(seed, flush=True)


def read(root: Path, ncdir: Path | None) -> None:
    from shearzone.piv import run_piv

    if ncdir is not None:
        ncdir.mkdir(parents=True, exist_ok=True)
    for folder in sorted(root.glob("f*_*"), key=lambda p: (p.name.split("_")[0], p.name)):
        meta = json.loads((folder / "meta.json").read_text())
        with open(folder / "truth.pkl", "rb") as fh:
            truth = pickle.load(fh)
        row: dict[str, Any] = dict(meta)
        t0 = time.time()
        try:
            row.update(S.read(folder, truth, auto=False))
        except Exception as e:  # refusals are outcomes
            row["error"] = f"{type(e).__name__}: {str(e)[:200]}"
        row["t"] = time.time() - t0
        keep = (
            "seed",
            "variant",
            "codec",
            "lost",
            "kind",
            "frames",
            "amp",
            "rms",
            "z_rms",
            "omega0_z",
            "omega0_err_pct",
            "beyond3",
            "valid",
            "n_rings",
            "warnings",
            "error",
            "t_piv",
        )
        print(json.dumps({k: row.get(k) for k in keep}, default=float), flush=True)
        if ncdir is not None and meta["variant"] == "full":
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                ds = run_piv(
                    next(folder.glob("footage.*")),
                    progress=False,
                    center_px=truth.center_px,
                    mm_per_px=truth.mm_per_px,
                )
            ds.attrs["source"] = "film"  # the path differs between the two runs
            ds.to_netcdf(ncdir / f"f{meta['seed']}.nc")


if __name__ == "__main__":
    if sys.argv[1] == "make":
        args = sys.argv[2:]
        codec = "mp4v"
        if "--codec" in args:
            k = args.index("--codec")
            codec = args[k + 1]
            del args[k : k + 2]
        make(int(args[0]), int(args[1]), Path(args[2]), codec)
    elif sys.argv[1] == "read":
        read(Path(sys.argv[2]), Path(sys.argv[3]) if len(sys.argv) > 3 else None)
    elif sys.argv[1] == "--compare":
        from dropped_frames_identical import compare

        compare(Path(sys.argv[2]), Path(sys.argv[3]))
    else:
        raise SystemExit(__doc__)

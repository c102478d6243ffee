"""Dropped and repeated frames: does the PIV notice a camera that lost or repeated frames?

    python dropped_frames.py SEED0 N [FOLDER]

Each film of the default survey's draw (calibration given, `survey_independent.easy_case`) is
read as rendered and in four damaged copies, each with the same truth (the frame rate is
unchanged; the damage is the camera's):

- ``drop1``: the middle frame's file deleted (numbering gap, one frame missing);
- ``drop3``: three files deleted, at a quarter, a half and three quarters;
- ``repeat1``: the middle frame's file overwritten with the one before it (a stalled frame);
- ``shift1``: a copy of the middle frame inserted after it, every later frame renumbered (a
  stall that delays the rest of the film by one frame).

One JSON row per film and variant: `survey_independent.read`'s numbers (ring z, the share of
valid rings beyond 3 sigma, omega0's z, warnings) or the refusal.

``--hard``: the hard survey's draws (`survey_independent.hard_case`, calibration given; frames
over 1000 px a side skipped). ``--naming numbered,unnumbered`` reads each damaged copy under
both namings (one render).
``--naming unnumbered``: each (damaged) folder's frames renamed ``x00000.png ...`` in order, so
that the names say nothing of a gap (as in a video); ``--naming mp4``: the damaged frames
written as one mp4v video (`footage.mp4`, the renderer's fps), read as a video. Run 2026-12-24
on seeds 12200-12205 (main 0e700f1, the probe) and 12210-12223 (87b222a and be720ce), numbered;
for the frame-timing change (branch `frame-timing`, `frame_timing_criteria.md`) on 12230-12235
(numbered and unnumbered) and 12260-12268 (all three namings), each run stopped once a
criterion had failed.
"""

from __future__ import annotations

import json
import shutil
import sys
import time
from pathlib import Path
from typing import Any

import cv2

HERE = Path(__file__).resolve()
sys.path.insert(0, str(HERE.parents[1] / "2026-12-23"))
sys.path.insert(0, str(HERE.parents[2]))  # bench/
import survey_independent as S  # noqa: E402
from bench_piv_independent import F  # noqa: E402


def frames(folder: Path) -> list[Path]:
    return sorted(folder.glob("frame*.*"), key=lambda p: int(p.stem[5:]))


def damage(src: Path, dst: Path, kind: str) -> None:
    shutil.copytree(src, dst)
    fs = frames(dst)
    n = len(fs)
    if kind == "drop1":
        fs[n // 2].unlink()
    elif kind == "drop3":
        for k in (n // 4, n // 2, 3 * n // 4):
            fs[k].unlink()
    elif kind == "repeat1":
        shutil.copy(fs[n // 2 - 1], fs[n // 2])
    elif kind == "shift1":
        ext = fs[0].suffix
        for f in reversed(fs[n // 2 :]):
            f.rename(dst / f"frame{int(f.stem[5:]) + 1}{ext}")
        shutil.copy(dst / f"frame{n // 2}{ext}", dst / f"frame{n // 2 + 1}{ext}")
    elif kind != "full":
        raise ValueError(kind)


def rename(folder: Path, naming: str, fps: float) -> None:
    """Give a damaged folder's frames names without gaps (`unnumbered`), or make them a video."""
    fs = frames(folder)
    if naming == "unnumbered":
        for j, f in enumerate(fs):
            f.rename(folder / f"x{j:05d}{f.suffix}")
    elif naming == "mp4":
        first = cv2.imread(str(fs[0]), cv2.IMREAD_GRAYSCALE)
        h, w = first.shape
        out = cv2.VideoWriter(
            str(folder / "footage.mp4"), cv2.VideoWriter_fourcc(*"mp4v"), fps, (w, h)
        )
        if not out.isOpened():
            raise OSError("cannot open an mp4 writer")
        for f in fs:
            out.write(cv2.cvtColor(cv2.imread(str(f), cv2.IMREAD_GRAYSCALE), cv2.COLOR_GRAY2BGR))
            f.unlink()
        out.release()
    elif naming != "numbered":
        raise ValueError(naming)


def main() -> None:
    args = sys.argv[1:]
    naming = "numbered"
    if "--naming" in args:
        k = args.index("--naming")
        naming = args[k + 1]
        del args[k : k + 2]
    namings = naming.split(",")  # several: each damaged copy read under each naming
    hard = "--hard" in args  # the hard survey's draws (frames at most 1000 px a side)
    if hard:
        args.remove("--hard")
    seed0, n = int(args[0]), int(args[1])
    root = Path(args[2]) if len(args) > 2 else Path("dropped_films")
    for seed in range(seed0, seed0 + n):
        c, _auto, drawn = S.hard_case(seed) if hard else S.easy_case(seed)
        if hard and max(c.size_px) > 1000:
            print(json.dumps(dict(seed=seed, skipped=f"frame {c.size_px} over 1000 px")))
            continue
        base = root / f"f{seed}"
        truth = F.render_case(c, base)
        for kind, name_as in (
            (k, nm) for k in ("full", "drop1", "drop3", "repeat1", "shift1") for nm in namings
        ):
            row: dict[str, Any] = dict(seed=seed, variant=kind, frames=c.n_frames, **drawn)
            folder = root / f"f{seed}_{kind}_{name_as}"
            damage(base, folder, kind)
            rename(folder, name_as, c.fps)
            row["naming"] = name_as
            t0 = time.time()
            try:
                row.update(S.read(folder, truth, auto=False))
            except Exception as e:  # refusals are outcomes
                row["error"] = f"{type(e).__name__}: {str(e)[:200]}"
            row["t"] = time.time() - t0
            keep = (
                "seed",
                "naming",
                "variant",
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
                "timing_check_rings",
                "frames_retimed",
                "frames_missing",
                "t",
            )
            print(json.dumps({k: row.get(k) for k in keep}, default=float), flush=True)
            shutil.rmtree(folder, ignore_errors=True)
        shutil.rmtree(base, ignore_errors=True)


if __name__ == "__main__":
    main()

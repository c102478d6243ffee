"""One process: median wall of measure_profile, run_piv and a one-thread decode on one PNG folder.

    PYTHONPATH=CODE/src python piv_speed_ab_one.py FOLDER REPEATS

Run 2026-12-24 11:05 UTC alternately on 7c612b3 (the code of 2026-12-18's speed figures, a
worktree) and main, three processes each, on `bench_piv.py --speed`'s clean 1000 px footage
(`piv_speed_ab_rows.jsonl`).
"""

from __future__ import annotations

import json
import statistics
import sys
import time
import warnings
from pathlib import Path

import cv2
import xarray as xr

import shearzone
from shearzone.piv import FrameSequence, measure_profile, run_piv


def main() -> None:
    out, reps = Path(sys.argv[1]), int(sys.argv[2])
    truth = xr.open_dataset(out / "truth.nc")
    kw = dict(
        fps=30.0,
        omega_drive=0.13,
        center_px=(float(truth.center_px_x), float(truth.center_px_y)),
        mm_per_px=float(truth.mm_per_px),
        progress=False,
    )
    files = sorted(p for p in out.iterdir() if p.suffix == ".png")

    def read_floor() -> None:
        for p in files:
            cv2.imread(str(p), cv2.IMREAD_GRAYSCALE)

    def piv() -> None:
        measure_profile(FrameSequence(out), **kw)

    def whole() -> None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            run_piv(out, **kw)

    piv()  # warm-up
    whole()
    times: dict[str, list[float]] = {"read": [], "piv": [], "whole": []}
    for _ in range(reps):
        for name, fn in (("read", read_floor), ("piv", piv), ("whole", whole)):
            t0 = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - t0)
    med = {k: statistics.median(v) for k, v in times.items()}
    row = dict(src=shearzone.__file__, **med)
    row.update(piv_over_read=med["piv"] / med["read"], whole_over_read=med["whole"] / med["read"])
    print(json.dumps(row))


if __name__ == "__main__":
    main()

"""Per ring of an H.264 film: the share of its pixels in skipped blocks, its true motion over
the film, and how it reads (a diagnostic for a next attempt at `codec_slow_criteria.md`).

    python skip_rings_probe.py SEED CRF AVPYTHON

`survey_independent.easy_case(SEED)` as drawn, rendered as PNG, encoded by `h264_encode.py`
(run with AVPYTHON), read from the video with the true axis and scale given (main's code).
Prints one JSON row per valid ring in 5-95 mm: r, the true texture motion over the film (px),
measured / true omega, z, and the share of the ring's pixels whose 16 x 16 block repeated bit
for bit from one frame to the next, averaged over the film's consecutive pairs.
Run 2026-12-24 ~20:20 UTC on main (c1fac78), CRF 23, films 12725, 12801, 12804, 12808
(`skip_rings_probe_rows.jsonl`).
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import subprocess
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve()
sys.path.insert(0, str(HERE.parents[1] / "2026-12-23"))
sys.path.insert(0, str(HERE.parents[2]))  # bench/
import survey_independent as S  # noqa: E402
from bench_piv_independent import F  # noqa: E402

from shearzone.piv import FrameSequence, run_piv  # noqa: E402


def skipped_pixels(video: Path) -> np.ndarray:
    """Per pixel, the share of consecutive pairs in which its 16 x 16 block repeated exactly."""
    fs = FrameSequence(video)
    prev, total, n = None, None, 0
    for i in range(len(fs)):
        f = fs[i]
        if prev is not None:
            eq = f == prev
            h, w = eq.shape[0] // 16 * 16, eq.shape[1] // 16 * 16
            blk = eq[:h, :w].reshape(h // 16, 16, w // 16, 16).all(axis=(1, 3))
            full = np.zeros(eq.shape)
            full[:h, :w] = np.kron(blk, np.ones((16, 16)))
            total = full if total is None else total + full
            n += 1
        prev = f
    return total / n


def main() -> None:
    seed, crf, avpy = int(sys.argv[1]), sys.argv[2], sys.argv[3]
    c, _, drawn = S.easy_case(seed)
    c = dataclasses.replace(c, fmt="png")
    tmp = Path(tempfile.mkdtemp(prefix="skip_rings_"))
    try:
        folder = tmp / "f"
        truth = F.render_case(c, folder)
        video = folder / "footage.mp4"
        enc = [avpy, str(HERE.parent / "h264_encode.py"), str(folder), str(video)]
        subprocess.run([*enc, str(c.fps), crf], check=True)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ds = run_piv(
                video, center_px=truth.center_px, mm_per_px=truth.mm_per_px, progress=False
            )
        share = skipped_pixels(video)
        cx, cy = truth.center_px
        yy, xx = np.mgrid[0 : share.shape[0], 0 : share.shape[1]]
        rr = np.hypot(xx - cx, yy - cy) * c.mm_per_px
        r = ds.r.values
        w = abs(ds.attrs["omega_drive"])
        t = truth.omega_norm(r)
        z = (ds.omega_norm.values - t) * w / ds.omega_err.values
        span = (c.n_frames - 1) / c.fps
        for i, ri in enumerate(r):
            if not (ds.valid.values[i] == 1 and 5 <= ri <= 95 and abs(t[i]) > 0):
                continue
            lo, hi = ds.r_bounds.values[i]
            ring = (rr >= lo) & (rr < hi)
            row = dict(seed=seed, kind=drawn["kind"], crf=crf, r=float(ri))
            row.update(moved_px=float(abs(t[i]) * w * span * ri / c.mm_per_px))
            row.update(ratio=float(ds.omega_norm.values[i] / t[i]), z=float(z[i]))
            row.update(skip_share=float(share[ring].mean()) if ring.any() else None)
            print(json.dumps(row), flush=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()

"""How much of each radius band an inter-frame encoder skipped: 16 x 16 blocks whose pixels
repeat bit for bit between consecutive frames (a diagnostic for `codec_slow_criteria.md`).

    python skip_blocks_probe.py FOLDER VIDEO SEED

FOLDER holds a default-survey film's PNG frames (`survey_independent.easy_case(SEED)`, which
also gives its axis and scale) and VIDEO, the same frames encoded by `h264_encode.py`. Prints,
per 10 mm band, the share of macroblocks (aligned 16 x 16 px, by their centre's radius) that
repeat exactly from one frame to the next, for the PNG frames and for the video.

Run 2026-12-24 ~20:08 UTC on films 12725 and 12804 at CRF 23:
- 12725 (rough, 31 frames): PNG 0 everywhere; H.264 0 inside 80 mm, 0.17 at 80-90 mm and 0.72
  at 90-100 mm: the frozen outer tail (rings at 84-95 mm read 0.15-0.95 of their motion).
- 12804 (smooth, 29 frames, slow everywhere): H.264 0.54-0.77 in every band; its wrong rings
  are at 6.5-13.5 mm and 68.5 mm, and many rings under such shares read right.
Sensor noise never repeats a whole block, so the share is a direct sign of the encoder's skips.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve()
sys.path.insert(0, str(HERE.parents[1] / "2026-12-23"))
sys.path.insert(0, str(HERE.parents[2]))  # bench/
import survey_independent as S  # noqa: E402

from shearzone.piv import FrameSequence  # noqa: E402


def skip_share(src: Path, cx: float, cy: float, mm: float) -> list[tuple[int, float]]:
    fs = FrameSequence(src)
    prev, total, n = None, None, 0
    for i in range(len(fs)):
        f = fs[i]
        if prev is not None:
            eq = f == prev
            h, w = eq.shape[0] // 16 * 16, eq.shape[1] // 16 * 16
            blk = eq[:h, :w].reshape(h // 16, 16, w // 16, 16).all(axis=(1, 3))
            total = blk.astype(float) if total is None else total + blk
            n += 1
        prev = f
    share = total / n
    yy, xx = np.mgrid[0 : share.shape[0], 0 : share.shape[1]]
    r = np.hypot(xx * 16 + 7.5 - cx, yy * 16 + 7.5 - cy) * mm
    return [(lo, float(share[(r >= lo) & (r < lo + 10)].mean())) for lo in range(0, 100, 10)]


def main() -> None:
    folder, video, seed = Path(sys.argv[1]), sys.argv[2], int(sys.argv[3])
    c, _, _ = S.easy_case(seed)
    cx = c.size_px[0] / 2 + c.center_offset_px[0]
    cy = c.size_px[1] / 2 + c.center_offset_px[1]
    for src in (folder, folder / video):
        print(src.name)
        for lo, s in skip_share(src, cx, cy, c.mm_per_px):
            print(f"   r {lo:3d}-{lo + 10:3d} mm: skipped-block share {s:.3f}")


if __name__ == "__main__":
    main()

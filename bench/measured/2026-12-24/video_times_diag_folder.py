"""The same film and lost frames as `video_times.py`, as a numbered PNG folder (no codec).

    python video_times_diag_folder.py SEED

A diagnostic of the second deciding run of `video_times_criteria.md`: is a damaged video's
ring RMS z the timing's or the codec's? The film is `survey_independent.easy_case(SEED)`; the
frames of `video_times.lost_frames` are deleted from the folder, which main measures in time
by their numbers (87b222a). Prints one line per variant.
"""

from __future__ import annotations

import shutil
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve()
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE.parents[1] / "2026-12-23"))
sys.path.insert(0, str(HERE.parents[2]))  # bench/
import survey_independent as S  # noqa: E402
from bench_piv_independent import F  # noqa: E402
from video_times import KINDS, lost_frames  # noqa: E402


def main(seed: int) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        c, _auto, _drawn = S.easy_case(seed)
        base = root / "png"
        truth = F.render_case(c, base)
        frames = sorted(base.glob("frame*.*"), key=lambda p: int(p.stem[5:]))
        for kind in KINDS:
            lost = lost_frames(kind, len(frames))
            folder = root / kind
            shutil.copytree(base, folder)
            for k in lost:
                (folder / frames[k].name).unlink()
            r = S.read(folder, truth, auto=False)
            print(
                seed,
                kind,
                lost,
                f"z_rms {r['z_rms']:.2f} beyond {r['beyond3']:.3f} omega0_z {r['omega0_z']:+.2f}",
                flush=True,
            )


if __name__ == "__main__":
    main(int(sys.argv[1]))

"""Still films of the default survey's draws in one format: are their errors honest?

    python still_codec_survey.py FMT SEED0 SEED1

The draw is ``survey_independent.easy_case(seed)`` with the surface at rest (amplitude 0),
written as FMT (mp4: one colour mp4v video; png: grey frames), read with the calibration
given. One JSON row per film on stdout. Run 2026-12-24 on seeds 11000-11029 in mp4 and png
(`still_codec_mp4_rows.jsonl`, `still_codec_png_rows.jsonl`), a diagnostic, not a decision.

``--halves`` also prints, per film, the pooled halves test of the blocks of pairs: for every
ring and lag whose 8 blocks all converged, ``F = 2 D^2 / s_w^2`` with ``D`` the difference of
the means of the first and last four blocks and ``s_w^2`` the variance within those halves;
F follows F(1, 6) (mean 1.5, median 0.515) when the blocks are independent.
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
import numpy as np  # noqa: E402
import survey_independent as S  # noqa: E402
from bench_piv_independent import F  # noqa: E402

import shearzone.piv.rings as rings  # noqa: E402


def main() -> None:
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    halves = "--halves" in sys.argv
    fmt, s0, s1 = args[0], int(args[1]), int(args[2])
    blocks: list[np.ndarray] = []
    if halves:
        orig = rings._block_scatter

        def spy(phis, oks, n_blocks, nk, pk, p):
            out = orig(phis, oks, n_blocks, nk, pk, p)
            if out.ok and len(phis) == n_blocks == 8 and all(oks):
                blocks.append(np.asarray(phis, float))
            return out

        rings._block_scatter = spy
    tmp = Path(tempfile.mkdtemp(prefix="still_codec_"))
    for seed in range(s0, s1):
        c, _, _ = S.easy_case(seed)
        c = dataclasses.replace(c, fmt=fmt, amplitude=0.0)
        folder = tmp / f"f{seed}"
        truth = F.render_case(c, folder)
        blocks.clear()
        row = S.read(folder, truth, auto=False)
        out = dict(seed=seed, fmt=fmt, mmpp=c.mm_per_px, grain_px=c.grain_diameter_mm / c.mm_per_px)
        out["frames"] = c.n_frames
        keys = ("omega0_abs", "omega0_z", "rms", "z_rms", "beyond3", "warnings")
        out.update({k: row[k] for k in keys})
        if halves and blocks:
            a = np.array(blocks)
            d = a[:, :4].mean(1) - a[:, 4:].mean(1)
            sw = (a[:, :4].var(1, ddof=1) + a[:, 4:].var(1, ddof=1)) / 2
            f = 2 * d**2 / sw
            out.update(halves_f_mean=float(f.mean()), halves_f_median=float(np.median(f)))
        print(json.dumps(out, default=float), flush=True)
        shutil.rmtree(folder, ignore_errors=True)
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()

"""Deciding runs of `codec_hidden_criteria.md`: each film rendered once, read with the check
off (main's behaviour) and on.

    python codec_hidden_decide.py h264|mp4v|h264-still SEED0 SEED1 AVPYTHON [CRF]

`survey_independent.easy_case(seed)` as drawn (``h264``, ``mp4v``) or at rest
(``h264-still``); H.264 at CRF (default 23) via `h264_encode.py` (run with AVPYTHON, a Python
with PyAV), mp4v by the independent renderer (OpenCV's writer). Read with the true axis and
scale given, with `codec_hidden_check` off and on (the blocks' test on in both). One JSON row
per film: per reading the ring RMS z and share beyond 3 sigma over valid rings in 5-95 mm, the
valid rings there, their median omega_err, omega0's z and `codec_hidden_rings`. Run
2026-12-24 on branch codec-hidden: H2 = h264 12900-12920, Z2 = h264-still 12920-12925,
M2 = mp4v 12925-12935, C2 = h264 12935-12945 at CRF 28 (`codec_hidden_decide_rows.jsonl`).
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

HERE = Path(__file__).resolve()
sys.path.insert(0, str(HERE.parents[1] / "2026-12-23"))
sys.path.insert(0, str(HERE.parents[2]))  # bench/
import numpy as np  # noqa: E402
import survey_independent as S  # noqa: E402
from bench_piv_independent import F  # noqa: E402

from shearzone.piv import run_piv  # noqa: E402


def reading(src: Path, truth, *, check: bool) -> dict:
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        ds = run_piv(
            src,
            center_px=truth.center_px,
            mm_per_px=truth.mm_per_px,
            codec_hidden_check=check,
            progress=False,
        )
    r = ds.r.values
    band = (r >= 5) & (r <= 95)
    sel = (ds.valid.values == 1) & band
    w = abs(ds.attrs["omega_drive"])
    z = (ds.omega_norm.values - truth.omega_norm(r)) * w / ds.omega_err.values
    t0 = truth.omega0_norm * w
    z0 = (float(ds.omega0_norm) * w - t0) / float(ds.omega0_err)
    return dict(
        z_rms=float(np.sqrt(np.mean(z[sel] ** 2))) if sel.any() else None,
        beyond3=float(np.mean(np.abs(z[sel]) > 3)) if sel.any() else None,
        beyond_r=[float(x) for x in r[sel & (np.abs(z) > 3)]],
        valid=int(sel.sum()),
        omega0_z=z0,
        codec_hidden_rings=int(ds.attrs["codec_hidden_rings"]),
        err_median=float(np.median(ds.omega_err.values[sel])) if sel.any() else None,
        warnings=sorted({str(x.message)[:90] for x in said}),
    )


def main() -> None:
    mode, s0, s1, avpy = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
    crf = sys.argv[5] if len(sys.argv) > 5 else "23"
    tmp = Path(tempfile.mkdtemp(prefix="codec_hidden_"))
    for seed in range(s0, s1):
        c, _, drawn = S.easy_case(seed)
        still = mode == "h264-still"
        fmt = "mp4" if mode == "mp4v" else "png"
        c = dataclasses.replace(c, fmt=fmt, **({"amplitude": 0.0} if still else {}))
        folder = tmp / f"f{seed}"
        row = dict(seed=seed, mode=mode, kind="still" if still else drawn["kind"], crf=crf)
        row.update(mmpp=c.mm_per_px, grain_px=c.grain_diameter_mm / c.mm_per_px)
        row.update(frames=c.n_frames)
        try:
            truth = F.render_case(c, folder)
            video = folder / "footage.mp4"
            if mode != "mp4v":
                enc = [avpy, str(HERE.parent / "h264_encode.py"), str(folder), str(video)]
                subprocess.run([*enc, str(c.fps), crf], check=True)
            row["main"] = reading(video, truth, check=False)
            row["branch"] = reading(video, truth, check=True)
        except Exception as e:  # a refusal is an outcome
            row["error"] = f"{type(e).__name__}: {str(e)[:200]}"
        print(json.dumps(row, default=float), flush=True)
        shutil.rmtree(folder, ignore_errors=True)
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()

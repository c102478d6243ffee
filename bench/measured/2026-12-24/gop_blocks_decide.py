"""Deciding runs of `gop_blocks_criteria.md`: each film rendered once as mp4v, read both ways.

    python gop_blocks_decide.py still|moving SEED0 SEED1

`survey_independent.easy_case(seed)` (the default survey's draw), at rest (``still``) or as
drawn (``moving``), written as one OpenCV mp4v video, read with the true axis and scale given,
with `block_check` off (main's behaviour: the factor is never applied) and on (the branch).
One JSON row per film: per reading the ring RMS z over valid rings in 5-95 mm, the share beyond
3 sigma, omega0's z, the median ring omega_err, Q and the factor. Run 2026-12-24 on branch
gop-blocks, S1 = still 12500-12530, S2 = moving 12530-12550 (`gop_blocks_decide_rows.jsonl`).
"""

from __future__ import annotations

import dataclasses
import json
import shutil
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


def reading(src: Path, truth, *, block_check: bool) -> dict:
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        ds = run_piv(
            src,
            center_px=truth.center_px,
            mm_per_px=truth.mm_per_px,
            block_check=block_check,
            progress=False,
        )
    r = ds.r.values
    sel = (ds.valid.values == 1) & (r >= 5) & (r <= 95)
    w = abs(ds.attrs["omega_drive"])
    z = (ds.omega_norm.values - truth.omega_norm(r)) * w / ds.omega_err.values
    t0 = truth.omega0_norm * w
    z0 = (float(ds.omega0_norm) * w - t0) / float(ds.omega0_err)
    return dict(
        z_rms=float(np.sqrt(np.mean(z[sel] ** 2))),
        beyond3=float(np.mean(np.abs(z[sel]) > 3)),
        omega0_z=z0,
        err_median=float(np.median(ds.omega_err.values[sel])),
        valid=int(sel.sum()),
        q=float(ds.attrs["block_correlation_q"]),
        factor=float(ds.attrs["block_error_factor"]),
        warnings=sorted({str(x.message)[:90] for x in said}),
    )


def main() -> None:
    mode, s0, s1 = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    tmp = Path(tempfile.mkdtemp(prefix="gop_blocks_"))
    for seed in range(s0, s1):
        c, _, drawn = S.easy_case(seed)
        c = dataclasses.replace(c, fmt="mp4", **({"amplitude": 0.0} if mode == "still" else {}))
        folder = tmp / f"f{seed}"
        row = dict(seed=seed, mode=mode, kind=drawn["kind"] if mode == "moving" else "still")
        row.update(mmpp=c.mm_per_px, grain_px=c.grain_diameter_mm / c.mm_per_px)
        row.update(frames=c.n_frames)
        try:
            truth = F.render_case(c, folder)
            src = folder / "footage.mp4"
            row["main"] = reading(src, truth, block_check=False)
            row["branch"] = reading(src, truth, block_check=True)
        except Exception as e:  # a refusal is an outcome
            row["error"] = f"{type(e).__name__}: {str(e)[:200]}"
        print(json.dumps(row, default=float), flush=True)
        shutil.rmtree(folder, ignore_errors=True)
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()

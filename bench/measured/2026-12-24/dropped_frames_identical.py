"""Gapless films read the same before and after the frame-times change (criterion 3).

    python dropped_frames_identical.py SEED0 N OUTDIR            # write OUTDIR/f{seed}.nc
    python dropped_frames_identical.py --compare DIR_A DIR_B     # compare two such folders

The films are `dropped_frames.py`'s `full` films (`survey_independent.easy_case`, calibration
given). Run once with main's code on the path (a worktree: ``PYTHONPATH=.../src``) and once
with the change, then ``--compare``: every variable must be identical, values and attributes,
and every global attribute of the older file equal in the newer one; attributes only the newer
file has are listed.
"""

from __future__ import annotations

import shutil
import sys
import warnings
from pathlib import Path

HERE = Path(__file__).resolve()
sys.path.insert(0, str(HERE.parents[1] / "2026-12-23"))
sys.path.insert(0, str(HERE.parents[2]))  # bench/
import numpy as np  # noqa: E402
import survey_independent as S  # noqa: E402
import xarray as xr  # noqa: E402
from bench_piv_independent import F  # noqa: E402

from shearzone.piv import run_piv  # noqa: E402


def write(seed0: int, n: int, out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    for seed in range(seed0, seed0 + n):
        c, _auto, _drawn = S.easy_case(seed)
        folder = out / f"film{seed}"
        truth = F.render_case(c, folder)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ds = run_piv(
                folder, progress=False, center_px=truth.center_px, mm_per_px=truth.mm_per_px
            )
        ds.attrs["source"] = "film"  # the folder's path differs between the two runs
        ds.to_netcdf(out / f"f{seed}.nc")
        shutil.rmtree(folder)
        print(seed, flush=True)


def _same(x, y) -> bool:
    """Equal values (NaN equal to NaN)."""
    if isinstance(x, str) or isinstance(y, str):
        return x == y
    return bool(np.array_equal(x, y, equal_nan=True))


def compare(a: Path, b: Path) -> None:
    bad = 0
    for fa in sorted(a.glob("f*.nc")):
        da, db = xr.open_dataset(fa), xr.open_dataset(b / fa.name)
        same_vars = all(da[v].identical(db[v]) for v in da.variables) and set(da.variables) == set(
            db.variables
        )
        same_attrs = all(k in db.attrs and _same(da.attrs[k], db.attrs[k]) for k in da.attrs)
        new = sorted(set(db.attrs) - set(da.attrs))
        extra = {k: db.attrs[k] for k in new}
        ok = same_vars and same_attrs
        bad += not ok
        print(fa.name, "identical" if ok else "DIFFERENT", "new attributes:", extra)
    print("all identical" if bad == 0 else f"{bad} differ")


if __name__ == "__main__":
    if sys.argv[1] == "--compare":
        compare(Path(sys.argv[2]), Path(sys.argv[3]))
    else:
        write(int(sys.argv[1]), int(sys.argv[2]), Path(sys.argv[3]))

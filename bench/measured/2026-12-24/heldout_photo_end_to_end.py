"""End to end on the held-out photograph (``heldout_photo_criteria.md``, cases E1-E3).

    python heldout_photo_end_to_end.py OUT.jsonl FILMS_DIR

Renders each case with ``tests/photo_footage.py`` into FILMS_DIR/<case> (kept), runs
``run_piv`` (axis and scale given, or nothing given for E2) and appends one JSON row: the
share of valid rings in 5-95 mm, the share beyond 3 stated sigma, RMS z, omega0 and its z, the
calibration's errors, the warnings, or the refusal.
"""

import json
import math
import sys
import time
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve()
sys.path.insert(0, str(HERE.parents[3] / "tests"))
import photo_footage as P  # noqa: E402
from test_piv_wall_photos import _case, _judge  # noqa: E402

from shearzone.errors import CalibrationError  # noqa: E402
from shearzone.piv import run_piv  # noqa: E402

BASE = dict(photo="colloids", wall="dark", zoom=1.0, n_frames=20, supersample=3, seed=31)
CASES = {
    "E1": dict(BASE, write_calibration=True),
    "E2": dict(BASE),
    "E3": dict(BASE, write_calibration=True, amplitude=0.03, n_frames=100),
}


def main() -> None:
    out_path, films = Path(sys.argv[1]), Path(sys.argv[2])
    for name, kw in CASES.items():
        case = _case(**kw)
        folder = films / name
        t0 = time.time()
        truth = P.render_photo_case(case, folder)
        row = dict(case=name, **{k: v for k, v in kw.items()}, t_render=time.time() - t0)
        with warnings.catch_warnings(record=True) as said:
            warnings.simplefilter("always")
            try:
                t0 = time.time()
                ds = run_piv(folder, progress=False)
                row["t_piv"] = time.time() - t0
            except CalibrationError as exc:
                row["refused"] = str(exc)
                ds = None
        row["warnings"] = [str(w.message) for w in said]
        if ds is not None:
            row.update(_judge(ds, truth, 5.0, 95.0))
            # as bench_piv_independent.evaluate: normalised, the error over |Omega|
            w0 = float(ds.omega0_norm.item())
            e0 = float(ds.omega0_err.item()) / abs(ds.attrs["omega_drive"])
            row.update(
                omega0_norm=w0,
                omega0_norm_true=float(truth.omega0_norm),
                omega0_z=(w0 - truth.omega0_norm) / e0 if np.isfinite(w0) else math.nan,
                center_source=ds.attrs["center_source"],
                centre_err_px=math.hypot(
                    ds.attrs["center_px_x"] - truth.center_px[0],
                    ds.attrs["center_px_y"] - truth.center_px[1],
                ),
                scale_err_pct=100 * (ds.attrs["mm_per_px"] / case.mm_per_px - 1),
                scale_rel_err_stated=ds.attrs["calibration_scale_rel_err"],
                axis_err_stated_px=ds.attrs["calibration_axis_err_px"],
            )
        with out_path.open("a") as out:
            out.write(json.dumps(row) + "\n")
        print(name, {k: row.get(k) for k in ("valid", "beyond3", "rms_z", "omega0_z", "refused")})


if __name__ == "__main__":
    main()

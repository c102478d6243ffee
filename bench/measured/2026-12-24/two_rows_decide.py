"""The deciding runs of ``two_rows_criteria.md``: survey films read by one version of the code.

    python two_rows_decide.py LABEL OUT.jsonl FILMS_DIR SEED...

Renders ``survey_independent.hard_case(seed)`` as the hard survey does (its own framing and
calibration) into FILMS_DIR/d<seed> unless it is there (kept, so that two versions read the
same frames), reads it with ``survey_independent.read`` and appends one JSON row, with the
per-ring omega_err and validity for the cost criterion. The code is whatever ``shearzone`` the
PYTHONPATH gives (main in a worktree for the A/B).
"""

import json
import pickle
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve()
sys.path.insert(0, str(HERE.parents[1] / "2026-12-23"))
sys.path.insert(0, str(HERE.parents[2]))  # bench/
import warnings  # noqa: E402

from survey_independent import F, hard_case, read  # noqa: E402

import shearzone  # noqa: E402
from shearzone.piv import run_piv  # noqa: E402


def main() -> None:
    label, out_path, films = sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3])
    for s in map(int, sys.argv[4:]):
        c, auto, drawn = hard_case(s)
        folder = films / f"d{s}"
        tfile = folder / "truth.pkl"
        row = dict(seed=s, code=label, path=shearzone.__file__, auto=auto, mmpp=c.mm_per_px)
        row.update(drawn, grain_px=c.grain_diameter_mm / c.mm_per_px, frames=c.n_frames)
        if not tfile.exists():
            t0 = time.time()
            tfile.parent.mkdir(parents=True, exist_ok=True)
            truth = F.render_case(c, folder)
            tfile.write_bytes(pickle.dumps(truth))
            row["t_render"] = time.time() - t0
        truth = pickle.loads(tfile.read_bytes())
        try:
            row.update(read(folder, truth, auto=auto))
            kw = {} if auto else dict(center_px=truth.center_px, mm_per_px=truth.mm_per_px)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                ds = run_piv(folder, progress=False, **kw)
            r = ds.r.values
            row.update(
                r=r.tolist(),
                ring_valid=ds.valid.values.tolist(),
                ring_err=(ds.omega_err.values / abs(ds.attrs["omega_drive"])).tolist(),
                omega0_norm=float(ds.omega0_norm),
            )
        except Exception as e:  # refusals are outcomes
            row["error"] = f"{type(e).__name__}: {str(e)[:200]}"
        with out_path.open("a") as out:
            out.write(json.dumps(row, default=float) + "\n")
        print(s, label, {k: row.get(k) for k in ("beyond3", "omega0_z", "z_rms", "error")})


if __name__ == "__main__":
    main()

"""Deciding runs of the halves test (`block_halves_criteria.md`): each film read both ways.

    python block_halves_decide.py SET SEED0 SEED1 [FOLDER]

SET: ``still-mp4`` (default draws at rest, mp4), ``mp4`` (default draws as drawn, mp4),
``png`` (default draws as drawn, PNG), ``hard`` (hard draws as drawn, ``--max-side 900``).
Needs branch ``block-halves`` (91d8e38), which has ``PivParams.block_check``; main has none
(the change failed its criteria). Each film is rendered once and read with ``block_check``
off (main's behaviour) and on; one JSON row per film on stdout: ``survey_independent.read``'s
judgement for each, the pooled Q and factor, and the median ratio of omega_err (on over off)
over rings valid in both.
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

from shearzone.piv import run_piv  # noqa: E402

KEEP = ("rms", "z_rms", "beyond3", "omega0_z", "valid", "warnings", "error")


def draw(kind: str, seed: int):
    if kind == "hard":
        c, auto, _ = S.hard_case(seed)
        return c, auto
    c, _, _ = S.easy_case(seed)
    if kind == "still-mp4":
        return dataclasses.replace(c, fmt="mp4", amplitude=0.0), False
    return dataclasses.replace(c, fmt="mp4" if kind == "mp4" else "png"), False


def main() -> None:
    kind, s0, s1 = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    tmp = Path(sys.argv[4]) if len(sys.argv) > 4 else Path(tempfile.mkdtemp(prefix="halves_"))
    for seed in range(s0, s1):
        c, auto = draw(kind, seed)
        row: dict = dict(seed=seed, set=kind, auto=auto, fmt=c.fmt, mmpp=c.mm_per_px)
        row.update(grain_px=c.grain_diameter_mm / c.mm_per_px, frames=c.n_frames)
        if kind == "hard" and max(c.size_px) > 900:
            row["skipped"] = f"frame {c.size_px} over --max-side 900"
            print(json.dumps(row), flush=True)
            continue
        folder = tmp / f"f{seed}"
        try:
            truth = F.render_case(c, folder)
        except Exception as e:  # a draw the renderer refuses
            row["error"] = f"render: {type(e).__name__}: {e}"
            print(json.dumps(row), flush=True)
            continue
        sets = {}
        for name, on in (("main", False), ("branch", True)):
            got = {}

            def piv(src, _on=on, _got=got, **kw):
                _got["ds"] = run_piv(src, block_check=_on, **kw)
                return _got["ds"]

            S.run_piv = piv
            try:
                out = S.read(folder, truth, auto=auto)
            except Exception as e:  # refusals are outcomes
                out = {"error": f"{type(e).__name__}: {str(e)[:160]}"}
            row[name] = {k: out[k] for k in KEEP if k in out}
            sets[name] = got.get("ds")
        b = sets["branch"]
        if b is not None:
            row["q"] = b.attrs["block_halves_q"]
            row["factor"] = b.attrs["block_error_factor"]
        if sets["main"] is not None and b is not None:
            both = (sets["main"].valid.values == 1) & (b.valid.values == 1)
            ratio = b.omega_err.values[both] / sets["main"].omega_err.values[both]
            row["err_ratio_median"] = float(np.median(ratio)) if both.any() else None
            o0m, o0b = sets["main"].omega0_err.item(), b.omega0_err.item()
            row["omega0_err_ratio"] = o0b / o0m if o0m > 0 else None
        print(json.dumps(row, default=float), flush=True)
        shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()

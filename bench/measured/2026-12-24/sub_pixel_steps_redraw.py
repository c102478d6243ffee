"""Film 10307 of the hard auto survey, its packing redrawn, with 4 x 4 or 8 x 8 supersampling.

    SS=4 python sub_pixel_steps_redraw.py 10307 [PACK_SEED]

The survey's draw for the seed (`survey_independent.hard_case`, framed as ``--auto``), read with
the true axis and scale given; PACK_SEED replaces the case's seed (the packing, the grains'
looks, the noise), nothing else. SS sets the renderer's supersampling grid: a scratch copy of
`tests/independent_footage.py` with ``ss = 4`` read from the environment. One JSON row.
Run 2026-12-24 19:00 UTC on main (346e1fe): PACK_SEED none and 1-6, SS 4 and 8
(`sub_pixel_steps_redraw_rows.jsonl`).
"""

from __future__ import annotations

import dataclasses
import importlib.util
import json
import os
import shutil
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve()
ROOT = HERE.parents[3]
sys.path.insert(0, str(HERE.parents[1] / "2026-12-23"))
sys.path.insert(0, str(HERE.parents[2]))  # bench/
import survey_independent as S  # noqa: E402


def _renderer():
    src = (ROOT / "tests" / "independent_footage.py").read_text()
    old = "    ss = 4\n"
    assert old in src
    src = src.replace(old, '    ss = int(__import__("os").environ.get("SS", "4"))\n')
    path = Path(tempfile.mkdtemp()) / "independent_footage_ss.py"
    path.write_text(src)
    spec = importlib.util.spec_from_file_location("independent_footage_ss", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # numba and dataclasses look the module up
    spec.loader.exec_module(mod)
    return mod


def main() -> None:
    seed = int(sys.argv[1])
    pack = int(sys.argv[2]) if len(sys.argv) > 2 else None
    F = _renderer()
    S.F = F
    c, _auto, _drawn = S.hard_case(seed)
    c = dataclasses.replace(c, size_px=S.auto_frame_px(c.mm_per_px, c.size_px[0] / c.size_px[1]))
    if pack is not None:
        c = dataclasses.replace(c, seed=pack)
    folder = Path(tempfile.mkdtemp()) / "f"
    try:
        truth = F.render_case(c, folder)
        row = S.read(folder, truth, auto=False)
    finally:
        shutil.rmtree(folder.parent, ignore_errors=True)
    out = dict(seed=seed, pack=pack, ss=int(os.environ.get("SS", "4")))
    out.update(grain_px=c.grain_diameter_mm / c.mm_per_px, frames=c.n_frames, psf=c.psf_sigma_px)
    keep = ("omega0_err_pct", "omega0_z", "z_rms", "beyond3", "beyond_r", "warnings")
    out.update({k: row.get(k) for k in keep})
    print(json.dumps(out, default=float))


if __name__ == "__main__":
    main()

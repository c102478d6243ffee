"""Calibration only, on 5 frames of the hard survey's draws, framed as for auto-calibration.

    python dark_wall_calib.py OUT.jsonl FILMS_DIR SEED...

Renders each draw of ``survey_independent.hard_case(seed)`` with 5 frames and the auto framing
(side ``min(1300, 232 / mm_per_px)`` px, aspect 1.15) into FILMS_DIR/w<seed> (kept, so that
two versions of the code read the same frames), runs ``calibrate`` with nothing given (and the
drawn grain diameter where the code takes it), and appends one JSON row: the radius error (px)
against its stated standard error (fit scatter and bias, as ``run_piv`` carries them), the
centre error against ``wall_center_err_px``, the scale error (%), or the refusal. The code is
whatever ``shearzone`` PYTHONPATH gives (main in a worktree for the A/B). Used for
``dark_wall_criteria.md`` (rows ``dark_wall_decide_v*.jsonl``).
"""

import dataclasses
import json
import math
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parents[1]))  # bench/
from survey_independent import F, auto_frame_px, hard_case  # noqa: E402

import shearzone  # noqa: E402
from shearzone.piv import calibration as C  # noqa: E402
from shearzone.piv.frames import FrameSequence  # noqa: E402
from shearzone.piv.run import _calibration_frames  # noqa: E402


def main() -> None:
    out_path, films = Path(sys.argv[1]), Path(sys.argv[2])
    with out_path.open("a") as out:
        for s in map(int, sys.argv[3:]):
            c, _auto, _drawn = hard_case(s)
            c = dataclasses.replace(c, n_frames=5, size_px=auto_frame_px(c.mm_per_px, 1.15))
            folder = films / f"w{s}"
            tfile = folder / "truth.json"
            if not tfile.exists():
                t = F.render_case(c, folder)
                tfile.write_text(json.dumps(dict(center_px=t.center_px, mm_per_px=t.mm_per_px)))
            t = json.loads(tfile.read_text())
            stack = _calibration_frames(FrameSequence(folder))
            R_px = c.cell_radius_mm / c.mm_per_px
            row = dict(
                seed=s,
                code=shearzone.__file__,
                wall=c.wall,
                grain_px=round(c.grain_diameter_mm / c.mm_per_px, 2),
                psf=round(c.psf_sigma_px, 2),
                R_px=round(R_px, 2),
            )
            try:
                try:
                    cal = C.calibrate(
                        stack,
                        cell_radius_mm=c.cell_radius_mm,
                        grain_diameter_mm=c.grain_diameter_mm,
                    )
                except TypeError:  # main b247650: no such keyword
                    cal = C.calibrate(stack, cell_radius_mm=c.cell_radius_mm)
                sd_r = math.hypot(
                    cal.wall_fit_rms_px / math.sqrt(cal.n_edge_points), cal.wall_edge_bias_px
                )
                ex = cal.center_px[0] - t["center_px"][0]
                ey = cal.center_px[1] - t["center_px"][1]
                row.update(
                    dr=cal.wall_radius_px - R_px,
                    sd_r=sd_r,
                    z_r=(cal.wall_radius_px - R_px) / sd_r,
                    bias=cal.wall_edge_bias_px,
                    ex=ex,
                    ey=ey,
                    sd_c=cal.wall_center_err_px,
                    zc=max(abs(ex), abs(ey)) / cal.wall_center_err_px,
                    scale_err_pct=100 * (cal.mm_per_px / c.mm_per_px - 1),
                    cal=repr(cal),
                )
            except Exception as e:  # refusals are outcomes
                row["error"] = f"{type(e).__name__}: {str(e)[:160]}"
            out.write(json.dumps(row) + "\n")
            out.flush()


if __name__ == "__main__":
    main()

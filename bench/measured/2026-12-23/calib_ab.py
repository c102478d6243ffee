"""Calibration only, on 5 frames of hard-case draws (auto framing). Films kept in films/.
python calib_ab.py OUT.jsonl SEED...   (code from PYTHONPATH)"""
import dataclasses, json, math, sys
from pathlib import Path
sys.path.insert(0, "/work/main/bench/measured/2026-12-23"); sys.path.insert(0, "/work/main/bench")
from survey_independent import hard_case, F
import numpy as np
import shearzone
from shearzone.piv.frames import FrameSequence
from shearzone.piv.run import _calibration_frames
from shearzone.piv import calibration as C

out = open(sys.argv[1], "a")
for s in map(int, sys.argv[2:]):
    c, auto, drawn = hard_case(s)
    side = int(min(1300, 232 / c.mm_per_px))
    c = dataclasses.replace(c, n_frames=5, size_px=(int(side * 1.15) // 2 * 2, side // 2 * 2))
    folder = Path(f"/tmp/s13/films/w{s}")
    tfile = folder / "truth.json"
    if not tfile.exists():
        t = F.render_case(c, folder)
        tfile.write_text(json.dumps(dict(center_px=t.center_px, mm_per_px=t.mm_per_px)))
    t = json.loads(tfile.read_text())
    stack = _calibration_frames(FrameSequence(folder))
    R_px = c.cell_radius_mm / c.mm_per_px
    row = dict(seed=s, code=shearzone.__file__, wall=c.wall, grain_px=round(c.grain_diameter_mm / c.mm_per_px, 2),
               psf=round(c.psf_sigma_px, 2), R_px=round(R_px, 2))
    try:
        cal = C.calibrate(stack, cell_radius_mm=c.cell_radius_mm)
        sd_r = math.hypot(cal.wall_fit_rms_px / math.sqrt(cal.n_edge_points), cal.wall_edge_bias_px)
        ex, ey = cal.center_px[0] - t["center_px"][0], cal.center_px[1] - t["center_px"][1]
        row.update(dr=cal.wall_radius_px - R_px, sd_r=sd_r, z_r=(cal.wall_radius_px - R_px) / sd_r,
                   bias=cal.wall_edge_bias_px, ex=ex, ey=ey, sd_c=cal.wall_center_err_px,
                   zc=max(abs(ex), abs(ey)) / cal.wall_center_err_px,
                   scale_err_pct=100 * (cal.mm_per_px / c.mm_per_px - 1), cal=repr(cal))
    except Exception as e:
        row["error"] = f"{type(e).__name__}: {str(e)[:160]}"
    out.write(json.dumps(row) + "\n"); out.flush()

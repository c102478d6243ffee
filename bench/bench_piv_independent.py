"""Stress matrix of ``shearzone.piv.run_piv`` on independently rendered footage.

Footage comes from ``tests/independent_footage.py`` (not from ``shearzone.data_synthetic``). Each
case runs with the calibration given (``cal=given``) and/or found from the frames (``cal=auto``).

Columns: RMS of omega/Omega - truth over the valid rings with 5 <= r <= 95 mm; the valid fraction
of those rings (of the ones inside the frame); omega0 relative error (%); axis error (px) and scale
error (%) when auto-calibrated; ``z_rms`` = RMS of (measured - true) / omega_err over the valid
rings (about 1 when omega_err is honest); the run time; and the outcome:

- ``PASS``: within the reference target (docs/piv.md) and omega_err honest (z_rms <= 3);
- ``FAIL (flagged)``: outside the target, but omega_err covers it (z_rms <= 3) or rings invalid;
- ``QUIET FAIL``: wrong numbers with valid=1 and small omega_err (z_rms > 3) -- the worst;
- ``OK (refused)`` / ``LOUD FAIL``: an exception where one is expected / where it is not.
"""

from __future__ import annotations

import math
import shutil
import sys
import tempfile
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

from _timing import markdown, save  # noqa: E402

# the independent renderer lives with the tests, which use it too (tests never import bench)
TESTS = HERE.parent / "tests"
if str(TESTS) not in sys.path:
    sys.path.insert(0, str(TESTS))

import independent_footage as F  # noqa: E402


def _cases(quick: bool) -> list[dict[str, Any]]:
    """(name, Case, calibrations to try, expectation, targets)."""
    q = quick
    rough = {"rms": 0.0015, "valid": 0.9, "omega0_pct": 0.3}
    smooth = {"rms": 0.00005, "valid": 0.9, "omega0_pct": 1.0}
    still = {"rms": 0.0001, "valid": 0.9, "omega0_pct": None}
    small = {"size_px": (800, 600), "mm_per_px": 0.4}
    return [
        dict(
            name="rough, dark wall+bolts, 1024x768 png8",
            case=F.Case(n_frames=40),
            cals=("given", "auto"),
            expect="measure",
            target=rough,
        ),
        dict(
            name="rough, bright wall (control), 1000x1000 tif16",
            case=F.Case(
                size_px=(1000, 1000),
                mm_per_px=0.22,
                center_offset_px=(12.3, -9.6),
                wall="bright",
                wall_width_mm=6.0,
                n_frames=60,
                fps=30.0,
                omega_drive=0.13,
                bit_depth=16,
                fmt="tif",
                seed=11,
            ),
            cals=("given", "auto"),
            expect="measure",
            target=rough,
        ),
        dict(
            name="rough, wall ~ grains, textured beads, jpg colour",
            case=F.Case(
                wall="similar",
                grains="textured",
                fmt="jpg",
                n_frames=30 if q else 40,
                R_s_mm=58.0,
                delta_mm=11.0,
                seed=12,
            ),
            cals=("given", "auto"),
            expect="measure",
            target=rough,
        ),
        dict(
            name="rough, 60 fps, delta 4 mm, ccw, png16",
            case=F.Case(
                **small,
                fps=60.0,
                omega_drive=0.1,
                delta_mm=4.0,
                R_s_mm=68.0,
                sense="ccw",
                wall="similar",
                bit_depth=16,
                n_frames=40 if q else 60,
                seed=13,
            ),
            cals=("given", "auto"),
            expect="measure",
            target=rough,
        ),
        dict(
            name="smooth bottom A=0.03",
            case=F.Case(
                **small,
                amplitude=0.03,
                n_frames=150 if q else 400,
                R_s_mm=60.0,
                delta_mm=10.0,
                seed=14,
            ),
            cals=("given",),
            expect="measure",
            target=smooth,
        ),
        dict(
            name="smooth bottom A=0.03, 1000x1000 0.22 mm/px",
            case=F.Case(
                size_px=(1000, 1000),
                mm_per_px=0.22,
                center_offset_px=(12.3, -9.6),
                wall="bright",
                wall_width_mm=6.0,
                amplitude=0.03,
                n_frames=400,
                fps=30.0,
                omega_drive=0.13,
                R_s_mm=60.0,
                delta_mm=10.0,
                seed=22,
            ),
            cals=("given",),
            expect="measure",
            target=smooth,
            full_only=True,
        ),
        dict(
            name="mp4 video (mp4v, colour), bright wall",
            case=F.Case(**small, wall="bright", fmt="mp4", n_frames=40, seed=23),
            cals=("given", "auto"),
            expect="measure",
            target=rough,
        ),
        dict(
            name="still frames (omega = 0)",
            case=F.Case(**small, amplitude=0.0, wall="bright", n_frames=40, seed=15),
            cals=("given", "auto"),
            expect="measure",
            target=still,
        ),
        dict(
            name="no texture (uniform grey surface)",
            case=F.Case(**small, grains="flat", wall="bright", n_frames=30, seed=16),
            cals=("given", "auto"),
            expect="flag",
            target=rough,
        ),
        dict(
            name="no wall in view (zoomed 0.08 mm/px)",
            case=F.Case(
                size_px=(800, 600),
                mm_per_px=0.08,
                center_offset_px=(15.0, 10.0),
                wall="none",
                n_frames=30,
                seed=17,
            ),
            cals=("given", "auto"),
            expect="refuse_auto",
            target=rough,
        ),
        dict(
            name="fast: Omega 6 rad/s (~35 px/frame)",
            case=F.Case(**small, omega_drive=6.0, n_frames=30, seed=18),
            cals=("given",),
            expect="measure",
            target=rough,
        ),
        dict(
            name="axis 60 px off centre, rim cut by frame",
            case=F.Case(
                mm_per_px=0.28,
                center_offset_px=(61.0, 27.5),
                wall="bright",
                n_frames=40,
                seed=19,
            ),
            cals=("auto",),
            expect="measure",
            target=rough,
        ),
        dict(
            name="dark wall, 800x600 (table fills the frame edge)",
            case=F.Case(**small, n_frames=30, seed=21),
            cals=("auto",),
            expect="measure",
            target=rough,
        ),
        dict(
            name="wall ~ grains, 6 mm wall, 600x600 (rim near frame edge)",
            case=F.Case(
                size_px=(600, 600),
                mm_per_px=0.4,
                center_offset_px=(9.3, -6.6),
                wall="similar",
                wall_width_mm=6.0,
                n_frames=30,
                seed=4,
            ),
            cals=("auto",),
            expect="measure",
            target=rough,
        ),
        dict(
            name="1 frame",
            case=F.Case(**small, n_frames=1, seed=20),
            cals=("given",),
            expect="refuse",
            target=rough,
        ),
        dict(
            name="2 frames",
            case=F.Case(**small, n_frames=2, seed=20),
            cals=("given",),
            expect="refuse_or_measure",
            target=rough,
        ),
        dict(
            name="10 frames",
            case=F.Case(**small, n_frames=10, seed=20),
            cals=("given",),
            expect="refuse_or_measure",
            target=rough,
        ),
    ]


def evaluate(ds, truth, target: dict, r_lo: float = 5.0, r_hi: float = 95.0) -> dict[str, Any]:
    """Accuracy numbers of a piv.nc dataset against the truth."""
    r = ds.r.values
    valid = ds.valid.values == 1
    band = (r >= r_lo) & (r <= r_hi)
    # rings that lie inside the frame (the others cannot be measured and are not counted)
    cx, cy = truth.center_px
    inside = band.copy()
    if "frame_w" in ds.attrs:
        w, h = ds.attrs["frame_w"], ds.attrs["frame_h"]
        rpx = ds.r_bounds.values[:, 1] / truth.mm_per_px
        inside &= (cx - rpx >= 0) & (cy - rpx >= 0) & (cx + rpx <= w - 1) & (cy + rpx <= h - 1)
    true = truth.omega_norm(r)
    err = ds.omega_norm.values - true
    sel = band & valid
    rms = float(np.sqrt(np.mean(err[sel] ** 2))) if sel.any() else math.nan
    z = err * abs(ds.attrs["omega_drive"]) / ds.omega_err.values
    z_rms = float(np.sqrt(np.nanmean(z[sel] ** 2))) if sel.any() else math.nan
    n_in = int(inside.sum())
    vfrac = float(valid[inside].mean()) if n_in else math.nan
    o0 = float(ds.omega0_norm.item())
    if truth.omega0_norm != 0:
        o0_err = 100 * (o0 / truth.omega0_norm - 1)
    else:
        o0_err = math.nan
    o0_z = (o0 - truth.omega0_norm) * abs(ds.attrs["omega_drive"]) / float(ds.omega0_err.item())
    c_err = math.hypot(ds.attrs["center_px_x"] - cx, ds.attrs["center_px_y"] - cy)
    s_err = 100 * (ds.attrs["mm_per_px"] / truth.mm_per_px - 1)
    sense_ok = ds.attrs["rotation_sense_on_screen"] == truth.sense or truth.amplitude == 0
    return dict(
        rms=rms,
        valid_frac=vfrac,
        omega0_err_pct=o0_err,
        omega0_abs=o0 - truth.omega0_norm,
        omega0_z=float(o0_z),
        centre_err_px=c_err,
        scale_err_pct=s_err,
        z_rms=z_rms,
        z_max=float(np.nanmax(np.abs(z[sel]))) if sel.any() else math.nan,
        sense_ok=bool(sense_ok),
        n_valid_bad=int(np.sum(sel & (np.abs(z) > 5) & (np.abs(err) > 2 * target["rms"]))),
    )


def _outcome(ev: dict, expect: str, target: dict, cal: str) -> str:
    if expect == "flag":
        if ev["valid_frac"] < 0.1 and not np.isfinite(ev["omega0_abs"]):
            return "OK (flagged)"
        return "QUIET FAIL" if ev["z_rms"] > 3 or ev["valid_frac"] > 0.5 else "FAIL (flagged)"
    if expect == "refuse":
        return "FAIL (no refusal)"
    problems = []
    quiet = False
    if not ev["sense_ok"]:
        problems.append("sense")
        quiet = True
    if not (ev["rms"] <= target["rms"]):
        problems.append("rms")
        quiet |= ev["z_rms"] > 3
    if not (ev["valid_frac"] >= target["valid"]):
        problems.append("valid")
    if target["omega0_pct"] is not None:
        if not (abs(ev["omega0_err_pct"]) <= target["omega0_pct"]):
            problems.append("omega0")
            quiet |= abs(ev["omega0_z"]) > 3
    elif not (abs(ev["omega0_abs"]) <= target["rms"] * 3):
        problems.append("omega0")
        quiet |= abs(ev["omega0_z"]) > 3
    if cal == "auto":
        if ev["centre_err_px"] > 0.5:
            problems.append("centre")
        if abs(ev["scale_err_pct"]) > 0.1:
            problems.append("scale")
    if not problems and ev["z_rms"] > 3:
        return "PASS (omega_err low)"
    if not problems:
        return "PASS"
    return ("QUIET FAIL: " if quiet else "FAIL (flagged): ") + ",".join(problems)


def main(quick: bool = False) -> str:
    from shearzone.piv import run_piv

    rows: list[dict[str, Any]] = []
    tmp = Path(tempfile.mkdtemp(prefix="pivqa_bench_"))
    try:
        for k, cd in enumerate(_cases(quick)):
            if quick and cd.get("full_only"):
                continue
            c = cd["case"]
            folder = tmp / f"case{k}"
            truth = F.render_case(c, folder)
            src = folder / "footage.mp4" if c.fmt == "mp4" else folder
            for cal in cd["cals"]:
                kw: dict[str, Any] = {}
                if cal == "given":
                    kw = dict(center_px=truth.center_px, mm_per_px=truth.mm_per_px)
                t0 = time.perf_counter()
                row: dict[str, Any] = dict(
                    case=cd["name"],
                    cal=cal,
                    frames=c.n_frames,
                    size=f"{c.size_px[0]}x{c.size_px[1]}",
                )
                try:
                    with warnings.catch_warnings(record=True) as wlist:
                        warnings.simplefilter("always")
                        ds = run_piv(src, progress=False, **kw)
                    dt = time.perf_counter() - t0
                    ds.attrs["frame_w"], ds.attrs["frame_h"] = c.size_px
                    ev = evaluate(ds, truth, cd["target"])
                    exp = cd["expect"]
                    if exp == "refuse_auto":
                        exp = "refuse" if cal == "auto" else "measure"
                    if exp == "refuse_or_measure":
                        exp = "measure"
                    out = _outcome(ev, exp, cd["target"], cal)
                    if wlist:
                        out += f" [warn: {str(wlist[0].message)[:50]}]"
                    row.update(ev)
                    row.update(time_s=dt, outcome=out)
                except Exception as exc:  # the table records every way of failing
                    dt = time.perf_counter() - t0
                    exp = cd["expect"]
                    refused_ok = exp in ("refuse", "refuse_or_measure") or (
                        exp == "refuse_auto" and cal == "auto"
                    )
                    # nothing to measure and no texture edge to calibrate on: asking for the
                    # calibration is as honest as flagging every ring
                    refused_ok |= (
                        exp == "flag" and cal == "auto" and type(exc).__name__ == "CalibrationError"
                    )
                    # nothing to measure with the calibration given: one error saying that no
                    # ring holds texture is as honest as flagging every ring
                    refused_ok |= exp == "flag" and type(exc).__name__ == "MeasurementError"
                    msg = f"{type(exc).__name__}: {str(exc)[:70]}"
                    row.update(
                        {
                            k2: math.nan
                            for k2 in (
                                "rms",
                                "valid_frac",
                                "omega0_err_pct",
                                "omega0_abs",
                                "omega0_z",
                                "centre_err_px",
                                "scale_err_pct",
                                "z_rms",
                                "z_max",
                            )
                        }
                    )
                    row.update(
                        sense_ok=None,
                        n_valid_bad=0,
                        time_s=dt,
                        outcome=("OK (refused) " if refused_ok else "LOUD FAIL ") + msg,
                    )
                rows.append(row)
                print(row, file=sys.stderr, flush=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    save("piv_independent", rows)
    keys = [
        "case",
        "cal",
        "frames",
        "size",
        "rms",
        "valid_frac",
        "omega0_err_pct",
        "centre_err_px",
        "scale_err_pct",
        "z_rms",
        "time_s",
        "outcome",
    ]
    return markdown([{k2: r[k2] for k2 in keys} for r in rows])


if __name__ == "__main__":
    print(main(quick="--quick" in sys.argv))

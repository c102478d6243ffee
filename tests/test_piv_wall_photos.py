"""Auto-calibration on real photographs cut by a cell wall (issue 9, item 5).

``tests/photo_footage.py`` draws the photograph inside R = 100 mm and a wall beyond it (bright,
dark or grain-grey ring, then the table), area-sampled, so the wall's radius in px is exact.
Real texture is sharp and irregular and is cut by the wall: the grain at the cut can be as
bright as the wall, which moved per-ray crossings inwards by 0.07-0.12 px here and 0.51 px in an
independent tester's footage, and a dark or grain-grey wall was refused or found 7 px out.

Measured (2026-12-18, 5 frames, 500 and 1000 px, zoom 0.6 and 1, i.e. grains about 5-14 px): on
gravel and grass, all 24 cases found, radius within 0.16 px and axis within 0.19 px of the
truth; brick (bricks 15-25 px, courses that are themselves steps) found in 3 of 12, refused in
the other 9, never wrong.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import photo_footage as P  # the renderer beside this file (tests/)
import pytest

from shearzone.errors import CalibrationError
from shearzone.piv import FrameSequence, calibrate, run_piv

#: The wall's radius in px at 500 px frames: R = 0.44 of the frame, so the 8 mm ring (17.6 px)
#: ends 7 px inside the frame's edge.
R_PX_500 = 220.0


def _case(**kw) -> P.PhotoCase:
    n = kw.pop("size_px", 500)
    base = dict(
        size_px=n,
        mm_per_px=100.0 / (0.44 * n),
        n_frames=3,
        supersample=2,
        write_calibration=False,
        R_s_mm=60.0,
        delta_mm=8.0,
        seed=5,
    )
    return P.PhotoCase(**{**base, **kw})


def _calibrate(tmp_path, case: P.PhotoCase):
    truth = P.render_photo_case(case, tmp_path)
    frames = FrameSequence(tmp_path)
    stack = np.stack([np.asarray(frames[i], dtype=np.float32) for i in range(len(frames))])
    return truth, calibrate(stack, cell_radius_mm=case.cell_radius_mm)


@pytest.mark.parametrize(
    ("photo", "wall", "zoom"),
    [
        ("gravel", "bright", 1.0),
        ("gravel", "dark", 0.6),
        ("gravel", "similar", 1.0),
        ("grass", "dark", 1.0),
        ("grass", "similar", 0.6),
    ],
)
def test_wall_found_within_its_stated_error(tmp_path, photo, wall, zoom):
    case = _case(photo=photo, wall=wall, zoom=zoom)
    truth, cal = _calibrate(tmp_path, case)
    r_true = case.cell_radius_mm / case.mm_per_px
    # the stated standard error of the radius: the sectors' scatter and the method's measured
    # bias (0.5 px), as run_piv carries it into omega_err
    sd = math.hypot(cal.wall_fit_rms_px / math.sqrt(cal.n_edge_points), cal.wall_edge_bias_px)
    assert cal.scale_source == "wall" and cal.wall_edge_bias_px > 0
    # within the stated error (one sigma: the bias bound is a bound, measured up to 0.16 px on
    # these photographs)
    assert abs(cal.wall_radius_px - r_true) <= sd, (cal.wall_radius_px, r_true, sd)
    # a sharp cut widens the step by the optics alone (0.5-0.63 px here), so a dark or grey
    # wall's possible gap costs at most sqrt(3) times that (0.87-1.09 px), not half a grain
    assert cal.wall_edge_bias_px <= 1.2, cal.wall_edge_bias_px
    # the axis: measured within 0.19 px on photographs (the sectors' scatter, 0.05-0.47 px,
    # over about 70 sectors); 0.5 px is where the flow's check would start to act
    d = math.hypot(cal.center_px[0] - truth.center_px[0], cal.center_px[1] - truth.center_px[1])
    assert d < 0.5, d


@pytest.mark.parametrize("wall", ["bright", "dark", "similar"])
def test_brick_is_found_or_refused(tmp_path, wall):
    # bricks about 15 px wide at zoom 0.6 whose faces are nearly as smooth as a wall, and
    # courses that are steps of their own: found in 3 of 12 cases of the benchmark, refused in
    # the rest; whichever, never a wall off by more than its stated error
    case = _case(photo="brick", wall=wall, zoom=0.6)
    try:
        _truth, cal = _calibrate(tmp_path, case)
    except CalibrationError as exc:
        assert "center-px" in str(exc)
        return
    sd = math.hypot(cal.wall_fit_rms_px / math.sqrt(cal.n_edge_points), cal.wall_edge_bias_px)
    assert abs(cal.wall_radius_px - case.cell_radius_mm / case.mm_per_px) <= sd


@pytest.mark.parametrize(
    ("photo", "wall", "zoom", "psf"),
    [
        # bricks 25 px wide whose faces are as smooth as a wall: the texture map splits into
        # bricks and mortar, not grains and wall
        ("brick", "similar", 1.0, 0.0),
        # a 2 px lens blur: the grains' texture at 1.5 and 3 px is gone, the sensor's noise not
        ("gravel", "bright", 1.0, 2.0),
    ],
)
def test_beyond_the_boundary_is_refused(tmp_path, photo, wall, zoom, psf):
    case = _case(photo=photo, wall=wall, zoom=zoom, psf_sigma_px=psf, read_noise=0.03)
    with pytest.raises(CalibrationError, match="center-px"):
        _calibrate(tmp_path, case)


@pytest.mark.parametrize("wall", ["bright", "dark", "similar"])
def test_held_out_faint_colloids_are_refused_saying_why(tmp_path, wall):
    # tests/data/colloids.png, held out (bench/measured/2026-12-24/heldout_photo_criteria.md):
    # particles at 2-3 % contrast, less textured than the sensor noise on the dark table or
    # wall beyond them, so the texture map's textured side is outside the cell. All 12 cases
    # (500 and 1000 px, zoom 0.6 and 1, three walls) were refused, none misplaced; the message
    # used to say the two levels were 4-13 standard deviations apart "needed 3.3", as if the
    # gate had failed on separation
    with pytest.raises(CalibrationError, match="center-px") as exc:
        _calibrate(tmp_path, _case(photo="colloids", wall=wall, zoom=1.0))
    assert "at the frame centre" in str(exc.value)


def test_grains_without_a_wall_are_refused(tmp_path):
    # the photograph fills the frame: the texture map's split scores what a unimodal one does
    # (2.2-2.85 measured), under the 3.3 the gate asks for
    with pytest.raises(CalibrationError, match="center-px"):
        _calibrate(tmp_path, _case(photo="gravel", wall="none", zoom=0.6))


def _judge(ds, truth, r_min: float, r_max: float) -> dict[str, float]:
    r = ds.r.values
    sel = (r >= r_min) & (r <= r_max)
    ok = sel & (ds.valid.values == 1)
    ring = []
    for a, b in ds.r_bounds.values:
        rr = np.linspace(a, b, 201)
        ring.append(np.trapezoid(truth.omega_norm(rr) * rr, rr) / np.trapezoid(rr, rr))
    err = ds.omega_norm.values - np.array(ring)
    z = err * abs(ds.attrs["omega_drive"]) / ds.omega_err.values
    return {
        "valid": float(ok.sum() / sel.sum()),
        "beyond3": float(np.mean(np.abs(z[ok]) > 3)),
        "rms_z": float(np.sqrt(np.mean(z[ok] ** 2))),
    }


@pytest.mark.slow
@pytest.mark.parametrize(("photo", "wall"), [("gravel", "dark"), ("grass", "similar")])
def test_auto_calibrated_photo_footage_is_honest(tmp_path, photo, wall):
    # a whole run on footage with no calibration given: the axis and scale from the wall, the
    # scale's error in omega_err (0.5 px of bias over 220 px, 0.23 %, before the dark-wall gap's
    # mean, up to sqrt(3) x the step's width: 0.40 % since 2026-12-23, README); grains about 6 px
    # (zoom 0.6), the shear zone at 60 mm (132 px), Omega moving the core 0.7 px a frame at 30 mm
    case = _case(photo=photo, wall=wall, zoom=0.6, n_frames=20, supersample=3, seed=31)
    truth = P.render_photo_case(case, tmp_path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a sub-threshold axis offset may be reported
        ds = run_piv(tmp_path, progress=False)
    assert ds.attrs["scale_source"] == "wall"
    r_true = case.cell_radius_mm / case.mm_per_px
    assert abs(ds.attrs["wall_radius_px"] - r_true) < 0.5
    assert ds.attrs["calibration_scale_rel_err"] > 0.002
    # rings from 3 mm (15 px) to 90 mm (198 px, 4 grains inside the wall)
    j = _judge(ds, truth, 3.0, 90.0)
    assert j["valid"] >= 0.9, j
    # the rule of issue 9: over valid rings at most 5 % beyond 3 stated sigma
    assert j["beyond3"] <= 0.05, j

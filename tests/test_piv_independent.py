"""PIV accuracy on footage from an independent renderer (tests/independent_footage.py).

The renderer shares no code with ``shearzone.data_synthetic``: supersampled Lambertian spheres
with a specular spot on a jittered hexagonal packing, exposure motion blur, Poisson-Gaussian noise,
PRNU, a brightness drift, and a different wall and frame geometry. Frames are small (600 x 600 px
at 0.4 mm/px, grains 5 px across) so that the module runs in well under 40 s; the tolerances are
set for that resolution, with the reason beside each.
"""

from __future__ import annotations

import warnings

import independent_footage as F  # the renderer beside this file (tests/)
import numpy as np
import pytest

from shearzone.errors import CalibrationError, InputError, MeasurementError
from shearzone.piv import run_piv

SMALL = dict(size_px=(600, 600), mm_per_px=0.4, center_offset_px=(9.3, -6.6), wall_width_mm=6.0)


def _run(folder, truth, *, given: bool):
    kw = dict(center_px=truth.center_px, mm_per_px=truth.mm_per_px) if given else {}
    with warnings.catch_warnings():
        # the axis check may warn about a sub-threshold offset; accuracy is what is tested here
        warnings.simplefilter("ignore")
        return run_piv(folder, progress=False, **kw)


def _errors(ds, truth):
    r = ds.r.values
    sel = (r >= 5) & (r <= 95)
    valid = ds.valid.values == 1
    err = ds.omega_norm.values - truth.omega_norm(r)
    return r, sel, valid, err


@pytest.fixture(scope="module")
def rough(tmp_path_factory):
    folder = tmp_path_factory.mktemp("rough")
    case = F.Case(**SMALL, wall="bright", n_frames=24, fps=25.0, omega_drive=0.15, seed=3)
    return folder, F.render_case(case, folder)


def test_rough_bottom_given_calibration(rough):
    folder, truth = rough
    ds = _run(folder, truth, given=True)
    r, sel, valid, err = _errors(ds, truth)
    # every ring inside the frame holds hundreds of grains with sharp texture: all must be valid
    assert valid[sel].mean() >= 0.95
    # at 5 px grains the shear zone (delta 8 mm = 20 px) is sampled by few grains per ring;
    # grain sampling gives ~1e-3 per ring there (docs/piv.md target at 10 px/mm: 1.5e-3); 4e-3 is
    # a generous bound for 2.5 px/mm that a correct ring correlation stays well under
    rms = float(np.sqrt(np.mean(err[sel & valid] ** 2)))
    assert rms < 4e-3, rms
    # the rigid inner region (15-45 mm, omega = Omega exactly) must be unbiased to 1e-3
    rigid = (r > 15) & (r < 45) & valid
    assert abs(float(np.mean(err[rigid]))) < 1e-3
    # omega0: the 5 mm disk is only 12 px in radius here; 2 % covers the few-pixel disk
    assert abs(float(ds.omega0_norm) / truth.omega0_norm - 1) < 0.02
    # the renderer turns the surface clockwise on screen
    assert ds.attrs["rotation_sense_on_screen"] == "cw"


def test_rough_bottom_auto_calibration_bright_wall(rough):
    folder, truth = rough
    ds = _run(folder, truth, given=False)
    cx, cy = truth.center_px
    # the wall edge is traced on ~1440 rays: a correct fit finds the axis to a fraction of a
    # pixel (docs/piv.md target 0.5 px) and R to 0.1 % (docs/piv.md); at 250 px radius that is
    # 0.25 px, so the scale is allowed 0.2 %
    assert np.hypot(ds.attrs["center_px_x"] - cx, ds.attrs["center_px_y"] - cy) < 0.5
    assert abs(ds.attrs["mm_per_px"] / truth.mm_per_px - 1) < 2e-3


def test_ccw_sense_and_sign(tmp_path):
    case = F.Case(**SMALL, wall="similar", sense="ccw", n_frames=20, fps=60.0, seed=4)
    truth = F.render_case(case, tmp_path)
    ds = _run(tmp_path, truth, given=True)
    r, _sel, valid, _err = _errors(ds, truth)
    assert ds.attrs["rotation_sense_on_screen"] == "ccw"
    # omega is positive in the driving sense whatever the screen sense: the inner region
    # must read +Omega (to 1 %; the sign error would be -2)
    inner = (r > 10) & (r < 40) & valid
    assert np.all(np.abs(ds.omega_norm.values[inner] - 1) < 0.01)


def test_still_frames_read_zero(tmp_path):
    case = F.Case(**SMALL, wall="bright", amplitude=0.0, n_frames=20, seed=5)
    truth = F.render_case(case, tmp_path)
    ds = _run(tmp_path, truth, given=True)
    _r, sel, valid, err = _errors(ds, truth)
    ok = sel & valid
    assert valid[sel].mean() >= 0.95
    # still grains: only noise moves; docs/piv.md asks RMS <= 1e-4 (on larger frames); with 5 px
    # grains and 20 frames 5e-4 is the bound for a correct method
    assert float(np.sqrt(np.mean(err[ok] ** 2))) < 5e-4
    # and the reported error must cover it: no ring more than 5 sigma from zero
    z = err * abs(ds.attrs["omega_drive"]) / ds.omega_err.values
    assert np.nanmax(np.abs(z[ok])) < 5


def test_single_frame_is_refused(tmp_path):
    case = F.Case(**SMALL, n_frames=1, seed=6)
    truth = F.render_case(case, tmp_path)
    with pytest.raises(InputError):
        _run(tmp_path, truth, given=True)


def test_no_wall_and_no_centre_is_refused(tmp_path):
    # zoomed in: the frame shows only r < ~30 mm, no wall; without the calibration PIV must
    # refuse rather than guess an axis and a scale
    case = F.Case(size_px=(400, 300), mm_per_px=0.1, wall="none", n_frames=4, seed=7)
    truth = F.render_case(case, tmp_path)
    with pytest.raises(CalibrationError):
        _run(tmp_path, truth, given=False)


def test_dark_wall_auto_calibration(tmp_path):
    # R is where the grains end (interface.md) whatever the wall looks like
    case = F.Case(**SMALL, wall="dark", n_frames=4, seed=8)
    truth = F.render_case(case, tmp_path)
    from shearzone.piv import FrameSequence, calibrate

    img = np.mean([FrameSequence(tmp_path)[i] for i in range(4)], axis=0)
    cal = calibrate(img, cell_radius_mm=100.0)
    cx, cy = truth.center_px
    assert np.hypot(cal.center_px[0] - cx, cal.center_px[1] - cy) < 0.5
    assert abs(cal.mm_per_px / truth.mm_per_px - 1) < 2e-3


def test_short_video_is_measured_and_tiny_rings_are_not(rough):
    # ten frames of a rough bottom fill fewer blocks; they must be measured, not refused, and
    # the error (fewer degrees of freedom) must still cover the error
    folder, truth = rough
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = run_piv(
            folder,
            progress=False,
            frame_stop=10,
            center_px=truth.center_px,
            mm_per_px=truth.mm_per_px,
        )
    _r, sel, valid, err = _errors(ds, truth)
    assert valid[sel].mean() >= 0.9
    z = err * abs(ds.attrs["omega_drive"]) / ds.omega_err.values
    assert float(np.sqrt(np.nanmean(z[sel & valid] ** 2))) < 3
    # the innermost ring (r = 0.5 mm, 1.25 px here) holds one angular mode in the band: its
    # peak says nothing, so it must not be valid
    assert ds.valid.values[0] == 0


def test_texture_free_surface_is_not_measured(tmp_path):
    # a uniform grey surface shows only the camera's fixed pixel pattern (1 % PRNU) and noise:
    # their zero-shift peak must not be reported as omega = 0; with no ring valid the run is
    # refused rather than written
    case = F.Case(**SMALL, grains="flat", wall="bright", n_frames=6, seed=16)
    truth = F.render_case(case, tmp_path)
    with pytest.raises(MeasurementError, match="texture"):
        _run(tmp_path, truth, given=True)


def _calibrate_case(tmp_path, **kw):
    """Render the case and calibrate on all its frames, given the grain size as run_piv gives
    the experiment's."""
    case = F.Case(**{**SMALL, **kw})
    truth = F.render_case(case, tmp_path)
    from shearzone.piv import FrameSequence, calibrate

    frames = FrameSequence(tmp_path)
    stack = np.array([frames[i] for i in range(len(frames))], dtype=np.float32)
    return truth, calibrate(stack, cell_radius_mm=100.0, grain_diameter_mm=case.grain_diameter_mm)


def test_wall_as_bright_as_grains_near_frame_edge(tmp_path):
    # the rim of a grain-coloured wall ends 15 px from the frame edge: the coarse circle
    # comes from where the grain texture ends, not from a bright cell on a dark surround
    truth, cal = _calibrate_case(tmp_path, wall="similar", n_frames=4, seed=4)
    cx, cy = truth.center_px
    assert np.hypot(cal.center_px[0] - cx, cal.center_px[1] - cy) < 0.5
    assert abs(cal.mm_per_px / truth.mm_per_px - 1) < 2e-3


def test_dark_wall_with_a_gap_before_the_grains(tmp_path):
    # 7.5 px grains on the hexagonal packing leave a gap of floor, up to a grain wide, between
    # the wall (0.07) and the last grains, about as dark as it (0.10): the departure step sits
    # half a grain inside the wall (246.6 px, not 250) and used to refuse the two estimates'
    # disagreement; the rays see the wall against the gap and must be taken, within their
    # bias bound (RAY_EDGE_BIAS_PX, 0.5 px: 0.2 % of R)
    truth, cal = _calibrate_case(tmp_path, wall="dark", grain_diameter_mm=3.0, n_frames=4, seed=3)
    cx, cy = truth.center_px
    assert np.hypot(cal.center_px[0] - cx, cal.center_px[1] - cy) < 0.5
    assert abs(cal.wall_radius_px - 100.0 / truth.mm_per_px) < 0.5
    assert abs(cal.mm_per_px / truth.mm_per_px - 1) < 2e-3


@pytest.mark.parametrize("seed", [1, 2])
def test_dark_wall_behind_a_wide_gap_of_large_grains(tmp_path, seed):
    # 12.5 px grains leave a gap of floor up to a grain wide at a dark wall. The departure step
    # then finds no clear edge (seed 1, refused until 2026-12-24) or where the grains begin
    # (seed 2: 5.8 px inside, 2 px off in centre). The rays see the wall against that floor,
    # but their centre lay 4-6 px from the coarse texture circle's, which the gap moves, and
    # was refused. Within the rays' bias bound (RAY_EDGE_BIAS_PX, 0.5 px) now.
    truth, cal = _calibrate_case(
        tmp_path, wall="dark", grain_diameter_mm=5.0, n_frames=4, seed=seed
    )
    cx, cy = truth.center_px
    assert np.hypot(cal.center_px[0] - cx, cal.center_px[1] - cy) < 0.5
    assert abs(cal.wall_radius_px - 100.0 / truth.mm_per_px) < 0.5


@pytest.mark.slow
def test_flow_does_not_move_a_wall_axis_by_its_own_systematic(tmp_path):
    # 17.5 px grains lit from one side: the flow's axis sits (1.8, 1.0) px off the cell's
    # (lamp-facing highlights, FLOW_AXIS_BIAS_GRAIN = 0.1 grain a component), while the wall's
    # centre is good to 0.03 px. Until 2026-12-24 any flow offset over 1.5 px moved a found
    # axis, here to 2.05 px off; it must now exceed three standard errors of the difference of
    # the two estimates. 0.5 px: under a third of the flow's systematic (1.75 px), 15 times the
    # wall's stated error.
    case = F.Case(
        **{**SMALL, "wall": "bright", "grain_diameter_mm": 7.0, "n_frames": 20, "seed": 1}
    )
    truth = F.render_case(case, tmp_path)
    ds = _run(tmp_path, truth, given=False)
    assert ds.attrs["center_source"] == "wall"
    cx, cy = truth.center_px
    assert np.hypot(ds.attrs["center_px_x"] - cx, ds.attrs["center_px_y"] - cy) < 0.5


def test_dark_wall_found_by_the_step_alone_states_the_gap(tmp_path):
    # 3.25 px grains under a 1.2 px blur: the rays find no clear gap to cross, and the step
    # alone finds the wall, where the grains begin, 1.4 px inside it. The gap's bias (its
    # mean: at most half a grain, at most sqrt(3) times the step's width) must cover that as
    # the radius's stated error, as run_piv carries it; with main's 0.5 px it was 2.75 errors
    truth, cal = _calibrate_case(
        tmp_path, wall="dark", grain_diameter_mm=1.3, psf_sigma_px=1.2, n_frames=4, seed=2
    )
    sd = np.hypot(cal.wall_fit_rms_px / np.sqrt(cal.n_edge_points), cal.wall_edge_bias_px)
    assert cal.wall_edge_bias_px > 0.5
    assert abs(cal.wall_radius_px - 100.0 / truth.mm_per_px) <= sd


def test_wall_textured_like_small_blurred_grains_is_found_or_refused(tmp_path):
    """A grain-grey wall whose fine texture matches 2.9 px grains under a 1.5 px lens blur:
    both wall estimates take the wall's outer edge, one wall width out (survey seed 9115,
    9 mm wall: 8.3 % off, quietly, until 2026-12-23; this 6 mm wall: 5.7 %). The ring of gaps
    at the wall's inner edge, well inside the edge found, now refuses it. What a user needs:
    the scale within 1 %, or a CalibrationError asking for the axis and scale."""
    try:
        truth, cal = _calibrate_case(
            tmp_path,
            size_px=(548, 538),
            mm_per_px=0.43,
            wall="similar",
            grain_diameter_mm=1.265,
            psf_sigma_px=1.47,
            amplitude=0.05,
            n_frames=4,
            seed=1,
        )
    except CalibrationError:
        return  # refused, saying why: right
    assert abs(cal.mm_per_px / truth.mm_per_px - 1) < 0.01


def test_texture_free_surface_refuses_calibration(tmp_path):
    # no grain texture: no edge of it to find; asking for the calibration beats guessing
    with pytest.raises(CalibrationError, match="center-px"):
        _calibrate_case(tmp_path, grains="flat", wall="bright", n_frames=3, seed=16)


def _slow_smooth_film(tmp_path, *, seed: int):
    """A slow smooth bottom (amplitude 0.03, 60 frames, 800 x 600 px at 0.4 mm/px), read with
    the measured sampling scatter off and on: the truth and ``{on: dataset}``."""
    case = F.Case(
        size_px=(800, 600),
        mm_per_px=0.4,
        amplitude=0.03,
        n_frames=60,
        R_s_mm=60.0,
        delta_mm=10.0,
        seed=seed,
    )
    truth = F.render_case(case, tmp_path / "smooth")
    runs = {}
    for on in (False, True):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            runs[on] = run_piv(
                tmp_path / "smooth",
                center_px=truth.center_px,
                mm_per_px=truth.mm_per_px,
                sampling_scatter=on,
                progress=False,
            )
    return truth, runs


@pytest.mark.slow
def test_frozen_texture_sampling_is_in_omega_err(tmp_path):
    """A slow smooth bottom (amplitude 0.03, 60 frames, 800 x 600 px at 0.4 mm/px): the core's
    texture moves about a pixel over the film, so the error its pixels make is the same in every
    block. Without the even/odd-row estimate of it (``sampling_scatter=False``) 6.7-8.9 % of the
    rings lay beyond 3 stated sigma (seeds 14 and 15); with it none may be beyond 3 sigma in more
    than 5 % (the rule) and the RMS of z must stay at most 1.3 (criteria of 2026-12-23; 0.66-0.71
    measured). The footage must show the failure without it: RMS z above 1.3."""
    truth, runs = _slow_smooth_film(tmp_path, seed=14)
    out = {}
    for on, ds in runs.items():
        _, sel, valid, err = _errors(ds, truth)
        z = err * abs(ds.attrs["omega_drive"]) / ds.omega_err.values
        ok = sel & valid
        out[on] = (float(np.sqrt(np.mean(z[ok] ** 2))), float(np.mean(np.abs(z[ok]) > 3)))
    assert out[False][0] > 1.3, out  # the film exercises the failure
    assert out[True][0] <= 1.3 and out[True][1] <= 0.05, out


@pytest.mark.slow
def test_frozen_texture_sampling_is_in_omega0_err(tmp_path):
    """The same slow smooth bottom, seed 15: the 5 mm disk's texture moves about 0.1 px over the
    60 frames, and omega0 read 14.5 % high at z = +4.7 before the disk carried its rings'
    sampling scatter (+5.1 with ``sampling_scatter=False`` now; +1.8 with it). Over 26 films of
    150 frames omega0 had been 4 in 26 beyond 3 sigma (criteria of 2026-12-23,
    bench/measured/2026-12-23/omega0_sampling_criteria.md)."""
    truth, runs = _slow_smooth_film(tmp_path, seed=15)
    z = {}
    for on, ds in runs.items():
        om = abs(ds.attrs["omega_drive"])
        z[on] = (float(ds.omega0_norm) - truth.omega0_norm) * om / float(ds.omega0_err)
    assert abs(z[False]) > 3, z  # the film exercises the failure
    assert abs(z[True]) <= 3, z


@pytest.mark.slow
def test_coarse_rings_measure_their_sampling_scatter(tmp_path, monkeypatch):
    """0.5 mm/px: a ring of 1 mm is 2 px wide, under 2.25 row spacings, and used to get one
    polar row, so the even/odd-row estimate of its frozen sampling error had nothing to compare.
    On survey seed 10411 (a smooth bottom, 2.5 px grains under a low lamp, 185 frames) the slow
    core then read 10-45 % low at z down to -7 and omega0 20 % low at z -6.4, with 4.4 % of the
    rings beyond 3 sigma; with two rows a ring the errors carry it (z -1.96, none beyond 3
    sigma; criteria and the deciding runs: bench/measured/2026-12-24/two_rows_criteria.md)."""
    import shearzone.piv.profile as profile

    # survey seed 10411's draw, field for field (survey_independent.hard_case)
    case = F.Case(
        size_px=(502, 464),
        mm_per_px=0.49937375028350334,
        center_offset_px=(-4.296286093773061, -8.01781511623943),
        n_frames=185,
        fps=25.0,
        omega_drive=0.10256602901970424,
        amplitude=0.059535548675610325,
        R_s_mm=50.9042728716223,
        delta_mm=9.4258983608582,
        sense="ccw",
        grain_diameter_mm=1.2648894365330907,
        polydispersity=0.24429314985483047,
        vacancy=0.09927744337335331,
        wall="similar",
        lamp_azimuth_deg=303.3469507461884,
        lamp_elevation_deg=28.908430131823206,
        specular=0.8612991611946307,
        exposure_frac=0.6697762575460092,
        psf_sigma_px=0.6723674585700842,
        lamp_gradient=0.12,
        vignetting=0.25,
        prnu=0.01,
        drift=0.022578937501641284,
        read_noise_e=20.561505870356633,
        fmt="png",
        seed=10411,
    )
    truth = F.render_case(case, tmp_path / "coarse")
    out = {}
    for rows in (1, 2):
        monkeypatch.setattr(profile, "MIN_ROWS_PER_RING", rows)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ds = run_piv(
                tmp_path / "coarse",
                center_px=truth.center_px,
                mm_per_px=truth.mm_per_px,
                progress=False,
            )
        _, sel, valid, err = _errors(ds, truth)
        z = err * abs(ds.attrs["omega_drive"]) / ds.omega_err.values
        ok = sel & valid
        z0 = (float(ds.omega0_norm) - truth.omega0_norm) * abs(ds.attrs["omega_drive"])
        out[rows] = dict(
            beyond3=float(np.mean(np.abs(z[ok]) > 3)),
            z_rms=float(np.sqrt(np.mean(z[ok] ** 2))),
            omega0_z=z0 / float(ds.omega0_err),
            scatter_rings=int(ds.attrs["sampling_scatter_rings"]),
        )
    # the film exercises the failure with one row a ring
    assert out[1]["scatter_rings"] == 0 and abs(out[1]["omega0_z"]) > 3, out
    assert out[2]["scatter_rings"] > 0, out
    assert out[2]["beyond3"] <= 0.05 and out[2]["z_rms"] <= 1.3, out
    assert abs(out[2]["omega0_z"]) <= 3, out


@pytest.mark.slow
def test_the_slow_disks_rings_share_their_frozen_error(tmp_path, monkeypatch):
    """A smooth bottom whose 5 mm disk moves 0.39 px over the film (slow-disk seed 11268, 5 px
    grains at 0.42 mm/px, 53 frames): the disk's rings at 2.5-5.5 mm all read 3-6 % high, so
    their sampling errors, combined as independent, stated the disk 1.6 % and omega0 read 7.3 %
    high at z +3.48. Taken as one error the rings share, z +2.08 (decided on 60 fresh films:
    bench/measured/2026-12-24/disk_frozen_criteria.md)."""
    import shearzone.piv.halves as halves
    from shearzone.piv.uncertainty import disk_error

    # slow_disk.drawn_case(11268, 0.04, 0.4), field for field
    case = F.Case(
        size_px=(380, 380),
        mm_per_px=0.41995221612209543,
        center_offset_px=(-0.062489018492128956, 3.7314427418128773),
        n_frames=53,
        omega_drive=0.4755972013059675,
        amplitude=0.03226841613579398,
        R_s_mm=55.6774549143831,
        delta_mm=6.841206365929725,
        sense="cw",
        grain_diameter_mm=2.120142031232433,
        wall="dark",
        lamp_azimuth_deg=231.22702097573546,
        lamp_elevation_deg=46.58116911845246,
        specular=0.4985439129229007,
        exposure_frac=0.14444013260030708,
        psf_sigma_px=0.9319243277534639,
        read_noise_e=29.448891621066167,
        fmt="png",
        seed=11268,
    )
    truth = F.render_case(case, tmp_path / "slow")
    shared = halves.SamplingScatter.disk

    def independent(self, kappa):
        # the rings' pooled errors combined as independent: the code before 2026-12-24
        e = self.disk_ring_errors(kappa)
        return 0.0 if e is None else disk_error(e, kappa)

    z0 = {}
    for name, disk in (("independent", independent), ("shared", shared)):
        monkeypatch.setattr(halves.SamplingScatter, "disk", disk)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ds = run_piv(
                tmp_path / "slow",
                center_px=truth.center_px,
                mm_per_px=truth.mm_per_px,
                progress=False,
            )
        d0 = (float(ds.omega0_norm) - truth.omega0_norm) * abs(ds.attrs["omega_drive"])
        z0[name] = d0 / float(ds.omega0_err)
    assert abs(z0["independent"]) > 3, z0  # the film shows the failure
    assert abs(z0["shared"]) <= 3, z0


def test_a_moved_axis_keeps_a_finite_error(tmp_path):
    """Default survey seed 10826 (2026-12-24): the flow moved the given axis, and its second
    pass about the moved axis took in a ring next to one that was not valid, whose radial
    gradient of the shift was NaN. A comparison with NaN is False, so the ring passed the
    check's filter, and its NaN made the offset's error NaN. Then calibration_axis_err_px was
    NaN, and so was omega_err on every valid ring, silently."""
    case = F.Case(
        size_px=(680, 586),
        mm_per_px=0.36598566589054854,
        center_offset_px=(-15.831388694150924, -18.271434066972407),
        n_frames=22,
        omega_drive=0.12754915980110576,
        R_s_mm=45.232169082108236,
        delta_mm=9.39370058069867,
        sense="ccw",
        grain_diameter_mm=2.846069081412674,
        lamp_azimuth_deg=143.63300519386866,
        lamp_elevation_deg=35.290384366052365,
        specular=0.4077568000841274,
        exposure_frac=0.6730869603651493,
        psf_sigma_px=0.5695207237484594,
        read_noise_e=5.410748157149726,
        seed=10826,
    )
    truth = F.render_case(case, tmp_path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the flow's move of the given axis is reported
        ds = run_piv(tmp_path, center_px=truth.center_px, mm_per_px=truth.mm_per_px, progress=False)
    assert ds.attrs["center_source"] == "given+flow"
    assert np.isfinite(ds.attrs["center_check_err_px"])
    assert np.isfinite(ds.attrs["calibration_axis_err_px"])
    _, sel, valid, err = _errors(ds, truth)
    ok = sel & valid
    assert ok.sum() >= 80
    assert np.all(np.isfinite(ds.omega_err.values[valid]))
    z = err * abs(ds.attrs["omega_drive"]) / ds.omega_err.values
    assert np.mean(np.abs(z[ok]) > 3) <= 0.05

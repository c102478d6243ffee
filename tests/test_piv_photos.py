"""PIV on real photographs turned exactly by known omega(r) (issue 9, item 5).

The photographs (``tests/data/``, CC0, sources in its README) are turned by the renderer
``tests/photo_footage.py``: every ring of the photo turns rigidly at omega(r) of an error-function
profile, sampled in double precision with pixel-area and exposure integration, 1 % read noise and
0.5 % flicker. Frames are 480 x 480 px at 0.2 mm/px (r up to 48 mm), the axis and scale given.
Real texture is sharp and irregular where rendered spheres are smooth: what the spheres of
``independent_footage`` cannot show (the prefilter chosen from the measured spectrum, not from the
nominal grain size) is tested here.
"""

from __future__ import annotations

import warnings

import cv2
import numpy as np
import photo_footage as P  # the renderer beside this file (tests/)
import pytest

from shearzone.piv import run_piv
from shearzone.piv.spectrum import measure_texture_spectrum

#: Rings judged: from 3 mm (15 px: the ring holds enough angular modes) to 45 mm (the last
#: rings wholly inside the 480 px frame end at 47 mm).
R_MIN_MM, R_MAX_MM = 3.0, 45.0


def _ring_truth(ds, truth) -> np.ndarray:
    """omega/Omega of the truth averaged over each ring's area (what a ring sees)."""
    out = []
    for a, b in ds.r_bounds.values:
        rr = np.linspace(a, b, 201)
        out.append(np.trapezoid(truth.omega_norm(rr) * rr, rr) / np.trapezoid(rr, rr))
    return np.array(out)


def _measure(folder, **kw):
    with warnings.catch_warnings():
        # the axis check may warn about a sub-threshold offset; accuracy is what is tested here
        warnings.simplefilter("ignore")
        return run_piv(folder, progress=False, **kw)


def _judge(ds, truth) -> dict[str, float]:
    r = ds.r.values
    sel = (r >= R_MIN_MM) & (r <= R_MAX_MM)
    ok = sel & (ds.valid.values == 1)
    err = ds.omega_norm.values - _ring_truth(ds, truth)
    z = err * abs(ds.attrs["omega_drive"]) / ds.omega_err.values
    om0 = float(ds.omega0_norm)
    z0 = (om0 - truth.omega0_norm) * abs(ds.attrs["omega_drive"]) / float(ds.omega0_err)
    return {
        "valid": float(ok.sum() / sel.sum()),
        "rms": float(np.sqrt(np.mean(err[ok] ** 2))) if ok.any() else np.nan,
        "beyond3": float(np.mean(np.abs(z[ok]) > 3)) if ok.any() else 0.0,
        "omega0_rel": om0 / truth.omega0_norm - 1,
        "omega0_z": float(z0),
    }


@pytest.fixture(scope="module")
def gravel_rough(tmp_path_factory):
    folder = tmp_path_factory.mktemp("gravel_rough")
    # grains 8-14 px; Omega moves the rigid core (r < 22 mm) 1.1 px a frame at 10 mm
    case = P.PhotoCase(photo="gravel", n_frames=20, supersample=3, seed=21)
    truth = P.render_photo_case(case, folder)
    return truth, _measure(folder)


def test_gravel_rough_bottom(gravel_rough):
    truth, ds = gravel_rough
    j = _judge(ds, truth)
    # hundreds of sharp grains in every ring: all must be measured
    assert j["valid"] >= 0.95, j
    # measured 6e-4 with 30 frames (shear zone R_s = 30 mm, delta = 8 mm = 40 px): the grain
    # sampling of a real photo, whose "grains" keep no shape across a ring, scatters ~1e-3 in
    # the zone; 2e-3 is what a correct ring correlation stays under at 20 frames
    assert j["rms"] < 2e-3, j
    # the rule of issue 9: over valid rings at most 5 % beyond 3 stated sigma
    assert j["beyond3"] <= 0.05, j
    # omega0 on a 5 mm disk (25 px): within its stated error, and within 0.5 %
    assert abs(j["omega0_z"]) < 3 and abs(j["omega0_rel"]) < 5e-3, j
    assert ds.attrs["rotation_sense_on_screen"] == "cw"


def test_gravel_spectrum_sets_the_prefilter(gravel_rough):
    _truth, ds = gravel_rough
    # the gravel's grains are 8-14 px, above the 8 px under which the nominal rule would
    # prefilter; its sharp edges put 4-5 % of the texture's power at wavelengths under 4 px
    # (smooth spheres of 10 px: about 1 %), so the measured spectrum asks for a prefilter
    assert ds.attrs["texture_high_frequency_fraction"] > 0.03
    assert 0.6 <= ds.attrs["prefilter_sigma_used_px"] <= 0.9
    # the texture scale says grains of 8-16 px (2.4 x the autocorrelation scale)
    assert 8 < 2.4 * ds.attrs["texture_scale_px"] < 16
    assert ds.attrs["piv_prefilter_sigma_px"] == "auto"


def test_given_prefilter_wins(gravel_rough):
    truth, _ds = gravel_rough
    ds = _measure(truth.folder, prefilter_sigma_px=0.3)
    assert ds.attrs["prefilter_sigma_used_px"] == 0.3
    assert ds.attrs["piv_prefilter_sigma_px"] == 0.3


def test_grass_rough_bottom_ccw(tmp_path):
    # grass and leaves: sharp, fine, elongated texture (16 % of its power under 4 px at zoom 1);
    # turning counter-clockwise on screen
    case = P.PhotoCase(photo="grass", n_frames=20, supersample=3, sense="ccw", seed=22)
    truth = P.render_photo_case(case, tmp_path)
    ds = _measure(tmp_path)
    j = _judge(ds, truth)
    assert ds.attrs["rotation_sense_on_screen"] == "ccw"
    assert j["valid"] >= 0.95, j
    # as for the gravel: 2e-3 bounds the grain-sampling scatter in the shear zone at 20 frames
    assert j["rms"] < 2e-3, j
    assert j["beyond3"] <= 0.05, j
    assert abs(j["omega0_z"]) < 3 and abs(j["omega0_rel"]) < 5e-3, j


def test_brick_wall_is_right_or_flagged(tmp_path):
    # a nearly periodic texture (bricks about 25 px wide, mortar lines): rings along the
    # courses see a repeating pattern whose correlation peaks are ambiguous. Whatever the PIV
    # makes of it, no valid ring may be silently wrong: the rule, at most 5 % of the
    # valid rings beyond 3 stated sigma, and omega0 within 3 sigma
    case = P.PhotoCase(photo="brick", n_frames=20, supersample=3, seed=23)
    truth = P.render_photo_case(case, tmp_path)
    ds = _measure(tmp_path)
    j = _judge(ds, truth)
    assert j["beyond3"] <= 0.05, j
    assert abs(j["omega0_z"]) < 3, j


def test_held_out_faint_colloids_say_so_and_are_measured_when_allowed(tmp_path):
    # tests/data/colloids.png was held out (bench/measured/2026-12-24/heldout_photo_criteria.md):
    # a real microscope frame of colloids whose band-passed contrast is 1.4 % of the mean, under
    # the 3 % floor that keeps a camera's fixed pattern from reading as omega = 0. With that
    # floor a run measured 1 ring of 90 and said nothing; it now says why, in one warning
    case = P.PhotoCase(photo="colloids", n_frames=20, supersample=3, seed=24)
    truth = P.render_photo_case(case, tmp_path)
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        ds = run_piv(tmp_path, progress=False)
    assert float(ds.valid.mean()) < 0.1
    assert any("--min-contrast" in str(w.message) for w in said), [str(w.message) for w in said]
    # the lower floor the warning offers (the user's call): every ring measured, and honestly
    # (measured on the held-out cases: 100 % valid, none beyond 3 sigma, RMS z 0.25-0.57)
    ds = _measure(tmp_path, min_contrast=0.01)
    j = _judge(ds, truth)
    assert j["valid"] >= 0.95, j
    assert j["beyond3"] <= 0.05, j
    assert abs(j["omega0_z"]) < 3, j


@pytest.mark.slow
def test_gravel_smooth_bottom_near_the_axis(tmp_path):
    # issue 9: on a smooth bottom (omega0 = 0.03 Omega) the gravel's rings at 5-7 mm read 2 %
    # low at 3 sigma: texture sharper than the nominal grain size says aliases in the polar
    # sampling, and the bias turns with the texture, so the block scatter cannot see it.
    # Measured here (200 frames): no prefilter RMS 8.6e-5 over 3-45 mm with 5 % of the rings
    # beyond 3 sigma (3.2 at 5.5 mm); 0.7 px 3.8e-5, 1.0 px 3.0e-5, none beyond 3 sigma
    case = P.PhotoCase(photo="gravel", amplitude=0.03, n_frames=200, supersample=2, seed=24)
    truth = P.render_photo_case(case, tmp_path)
    ds = _measure(tmp_path)
    j = _judge(ds, truth)
    assert j["valid"] >= 0.95, j
    assert ds.attrs["prefilter_sigma_used_px"] > 0
    # 5e-5 lies between the two measured figures: with the prefilter chosen from the spectrum
    # the rings are at 3-4e-5, without it at 8.6e-5
    assert j["rms"] < 5e-5, j
    assert j["beyond3"] <= 0.05, j
    # the rings next to the axis, where the issue saw the bias: within 1 % of omega there
    r = ds.r.values
    near = (r > 3) & (r < 10) & (ds.valid.values == 1)
    err = ds.omega_norm.values - _ring_truth(ds, truth)
    assert np.all(np.abs(err[near]) < 0.01 * 0.03), err[near]


def test_spectrum_of_white_noise_and_of_blobs(rng):
    # white noise: power uniform over the frequency plane; the band from 1/60 to 1/2 cycles/px
    # inside the Nyquist disk holds (0.5^2 - 0.25^2) / (0.5^2 - (1/60)^2) = 0.751 of it above
    # 1/4 cycle/px (the 384 px window's bins make it exact to about 1 %)
    img = rng.normal(0.5, 0.1, (400, 400))
    s = measure_texture_spectrum(img, (199.5, 199.5), radius_px=1000)
    assert s.high_frequency_fraction == pytest.approx(0.751, abs=0.01)
    assert s.scale_px < 2.0  # a white texture decorrelates within a pixel
    # Gaussian blobs of sigma 1.5 px: power spectrum exp(-f^2 / (2 s_f^2)), s_f = 1 / (2 pi
    # 1.5 sqrt(2)) = 0.075 cycle/px, so exp(-0.25^2 / (2 s_f^2)) = 0.0039 of it above 1/4
    # cycle/px (0.0040 of the band from 1/60); autocorrelation sigma 1.5 sqrt(2), HWHM 1.1774
    # times that, scale 5.0 px (the band's low cut narrows it by about 2 %)
    spots = np.zeros((400, 400))
    pts = rng.integers(0, 400, (2, 6000))
    spots[pts[0], pts[1]] = 1.0
    blobs = cv2.GaussianBlur(spots, (0, 0), 1.5)
    s = measure_texture_spectrum(blobs, (199.5, 199.5), radius_px=1000)
    # 8 %: the Hann window and the 1 px bins broaden the peak, the low cut narrows it
    assert s.scale_px == pytest.approx(5.0, rel=0.08)
    # 30 %: the window leaks a little power across the spectrum's steep fall
    assert s.high_frequency_fraction == pytest.approx(0.0040, rel=0.3)
    # a 1 px prefilter multiplies the power at 1/4 cycle/px by exp(-(2 pi 0.25)^2) = 0.085
    assert s.high_frequency_fraction_after(1.0) < 0.2 * s.high_frequency_fraction


def test_spectrum_needs_a_square_about_the_axis():
    img = np.zeros((100, 100))
    with pytest.raises(ValueError, match="32 px"):
        measure_texture_spectrum(img, (5.0, 50.0), radius_px=1000)

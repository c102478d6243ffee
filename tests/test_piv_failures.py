"""Where the PIV fails it must say so: no silently wrong ring (issue 9), no silent bad calibration.

The rule: over valid rings at most 5 % lie beyond 3 stated sigma, in every regime; what cannot
be measured is valid = 0 per ring, or one error when nothing can be trusted. Each failure
boundary is pinned just inside (right) and just outside (flagged). Footage is small (400 x 400
px at 0.55 mm/px, 20-40 frames) so that each case takes seconds.
"""

from __future__ import annotations

import random
import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from test_piv_helpers import beyond_3_sigma, ring_z

from shearzone.data_synthetic import Camera, ErfProfile, Scene, synthesize
from shearzone.errors import CalibrationError, FrameError, MeasurementError
from shearzone.piv import run_piv
from shearzone.piv.rings import LagEstimate, consistent_lag

pytestmark = pytest.mark.slow

ROUGH = ErfProfile(R_s_mm=60.0, delta_mm=8.0)
CAM = Camera(size_px=(400, 400))  # fps 30


def _footage(tmp: Path, name: str, **kw) -> Path:
    out = tmp / name
    synthesize(out, kw.pop("profile", ROUGH), camera=kw.pop("camera", CAM), **kw)
    return out


def _quiet_run(folder, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return run_piv(folder, progress=False, **kw)


# --- the lag rule on its own ---------------------------------------------------------------


def _est(shift: float, err: float = 1e-4, ok: bool = True) -> LagEstimate:
    return LagEstimate(shift, err, 0.9, 0.1, ok)


def test_an_alias_a_whole_turn_off_is_not_used() -> None:
    # 0.45 rad a frame: lags 1, 2 in range, 4 and 8 beyond it (at the edge), 16 wraps to 0.917
    lags = np.array([1, 2, 4, 8, 16])
    ests = [_est(0.45), _est(0.90), _est(np.nan, ok=False), _est(np.nan, ok=False)]
    ests.append(_est(0.45 * 16 - 2 * np.pi, err=1e-5))  # the smallest error: chosen before
    li, _err = consistent_lag(ests, lags, 1.0, 4.0)
    assert lags[li] in (1, 2)


def test_a_lone_lag_or_a_missing_shortest_lag_is_not_a_measurement() -> None:
    lags = np.array([1, 2, 4])
    # only the shortest lag valid: nothing backs it
    assert (
        consistent_lag([_est(0.1), _est(np.nan, ok=False), _est(np.nan, ok=False)], lags, 1, 4)
        is None
    )
    # shortest lag beyond the search range, longer ones agree with each other (aliases do)
    assert consistent_lag([_est(np.nan, ok=False), _est(0.2), _est(0.4)], lags, 1, 4) is None
    # two lags that disagree by 10 sigma
    assert (
        consistent_lag([_est(0.1), _est(0.2 + 10 * 1.4e-4), _est(np.nan, ok=False)], lags, 1, 4)
        is None
    )
    # and agreeing ones are measured
    assert consistent_lag([_est(0.1), _est(0.2), _est(0.4)], lags, 1, 4) is not None


# --- fast motion: aliases and the search range -----------------------------------------------


def test_fast_motion_does_not_alias(tmp_path: Path) -> None:
    """Omega = 13.5 rad/s at 30 fps: the core turns 0.45 rad a frame, 7.2 rad in 16 frames,
    which looks like 0.917 rad. Before the lag rule the core and omega0 read 0.127, valid,
    with errors of 1e-4 (z of -640); the answer must come from the lags that agree."""
    f = _footage(tmp_path, "fast", n_frames=40, scene=Scene(omega_drive=13.5), seed=1)
    ds = _quiet_run(f)
    ok, z = ring_z(ds, f)
    core = (ds.r.values > 5) & (ds.r.values < 45)
    assert ok[core].mean() > 0.9  # measured 1.0
    assert np.mean(np.abs(z[ok]) > 3) <= 0.05  # measured 0
    assert abs(float(ds.omega0_norm) - 1) < 3 * float(ds.omega0_err) / 13.5


@pytest.mark.parametrize(("omega", "inside"), [(20.0, True), (27.0, False)])
def test_search_range_boundary(tmp_path: Path, omega: float, inside: bool) -> None:
    """The search range is a quarter turn (max_shift_fraction); a ring needs two lags that
    agree, so the core is measured while lag 2 stays inside it (2 Omega / fps < pi / 2, i.e.
    Omega < 23.6 rad/s at 30 fps): 20 rad/s inside, 27 rad/s outside, where it must be flagged."""
    f = _footage(tmp_path, "f", n_frames=20, scene=Scene(omega_drive=omega), seed=1)
    ds = _quiet_run(f)
    ok, z = ring_z(ds, f)
    core = (ds.r.values > 5) & (ds.r.values < 45)
    if inside:
        assert ok[core].mean() > 0.9  # measured 1.0
        assert abs(float(ds.omega0_norm) - 1) < 3 * float(ds.omega0_err) / omega
    else:
        assert not ok[core].any()
        assert not np.isfinite(float(ds.omega0))
    assert np.mean(np.abs(z[ok]) > 3) <= 0.05  # measured 0 on both sides


@pytest.mark.parametrize("seed", [12, 17])
def test_far_beyond_the_search_range_the_slow_tail_is_honest(tmp_path: Path, seed: int) -> None:
    """1024 px a frame at r = 50 mm (the stability map's fastest point, 500 px at 0.44 mm/px,
    2 mm grains): only the outer tail, r = 75-85 mm, is left valid, where omega halves across
    each ring. On these two seeds 1 and 2 of 19 valid rings read beyond 3 sigma before the
    grain-sampling slope at the edge of the measured rings and the curvature term were right
    (z -3.5, +3.3, +3.2); measured now 0 of 19 on 12 seeds, largest |z| 2.5."""
    cam = Camera(size_px=(500, 500), mm_per_px=0.44)
    om = 1024 * 0.44 * 30.0 / (50.0 * float(ROUGH.omega_norm(np.array([50.0]))[0]))
    f = _footage(tmp_path, "f", n_frames=30, camera=cam, scene=Scene(omega_drive=om), seed=seed)
    truth = xr.open_dataset(f / "truth.nc")
    ds = _quiet_run(
        f,
        center_px=(float(truth.center_px_x), float(truth.center_px_y)),
        mm_per_px=float(truth.mm_per_px),
    )
    ok, z = ring_z(ds, f)
    assert ok[ds.r.values < 70].sum() == 0  # beyond the search range: flagged, not measured
    assert ok.sum() >= 10  # the tail is measured (19 valid rings)
    assert np.mean(np.abs(z[ok]) > 3) <= 0.05


def test_a_run_with_no_valid_ring_is_an_error(tmp_path: Path) -> None:
    # 60 rad/s: 2 rad a frame, beyond the search range at every lag and at every radius that
    # holds grains turning with the drive; what still reads is only the static outer region
    f = _footage(
        tmp_path,
        "f",
        n_frames=20,
        profile=ErfProfile(R_s_mm=150.0, delta_mm=8.0),
        scene=Scene(omega_drive=60.0),
        seed=1,
    )
    with pytest.raises(MeasurementError, match="no ring could be measured"):
        _quiet_run(f)


# --- frames out of order --------------------------------------------------------------------


@pytest.fixture(scope="module")
def ordered(tmp_path_factory) -> Path:
    return _footage(tmp_path_factory.mktemp("ord"), "ordered", n_frames=40, seed=2)


def test_shuffled_frames_are_refused(ordered: Path, tmp_path: Path) -> None:
    """A shuffled folder read 40 of 90 rings valid with the core at -0.21 (z = -7) and slow
    rings at zero with small errors; it must be refused with one message."""
    g = tmp_path / "shuffled"
    g.mkdir()
    shutil.copy(ordered / "experiment.toml", g)
    names = sorted(ordered.glob("frame_*.png"))
    perm = list(range(len(names)))
    random.Random(0).shuffle(perm)
    for i, j in enumerate(perm):
        shutil.copy(names[j], g / names[i].name)
    with pytest.raises(FrameError, match="not in time order"):
        _quiet_run(g)


# --- a given axis is checked against the flow -----------------------------------------------


@pytest.mark.parametrize("offset_px", [0.3, 1.5, 6.0])
def test_given_axis_is_checked(ordered: Path, offset_px: float) -> None:
    """An axis given 6 px off scattered a rigid core by several times its stated errors (67 %
    of rings beyond 3 sigma here, 24 % at 1.5 px off, 16 % at 1 px, 4 % at 0.5 px, 3 % at 0.3
    px). Where the wall is in view, an axis more than max(2 px, 1 % of R) from its centre is
    refused; the flow moves a given axis that it finds more than max(0.5 px, 0.15 grain) off,
    with a warning; below that (0.3 px) the axis is kept and the rings stay within their errors.
    """
    truth = xr.open_dataset(ordered / "truth.nc")
    cx, cy = float(truth.center_px_x), float(truth.center_px_y)
    given = (cx + 0.8 * offset_px, cy + 0.6 * offset_px)
    kw = dict(progress=False, center_px=given, mm_per_px=float(truth.mm_per_px))
    if offset_px > 2:
        with pytest.raises(CalibrationError, match="from the centre of the cell wall"):
            run_piv(ordered, **kw)
        return
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ds = run_piv(ordered, **kw)
    moved = np.hypot(ds.attrs["center_px_x"] - given[0], ds.attrs["center_px_y"] - given[1])
    if offset_px > 1:
        assert ds.attrs["center_source"] == "given+flow"
        assert any("given axis" in str(w.message) for w in caught)
        # the flow's axis is good to a few tenths of a pixel (lamp-facing highlights)
        assert np.hypot(ds.attrs["center_px_x"] - cx, ds.attrs["center_px_y"] - cy) < 0.5
    else:
        assert moved < 0.6
    assert beyond_3_sigma(ds, ordered) <= 0.05


# --- the calibration's uncertainty in omega_err ---------------------------------------------


def test_scale_error_term_matches_a_shifted_profile() -> None:
    """A scale off by a fraction e reads omega(r (1 + e)) at r: the stated term must be the size
    of that change (to 10 %: the slope is taken over a grain, the profile is smooth on it)."""
    from scipy.special import erf

    from shearzone.piv.uncertainty import calibration_error

    edges = np.arange(0.0, 100.5, 1.0)
    r = 0.5 * (edges[:-1] + edges[1:])

    def prof(x):
        return 0.5 * (1 - erf((x - 60.0) / 8.0))

    e = 2e-3
    got = calibration_error(
        edges,
        prof(r),
        np.ones(len(r), int),
        grain_diameter_mm=2.0,
        mm_per_px=0.2,
        scale_rel_err=e,
        axis_err_px=0.0,
    )
    want = np.abs(prof(r * (1 + e)) - prof(r))
    zone = (r > 50) & (r < 70)
    np.testing.assert_allclose(got[zone], want[zone], rtol=0.1)
    assert np.all(got[r < 30] < 1e-6)  # no slope, no error: angles do not depend on the scale


def test_axis_term_is_the_size_of_what_an_offset_axis_does(ordered: Path) -> None:
    """An axis 1 px off moves each ring by the texture-weighted first harmonic of its shift,
    ``a |omega / r_px + d omega / d r_px|`` times a gain. Where the stated axis term (for a
    per-component error of 1/sqrt 2 px) is at least the ring's other errors, the change must be
    within them all (RMS of change / total at most 1.3, criteria of 2026-12-23) and of the
    term's size (RMS of change / term at least 0.2: a term many times too large fails). Rings
    with 1 px <= 0.2 r_px (first order); 400 px footage, 3.6 px grains."""
    from shearzone.piv import FrameSequence, measure_profile
    from shearzone.piv.uncertainty import calibration_error

    truth = xr.open_dataset(ordered / "truth.nc")
    c = (float(truth.center_px_x), float(truth.center_px_y))
    mmpp = float(truth.mm_per_px)
    frames = FrameSequence(ordered)
    frames.keep_decoded(1 << 30)

    def run(dx: float, dy: float) -> xr.Dataset:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return measure_profile(
                frames,
                fps=30.0,
                omega_drive=float(truth.attrs.get("omega_drive", 0.13)),
                center_px=(c[0] + dx, c[1] + dy),
                mm_per_px=mmpp,
                progress=False,
            )

    base = run(0.0, 0.0)
    over_total, over_term = [], []
    for ang in (0.3, 0.3 + np.pi / 2, 0.3 + np.pi, 0.3 + 1.5 * np.pi):
        ds = run(np.cos(ang), np.sin(ang))
        edges = np.append(ds.r_bounds.values[:, 0], ds.r_bounds.values[-1, 1])
        term = calibration_error(
            edges,
            ds.omega.values,
            ds.valid.values,
            grain_diameter_mm=2.0,  # measure_profile's default, the footage's grains
            mm_per_px=mmpp,
            scale_rel_err=0.0,
            axis_err_px=1 / np.sqrt(2),
        )
        err0 = base.omega_err.values
        ok = (ds.valid.values == 1) & (base.valid.values == 1) & (ds.r.values <= 95.0)
        ok &= (ds.r.values / mmpp >= 5.0) & (term >= err0)
        change = ds.omega.values[ok] - base.omega.values[ok]
        over_total += list(change / np.hypot(term[ok], err0[ok]))
        over_term += list(change / term[ok])
    assert len(over_total) >= 20  # the term matters somewhere at 400 px
    assert np.sqrt(np.mean(np.square(over_total))) <= 1.3
    assert np.sqrt(np.mean(np.square(over_term))) >= 0.2


# --- a given scale is checked against the wall ----------------------------------------------


@pytest.mark.parametrize("off", [0.0, 0.015])
def test_given_scale_is_checked_against_the_wall(ordered: Path, off: float) -> None:
    """A given scale a fraction `off` wrong moves every ring by that fraction of its radius.
    At 400 px the wall's radius is good to about 0.28 % (its traced edge's 0.5 px bias over
    R = 180 px), so a scale 1.5 % off (under the 2 % refusal) must be reported, carried into
    omega_err and keep the rings honest; the true scale must pass quietly."""
    truth = xr.open_dataset(ordered / "truth.nc")
    scale = float(truth.mm_per_px) * (1 + off)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ds = run_piv(ordered, progress=False, mm_per_px=scale)
    said = [str(w.message) for w in caught if "given scale" in str(w.message)]
    rel, err = ds.attrs["scale_check_rel"], ds.attrs["scale_check_rel_err"]
    # the wall under the given scale reads (1 + off) R, within its own error
    assert abs(rel - off) <= 3 * err
    if off:
        assert len(said) == 1 and f"{100 * rel:+.2f} %" in said[0]
        assert ds.attrs["calibration_scale_rel_err"] >= 0.9 * off
    else:
        assert not said
        assert ds.attrs["calibration_scale_rel_err"] == 0.0
    assert beyond_3_sigma(ds, ordered) <= 0.05

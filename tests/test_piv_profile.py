"""Accuracy of omega(r), omega0, the error estimate and the calibration on synthetic footage.

Small videos (400 x 400 px, 60 frames) keep these tests fast; at this size the scale is
0.55 mm/px, a grain is 3.6 px across and the 5 mm disk of omega0 only 9 px in radius, so the
tolerances are looser than the targets for 1000 x 1000 px (those are measured in
bench/bench_piv.py). Each bound below is about twice what was measured when it was written.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from test_piv_helpers import evaluate

from shearzone.data_synthetic import Camera, ErfProfile, synthesize
from shearzone.piv import run_piv

pytestmark = pytest.mark.slow

ROUGH = ErfProfile(R_s_mm=60.0, delta_mm=8.0)


def _case(tmp: Path, name: str, **kw) -> tuple[xr.Dataset, xr.Dataset]:
    out = tmp / name
    piv = kw.pop("piv", {})
    synthesize(out, kw.pop("profile", ROUGH), n_frames=kw.pop("n_frames", 60), **kw)
    return run_piv(out, **piv), xr.open_dataset(out / "truth.nc")


@pytest.fixture(scope="module")
def rough(tmp_path_factory) -> list[tuple[xr.Dataset, xr.Dataset]]:
    """Three seeds of the rough-bottom profile; axis and scale found from the wall."""
    tmp = tmp_path_factory.mktemp("rough")
    return [
        _case(tmp, f"s{s}", camera=Camera(size_px=(400, 400)), seed=s, calibration=False)
        for s in range(3)
    ]


@pytest.fixture(scope="module")
def offcentre_cw(tmp_path_factory) -> tuple[xr.Dataset, xr.Dataset]:
    """Non-square frame, axis off the frame centre with the rim cut by the frame edge, cw."""
    tmp = tmp_path_factory.mktemp("offc")
    cam = Camera(size_px=(480, 400), center_px=(250.3, 190.7), rotation_sense="cw")
    return _case(tmp, "o", camera=cam, seed=4, calibration=False)


def test_rough_profile_accuracy(rough) -> None:
    # measured 0.0044-0.0054 RMS, all rings valid, omega0 within 1.6 %
    for ds, truth in rough:
        ev = evaluate(ds, truth)
        assert ev["rms"] < 0.01
        assert ev["valid"] >= 0.9
        assert abs(ev["omega0_rel"]) < 0.04
        assert ds.attrs["rotation_sense_on_screen"] == truth.attrs["rotation_sense_on_screen"]


def test_calibration_from_wall(rough, offcentre_cw) -> None:
    # measured: centre within 0.26 px (3.6 px beads: the lamp's shading of the beads against
    # the wall moves it, and its stated error says so, 0.15-0.16 px per component here: within
    # three of them); scale +0.01 to -0.18 % (the step reads the wall up to ~0.3 px out on
    # such beads, bench_wall_bias.py; 0.17-0.20 % small before data_synthetic stopped hiding
    # the wall under the beads' blurred edges)
    for ds, truth in [*rough, offcentre_cw]:
        ev = evaluate(ds, truth)
        axis_err = ds.attrs["calibration_axis_err_px"]
        assert abs(ev["dcx"]) < 3 * axis_err and abs(ev["dcy"]) < 3 * axis_err
        assert abs(ev["dcx"]) < 0.3 and abs(ev["dcy"]) < 0.3
        assert abs(ev["dscale"]) < 0.004
        assert ds.attrs["center_source"] in ("wall", "wall+flow")


def test_offcentre_clockwise(offcentre_cw) -> None:
    ds, truth = offcentre_cw
    ev = evaluate(ds, truth)
    assert ds.attrs["rotation_sense_on_screen"] == "cw"
    assert ev["rms"] < 0.01 and ev["valid"] >= 0.9
    inner = ds.omega_norm.where(ds.r < 40).mean()
    assert float(inner) > 0.95  # positive in the driving sense


def test_error_estimate_matches_actual_error(rough, offcentre_cw) -> None:
    """(measured - true) / omega_err over all rings of four videos should be of order 1.

    The ~340 z-scores are not independent (neighbouring rings share grains) and omega_err is
    itself estimated from 8 blocks, so RMS(z) within 0.5-2.5 and few |z| > 4 are asked. Measured:
    RMS(z) 1.5-1.8 per video here (at 1000 px, where the texture floor was calibrated, 0.8-1.0).
    """
    z = np.concatenate([evaluate(ds, tr)["z"] for ds, tr in [*rough, offcentre_cw]])
    rms = float(np.sqrt(np.mean(z**2)))
    assert 0.5 < rms < 2.5
    assert np.mean(np.abs(z) > 4) < 0.05


# a still disk's omega0 a little off 0 (2-5 of its errors) is flagged: it barely moved (0.1 px)
# yet reads as moving, so its error may be short (profile.FROZEN_DISK_PX; checked below)
@pytest.mark.filterwarnings("ignore:omega0 may be off by more than omega0_err")
def test_still_frames_give_zero(tmp_path: Path) -> None:
    ds, _ = _case(
        tmp_path, "still", camera=Camera(size_px=(400, 400)), profile=ErfProfile(amplitude=0.0)
    )
    ok = ds.valid.values == 1
    assert ok.mean() > 0.9
    om = ds.omega_norm.values[ok]
    err = ds.omega_err.values[ok] / abs(ds.attrs["omega_drive"])
    assert np.sqrt(np.mean((om / err) ** 2)) < 2.0  # consistent with zero (measured 0.4)
    assert np.sqrt(np.mean(om[ds.r.values[ok] >= 5] ** 2)) < 0.004  # measured 0.0014
    z0 = float(ds.omega0_norm) / (float(ds.omega0_err) / abs(ds.attrs["omega_drive"]))
    assert abs(z0) < 5
    # the flag follows the rule: omega0 clear of 0 by 2 errors, from a disk that moved under
    # 0.1 px (a still one, here)
    assert ds.attrs["omega0_frozen"] == int(abs(z0) > 2)


def test_rings_without_texture_are_invalid(tmp_path: Path) -> None:
    """A flat grey patch over part of the grains: those rings get valid = 0 and NaN."""
    import cv2

    src = tmp_path / "src"
    synthesize(src, ROUGH, n_frames=24, camera=Camera(size_px=(400, 400)), seed=7)
    for f in sorted(src.glob("frame_*.png")):
        img = cv2.imread(str(f), cv2.IMREAD_UNCHANGED)
        yy, xx = np.mgrid[0 : img.shape[0], 0 : img.shape[1]]
        rr = np.hypot(xx - 199.5, yy - 199.5) * 0.55
        img[(rr > 20) & (rr < 30)] = 120
        cv2.imwrite(str(f), img)
    ds = run_piv(src)
    blank = ((ds.r > 21) & (ds.r < 29)).values
    assert np.all(ds.valid.values[blank] == 0)
    assert np.all(np.isnan(ds.omega.values[blank]))
    assert np.mean(ds.valid.values[~blank & (ds.r.values > 5)]) > 0.9


def test_omega0_when_the_centre_is_sheared(tmp_path: Path) -> None:
    """Shear zone reaching into the 5 mm disk (R_s = 8 mm, delta = 6 mm): omega varies by ~25 %
    across the disk. The rigid-disk peak alone weights the outer part and came out 7-10 % low
    here; with the non-rigid correction the measured errors were +3.2 % and -1.8 % (z 1.1, -1.6)
    on two seeds at this coarse scale (the disk is 9 px in radius). Bound: 6 % and |z| < 3.
    """
    ds, truth = _case(
        tmp_path,
        "sheared",
        camera=Camera(size_px=(400, 400)),
        profile=ErfProfile(R_s_mm=8.0, delta_mm=6.0),
        seed=0,
    )
    ev = evaluate(ds, truth)
    assert abs(ev["omega0_rel"]) < 0.06
    assert abs(ev["omega0_z"]) < 3

"""Every valid ring, and omega0, comes with a finite error, or is not reported.

Before 2026-12-24 a NaN axis error from the flow's check (default survey seed 10826) made
every ring's omega_err NaN while the rings stayed valid, and the run said nothing. The cause
is fixed in ``piv/centre.py``; this is the guard behind it (``profile._finite_or_not_valid``),
exercised by handing ``measure_profile`` the NaN it used to get.
"""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from shearzone.data_synthetic import Camera, ErfProfile, synthesize
from shearzone.piv import FrameSequence, measure_profile


def test_a_nan_calibration_error_makes_rings_not_valid_and_says_so(tmp_path) -> None:
    synthesize(
        tmp_path,
        ErfProfile(R_s_mm=60.0, delta_mm=8.0),
        n_frames=12,
        camera=Camera(size_px=(400, 400)),
        seed=3,
    )
    truth = xr.open_dataset(tmp_path / "truth.nc")
    kw = dict(
        fps=30.0,
        omega_drive=float(truth.attrs.get("omega_drive", 0.13)),
        center_px=(float(truth.center_px_x), float(truth.center_px_y)),
        mm_per_px=float(truth.mm_per_px),
        progress=False,
    )
    good = measure_profile(FrameSequence(tmp_path), **kw)
    assert (good.valid.values == 1).sum() > 50
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        bad = measure_profile(FrameSequence(tmp_path), axis_err_px=float("nan"), **kw)
    messages = [str(w.message) for w in said]
    assert any("no finite error" in m for m in messages), messages
    valid = bad.valid.values == 1
    # no ring is valid with an error that is not a finite positive number
    assert np.all(np.isfinite(bad.omega_err.values[valid]))
    assert np.all(np.isnan(bad.omega.values[~valid]))

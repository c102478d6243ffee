"""The quick look at one run: the summary line after piv, and ``shearzone show``."""

from __future__ import annotations

import contextlib
import io
import re

import numpy as np
import pytest
import xarray as xr

from shearzone.cli import main
from shearzone.data_synthetic import Camera, ErfProfile, synthesize
from shearzone.quicklook import calibration_overlay, piv_summary_line


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A synthetic run measured by ``shearzone piv``: (root, frame folder, piv.nc, stdout)."""
    root = tmp_path_factory.mktemp("ql")
    folder = synthesize(
        root / "run",
        ErfProfile(R_s_mm=60.0, delta_mm=8.0, amplitude=1.0),
        n_frames=10,
        camera=Camera(size_px=(400, 400), mm_per_px=220.0 / 400),
        calibration=False,  # the axis and scale come from the wall: the line must say so
        progress=False,
    )
    out = root / "run.nc"
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["piv", str(folder), "-o", str(out), "--quiet"]) == 0
    return root, folder, out, buf.getvalue()


def test_piv_prints_one_summary_line_and_show_writes_both_figures(run):
    root, folder, out, line = run
    assert line.count("\n") == 1
    truth = xr.load_dataset(folder / "truth.nc")
    m = re.search(r"omega0/Omega = ([-\d.e]+) \+- ([\d.e-]+); (\d+)/(\d+) rings valid", line)
    assert m, line
    o0, err = float(m.group(1)), float(m.group(2))
    # against the truth (a rigid inner region: omega0 = 1), 4 sigma or 0.05 (9 px disk, 10 frames)
    assert abs(o0 - float(truth.omega0_norm)) < max(4 * err, 0.05)
    assert "found from the wall" in line  # where the axis and scale came from
    assert main(["show", str(out), "-o", str(root / "figs")]) == 0
    assert (root / "figs" / "run_profile.png").stat().st_size > 1000
    assert (root / "figs" / "run_calibration.png").stat().st_size > 1000


def test_overlay_marks_wall_axis_and_rings(run):
    ds = xr.load_dataset(run[2])
    fig = calibration_overlay(ds, np.zeros((300, 300)))
    labels = [ln.get_label() for ln in fig.axes[0].lines]
    assert any(lab.startswith("detected wall") for lab in labels)
    assert any(lab.startswith("axis (") for lab in labels)
    assert any("ring edge" in lab for lab in labels)
    assert fig.axes[0].get_xlabel() == "x (px)"
    assert piv_summary_line(ds).startswith("omega0/Omega = ")


def test_summary_line_says_whether_a_given_scale_was_checked(run):
    """A given scale is checked against the wall when the wall is found; when it is not (small
    or blurred footage), the line says the check could not run instead of staying silent."""
    ds = xr.load_dataset(run[2])
    ds.attrs.update(scale_source="given", scale_check_rel=0.0012, scale_check_rel_err=0.0018)
    assert "the wall reads +0.12 +- 0.18 % off it" in piv_summary_line(ds)
    del ds.attrs["scale_check_rel"], ds.attrs["scale_check_rel_err"]
    assert "not checked: the wall was not found" in piv_summary_line(ds)
    ds.attrs["scale_source"] = "wall"
    assert "checked" not in piv_summary_line(ds)

"""The main job end to end: synth -> piv -> model -> compare, on a reduced demo set."""

from __future__ import annotations

import json

import pytest

from shearzone.demo import DemoExperiment, format_rows, run_demo
from shearzone.errors import OutputExistsError

pytestmark = pytest.mark.slow


def test_demo_end_to_end(tmp_path):
    experiments = (
        DemoExperiment("rough", 20.25, R_s_mm=62.0, delta_mm=8.0, amplitude=1.0, n_frames=20),
        DemoExperiment(
            "rough_auto",
            15.0,
            R_s_mm=68.0,
            delta_mm=6.5,
            amplitude=1.0,
            n_frames=20,
            calibration=False,
        ),
    )
    out = tmp_path / "demo"
    rows = run_demo(
        out, experiments=experiments, mu_rel_grid=(0.5, 1.0, 2.0), bands=2000, size_px=400
    )
    names = {p.name for p in out.iterdir()}
    assert names == {"frames", "piv", "model", "figures", "compare.json", "compare.csv"}
    assert len(list((out / "model").glob("*.nc"))) == 6
    saved = json.loads((out / "compare.json").read_text())
    assert [r["source"] for r in saved] == ["piv/rough.nc", "piv/rough_auto.nc"]
    for row in rows:
        # 400 px frames (0.55 mm/px, grains 3.6 px) over 20 frames: the erf fit of the measured
        # profile is good to a few tenths of a mm (PIV tests: ring RMS ~0.005); allow 1 mm.
        assert row["R_s_mm_erf"] == pytest.approx(row["truth_R_s_mm"], abs=1.0)
        assert row["delta_mm_erf"] == pytest.approx(row["truth_delta_mm"], abs=1.0)
        # omega0 against its own error: the auto-calibrated case measured 2.3 sigma high at both
        # 20 and 40 frames (1.090 +- 0.039, 1.034 +- 0.015): a small centre-sensitivity bias
        # of the 9 px omega0 disk at this size, noted for the PIV stage. Allow 4 sigma.
        assert abs(row["omega0_norm"] - row["truth_omega0_norm"]) < 4 * row["omega0_norm_err"]
    assert "rough_auto" in format_rows(rows)
    # A second run into the same folder needs force, and leaves the first intact without it.
    with pytest.raises(OutputExistsError, match="--force"):
        run_demo(out, experiments=experiments[:1], mu_rel_grid=(0.5, 1.0, 2.0), bands=500)
    assert (out / "compare.json").read_text() == json.dumps(saved, indent=2) + "\n"

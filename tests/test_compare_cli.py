"""``shearzone compare`` end to end on contract-shaped files."""

from __future__ import annotations

import json
import math

import pytest
import xarray as xr
from contract_files import write_model, write_piv

from shearzone._files import write_netcdf_atomic
from shearzone.cli import main
from shearzone.compare.figures import plot_speed_accuracy, save_figure
from shearzone.compare.profile import erf_profile  # noqa: F401


def _piv(path, **kw):
    return write_piv(path, **kw)


def _model(path, *, H, mu, R_s):
    return write_model(path, H=H, mu=mu, R_s=R_s)


@pytest.mark.slow
def test_json_table_has_contract_keys_and_values(tmp_path, capsys):
    a = _piv(tmp_path / "a.nc", H=15.0, R_s=65.0, delta=8.0)  # the models' width: R_s decides
    b = _piv(tmp_path / "b.nc", H=25.0, R_s=55.0, delta=9.0)
    models = [
        _model(tmp_path / f"m{i}.nc", H=15.0, mu=mu, R_s=60.0 + 2.0 * i)
        for i, mu in enumerate([0.1, 0.2, 0.4, 0.8, 1.6])
    ]
    figs = tmp_path / "figs"
    status = main(
        ["compare", str(a), str(b), "--model", *map(str, models), "--json", "--figures", str(figs)]
    )
    assert status == 0
    rows = json.loads(capsys.readouterr().out)
    keys = {
        "source",
        "fill_height_mm",
        "pressure_ratio",
        "R_s_mm",
        "delta_mm",
        "R_s_mm_erf",
        "delta_mm_erf",
        "omega0_norm",
        "mu_rel_fit",
    }
    assert all(keys <= set(r) for r in rows)
    assert rows[0]["R_s_mm"] == pytest.approx(65.0, abs=0.02)
    assert rows[1]["delta_mm_erf"] == pytest.approx(9.0, rel=1e-4)
    # a: R_s = 65 lies between the models at mu 0.4 (R_s 64) and 0.8 (66): halfway in ln(mu)
    # (the displacement interpolation moves the zone linearly in ln(mu) between grid points).
    assert rows[0]["mu_rel_fit"] == pytest.approx(math.sqrt(0.4 * 0.8), rel=0.02)
    assert rows[1]["mu_rel_fit"] is None  # no model at H = 25 mm: null, not a number
    names = {p.name for p in figs.iterdir()}
    assert {"profiles.png", "zone_trends.png", "omega0.png"} <= names
    # and the paper's set, PNG and PDF; Fig. 1b needs frames, Figs. 5, 6 a model series: none here
    for name in ("fig2_profiles", "fig3_omega0", "fig4_zone", "fig5_mu_rel"):
        assert {f"{name}.png", f"{name}.pdf"} <= names
    assert "fig1b_displacement: no frame" in (figs / "figures.txt").read_text()
    assert "fig6_grain_size: no (H, P, mu_rel)" in (figs / "figures.txt").read_text()


def test_missing_file_is_one_line_and_status_2(tmp_path, capsys):
    status = main(["compare", str(tmp_path / "nope.nc")])
    assert status == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "nope.nc" in err


def test_file_without_profile_is_refused(tmp_path, capsys):
    lab = {"units": "1", "long_name": "x"}
    path = write_netcdf_atomic(xr.Dataset({"x": ((), 1.0, lab)}), tmp_path / "x.nc")
    assert main(["compare", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "x.nc: not a shearzone piv.nc or model.nc" in err


def test_speed_accuracy_chart_shows_failures(tmp_path):
    rows = [
        {"method": "fast", "seconds": 0.01, "rms_error": 0.01},
        {"method": "good", "seconds": 1.0, "rms_error": 0.0005},
        {"method": "broke", "seconds": 0.1, "rms_error": math.nan},
    ]
    fig = plot_speed_accuracy(rows)
    texts = [t.get_text() for t in fig.axes[0].texts]
    assert texts == ["fast", "good", "broke"]
    assert fig.axes[0].get_legend() is not None  # the failure is labelled, not dropped
    path = save_figure(fig, tmp_path / "c.png")
    assert path.stat().st_size > 1000


@pytest.mark.slow
def test_model_inputs_get_the_mu_rel_figure(tmp_path, capsys):
    """compare on model.nc files over mu_rel draws R_s and delta against mu_rel (paper Fig. 5)."""
    paths = [
        _model(tmp_path / f"m{i}.nc", H=20.0, mu=mu, R_s=60.0 + 2.0 * i)
        for i, mu in enumerate([0.1, 0.3, 1.0])
    ]
    figs = tmp_path / "figs"
    assert main(["compare", *map(str, paths), "--json", "--figures", str(figs)]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["mu_rel"] for r in rows] == [0.1, 0.3, 1.0]
    assert (figs / "zone_vs_mu_rel.png").stat().st_size > 1000
    assert not (figs / "zone_vs_grain_diameter_mm.png").exists()  # d did not vary


def test_trend_lines_never_double_back():
    """Two profiles at one (H, P) (a rough and a smooth bottom) are two lines, not a zigzag."""
    from shearzone.compare.figures import plot_zone_trends

    def row(h, rs):
        return {
            "fill_height_mm": h,
            "pressure_ratio": 0.0,
            "R_s_mm": rs,
            "delta_mm": 8.0,
            "R_s_mm_erf": rs,
            "delta_mm_erf": 8.0,
        }

    rows = [row(15.0, 73.0), row(20.0, 72.0), row(20.0, 60.0), row(25.0, 70.0)]
    ax = plot_zone_trends(rows).axes[0]
    xs = [tuple(line.get_xdata()) for line in ax.get_lines() if line.get_linestyle() == "-"]
    assert all(list(x) == sorted(set(x)) for x in xs)  # each line strictly increasing in H
    assert sorted(len(x) for x in xs) == [1, 3]
    labelled = [dict(r, series=s) for r, s in zip(rows, ["a", "a", "b", "a"], strict=True)]
    names = [t.get_text() for t in plot_zone_trends(labelled).axes[0].get_legend().get_texts()]
    assert names[0].startswith("a, P/P0=0") and any(n.startswith("b, ") for n in names)


def test_compare_fits_the_shape_jointly_over_experiments(tmp_path, capsys):
    # stand-in models: the zone moves with ln(mu_rel) and widens as the gamma shape k falls;
    # two experiments share k = 1 (the models' grid point), each has its own mu_rel
    from contract_files import model_dataset, piv_dataset

    def model(path, h, mu, k):
        ds = model_dataset(H=h, mu=mu, R_s=60.0 + 4.0 * math.log(mu / 0.3), delta=4.0 + 4.0 / k)
        ds.attrs["mu_shape"] = k
        return write_netcdf_atomic(ds, path, kind="model")

    models = [
        str(model(tmp_path / f"m_{h}_{mu}_{k}.nc", h, mu, k))
        for h in (15.0, 25.0)
        for mu in (0.15, 0.2, 0.3, 0.45, 0.6)
        for k in (0.5, 1.0, 2.0)
    ]
    a = write_netcdf_atomic(piv_dataset(H=15.0, R_s=60.0, delta=8.0), tmp_path / "a.nc", kind="piv")
    r_s_b = 60.0 + 4.0 * math.log(0.45 / 0.3)
    b = write_netcdf_atomic(
        piv_dataset(H=25.0, R_s=r_s_b, delta=8.0), tmp_path / "b.nc", kind="piv"
    )
    assert main(["compare", str(a), str(b), "--model", *models, "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert rows[0]["mu_shape_fit"] == pytest.approx(1.0, abs=3 * rows[0]["mu_shape_fit_err"] + 0.05)
    assert rows[0]["mu_rel_fit"] == pytest.approx(0.3, rel=0.02)
    assert rows[1]["mu_rel_fit"] == pytest.approx(0.45, rel=0.02)

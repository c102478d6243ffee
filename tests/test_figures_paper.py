"""The paper's figure set: every figure drawn from small hand-made data, axes labelled with units.

The datasets are built here from the error function (no PIV, no model run), so each test is
cheap; what is checked is what a reader of the figure relies on: the files exist in both formats,
every axis says its unit, measured points carry error bars, the bottom is named, a short log axis
has tick labels, and what could not be drawn is said.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr
from contract_files import model_dataset, write_piv
from scipy.special import erf

from shearzone._files import write_netcdf_atomic
from shearzone.compare import run_compare, zone_summary
from shearzone.compare.figures.paper import (
    FIGURE_NAMES,
    FigureRun,
    fig1b_displacement,
    fig2_profiles,
    fig3_omega0,
    fig4_zone,
    fig5_mu_rel,
    fig6_grain_size,
    fmt_height,
    model_field,
    write_paper_figures,
)
from shearzone.compare.models import load_models, split_sweep

RC = 75.0


def _profile(h, p, *, amp, rs=60.0, delta=8.0, err=0.002, mu=math.nan, d=2.0, n=90):
    r = np.arange(n) + 0.5
    w = amp * 0.5 * (1 - erf((r - rs) / delta))
    ds = xr.Dataset(
        {
            "omega_norm": ("r", w, {"units": "1", "long_name": "omega/Omega"}),
            "omega_norm_err": ("r", np.full(n, err), {"units": "1", "long_name": "error"}),
            "omega0_norm": ((), amp, {"units": "1", "long_name": "omega0/Omega"}),
            "omega0_norm_err": ((), err, {"units": "1", "long_name": "error"}),
            "valid": ("r", np.ones(n, np.int8), {"units": "1", "long_name": "valid"}),
        },
        coords={"r": ("r", r, {"units": "mm", "long_name": "radius"})},
        attrs={
            "fill_height_mm": h,
            "pressure_ratio": p,
            "split_radius_mm": RC,
            "grain_diameter_mm": d,
            "mu_rel": mu,
            "omega_drive": 0.13,
        },
    )
    return ds


def _runs():
    runs = []
    # smooth: omega0 decays with H and P (exp tails), zone moves in and widens
    for h, p in [(10.0, 0), (15.0, 0), (20.25, 0), (30.0, 0), (20.25, 0.5), (20.25, 1), (20.25, 2)]:
        amp = 0.5 * math.exp(-6 * h / RC - 1.5 * p)
        ds = _profile(h, p, amp=amp, rs=70 - 0.4 * h - 3 * p, delta=4 + 0.2 * h + p, err=amp / 500)
        model = _profile(h, p, amp=amp * 1.1, rs=70 - 0.4 * h - 3 * p, delta=5, mu=0.5)
        runs.append(
            FigureRun(ds, zone_summary(ds), "smooth", model, zone_summary(model, source="m"))
        )
    for h in (15.0, 30.0):
        ds = _profile(
            h, 0, amp=1.0, rs=RC * (1 - (h / RC) ** 2.5), delta=0.255 * RC * (h / RC) ** (2 / 3)
        )
        runs.append(FigureRun(ds, zone_summary(ds), "rough"))
    return runs


def _axes_with_data(fig):
    return [ax for ax in fig.axes if ax.get_visible() and (ax.lines or ax.collections)]


def _assert_units(fig):
    """Every drawn axis (and colour bar) names its quantity with a unit in parentheses."""
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        for label in (ax.get_xlabel(), ax.get_ylabel()):
            if label:
                assert label.rstrip().endswith(")") and "(" in label, label
        if ax in _axes_with_data(fig) and not _is_colorbar(ax):
            assert ax.get_xlabel() and ax.get_ylabel(), ax.get_title()


def _is_colorbar(ax):
    return ax.get_label() == "<colorbar>"


def test_height_labels_have_no_false_precision():
    assert fmt_height(20.25) == "H = 0.27 R$_c$ (20.25 mm)"  # not 20.2, not 20.250
    assert fmt_height(15.0) == "H = 0.20 R$_c$ (15 mm)"


def test_profiles_figure_names_bottoms_and_has_error_bars_and_model_lines():
    runs = _runs()
    fig = fig2_profiles(runs)
    _assert_units(fig)
    titles = [ax.get_title() for ax in fig.axes]
    assert any("smooth bottom" in t and "(a)" in t for t in titles)
    assert any("rough bottom" in t and "(b)" in t for t in titles)
    smooth_a = next(ax for ax in fig.axes if ax.get_title().startswith("(a) smooth"))
    # four P = 0 smooth runs: four error-bar containers and four model lines beside them
    assert len(smooth_a.containers) == 4
    assert sum(1 for ln in smooth_a.lines if ln.get_linestyle() == "-") >= 4
    smooth_b = next(ax for ax in fig.axes if ax.get_title().startswith("(b) smooth"))
    assert len(smooth_b.containers) == 4  # H = 0.27 R_c at P = 0, 0.5, 1, 2


def test_omega0_figure_fits_the_exponential_tails():
    runs = _runs()
    fig = fig3_omega0(runs)
    _assert_units(fig)
    alpha_axes = [ax for ax in fig.axes if ax.get_ylabel().startswith(r"$\alpha$")]
    assert len(alpha_axes) == 2
    # the data decay as exp(-6 H/R_c) at P = 0 and exp(-1.5 P) at H = 0.27 R_c: the fitted
    # alpha points (errorbar y data of the lower panels) recover them (exact exponentials: 5 % room)
    against_p = next(ax for ax in alpha_axes if "P" in ax.get_xlabel())  # alpha(P) from omega0(H)
    y = against_p.lines[0].get_ydata()
    assert y[0] == pytest.approx(6.0, rel=0.05)
    against_h = next(ax for ax in alpha_axes if "H" in ax.get_xlabel())
    assert against_h.lines[0].get_ydata()[0] == pytest.approx(1.5, rel=0.05)
    log_axes = [ax for ax in fig.axes if ax.get_yscale() == "log" and not _is_colorbar(ax)]
    assert len(log_axes) == 2


def test_zone_figure_has_guides_and_error_bars():
    fig = fig4_zone(_runs())
    _assert_units(fig)
    labels = [ln.get_label() for ax in fig.axes for ln in ax.lines]
    assert any("5/2" in lab for lab in labels)
    assert any("Gaussian" in lab for lab in labels)
    assert any("sqrt" in lab for lab in labels) and any(r"\propto H" in lab for lab in labels)
    assert sum(len(ax.containers) for ax in fig.axes) >= 8


def _model_rows():
    rows = []
    for h in (15.0, 30.0):
        for mu in (0.3, 0.5, 1.0, 2.0):
            rows.append(zone_summary(_profile(h, 0, amp=1, rs=60 + 5 * math.log(mu), mu=mu)))
        for d in (1.0, 1.5, 2.0):
            rows.append(zone_summary(_profile(h, 0, amp=1, delta=4 + d, mu=1.0, d=d)))
    return rows


def test_model_figures_label_their_log_axes():
    rows = _model_rows()
    f5 = fig5_mu_rel(rows)
    f6 = fig6_grain_size(rows)
    for fig in (f5, f6):
        _assert_units(fig)
        ax = fig.axes[0]
        assert ax.get_xscale() == "log"
        fig.canvas.draw() if hasattr(fig.canvas, "draw") else None
        labels = [t.get_text() for t in ax.get_xticklabels()]
        assert any(labels), "a log axis without tick labels"
    # d/R_c from 0.013 to 0.027 spans less than a decade: the ticks sit at the grain sizes
    ticks = [float(t.get_text()) for t in f6.axes[0].get_xticklabels() if t.get_text()]
    assert ticks == pytest.approx([1 / RC, 1.5 / RC, 2 / RC], rel=0.01)
    assert len(f6.axes[0].containers) == 2  # one line per (H, P)


def test_model_field_and_displacement_draw():
    r = np.arange(50) * 2.0
    h = np.arange(11) * 2.0
    field = (r[None, :] < 60 - h[:, None]).astype(float)
    ds = xr.Dataset(
        {
            "omega_norm_field": (("h", "r"), field),
            "band_density": (("h", "r"), np.abs(np.gradient(field, axis=1))),
            "closed_fraction": ((), 0.0),
        },
        coords={"r": r, "h": h},
        attrs={"fill_height_mm": 20.0, "mu_rel": 1.0},
    )
    fig = model_field([ds, ds])
    _assert_units(fig)
    assert "closed fraction 0.00" in fig.axes[0].get_title()
    prof = _profile(20.25, 0, amp=0.03)
    prof.attrs.update(center_px_x=99.5, center_px_y=99.5, mm_per_px=1.1, fps=30.0)
    fig = fig1b_displacement(np.random.default_rng(0).random((200, 200)), prof)
    _assert_units(fig)
    ax = fig.axes[0]
    assert any("5 mm" in ln.get_label() for ln in ax.lines)  # the omega0 disk is marked
    quiv = [c for c in ax.collections if c.__class__.__name__ == "Quiver"]
    assert quiv and float(np.max(np.hypot(quiv[0].U, quiv[0].V))) == pytest.approx(8.0, rel=0.05)


@pytest.mark.slow
def test_write_paper_figures_writes_each_figure_and_says_what_is_missing(tmp_path):
    # PNG only here, to keep the test cheap; the demo test checks the PDFs.
    status = write_paper_figures(tmp_path, _runs(), model_rows=_model_rows(), formats=("png",))
    for name in ("fig2_profiles", "fig3_omega0", "fig4_zone", "fig5_mu_rel", "fig6_grain_size"):
        assert status[name] == "written"
        assert (tmp_path / f"{name}.png").stat().st_size > 1000
    assert not (tmp_path / "fig1b_displacement.png").exists()
    text = (tmp_path / "figures.txt").read_text()
    assert text.count("\n") == len(FIGURE_NAMES)
    assert "fig1b_displacement: no frame" in text
    assert "model_field: no model dataset" in text


def _sweep_file(tmp_path):
    """A contract sweep.nc over (H, mu_rel) whose profiles move with mu_rel (R_s = 50 + 10 ln mu),
    stacked from the contract's model datasets (tests/contract_files.py)."""
    mus = [0.25, 0.5, 1.0, 2.0]
    hs = [20.0, 20.25]
    pts = [[model_dataset(H=h, mu=mu, R_s=50 + 10 * math.log(mu)) for mu in mus] for h in hs]
    first = pts[0][0]
    lab = {"units": "1", "long_name": "x"}

    def stack(name):
        return np.array([[p[name].values for p in row] for row in pts])

    ds = xr.Dataset(
        {
            "omega_norm": (("fill_height_mm", "mu_rel", "r"), stack("omega_norm"), lab),
            "omega_norm_err": (("fill_height_mm", "mu_rel", "r"), stack("omega_norm_err"), lab),
            "omega0_norm": (("fill_height_mm", "mu_rel"), stack("omega0_norm"), lab),
        },
        coords={
            "fill_height_mm": ("fill_height_mm", hs, {"units": "mm", "long_name": "H"}),
            "mu_rel": ("mu_rel", mus, lab),
            "r": first["r"],
        },
        attrs={k: v for k, v in first.attrs.items() if k not in ("fill_height_mm", "mu_rel")},
    )
    ds.attrs["sweep_axes"] = "fill_height_mm, mu_rel"
    return write_netcdf_atomic(ds, tmp_path / "sweep.nc", kind="sweep")


def test_compare_takes_sweep_nc_as_the_model(tmp_path):
    sweep = _sweep_file(tmp_path)
    points = load_models([sweep])
    assert len(points) == 8 and {p.attrs["mu_rel"] for p in points} == {0.25, 0.5, 1.0, 2.0}
    assert split_sweep(xr.load_dataset(sweep))[5].attrs["fill_height_mm"] == 20.25
    # measured: the profile at mu_rel = 0.7 (between grid points), H = 20.25
    write_piv(tmp_path / "m.nc", H=20.25, R_s=50 + 10 * math.log(0.7), err=1e-4)
    (row,) = run_compare([tmp_path / "m.nc"], models=[sweep])
    # interpolation in ln(mu) between 0.5 and 1 of erf profiles is not exactly the erf at 0.7;
    # the fit must still land within the interval and near 0.7 (10 % room)
    assert row["mu_rel_fit"] == pytest.approx(0.7, rel=0.1)


def test_no_matching_model_note_names_what_was_looked_for_and_found(tmp_path):
    sweep = _sweep_file(tmp_path)
    write_piv(tmp_path / "m.nc", H=30.0, P=0.5)
    (row,) = run_compare([tmp_path / "m.nc"], models=[sweep])
    note = row["mu_rel_fit_note"]
    assert math.isnan(row["mu_rel_fit"])
    assert "H = 30 mm, P/P0 = 0.5" in note
    assert "H = 20 mm, P/P0 = 0 (4 model profiles)" in note
    assert "H = 20.25 mm, P/P0 = 0 (4 model profiles)" in note

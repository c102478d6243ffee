"""Tests of shearzone.model: narrow band against the continuum, fluctuating band, CLI."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from scipy.optimize import curve_fit
from scipy.special import erf

from shearzone.cli import main
from shearzone.errors import InputError
from shearzone.model import (
    FluctuationParameters,
    Lattice,
    ModelParameters,
    StrengthDistribution,
    continuum_band,
    continuum_transition,
    fluctuating_band,
    narrow_band,
    stencil_offsets,
)
from shearzone.model._kernels import record_path

RC = 75.0
TABLE = {0.1: 0.995, 0.2: 0.980, 0.3: 0.953, 0.4: 0.912, 0.5: 0.854, 0.6: 0.768, 0.7: 0.614}


@pytest.fixture(params=["numba", "python"])
def engine(request) -> str:
    return request.param


def fine(h_ratio: float, *, n: int = 200, k: int = 5, **kw) -> ModelParameters:
    """Paper geometry (R = 4/3 R_c) on a lattice of R_c / n (one node per grain: the narrow
    band has uniform strength, so only the lattice spacing matters)."""
    kw.setdefault("refine", 1)
    return ModelParameters(fill_height_mm=h_ratio * RC, grain_diameter_mm=RC / n, stencil=k, **kw)


# --- parameters -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"fill_height_mm": 0.0}, "fill_height_mm must lie between"),
        ({"fill_height_mm": 100.0}, "fill_height_mm must lie between"),
        ({"grain_diameter_mm": 20.0}, "too coarse"),
        ({"mu_rel": -0.1}, "mu_rel must be >= 0"),
        ({"split_radius_mm": 120.0}, "split_radius_mm must lie"),
        ({"stencil": 0}, "stencil must be a positive"),
        ({"pressure_ratio": -1.0}, "pressure_ratio"),
        ({"fill_height_mm": float("nan")}, "finite"),
    ],
)
def test_bad_model_parameters(kw, match):
    with pytest.raises(InputError, match=match):
        ModelParameters(**kw)


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"kind": "uniform", "low": -0.5, "high": 1.0}, "negative support"),
        ({"kind": "exponential", "low": -1.0}, "negative support"),
        ({"kind": "truncnorm", "low": -1.0}, "negative support"),
        ({"kind": "tabulated", "edges": (-1, 0, 1), "weights": (1, 1)}, "negative support"),
        ({"kind": "tabulated", "edges": (0, 1), "weights": (1, 1)}, "n \\+ 1 edges"),
        ({"kind": "gamma", "shape": 0.0}, "gamma shape must be positive"),
        ({"kind": "weibull"}, "distribution must be"),
    ],
)
def test_bad_distribution(kw, match):
    with pytest.raises(InputError, match=match):
        StrengthDistribution(**kw)


def test_zero_bands_rejected():
    with pytest.raises(InputError, match="bands must be a positive"):
        FluctuationParameters(bands=0)


@pytest.mark.parametrize("kind", ["uniform", "truncnorm", "exponential", "tabulated"])
def test_distributions_sample_in_support(kind):
    d = StrengthDistribution(kind=kind, edges=(0.0, 0.5, 2.0), weights=(1.0, 3.0))
    x = d.sample(np.random.default_rng(0), 20_000)
    assert np.all(x >= 0) and abs(x.mean() - d.mean_value()) < 0.02 * d.mean_value() + 0.01


def test_stencil_direction_counts():
    assert [len(stencil_offsets(k)) for k in (1, 2, 3, 5)] == [8, 16, 32, 80]


def test_lattice_places_axis_split_and_surface():
    lat = Lattice.build(ModelParameters(fill_height_mm=20.25, grain_diameter_mm=2.0))
    assert lat.r_mm[0] == 0.0 and lat.r_mm[lat.i_split] == pytest.approx(75.0)
    assert lat.h_mm[-1] == pytest.approx(20.25) and lat.load_mm[-1] == 0.0
    assert abs(lat.r_mm[-1] - 100.0) <= lat.dr_mm / 2


def test_record_path_winding():
    # a 6 x 4 lattice (ni1 = 6, nh = 3): band (4,0) -> (3,1) -> (3,2) -> (2,3) on the surface
    ni1, nh = 6, 3
    path = np.array([4, 1 * ni1 + 3, 2 * ni1 + 3, 3 * ni1 + 2])
    count = np.zeros(ni1 * (nh + 1), dtype=np.int64)
    diff = np.zeros((nh + 1, ni1 + 1))
    assert record_path(path, 4, ni1, nh, count, diff) == 2
    field = np.cumsum(diff, axis=1)[:, :ni1]
    np.testing.assert_allclose(field[0], [1, 1, 1, 1, 0.5, 0])
    np.testing.assert_allclose(field[1], [1, 1, 1, 0.5, 0, 0])
    np.testing.assert_allclose(field[3], [1, 1, 0.5, 0, 0, 0])
    assert count.sum() == 4


# --- continuum solver ---------------------------------------------------------------------------


@pytest.mark.parametrize("h_ratio, expected", TABLE.items())
def test_continuum_reproduces_table(h_ratio, expected):
    band = continuum_band(h_ratio)
    assert band.branch == "open"
    assert band.r_end == pytest.approx(expected, abs=0.003)


def test_continuum_small_height_limit():
    h = 0.05
    assert 1 - continuum_band(h).r_end == pytest.approx(0.5 * h**2, rel=0.05)


@pytest.mark.slow
def test_continuum_transition():
    assert continuum_transition() == pytest.approx(0.726, abs=0.003)
    assert continuum_band(0.75).branch == "dome"


# --- narrow band on the lattice -----------------------------------------------------------------


@pytest.mark.slow
@pytest.mark.parametrize("k", [3, 5])
def test_narrow_band_matches_continuum_table(k, engine):
    for h_ratio, expected in TABLE.items():
        band = narrow_band(fine(h_ratio, k=k), engine=engine)
        assert not band.closed
        assert band.surface_radius_mm / RC == pytest.approx(expected, abs=0.01), h_ratio


@pytest.mark.parametrize("h_ratio", [0.3, 0.6])
def test_engines_agree_on_narrow_band(h_ratio):
    a = narrow_band(fine(h_ratio, n=100, k=3), engine="numba")
    b = narrow_band(fine(h_ratio, n=100, k=3), engine="python")
    np.testing.assert_array_equal(a.path, b.path)
    assert a.energy == pytest.approx(b.energy, rel=1e-12)


def test_narrow_band_python_engine_small(engine):
    band = narrow_band(fine(0.3, n=60, k=3), engine=engine)
    assert band.surface_radius_mm / RC == pytest.approx(0.953, abs=0.015)


@pytest.mark.slow
def test_lattice_transition_open_to_closed(engine):
    lo, hi = 0.68, 0.78
    while hi - lo > 0.002:
        mid = 0.5 * (lo + hi)
        if narrow_band(fine(mid, k=3), engine=engine).closed:
            hi = mid
        else:
            lo = mid
    assert 0.5 * (lo + hi) == pytest.approx(0.726, abs=0.01)


@pytest.mark.parametrize("pressure_ratio", [0.5, 2.0])
@pytest.mark.parametrize("h_ratio", [0.2, 0.4, 0.6])
def test_continuum_and_lattice_agree_with_top_load(pressure_ratio, h_ratio, engine):
    c = continuum_band(h_ratio, pressure_ratio=pressure_ratio)
    b = narrow_band(fine(h_ratio, k=3, pressure_ratio=pressure_ratio), engine=engine)
    assert b.closed == c.closed
    if not c.closed:
        assert b.surface_radius_mm / RC == pytest.approx(c.r_end, abs=0.01)


@pytest.mark.parametrize("h_ratio, pressure_ratio", [(0.1, 0.0), (0.3, 0.0), (0.2, 1.0)])
def test_bottom_slide_condition(h_ratio, pressure_ratio, engine):
    c = continuum_band(h_ratio, pressure_ratio=pressure_ratio)
    crit = 3 * c.energies["open"] / (h_ratio * (1 + pressure_ratio))  # mu_rel (H + hP)/3 = E_open
    if pressure_ratio == 0:
        assert crit == pytest.approx(1.5 * h_ratio, rel=0.05)  # shallow-layer estimate
    kw = {"k": 3, "pressure_ratio": pressure_ratio}
    below = narrow_band(fine(h_ratio, mu_rel=0.95 * crit, **kw), engine=engine)
    above = narrow_band(fine(h_ratio, mu_rel=1.05 * crit, **kw), engine=engine)
    assert below.closed and below.slides_on_bottom
    assert not above.closed and np.all(above.path_h_mm[1:] > 0)


@pytest.mark.slow
def test_error_falls_with_stencil_and_k1_locks_in(engine):
    errs = {}
    for k in (1, 2, 3, 5):
        band = narrow_band(fine(0.3, n=200, k=k), engine=engine)
        errs[k] = abs(band.surface_radius_mm / RC - 0.953)
    assert errs[1] == pytest.approx(1 - 0.953)  # K = 1: locked to the vertical
    k1_fine = narrow_band(fine(0.3, n=400, k=1))
    assert k1_fine.surface_radius_mm == pytest.approx(RC)  # and it stays locked as d -> 0
    assert errs[1] > errs[2] > errs[3] >= errs[5]
    assert errs[5] < 0.005  # lattice resolution d / R_c = 0.005


# --- fluctuating band ---------------------------------------------------------------------------

PAPER = {"fill_height_mm": 20.25, "grain_diameter_mm": 2.0, "stencil": 2}


def test_engines_give_identical_chains():
    p = ModelParameters(**PAPER)
    f = FluctuationParameters(bands=200, burn_in=20, chains=2, seed=3)
    a = fluctuating_band(p, f, engine="numba")
    b = fluctuating_band(p, f, engine="python")
    for ea, eb in zip(a.end_columns, b.end_columns, strict=True):
        np.testing.assert_array_equal(ea, eb)
    np.testing.assert_array_equal(a.omega_norm_field, b.omega_norm_field)


def test_neighbour_renewal_engines_agree():
    p = ModelParameters(**PAPER)
    f = FluctuationParameters(bands=60, burn_in=10, chains=1, seed=4, renewal="neighbours")
    a = fluctuating_band(p, f, engine="numba")
    b = fluctuating_band(p, f, engine="python")
    np.testing.assert_array_equal(a.end_columns[0], b.end_columns[0])


def test_reproducible_and_independent_of_workers():
    p = ModelParameters(**PAPER)
    f = FluctuationParameters(bands=4000, burn_in=100, chains=4, seed=11)
    a = fluctuating_band(p, f, workers=1)
    b = fluctuating_band(p, f, workers=2)
    np.testing.assert_array_equal(a.omega_norm, b.omega_norm)
    assert a.omega0_norm == b.omega0_norm
    c = fluctuating_band(p, FluctuationParameters(bands=4000, burn_in=100, chains=4, seed=12))
    assert not np.array_equal(a.omega_norm, c.omega_norm)


def test_fields_are_consistent():
    p = ModelParameters(**PAPER)
    r = fluctuating_band(p, FluctuationParameters(bands=3000, burn_in=300, seed=1))
    np.testing.assert_allclose(r.omega_norm_field[-1], r.omega_norm)
    assert np.all((r.omega_norm_field >= -1e-12) & (r.omega_norm_field <= 1 + 1e-12))
    assert np.all(np.diff(r.omega_norm) <= 1e-12)  # surface profile falls outward
    lat = r.lattice
    assert r.band_density[0, lat.i_split] == 1.0  # every band starts at the split
    assert r.omega_norm_field[0, 0] == pytest.approx(1.0)  # above the disk near the axis


def erf_profile(r, a, rs, delta):
    return 0.5 * a * (1 - erf((r - rs) / delta))


def test_shallow_rough_bottom_gives_error_function():
    p = ModelParameters(fill_height_mm=15.0, mu_rel=1.0)
    r = fluctuating_band(p, FluctuationParameters(bands=8000, burn_in=500, seed=2))
    x, y = r.lattice.r_mm, r.omega_norm
    (a, rs, delta), _ = curve_fit(erf_profile, x, y, p0=(1.0, 70.0, 3.0))
    resid = np.sqrt(np.mean((y - erf_profile(x, a, rs, delta)) ** 2))
    assert resid < 0.02  # an erf within the statistical noise of 8000 bands (~0.01 per column)
    assert a == pytest.approx(1.0, abs=0.02)
    # the calibration (bench_model_calibration.py) gave R_s 72.97 mm and delta 6.55 mm against
    # the rough-bottom 73.66 and 6.54 at H = 15 mm; allow the statistical error and the fit
    assert 71 < rs < 75 and 5.0 < delta < 8.5


@pytest.mark.slow
def test_lower_mu_rel_moves_zone_inward_and_lowers_omega0():
    out = {}
    # the calibrated default reading slides between mu_rel ~ 0.3 and 0.1 at H = 0.27 R_c
    for mu_rel in (1.0, 0.2, 0.12):
        p = ModelParameters(**{**PAPER, "mu_rel": mu_rel})
        r = fluctuating_band(p, FluctuationParameters(bands=4000, burn_in=500, seed=5))
        out[mu_rel] = (r.surface_radii_mm().mean(), r.omega0_norm)
    assert out[1.0][0] > out[0.2][0] > out[0.12][0]
    assert out[1.0][1] > out[0.2][1] > out[0.12][1]


@pytest.mark.slow
def test_reported_errors_match_seed_scatter():
    # the surface profile in the zone, chains much longer than the autocorrelation time (~3
    # bands in the default reading)
    p = ModelParameters(**PAPER)
    vals, errs = [], []
    for seed in range(12):
        f = FluctuationParameters(bands=4000, burn_in=200, seed=seed, chains=2)
        r = fluctuating_band(p, f)
        vals.append(r.omega_norm)
        errs.append(r.omega_norm_err)
    scatter = np.std(vals, axis=0, ddof=1)
    zone = scatter > 0.003
    assert zone.sum() >= 3
    ratio = np.mean(errs, axis=0)[zone] / scatter[zone]
    assert 0.6 < np.mean(ratio) < 1.6  # 12 seeds: +-20 % from the scatter alone


# --- command line -------------------------------------------------------------------------------


def test_cli_fluctuating(tmp_path):
    out = tmp_path / "model.nc"
    argv = ["model", "-o", str(out), "--bands", "2000", "--seed", "3", "--stencil", "2"]
    assert main([*argv, "--fill-height-mm", "20.25", "--mu-rel", "0.5", "--burn-in", "100"]) == 0
    ds = xr.open_dataset(out)
    for name in ("omega_norm", "omega_norm_err", "omega0_norm", "omega_norm_field", "band_density"):
        assert name in ds and "units" in ds[name].attrs and "long_name" in ds[name].attrs
    assert ds.omega_norm_field.dims == ("h", "r") and ds.r.attrs["units"] == "mm"
    assert ds.attrs["seed"] == 3 and ds.attrs["bands"] == 2000 and ds.attrs["mu_rel"] == 0.5
    assert "shearzone_version" in ds.attrs
    ds.close()


def test_cli_narrow(tmp_path):
    out = tmp_path / "narrow.nc"
    assert main(["model", "-o", str(out), "--narrow", "--fill-height-mm", "60"]) == 0
    ds = xr.open_dataset(out)
    assert int(ds.closed) == 1 and np.isnan(float(ds.surface_radius_mm))
    assert ds.path_r.dims == ("s",) and float(ds.path_r[-1]) == 0.0
    ds.close()
    assert main(["model", "-o", str(out), "--force", "--narrow", "--fill-height-mm", "20"]) == 0
    with xr.open_dataset(out) as ds:
        assert int(ds.closed) == 0 and 60 < float(ds.surface_radius_mm) < 76


def test_cli_missing_output(capsys):
    assert main(["model", "--narrow"]) == 2
    assert "-o/--output is required" in capsys.readouterr().err


def test_cli_tabulated_distribution(tmp_path):
    table = tmp_path / "pmu.txt"
    table.write_text("# edge weight\n0.0 1\n0.5 3\n2.0\n")
    out = tmp_path / "model.nc"
    argv = ["model", "-o", str(out), "--bands", "500", "--burn-in", "50", "--mu-table", str(table)]
    assert main([*argv, "--stencil", "2", "--renewal", "neighbours", "--chains", "2"]) == 0
    with xr.open_dataset(out) as ds:
        assert ds.attrs["distribution"].startswith("tabulated")
        assert ds.attrs["renewal"] == "neighbours"


@pytest.mark.parametrize(
    "extra",
    [
        ["--workers", "-1"],
        ["--mu-table", "/nonexistent/pmu.txt"],
        ["--fill-height-mm", "0"],
        ["--fill-height-mm", "120"],
        ["--grain-diameter-mm", "15"],
        ["--mu-rel", "-1"],
        ["--mu-low", "-0.5"],
        ["--bands", "0"],
        ["--distribution", "exponential", "--mu-low", "-2"],
    ],
)
def test_cli_bad_input(tmp_path, capsys, extra):
    out = tmp_path / "model.nc"
    assert main(["model", "-o", str(out), *extra]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "error" in err
    assert not out.exists() and list(tmp_path.iterdir()) == []


# --- strength fields -----------------------------------------------------------------------------


def _segment_integral(lat: Lattice, a: int, k: int) -> float:
    """integral of r**2 p(h) ds along move k out of site a (fine Gauss-Legendre, independent)."""
    di, dj = lat.offsets[k]
    ia, ja = a % lat.ni1, a // lat.ni1
    x, w = np.polynomial.legendre.leggauss(20)
    t = 0.5 * (x + 1)
    r = (ia + t * di) * lat.dr_mm
    h = (ja + t * dj) * lat.dh_mm
    p = lat.params.fill_height_mm - h + lat.params.top_load_mm
    length = np.hypot(di * lat.dr_mm, dj * lat.dh_mm)
    return float(0.5 * length * np.sum(w * r**2 * p))


# a coarse lattice on purpose (25 sites across the split at refine 1): the weights, not the band
@pytest.mark.filterwarnings("ignore:the path lattice has")
@pytest.mark.parametrize(
    "field, refine", [("grain", 1), ("grain", 3), ("smooth", 1), ("smooth", 2)]
)
def test_edge_weights_integrate_the_dissipation(field, refine):
    # with every strength 1, the weights a move pays its cells must add up to the exact
    # integral of r^2 p along it (partition of unity of the cells; away from the plate, where
    # mu_rel = 0.5 would halve them)
    p = ModelParameters(fill_height_mm=12.0, grain_diameter_mm=3.0, stencil=3, refine=refine,
                        strength_field=field, mu_rel=0.5, pressure_ratio=0.5)  # fmt: skip
    lat = Lattice.build(p)
    cnt, cell, w = lat.edge_tables
    rng = np.random.default_rng(0)
    for a in rng.choice(lat.n_sites, 60, replace=False):
        for k in range(len(lat.offsets)):
            b = lat.neighbours[a, k]
            if b < 0:
                continue
            total = w[a, k, : cnt[a, k]].sum()
            ref = _segment_integral(lat, a, k)
            on_plate = a // lat.ni1 == 0 and b // lat.ni1 == 0
            assert total == pytest.approx(ref * (0.5 if on_plate else 1.0), rel=1e-9, abs=1e-9)
            assert np.all(cell[a, k, : cnt[a, k]] < lat.n_cells)


@pytest.mark.parametrize("field", ["grain", "smooth"])
def test_strength_fields_give_identical_chains_on_both_engines(field):
    p = ModelParameters(**PAPER, strength_field=field, refine=2)
    f = FluctuationParameters(bands=60, burn_in=10, chains=1, seed=4, renewal_radius=2)
    a = fluctuating_band(p, f, engine="numba")
    b = fluctuating_band(p, f, engine="python")
    np.testing.assert_array_equal(a.end_columns[0], b.end_columns[0])


def test_site_field_needs_refine_one():
    with pytest.raises(InputError, match="refine > 1 needs strength_field"):
        ModelParameters(strength_field="site", refine=2)


def test_gamma_distribution_moments():
    rng = np.random.default_rng(1)
    for k in (0.5, 1.0, 4.0):
        x = StrengthDistribution(kind="gamma", shape=k, mean=2.0).sample(rng, 400_000)
        assert x.mean() == pytest.approx(2.0, rel=0.01)  # 400k draws: 0.2-0.4 % standard error
        assert x.std() / x.mean() == pytest.approx(1 / np.sqrt(k), rel=0.02)


def test_short_chains_are_flagged():
    p = ModelParameters(**{**PAPER, "mu_rel": 1.0})
    lit = FluctuationParameters(
        bands=400, burn_in=50, chains=2, seed=1, renewal="path",
        distribution=StrengthDistribution(kind="uniform"),
    )  # fmt: skip
    r = fluctuating_band(p, lit)  # tau ~ 100 bands: 200-band chains hold ~ 2 tau
    assert r.chain_too_short and r.bands_per_tau < 50
    ok = fluctuating_band(p, FluctuationParameters(bands=8000, burn_in=200, chains=2, seed=1))
    assert not ok.chain_too_short  # default reading: tau ~ 3 bands


@pytest.mark.slow
def test_smooth_field_converges_in_refinement_no_slip():
    # bench_model_convergence.py: (1, 3) against (3, 3) at H = 0.27 R_c, mu_rel = 1 measured
    # R_s 71.99 / 71.94 mm and delta 8.01 / 7.79 mm; here (1, 3) against (2, 3), fewer bands
    out = []
    for m in (1, 2):
        p = ModelParameters(fill_height_mm=20.25, refine=m)
        r = fluctuating_band(p, FluctuationParameters(bands=6000, burn_in=300, seed=2))
        rs = r.surface_radii_mm()
        out.append((rs.mean(), np.sqrt(2) * rs.std()))
    assert abs(out[0][0] - out[1][0]) < 0.5  # mm: the convergence criterion
    assert abs(out[0][1] - out[1][1]) < 0.7  # mm: 0.5 plus the ~0.1 mm statistical error x2
    assert 6.0 < out[0][1] < 10.0  # calibrated on 8 mm rough-bottom zones (not one grain)

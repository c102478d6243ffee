"""The model at the frictionless end of its bottom-friction range, against a limit known without it.

mu_rel = 0 makes moves along the bottom free: the band slides along it to the axis, the surface
does not turn (omega0 = 0, omega = 0 everywhere) and every band is closed. (The sweep of mu_rel
from 0 to 10 with charts is ``bench/bench_stability_model.py``.)
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

from shearzone.model import ModelParameters, solve_model


def test_frictionless_bottom_does_not_turn_the_surface() -> None:
    ds = solve_model(fill_height_mm=20.25, mu_rel=0.0, bands=300, burn_in=50, chains=2, seed=5)
    assert float(ds.closed_fraction) == 1.0
    assert float(ds.omega0_norm) == 0.0
    assert np.nanmax(np.abs(ds.omega_norm.values)) == 0.0


def test_too_few_bands_are_flagged() -> None:
    # bench_stability_model: 30 bands in 4 chains estimate tau ~ 0.6 and state an omega0 error
    # 0.18 times the scatter over seeds; a chain of 8 bands is far below 50 tau however tau is
    # estimated
    ds = solve_model(fill_height_mm=20.25, mu_rel=0.15, bands=30, burn_in=20, seed=5)
    assert ds.attrs["chain_too_short"] == 1
    assert float(ds.bands_per_autocorrelation_time) < 50


def test_compare_notes_a_model_with_too_short_chains(tmp_path) -> None:
    from shearzone.compare import run_compare
    from shearzone.model import run_model

    path = run_model(tmp_path / "m.nc", fill_height_mm=20.25, bands=30, burn_in=20, seed=5)
    (row,) = run_compare([path])
    assert "shorter than 50 autocorrelation times" in row["notes"]


@pytest.mark.parametrize(("sites", "coarse"), [(37.5, False), (20.0, True)])
def test_a_lattice_coarser_than_verified_is_flagged(sites: float, coarse: bool) -> None:
    """The narrow band's surface radius is measured within 0.01 R_c of the continuum from 37.5
    sites across the split (bench_stability_model: 0.009 R_c at most) but 0.012 R_c off at 20
    and 10, where it used to be silent: there a warning says so and model.nc marks it."""
    p = ModelParameters(fill_height_mm=0.4 * 75.0, grain_diameter_mm=75.0 / sites, refine=1)
    assert p.coarse_lattice is coarse
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ds = solve_model(narrow=True, **dataclasses.asdict(p))
    said = [w for w in caught if "sites across the split" in str(w.message)]
    assert bool(said) is coarse
    assert ds.attrs["coarse_lattice"] == int(coarse)
    assert ds.attrs["sites_across_split"] == pytest.approx(sites)

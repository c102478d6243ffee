"""Speed of the model where a user waits for it: a profile to a given statistical error, and the
mu_rel fit of a set of experiments end to end.

Questions (issue 11, item 6):
1. How long does a surface profile take to reach a statistical error of 0.01 (largest
   omega_norm_err over r) at d = 0.5 mm with the default reading and numerics? Target <= 10 s.
   Baseline, same run: the paper's lattice (site field, K = 1, uniform P(mu), band renewal) on
   the same cell and d, timed per band.
2. How long does fitting mu_rel to four experiments take end to end (model grid solved at each
   experiment's H and P, then ``fit_mu_rel``)? Target <= 60 s. The four "measured" profiles are
   model profiles at known mu_rel plus noise of 0.002 per 1 mm ring, so the fit's accuracy is
   reported against the truth too.

Usage: ``python bench/bench_model_fit.py``; writes bench/results/model_fit.json.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
import xarray as xr

sys.path.insert(0, str(Path(__file__).parent))

from _timing import markdown, save

from shearzone.compare import fit_mu_rel
from shearzone.model import solve_model


def profile_to_error(target: float = 0.01) -> dict:
    kw = {"fill_height_mm": 20.25, "grain_diameter_mm": 0.5}
    solve_model(**kw, bands=200, burn_in=50)  # compile and warm up
    bands = 2000
    while True:
        t0 = time.perf_counter()
        ds = solve_model(**kw, bands=bands, burn_in=200)
        dt = time.perf_counter() - t0
        err = float(np.nanmax(ds["omega_norm_err"]))
        if err <= target or bands >= 256_000:
            break
        bands = int(bands * min(4.0, 1.2 * (err / target) ** 2))
    t0 = time.perf_counter()
    site = {"strength_field": "site", "stencil": 1, "distribution": "uniform", "renewal": "path"}
    solve_model(**kw, **site, bands=2000, burn_in=0, chains=2)
    base = (time.perf_counter() - t0) / 2000
    return {
        "case": "profile to 0.01 error, d = 0.5 mm, H = 20.25 mm",
        "bands": bands,
        "max omega_norm_err": round(err, 4),
        "seconds": round(dt, 2),
        "ms per band": round(1e3 * dt / bands, 3),
        "paper lattice ms per band": round(1e3 * base, 3),
        "ratio to paper lattice": round(dt / bands / base, 2),
    }


def _noisy(ds: xr.Dataset, rng: np.random.Generator, noise: float = 0.002) -> xr.Dataset:
    """A "measured" profile: the truth model's profile on 1 mm rings plus `noise`; its stated
    error carries the truth model's own statistical error too (a finite-band profile is itself
    a noisy draw of the model at the true mu_rel)."""
    r = np.arange(0.5, 99.0, 1.0)
    w = np.interp(r, ds["r"].values, ds["omega_norm"].values) + rng.normal(0, noise, r.size)
    own = np.interp(r, ds["r"].values, ds["omega_norm_err"].values)
    return xr.Dataset(
        {
            "omega_norm": ("r", w),
            "omega_norm_err": ("r", np.hypot(noise, own)),
            "valid": ("r", np.ones(r.size, int)),
        },
        coords={"r": r},
        attrs=dict(ds.attrs),
    )


def fit_four() -> list[dict]:
    rng = np.random.default_rng(3)
    cases = [(15.0, 0.0, 1.0), (20.25, 0.0, 0.3), (20.25, 1.0, 0.3), (10.0, 0.0, 0.06)]
    grid_factors = (0.5, 0.7, 1.0, 1.4, 2.0)
    rows = []
    t_all = time.perf_counter()
    for h, p, mu in cases:
        t0 = time.perf_counter()
        truth = solve_model(fill_height_mm=h, pressure_ratio=p, mu_rel=mu, bands=6000, seed=11)
        measured = _noisy(truth, rng)
        t1 = time.perf_counter()
        models = [
            solve_model(fill_height_mm=h, pressure_ratio=p, mu_rel=mu * f, bands=6000, seed=1)
            for f in grid_factors
        ]
        fit = fit_mu_rel(measured, models)
        rows.append(
            {
                "H mm": h,
                "P/P0": p,
                "true mu_rel": mu,
                "fitted": round(fit.mu_rel, 4),
                "error": round(fit.mu_rel_err, 4),
                "pull": round((fit.mu_rel - mu) / fit.mu_rel_err, 2) if fit.mu_rel_err else None,
                "chi2/dof": round(fit.reduced_chi2, 2),
                "fit seconds (grid + fit)": round(time.perf_counter() - t1, 2),
                "truth seconds": round(t1 - t0, 2),
                "note": fit.note,
            }
        )
        print(rows[-1], flush=True)
    rows.append({"H mm": "all four", "fit seconds (grid + fit)": round(
        sum(r["fit seconds (grid + fit)"] for r in rows), 2),
        "truth seconds": round(time.perf_counter() - t_all, 2)})  # fmt: skip
    return rows


def main(quick: bool = False) -> str:
    """Both measurements (no quick form: the targets are about these sizes); return Markdown."""
    one = profile_to_error()
    print(one, flush=True)
    four = fit_four()
    save("model_fit", [one, *four])
    return "\n".join(
        [
            "## A profile to 0.01 statistical error\n",
            markdown([one]),
            "\n## mu_rel fitted to four experiments (grid of 5 mu_rel each, 6000 bands a solve)\n",
            markdown([{k: r.get(k, "") for k in four[0]} for r in four]),
        ]
    )


if __name__ == "__main__":
    print(main())

"""Stability of the model where it is pushed: coarse lattice, the open-to-closed transition,
bottom friction toward 0 and 10, too few bands.

Each knob is swept alone; each point is classed ``right``, ``flagged`` (refused with an error,
or a flag in the result) or ``silently wrong`` (an answer off its independent truth, unflagged):

- ``d/R_c`` (narrow band, H = 0.4 R_c, default stencil): surface radius r_end against the
  continuum ray solver (:func:`shearzone.model.continuum_band`); right within 0.01 R_c, the
  accuracy the default stencil is chosen for (``model/params.py``). The narrow band states no
  error, so an answer further off is silently wrong unless the lattice is marked coarse (fewer
  than ``VERIFIED_SITES_ACROSS_SPLIT`` sites across the split: a warning, ``coarse_lattice`` in
  model.nc), which makes it flagged.
- ``H/R_c`` across the transition (narrow band, d = R_c / 100): open or closed as the continuum
  says (:func:`shearzone.model.continuum_transition`), and r_end within 0.02 R_c when open.
  Within 0.01 of the transition both are nearly equal in dissipation, so either answer is right.
- ``mu_rel`` (fluctuating band, H = 20.25 mm, 2,000 bands, 2 chains): omega0 and its stated error;
  the truths are limits: mu_rel = 0 lets the band slide along the bottom to the axis, so the
  surface does not turn (omega0 = 0, closed); a bottom at least as rough as the bulk (mu_rel >= 1)
  at this shallow fill keeps the band open, so the core turns with the disk, omega0 = 1 as at
  mu_rel = 1 (the profile itself does change with mu_rel >= 1: with random strengths a band can
  run a few sites along a weak bottom row, which mu_rel > 1 makes dearer).
- ``bands`` (fluctuating band, mu_rel = 0.3, where omega0 fluctuates): the stated omega0 error
  against the scatter over 6 seeds (the independent truth of the error), and the chain length over
  the integrated autocorrelation time; below about 50 tau (emcee's rule) the error is not to be
  trusted and must be flagged (``flagged`` when the dataset carries such a flag; a variable or
  attribute whose name contains ``short``).

Rows go to ``bench/results/stability_model.json``, a chart per knob to
``bench/results/stability_model_<knob>.png``.
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

from _timing import RESULTS, markdown, save

from shearzone.compare.figures import save_figure
from shearzone.errors import ShearzoneError
from shearzone.model import (
    ModelParameters,
    continuum_band,
    continuum_transition,
    narrow_band,
    solve_model,
)

RC = 75.0


def coarse_lattice(quick: bool) -> list[dict[str, Any]]:
    x = 0.4
    ref = continuum_band(x).r_end
    rows = []
    for n in (200, 100, 37.5, 20, 10, 5) if not quick else (100, 20, 5):
        d = RC / n
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                p = ModelParameters(fill_height_mm=x * RC, grain_diameter_mm=d, refine=1)
                b = narrow_band(p)
        except ShearzoneError as exc:
            rows.append({"knob": "d/R_c", "value": 1 / n, "error": np.nan, "class": "flagged",
                         "note": str(exc)[:120]})  # fmt: skip
            continue
        err = b.surface_radius_mm / RC - ref
        rows.append(
            {
                "knob": "d/R_c",
                "value": 1 / n,
                "error": err,
                "class": "right"
                if abs(err) <= 0.01
                else ("flagged" if p.coarse_lattice else "silently wrong"),
                "note": "; ".join(str(w.message) for w in caught)[:120],
            }
        )
    return rows


def transition(quick: bool) -> list[dict[str, Any]]:
    hc = continuum_transition()
    rows = []
    xs = (0.6, 0.66, 0.7, 0.72, 0.74, 0.78, 0.85) if not quick else (0.6, 0.72, 0.85)
    for x in xs:
        p = ModelParameters(fill_height_mm=x * RC, grain_diameter_mm=RC / 100, refine=1)
        b = narrow_band(p)
        want_closed = x > hc
        near = abs(x - hc) < 0.01
        err = np.nan
        if not b.closed and not want_closed:
            err = b.surface_radius_mm / RC - continuum_band(x).r_end
        ok = near or (b.closed == want_closed and (b.closed or abs(err) <= 0.02))
        rows.append(
            {
                "knob": "H/R_c",
                "value": x,
                "error": err,
                "class": "right" if ok else "silently wrong",
                "note": f"closed={bool(b.closed)}, continuum: {want_closed} (H_c/R_c={hc:.3f})",
            }
        )
    return rows


def _flag(ds) -> bool:
    names = list(ds.data_vars) + list(ds.attrs)
    return any("short" in str(n).lower() for n in names)


def friction(quick: bool) -> list[dict[str, Any]]:
    kw = dict(fill_height_mm=20.25, bands=2000, burn_in=200, chains=2, seed=1)
    ref = solve_model(mu_rel=1.0, **kw)
    w1, e1 = float(ref.omega0_norm), float(ref.omega0_norm_err)
    rows = []
    for mu in (0.0, 0.01, 0.1, 0.3, 1.0, 3.0, 10.0) if not quick else (0.0, 0.3, 10.0):
        ds = solve_model(mu_rel=mu, **kw)
        w, e = float(ds.omega0_norm), float(ds.omega0_norm_err)
        if mu == 0:
            ok = w == 0 and float(ds.closed_fraction) == 1
            truth = "omega0 = 0, closed"
        elif mu >= 1:
            ok = abs(w - w1) <= 3 * np.hypot(e, e1) + 1e-12
            truth = f"omega0 = {w1:.4g} (mu_rel = 1)"
        else:
            ok = 0 <= w <= 1 and np.isfinite(e)
            truth = "0 <= omega0 <= 1, finite error"
        rows.append(
            {
                "knob": "mu_rel",
                "value": mu,
                "error": w,
                "class": "right" if ok else "silently wrong",
                "note": f"omega0={w:.4g}+-{e:.2g}, closed_fraction={float(ds.closed_fraction):.2f};"
                f" truth: {truth}",
            }
        )
    return rows


def too_few_bands(quick: bool) -> list[dict[str, Any]]:
    rows = []
    seeds = range(4) if quick else range(6)
    for bands in (30, 100, 300, 1000, 3000) if not quick else (30, 300):
        w, e, tau, flagged = [], [], [], False
        for s in seeds:
            ds = solve_model(
                fill_height_mm=20.25, mu_rel=0.3, bands=bands, burn_in=50, chains=2, seed=s
            )
            w.append(float(ds.omega0_norm))
            e.append(float(ds.omega0_norm_err))
            tau.append(float(ds.autocorrelation_time_omega0))
            flagged |= _flag(ds)
        scatter = float(np.std(w, ddof=1))
        stated = float(np.median(e))
        t = float(np.nanmedian(tau)) if np.isfinite(tau).any() else np.nan
        ratio = stated / scatter if scatter > 0 else np.nan
        # the stated error is honest when it is within a factor 2 of the seeds' scatter
        # (6 seeds: the scatter itself is known to about +-30 %)
        honest = np.isfinite(ratio) and 0.5 <= ratio <= 2
        cls = "right" if honest else ("flagged" if flagged else "silently wrong")
        rows.append(
            {
                "knob": "bands",
                "value": bands,
                "error": ratio,
                "class": cls,
                "note": f"stated/scatter={ratio:.2f}, tau={t:.3g}, bands/tau={bands / t:.3g}, "
                f"flag={'yes' if flagged else 'no'}",
            }
        )
    return rows


def plot(rows: list[dict[str, Any]], knob: str):
    from matplotlib.figure import Figure

    colours = {"right": "C2", "flagged": "C1", "silently wrong": "C3"}
    rs = [r for r in rows if r["knob"] == knob]
    fig = Figure(figsize=(5, 3.2))
    ax = fig.subplots()
    x = [r["value"] for r in rs]
    y = [r["error"] for r in rs]
    ax.plot(x, y, "-", c="0.6")
    for r in rs:
        ax.scatter(r["value"], r["error"], c=colours[r["class"]], label=r["class"], zorder=3)
    handles, labels = ax.get_legend_handles_labels()
    uniq = dict(zip(labels, handles, strict=True))
    ax.legend(uniq.values(), uniq.keys(), fontsize=7)
    ylabel = {
        "d/R_c": "r_end error / R_c",
        "H/R_c": "r_end error / R_c (open)",
        "mu_rel": "omega0 / Omega",
        "bands": "stated / seed-scatter error of omega0",
    }[knob]
    ax.set_xlabel(knob)
    ax.set_ylabel(ylabel, fontsize=8)
    if knob in ("d/R_c", "bands"):
        ax.set_xscale("log")
    ax.set_title(f"model stability: {knob}", fontsize=9)
    return fig


def main(quick: bool = False) -> str:
    """Run the model sweeps; save rows and charts; return the table."""
    rows = coarse_lattice(quick) + transition(quick) + friction(quick) + too_few_bands(quick)
    RESULTS.mkdir(exist_ok=True)
    for knob in dict.fromkeys(r["knob"] for r in rows):
        name = knob.replace("/", "_")
        save_figure(plot(rows, knob), RESULTS / f"stability_model_{name}.png")
    save("stability_model", rows)
    return markdown(rows)


if __name__ == "__main__":
    print(main(quick="--quick" in sys.argv))

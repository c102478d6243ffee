"""The claims of the seed paper and of Fenistein et al., computed from the model, per reading.

Question: which of the published statements about split-bottom shear zones does the model
reproduce, for the literal reading (uniform P(mu) on [0, 1), the band's grains renewed) and for
the reading calibrated on no-slip zones (bench_model_calibration.py)? Each row gives the number
measured and whether the claim holds (Y), partly holds (p) or fails (-). Numerics: the default
smooth field at (m, K) = (1, 3) (bench_model_convergence.py), d = 2 mm unless the claim varies d.

Usage: ``python bench/bench_model_claims.py [--reading literal|selected|k,radius] [--quick]``;
writes bench/results/model_claims_<reading>.json and prints the scorecard.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

from _model_cases import RC_MM, params_for, solve
from _timing import markdown, save
from bench_model_convergence import reading_from

from shearzone.model.params import DEFAULT_STENCIL, MAX_SPACING_MM

# the default numerics: m from the grain size (spacing d / m <= MAX_SPACING_MM), stencil K
M, K = None, DEFAULT_STENCIL
M_LABEL = f"d/m <= {MAX_SPACING_MM:g} mm"


def run(reading, bands, h, p=0.0, mu=1.0, **kw):
    return solve(params_for(h, p, mu, M, K, **kw), reading, bands)


def power_law(x, y) -> float:
    ok = np.isfinite(y) & (np.asarray(y) > 0)
    return float(np.polyfit(np.log(np.asarray(x)[ok]), np.log(np.asarray(y)[ok]), 1)[0])


def exp_tail(x, y) -> tuple[float, float]:
    """alpha and r^2 of ln(y) = c - alpha x over the points with 1e-4 < y < 0.9."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    ok = (y > 1e-4) & (y < 0.9)
    if ok.sum() < 3:
        return math.nan, math.nan
    c = np.polyfit(x[ok], np.log(y[ok]), 1)
    pred = np.polyval(c, x[ok])
    ly = np.log(y[ok])
    r2 = 1 - np.sum((ly - pred) ** 2) / max(np.sum((ly - ly.mean()) ** 2), 1e-300)
    return float(-c[0]), float(r2)


def mu_rel_at(reading, bands, h, target=0.03) -> float:
    """mu_rel where omega0 crosses `target` at H = h R_c (log-interpolated on a grid)."""
    grid = (0.01, 0.02, 0.035, 0.05, 0.075, 0.1, 0.15, 0.2, 0.3, 0.45)
    om = [run(reading, bands, h, mu=m).omega0 for m in grid]
    for a, b, oa, ob in zip(grid, grid[1:], om, om[1:], strict=False):
        if (oa - target) * (ob - target) <= 0 and oa != ob:
            la, lb = math.log(max(oa, 1e-6)), math.log(max(ob, 1e-6))
            f = (math.log(target) - la) / (lb - la)
            return math.exp(math.log(a) + f * (math.log(b) - math.log(a)))
    return math.nan


def yn(ok: bool | None, partial: bool = False) -> str:
    if ok:
        return "Y"
    return "p" if partial else "-"


def main(quick: bool = False, argv: list[str] | None = None) -> str:
    """Compute the scorecard of one reading (``--reading``; by ``make bench``: the default and
    the literal one); return it as Markdown."""
    if argv is None:
        return "\n\n".join(main(quick, ["--reading", r]) for r in ("selected", "literal"))
    ap = argparse.ArgumentParser()
    ap.add_argument("--reading", default="selected")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--bands", type=int, default=None, help="bands per run (default by reading)")
    args = ap.parse_args(argv)
    args.quick = args.quick or quick
    reading = reading_from(args.reading)
    ap_bands = args.bands or (24_000 if reading.renewal_radius == 0 else 6_000)
    bands = ap_bands // (3 if args.quick else 1)
    rows: list[dict] = []

    def claim(text, value, verdict):
        rows.append({"claim": text, "measured": value, "holds": verdict})
        print(rows[-1], flush=True)

    hs = (0.1, 0.2, 0.27, 0.33, 0.4)
    rough = [run(reading, bands, h) for h in hs]
    # 1. error-function profile at mu_rel = 1 in shallow layers
    s = rough[1]
    claim("mu_rel = 1, shallow (H = 0.2 R_c): omega0 = 1, erf-shaped profile",
          f"omega0 {s.omega0:.3f}, delta {s.delta_mm:.1f} mm", yn(s.omega0 > 0.98))  # fmt: skip
    # 2. R_s(H): 5/2 law (rough bottom) and Gaussian
    rs = np.array([x.R_s_mm for x in rough])
    x = np.array(hs)
    law = RC_MM * (1 - x**2.5)
    rms_law = float(np.sqrt(np.mean((rs - law) ** 2)))
    a2 = np.polyfit(x**2, np.log(rs / RC_MM), 1)
    gauss = RC_MM * np.exp(np.polyval(a2, x**2))
    rms_g = float(np.sqrt(np.mean((rs - gauss) ** 2)))
    claim("rough bottom: R_s/R_c = 1 - (H/R_c)^(5/2) (Fenistein 2004)",
          f"RMS {rms_law:.2f} mm over H/R_c 0.1-0.4", yn(rms_law < 1.0, rms_law < 2.0))  # fmt: skip
    claim("R_s(H) closer to a Gaussian than to the 5/2 law (seed paper; here mu_rel = 1)",
          f"RMS {rms_g:.2f} (Gaussian) vs {rms_law:.2f} mm", yn(rms_g < rms_law))  # fmt: skip
    # 3. delta between sqrt(H) and H
    beta = power_law(x, [x_.delta_mm for x_ in rough])
    claim("delta grows between sqrt(H) and H (~H^(2/3))", f"delta ~ H^{beta:.2f}",
          yn(0.5 <= beta <= 1.0, 0.4 <= beta <= 1.1))  # fmt: skip
    # 4. pressure: R_s inward, delta wider
    ps = (0.0, 0.5, 1.0, 2.0)
    press = [run(reading, bands, 0.27, p=p) for p in ps]
    rsp = [s.R_s_mm for s in press]
    dp = [s.delta_mm for s in press]
    claim("R_s moves inward with P (H = 0.27 R_c, mu_rel = 1)",
          " > ".join(f"{v:.1f}" for v in rsp), yn(bool(np.all(np.diff(rsp) < 0))))  # fmt: skip
    claim("delta grows with P", " < ".join(f"{v:.1f}" for v in dp),
          yn(bool(np.all(np.diff(dp) > 0)), dp[-1] > dp[0]))  # fmt: skip
    # 5-8. omega0 against H and P in the slip regime, transitions
    slip = 0.1
    hs2 = (0.05, 0.1, 0.15, 0.2, 0.27, 0.33)
    o_h = {p: [run(reading, bands, h, p=p, mu=slip).omega0 for h in hs2] for p in (0.0, 1.0)}
    al0, r20 = exp_tail(hs2, o_h[0.0])
    al1, r21 = exp_tail(hs2, o_h[1.0])
    mono = all(bool(np.all(np.diff(v) <= 0.02)) for v in o_h.values())
    claim(f"omega0 falls smoothly with H, near-exponential tail (mu_rel = {slip})",
          f"alpha {al0:.1f} (r^2 {r20:.2f}) P=0; {al1:.1f} (r^2 {r21:.2f}) P=P0",
          yn(mono and r20 > 0.9, mono))  # fmt: skip
    dal = abs(al0 - al1) / max(al0, al1)
    claim("alpha of the omega0-H tail independent of P", f"{al0:.1f} vs {al1:.1f}",
          yn(dal < 0.25, dal < 0.5))  # fmt: skip
    ps2 = (0.0, 0.5, 1.0, 2.0, 4.0)
    alp = []
    for h in (0.1, 0.2):
        o_p = [run(reading, bands, h, p=p, mu=slip).omega0 for p in ps2]
        alp.append(exp_tail(ps2, o_p)[0])
    claim("alpha of the omega0-P tail grows with H", f"{alp[0]:.2f} (H 0.1) -> {alp[1]:.2f} (0.2)",
          yn(alp[1] > alp[0]))  # fmt: skip

    def transition(mu, p):
        """Smallest H/R_c on a grid at which omega0 < 0.01 (inf: open up to 1.0)."""
        for h in (0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0):
            if run(reading, bands // 2, h, p=p, mu=mu).omega0 < 0.01:
                return h
        return math.inf

    def fmt(h):
        return f"{h:g}" if math.isfinite(h) else "> 1"

    t1, t01, t1p = transition(1.0, 0.0), transition(slip, 0.0), transition(1.0, 1.0)
    claim("slip moves the transition to closed zones to smaller H",
          f"omega0 < 0.01 from H/R_c {fmt(t1)} (mu_rel 1) vs {fmt(t01)} (mu_rel {slip})",
          yn(t01 < t1))  # fmt: skip
    claim("rough bottom: surface flow gone above H/R_c ~ 0.6-0.7 (Cheng 2006, Fenistein 2006)",
          f"omega0 < 0.01 from H/R_c {fmt(t1)}",
          yn(0.6 <= t1 <= 0.8, 0.5 <= t1 <= 0.9))  # fmt: skip
    claim("pressure promotes closed zones",
          f"from H/R_c {fmt(t1)} (P = 0) vs {fmt(t1p)} (P = P0)", yn(t1p < t1))  # fmt: skip
    # 9-10. grain size
    ds = (1.0, 2.0, 3.0, 4.0)
    by_d = [run(reading, bands, 0.27, grain_diameter_mm=d) for d in ds]
    rsd = [s.R_s_mm for s in by_d]
    dd = [s.delta_mm for s in by_d]
    claim("R_s independent of d (d = 1-4 mm)", f"{min(rsd):.1f}-{max(rsd):.1f} mm",
          yn(max(rsd) - min(rsd) < 1.5, max(rsd) - min(rsd) < 3))  # fmt: skip
    claim("delta independent of small d, smaller above ~1 % of R",
          ", ".join(f"{d:g}: {v:.1f}" for d, v in zip(ds, dd, strict=True)),
          yn(abs(dd[1] - dd[0]) < 0.15 * dd[0] and dd[-1] < dd[1]))  # fmt: skip
    # 11-12. mu_rel
    mus = (1.0, 0.3, 0.1)
    sh = [run(reading, bands, 0.1, mu=m) for m in (1.0, 0.3)]
    dpn = [run(reading, bands, 0.4, mu=m) for m in (1.0, 0.3)]
    d_sh = sh[0].R_s_mm - sh[-1].R_s_mm
    d_dp = dpn[0].R_s_mm - dpn[-1].R_s_mm
    claim("lower mu_rel moves R_s inward, strongly only in shallow layers",
          f"R_s shift (mu_rel 1 -> 0.3): {d_sh:.1f} mm at H 0.1 R_c, {d_dp:.1f} mm at 0.4 "
          "(nan: no open band)", yn(d_sh > 0 and d_sh > d_dp, d_sh > 0))  # fmt: skip
    mid = [run(reading, bands, 0.27, mu=m) for m in mus]
    dm = [s.delta_mm for s in mid]
    spread = (max(dm) - min(dm)) / np.nanmean(dm)
    claim("no systematic dependence of delta on mu_rel (H = 0.27 R_c)",
          ", ".join(f"{m:g}: {v:.1f}" for m, v in zip(mus, dm, strict=True)),
          yn(spread < 0.2, spread < 0.4))  # fmt: skip
    # 13-14. the smooth bottom
    m_star = mu_rel_at(reading, bands, 0.1)
    claim("smooth bottom: omega0 ~ 0.03 at H = 0.1 R_c for mu_rel in [0.05, 0.1]",
          f"omega0 = 0.03 at mu_rel = {m_star:.3f}", yn(0.05 <= m_star <= 0.1,
                                                        0.025 <= m_star <= 0.2))  # fmt: skip
    name = args.reading.replace(",", "_")
    save(f"model_claims_{name}_K{K}", rows)
    n_y = sum(r["holds"] == "Y" for r in rows)
    n_p = sum(r["holds"] == "p" for r in rows)
    return "\n".join(
        [
            f"## Claims, {reading.name} ({bands} bands, m: {M_LABEL}, K = {K})\n",
            markdown(rows),
            f"\nholds {n_y}, partly {n_p}, fails {len(rows) - n_y - n_p} of {len(rows)}",
        ]
    )


if __name__ == "__main__":
    print(main(argv=sys.argv[1:]))

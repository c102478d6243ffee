"""Convergence of the fluctuating band in the lattice refinement m and the stencil K.

Question: do the model's omega0, R_s and delta converge as the path lattice refines (spacing
d / m) and the stencil grows (K), at fixed grain size d = 2 mm, in every regime: no slip
(mu_rel = 1), partial slip (0.3), strong slip (0.1, 0.05), shallow to near the open-to-closed
transition (H/R_c = 0.1, 0.27, 0.5), with and without top load (P/P0 = 0, 1)?

Settings ladder: (m, K) = (2, 3) (the default) and (3, 3) (``--ladder "1,3;3,3;5,5"`` for more; the
strength field is the default ``smooth`` one unless ``--field`` says otherwise).
The criterion (issue 11): between a setting and the next finer one, omega0 within 10 % relative
or 0.005 absolute, R_s and delta (mean and sqrt(2) x standard deviation of the radius where open
bands meet the surface) within 0.5 mm, each beyond twice the combined statistical error
(errors from the integrated autocorrelation time). Baseline: the next finer setting, run in
the same process.

Question 2 (the refinement at small d), written before its runs (2026-12-18): is it the lattice
spacing d / m, not m itself, that convergence needs? Hypothesis: the default (2, 3) converges at
d = 2 mm with a spacing of 1 mm; if spacing is what matters, (1, 3) at d = 0.5 mm (spacing 0.5 mm)
converges against (2, 3) there. Test: ``--grain-mm 0.5 --ladder "1,3;2,3"`` on the three cases
(1, 3) failed at d = 2 mm (H/R_c, P/P0, mu_rel = 0.27, 1, 0.3; 0.5, 0, 0.3; 0.1, 1, 0.05) and the
no-slip cases at P = 0 (0.1, 0.27, 0.5 x mu_rel = 1), same criterion. Decision rule: only if all
six pass, the default refine becomes the coarsest m with d / m <= 1 mm (m = 1 at d <= 1 mm);
otherwise the default stays m = 2 and a d = 0.5 mm profile costs what it costs.
Amendment after the first run (all six passed) and before the second: two partial-slip rows
passed only within statistical errors of 0.01-0.03 while their point estimates missed the
tolerance (omega0 0.838 against 0.935; 0.029 against 0.049), the pattern (1, 3) showed at
d = 2 mm. A pass that is only a lack of power decides nothing, so those two rows are rerun with
four times the bands (``--bands-factor 4``) and the decision uses the rerun.

Usage: ``python bench/bench_model_convergence.py [--reading literal|selected|k,radius]
[--grain-mm D] [--quick]``; writes ``bench/results/model_convergence_<reading>.json`` and a
Markdown table.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import asdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from _model_cases import LITERAL, Reading, agree, gamma_reading, params_for, rounded, solve
from _timing import markdown, save

H_RATIOS = (0.1, 0.27, 0.5)
MU_RELS = (1.0, 0.3, 0.1, 0.05)
PRESSURES = (0.0, 1.0)


def reading_from(text: str) -> Reading:
    if text == "literal":
        return LITERAL
    if text == "selected":
        from shearzone.model import FluctuationParameters

        f = FluctuationParameters()
        return Reading("selected (the defaults)", f.distribution, f.radius)
    k, r = text.split(",")
    return gamma_reading(float(k), int(r))


def bands_for(reading: Reading) -> int:
    # chains of >= 50 autocorrelation times: tau ~ 150 bands with the band's grains renewed,
    # ~ 3 with a renewal radius of one grain or more
    return 24_000 if reading.renewal_radius == 0 else 6_000


def converged(a, b) -> dict[str, bool]:
    rel = max(0.1 * max(abs(a.omega0), abs(b.omega0)), 0.005)
    return {
        "omega0": agree(a.omega0, b.omega0, a.omega0_err, b.omega0_err, rel),
        "R_s": agree(a.R_s_mm, b.R_s_mm, a.R_s_err_mm, b.R_s_err_mm, 0.5),
        "delta": agree(a.delta_mm, b.delta_mm, a.delta_err_mm, b.delta_err_mm, 0.5),
    }


def main(quick: bool = False, argv: list[str] | None = None) -> str:
    """Run the table (the defaults unless `argv` says otherwise); return it as Markdown."""
    ap = argparse.ArgumentParser()
    ap.add_argument("--reading", default="literal")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--field", default="smooth", choices=("smooth", "grain", "site"))
    ap.add_argument("--ladder", default="2,3;3,3", help="settings m,K;m,K;...")
    ap.add_argument("--cases", default=None, help="only H/R_c,P/P0,mu_rel;... cases")
    ap.add_argument("--grain-mm", type=float, default=2.0, help="grain diameter d (mm)")
    ap.add_argument("--bands-factor", type=float, default=1.0, help="times the usual bands")
    args = ap.parse_args(argv if argv is not None else [])
    args.quick = args.quick or quick
    ladder = tuple(tuple(int(v) for v in s.split(",")) for s in args.ladder.split(";"))
    only = None
    if args.cases:
        only = {tuple(float(v) for v in c.split(",")) for c in args.cases.split(";")}
    reading = reading_from(args.reading)
    bands = int(bands_for(reading) * args.bands_factor) // (3 if args.quick else 1)
    rows = []
    for h in H_RATIOS:
        for p in PRESSURES:
            for mu in MU_RELS:
                if only is not None and (h, p, mu) not in only:
                    continue
                stats = [
                    solve(
                        params_for(
                            h,
                            p,
                            mu,
                            m,
                            k,
                            strength_field=args.field,
                            grain_diameter_mm=args.grain_mm,
                        ),
                        reading,
                        bands,
                    )
                    for m, k in ladder
                ]
                row = {"H/R_c": h, "P/P0": p, "mu_rel": mu}
                for (m, k), s in zip(ladder, stats, strict=True):
                    tag = f"m{m}K{k}"
                    row[f"omega0 {tag}"] = rounded(s.omega0)
                    row[f"R_s {tag}"] = rounded(s.R_s_mm, 2)
                    row[f"delta {tag}"] = rounded(s.delta_mm, 2)
                    row[f"s {tag}"] = round(s.seconds, 2)
                for lo in range(len(ladder) - 1):
                    ok = converged(stats[lo], stats[lo + 1])
                    m, k = ladder[lo]
                    row[f"m{m}K{k} ok"] = "".join(
                        c if ok[n] else "-"
                        for c, n in zip("oRd", ("omega0", "R_s", "delta"), strict=True)
                    )
                row["detail"] = [asdict(s) for s in stats]
                rows.append(row)
                print(
                    {k: v for k, v in row.items() if k != "detail"},
                    flush=True,
                )
    name = f"{args.reading.replace(',', '_')}_{args.field}"
    if args.grain_mm != 2.0:
        name += f"_d{args.grain_mm:g}"
    if args.bands_factor != 1.0:
        name += f"_x{args.bands_factor:g}"
    save(f"model_convergence_{name}", rows)
    out = [
        f"## Convergence in (m, K), {args.field} field, {reading.name}, d = {args.grain_mm:g} mm,"
        f" {bands} bands\n"
    ]
    out.append(markdown([{k: v for k, v in r.items() if k != "detail"} for r in rows]))
    for lo in range(len(ladder) - 1):
        m, k = ladder[lo]
        n_ok = sum(r[f"m{m}K{k} ok"] == "oRd" for r in rows)
        out.append(f"\n(m, K) = ({m}, {k}) against the next finer: {n_ok}/{len(rows)} converged")
    return "\n".join(out)


if __name__ == "__main__":
    print(main(argv=sys.argv[1:]))

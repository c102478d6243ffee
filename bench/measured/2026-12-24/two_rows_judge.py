"""Judge ``two_rows_decide.py``'s rows by ``two_rows_criteria.md``.

python two_rows_judge.py MAIN.jsonl BRANCH.jsonl
"""

import json
import math
import statistics
import sys

import numpy as np


def load(path: str) -> dict[int, dict]:
    return {r["seed"]: r for r in map(json.loads, open(path))}


def quiet(r: dict) -> bool:
    """More than 5 % of the valid rings beyond 3 sigma, or a finite omega0 beyond 3 sigma."""
    if r.get("error"):
        return False
    b3 = r.get("beyond3") or 0.0
    z0 = r.get("omega0_z")
    return b3 > 0.05 or (z0 is not None and math.isfinite(z0) and abs(z0) > 3)


def summary(r: dict) -> str:
    """One film's outcome in a few numbers."""
    if r.get("error"):
        return "refused"
    return f"b3 {r['beyond3']:.3f} z0 {r['omega0_z']:+.2f} zrms {r['z_rms']:.2f}"


def main() -> None:
    m, b = load(sys.argv[1]), load(sys.argv[2])
    seeds = sorted(set(m) & set(b))
    qm = [s for s in seeds if quiet(m[s])]
    qb = [s for s in seeds if quiet(b[s])]
    worse = [s for s in seeds if quiet(b[s]) and not quiet(m[s])]
    print(
        f"films {len(seeds)}; refused main {sum(bool(m[s].get('error')) for s in seeds)} "
        f"branch {sum(bool(b[s].get('error')) for s in seeds)}"
    )
    print(f"quietly wrong: main {len(qm)} {qm}; branch {len(qb)} {qb}; newly wrong {worse}")
    ok = [s for s in seeds if not m[s].get("error") and not b[s].get("error")]
    rms_m = [m[s]["rms"] for s in ok if m[s].get("rms") is not None]
    rms_b = [b[s]["rms"] for s in ok if b[s].get("rms") is not None]
    print(
        f"median RMS error main {statistics.median(rms_m):.3g} branch "
        f"{statistics.median(rms_b):.3g} "
        f"ratio {statistics.median(rms_b) / statistics.median(rms_m):.3f}"
    )
    lost = [s for s in ok if b[s]["valid"] < 0.95 * m[s]["valid"]]
    print(f"films losing over 5 % of valid rings: {lost}")
    nan_m = sum(not math.isfinite(m[s].get("omega0_norm", float("nan"))) for s in ok)
    nan_b = sum(not math.isfinite(b[s].get("omega0_norm", float("nan"))) for s in ok)
    print(f"omega0 NaN: main {nan_m} branch {nan_b}")
    ratios, tr = [], []
    for s in ok:
        vm, vb = np.array(m[s]["ring_valid"]) == 1, np.array(b[s]["ring_valid"]) == 1
        both = vm & vb
        if both.any():
            ratios.append(
                float(
                    np.median(np.array(b[s]["ring_err"])[both] / np.array(m[s]["ring_err"])[both])
                )
            )
        tr.append(b[s]["t_piv"] / m[s]["t_piv"])
    print(
        f"omega_err ratio branch/main: median over films {statistics.median(ratios):.3f} "
        f"(range {min(ratios):.3f}-{max(ratios):.3f}); "
        f"t_piv ratio median {statistics.median(tr):.2f}"
    )
    for s in seeds:
        print(
            s,
            m[s]["kind"],
            "auto" if m[s]["auto"] else "given",
            "| main",
            summary(m[s]),
            "| branch",
            summary(b[s]),
        )


if __name__ == "__main__":
    main()

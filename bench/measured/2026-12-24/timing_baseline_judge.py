"""Judge the deciding runs of `timing_baseline_criteria.md` (criteria 1-4, from the rows).

    python timing_baseline_judge.py BRANCH_ROWS.jsonl MAIN_ROWS.jsonl

Rows are `dropped_frames.py`'s (``--naming numbered,unnumbered``), with the branch's code and
with main's on the same seeds.
"""

from __future__ import annotations

import json
import math
import sys

TIMING = ("not evenly spaced in time", "missing from the numbering")
NUMBERS = ("rms", "z_rms", "omega0_z", "beyond3", "valid", "frames_missing", "frames_retimed")


def _load(path: str) -> list[dict]:
    return [json.loads(line) for line in open(path) if line.strip()]


def _resolved(r: dict) -> bool:
    return (r.get("timing_check_rings") or 0) >= 2


def _same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def main() -> None:
    branch, main_rows = _load(sys.argv[1]), _load(sys.argv[2])
    ref = {(r["seed"], r["naming"], r["variant"]): r for r in main_rows}
    ok = True
    n_valid = n_beyond = 0
    for naming in sorted({r["naming"] for r in branch}):
        films = [r for r in branch if r["naming"] == naming and r["variant"] == "full"]
        moving = {r["seed"] for r in films if r["kind"] != "still"}
        for variant in ("full", "drop1", "drop3", "repeat1", "shift1"):
            sel = [r for r in branch if r["naming"] == naming and r["variant"] == variant]
            mov = [r for r in sel if r["seed"] in moving and not r.get("error")]
            res = [r for r in mov if _resolved(r)]
            res_main = [r for r in mov if _resolved(ref[(r["seed"], naming, variant)])]
            warned = [r for r in res if any(t in w for w in r["warnings"] for t in TIMING)]
            b3 = max((r["beyond3"] for r in res), default=float("nan"))
            m3 = max((ref[(r["seed"], naming, variant)]["beyond3"] for r in mov), default=0)
            print(
                f"{naming:10s} {variant:8s} moving {len(mov):2d} resolved {len(res):2d} "
                f"(main {len(res_main):2d})  beyond3 max {100 * b3:5.1f} % (main "
                f"{100 * m3:5.1f} %)  timing warnings {len(warned)}"
            )
            for r in sel:
                if r.get("error"):
                    print("   refused:", r["seed"], r["error"][:120])
                    ok = False
            lost = sorted({r["seed"] for r in res_main} - {r["seed"] for r in res})
            if lost:
                ok = False
                print("   FAIL 3: main resolves, the branch does not:", lost)
            if len(res) < 0.75 * len(mov):
                ok = False
                print(f"   FAIL 3: resolved {len(res)} of {len(mov)} moving films")
            if variant == "full":
                for r in sel:
                    m = ref[(r["seed"], naming, variant)]
                    if any(t in w for w in r["warnings"] for t in TIMING):
                        ok = False
                        print("   FAIL 4: a whole film warns:", r["seed"])
                    diff = [k for k in NUMBERS if not _same(r.get(k), m.get(k))]
                    if diff or (r.get("timing_check_rings") or 0) < (
                        m.get("timing_check_rings") or 0
                    ):
                        ok = False
                        print("   FAIL 4: a whole film's numbers differ:", r["seed"], diff)
                continue
            for r in res:
                n_valid += r["valid"]
                n_beyond += r["beyond3"] * r["valid"]
                if r["beyond3"] > 0.05 or abs(r["omega0_z"]) > 3:
                    ok = False
                    print("   FAIL 1:", r["seed"], r["beyond3"], r["omega0_z"])
            if len(warned) != len(res):
                ok = False
                print(
                    "   FAIL 2: silent:",
                    sorted({r["seed"] for r in res} - {r["seed"] for r in warned}),
                )
            for r in mov:
                if r in res:
                    continue
                m = ref[(r["seed"], naming, variant)]
                worse = r["beyond3"] > m["beyond3"] + 1e-9
                print(
                    f"   unresolved {r['seed']} ({r['kind']}, amp {r['amp']:.3f}): beyond3 "
                    f"{100 * r['beyond3']:.1f} % (main {100 * m['beyond3']:.1f} %)"
                    + ("  FAIL 3: worse than main" if worse else "")
                )
                ok = ok and not worse
    pooled = n_beyond / max(n_valid, 1)
    print(f"pooled beyond 3 sigma over resolved damaged moving films: {100 * pooled:.2f} %")
    print("criteria 1-4 (rows):", "hold" if ok and pooled <= 0.02 else "FAIL")


if __name__ == "__main__":
    main()

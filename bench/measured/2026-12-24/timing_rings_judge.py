"""Judge the deciding runs of `timing_rings_criteria.md` (criteria 1-3, as amended, from rows).

    python timing_rings_judge.py BRANCH_ROWS.jsonl MAIN_ROWS.jsonl

Rows are `dropped_frames.py --hard --naming numbered,unnumbered`'s with the branch's code and
with main's on the same seeds (skipped draws left out).
"""

from __future__ import annotations

import json
import sys

TIMING = ("not evenly spaced in time", "missing from the numbering")
NUMBERS = ("rms", "z_rms", "omega0_z", "beyond3", "valid", "frames_missing", "frames_retimed")


def _rows(path: str) -> list[dict]:
    rows = [json.loads(line) for line in open(path) if line.strip()]
    return [r for r in rows if "skipped" not in r]


def _resolved(r: dict) -> bool:
    return (r.get("timing_check_rings") or 0) >= 2


def _same(a, b) -> bool:
    return a == b or (isinstance(a, float) and isinstance(b, float) and a != a and b != b)


def _warns(r: dict) -> bool:
    return any(t in w for w in r["warnings"] for t in TIMING)


def main() -> None:
    branch = _rows(sys.argv[1])
    ref = {(r["seed"], r["naming"], r["variant"]): r for r in _rows(sys.argv[2])}
    whole = {(r["seed"], r["naming"]): r for r in branch if r["variant"] == "full"}
    kind = {r["seed"]: r["kind"] for r in whole.values()}
    ok = True
    for r in branch:  # a refusal is an outcome: the same as main's, or a failure
        if r.get("error"):
            m = ref[(r["seed"], r["naming"], r["variant"])]
            same = (m.get("error") or "")[:80] == r["error"][:80]
            ok = ok and same
            print(
                "   refused:",
                r["seed"],
                r["naming"],
                r["variant"],
                r["error"][:90],
                "(main the same)" if same else "FAIL: main did not refuse",
            )
    branch = [r for r in branch if not r.get("error")]
    moving = [r for r in branch if r["variant"] != "full" and kind[r["seed"]] != "still"]
    res = [r for r in moving if _resolved(r)]
    res_main = [r for r in moving if _resolved(ref[(r["seed"], r["naming"], r["variant"])])]
    print(
        f"films {len(kind)}, damaged moving copies {len(moving)}: resolved {len(res)}, "
        f"main {len(res_main)}"
    )
    for r in res:  # criterion 1, with the amended omega0 bound
        bound = max(3.0, abs(whole[(r["seed"], r["naming"])]["omega0_z"]) + 0.5)
        if r["beyond3"] > 0.05 or abs(r["omega0_z"]) > bound or not _warns(r):
            ok = False
            print("   FAIL 1:", r["seed"], r["naming"], r["variant"], r["beyond3"], r["omega0_z"])
    n_valid = sum(r["valid"] for r in res)
    pooled = sum(r["valid"] * r["beyond3"] for r in res) / max(n_valid, 1)
    print(f"pooled beyond 3 sigma over resolved copies: {100 * pooled:.2f} %")
    ok = ok and pooled <= 0.02
    lost = [r for r in res_main if not _resolved(r)]  # criterion 2
    worse = [
        r
        for r in moving
        if not _resolved(r)
        and r["beyond3"] > ref[(r["seed"], r["naming"], r["variant"])]["beyond3"] + 1e-9
    ]
    if lost or worse or len(res) <= len(res_main):
        ok = False
        print("   FAIL 2:", [r["seed"] for r in lost], [r["seed"] for r in worse])
    for r in whole.values():  # criterion 3
        m = ref[(r["seed"], r["naming"], "full")]
        diff = [k for k in NUMBERS if not _same(r.get(k), m.get(k))]
        low = (r.get("timing_check_rings") or 0) < (m.get("timing_check_rings") or 0)
        if _warns(r) or diff or low:
            ok = False
            print("   FAIL 3:", r["seed"], r["naming"], diff)
    for r in moving:
        if not _resolved(r) and r["beyond3"] > 0.05:
            print(
                f"   not resolved, silent: {r['seed']} {r['naming']} {r['variant']} "
                f"{100 * r['beyond3']:.1f} % beyond 3 sigma"
            )
    print("criteria 1-3 (rows):", "hold" if ok else "FAIL")


if __name__ == "__main__":
    main()

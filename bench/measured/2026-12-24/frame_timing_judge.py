"""Judge the frame-timing deciding runs against `frame_timing_criteria.md` (1-3).

    python frame_timing_judge.py ROWS.jsonl [ROWS.jsonl ...]

Rows are `dropped_frames.py`'s (any naming). Prints, per naming and damage, the films that
move, their largest share of valid rings beyond 3 sigma, ring RMS z and |omega0 z|, and the
verdict on criteria 1 (each damaged moving film at most 5 % beyond and |omega0 z| <= 3; pooled
at most 2 %), 2 (each damaged moving film warns) and 3's first half (no whole film warns of its
timing).
"""

from __future__ import annotations

import json
import sys

TIMING = ("not evenly spaced in time", "missing from the numbering")


def main() -> None:
    rows = [json.loads(line) for path in sys.argv[1:] for line in open(path)]
    ok = True
    n_valid = n_beyond = 0
    for naming in sorted({r["naming"] for r in rows}):
        for variant in ("full", "drop1", "drop3", "repeat1", "shift1"):
            sel = [r for r in rows if r["naming"] == naming and r["variant"] == variant]
            moving = [r for r in sel if r["kind"] != "still" and not r.get("error")]
            errors = [r for r in sel if r.get("error")]
            warned = [r for r in moving if any(t in w for w in r["warnings"] for t in TIMING)]
            b3 = max((r["beyond3"] for r in moving), default=float("nan"))
            zr = [r["z_rms"] for r in moving]
            o0 = max((abs(r["omega0_z"]) for r in moving), default=float("nan"))
            print(
                f"{naming:10s} {variant:8s} moving {len(moving):2d}  beyond3 max {100 * b3:5.1f} %"
                f"  z_rms {min(zr, default=0):.2f}-{max(zr, default=0):.2f}  |omega0 z| max "
                f"{o0:.2f}  timing warnings {len(warned)}  refused {len(errors)}"
            )
            for r in errors:
                print("   refused:", r["seed"], r["error"][:120])
                ok = False
            if variant == "full":
                whole = [r for r in sel if any(t in w for w in r["warnings"] for t in TIMING)]
                if whole:
                    ok = False
                    print("   FAIL 3: whole films warn:", [r["seed"] for r in whole])
                continue
            for r in moving:
                n_valid += r["valid"]
                n_beyond += r["beyond3"] * r["valid"]
                if r["beyond3"] > 0.05 or abs(r["omega0_z"]) > 3:
                    ok = False
                    print("   FAIL 1:", r["seed"], r["beyond3"], r["omega0_z"])
            if len(warned) != len(moving):
                ok = False
                print(
                    "   FAIL 2: silent:",
                    sorted({r["seed"] for r in moving} - {r["seed"] for r in warned}),
                )
    pooled = n_beyond / max(n_valid, 1)
    print(f"pooled beyond 3 sigma over damaged moving films: {100 * pooled:.2f} %")
    print("criteria 1-3 (first half):", "hold" if ok and pooled <= 0.02 else "FAIL")


if __name__ == "__main__":
    main()

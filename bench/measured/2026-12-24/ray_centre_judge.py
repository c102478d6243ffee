"""Judge dark_wall_calib.py rows against ray_centre_criteria.md (A-C).

    python ray_centre_judge.py BRANCH.jsonl[,MORE] MAIN.jsonl[,MORE]

Prints the refusals on each side by wall look, every film whose calibration changed (with its
radius and centre errors in stated errors), and whether A (a changed film within 2 stated
errors in radius and 3 in centre) and B (fewer refusals) hold.
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "2026-12-23"))
from dark_wall_judge import load, refused, show


def main() -> None:
    b, m = load(sys.argv[1]), load(sys.argv[2])
    seeds = sorted(set(b) & set(m))
    print(f"films {len(seeds)}")
    for wall in ("dark", "bright", "similar"):
        ss = [s for s in seeds if b[s]["wall"] == wall]
        print(
            f"  {wall}: {len(ss)} films, refused main {sum(refused(m[s]) for s in ss)}, "
            f"branch {sum(refused(b[s]) for s in ss)}"
        )
    changed = [
        s for s in seeds if b[s].get("cal", b[s].get("error")) != m[s].get("cal", m[s].get("error"))
    ]
    a_ok = True
    print(f"changed {len(changed)}:")
    for s in changed:
        ok = refused(b[s]) or (abs(b[s]["z_r"]) <= 2 and b[s]["zc"] <= 3)
        a_ok &= ok
        print(
            f"  {s} {b[s]['wall']} grain {b[s]['grain_px']} px blur {b[s]['psf']}: "
            f"branch {show(b[s])} | main {show(m[s])}{'' if ok else '  <- A FAILS'}"
        )
    n_b = sum(refused(b[s]) for s in seeds)
    n_m = sum(refused(m[s]) for s in seeds)
    print(f"A (changed films within 2 / 3 stated errors): {'met' if a_ok else 'FAILED'}")
    print(f"B (fewer refusals): main {n_m}, branch {n_b}: {'met' if n_b < n_m else 'FAILED'}")
    acc = [s for s in seeds if not refused(b[s])]
    worst = max(acc, key=lambda s: abs(b[s]["z_r"]))
    print(
        f"all accepted on the branch ({len(acc)}): largest |z_r| "
        f"{abs(b[worst]['z_r']):.2f} ({worst})"
    )
    print("still refused on the branch:")
    for s in seeds:
        if refused(b[s]):
            print(f"  {s} {b[s]['wall']} grain {b[s]['grain_px']} px: {b[s]['error'][18:130]}")


if __name__ == "__main__":
    main()

"""Judge dark_wall_calib.py rows against outer_edge_criteria.md (G1-G3).

python outer_edge_judge.py BRANCH.jsonl[,MORE] MAIN.jsonl[,MORE]
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from dark_wall_judge import load, refused


def main() -> None:
    b, m = load(sys.argv[1]), load(sys.argv[2])
    seeds = sorted(set(b) & set(m))
    walls = {w: sum(b[s]["wall"] == w for s in seeds) for w in ("bright", "dark", "similar")}
    print(f"films {len(seeds)}: {walls}")
    wrong = [s for s in seeds if not refused(m[s]) and abs(m[s]["dr"]) > 5]
    print(f"G1 main's edge > 5 px off: {len(wrong)}")
    for s in wrong:
        r = b[s]
        out = r["error"][18:110] if refused(r) else f"z {r['z_r']:+.2f} (dr {r['dr']:+.2f} px)"
        print(
            f"   {s} {r['wall']} grain {r['grain_px']} px psf {r['psf']}: main dr "
            f"{m[s]['dr']:+.2f} px -> branch {out}"
        )
    right = [s for s in seeds if not refused(m[s]) and abs(m[s]["z_r"]) <= 3]
    lost = [s for s in right if refused(b[s])]
    print(f"G2 main right on {len(right)}; the branch refuses {len(lost)}: {lost}")
    kept = [s for s in seeds if not refused(b[s])]
    differ = [s for s in kept if b[s].get("cal") != m[s].get("cal")]
    print(f"G3 branch accepts {len(kept)}; differ from main: {differ}")
    other = [s for s in seeds if refused(b[s]) and s not in wrong and s not in lost]
    print(f"   refused by both (or main beyond 3 z but within 5 px): {len(other)}")


if __name__ == "__main__":
    main()

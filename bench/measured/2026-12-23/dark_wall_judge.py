"""Judge dark_wall_calib.py rows against dark_wall_criteria.md (version 2's A2-D2).

python dark_wall_judge.py BRANCH.jsonl[,MORE] MAIN.jsonl[,MORE]
"""

import json
import statistics
import sys


def load(files: str) -> dict[int, dict]:
    rows: dict[int, dict] = {}
    for f in files.split(","):
        with open(f) as fh:
            for line in fh:
                r = json.loads(line)
                rows[r["seed"]] = r
    return rows


def refused(r: dict) -> bool:
    return "error" in r


def show(r: dict) -> str:
    if refused(r):
        return "REFUSED"
    return f"z {r['z_r']:+.2f} zc {r['zc']:.2f} bias {r['bias']:.2f}"


def main() -> None:
    b, m = load(sys.argv[1]), load(sys.argv[2])
    seeds = sorted(set(b) & set(m))
    dark = [s for s in seeds if b[s]["wall"] == "dark"]
    print(f"films {len(seeds)}: dark {len(dark)}")
    n_m, n_b = sum(refused(m[s]) for s in dark), sum(refused(b[s]) for s in dark)
    print(f"A2 dark refused: main {n_m}, branch {n_b}")
    acc = [s for s in dark if not refused(b[s])]
    zs = [abs(b[s]["z_r"]) for s in acc]
    zc = [b[s]["zc"] for s in acc]
    print(
        f"B2 accepted dark {len(acc)}: radius beyond 3 sd {sum(z > 3 for z in zs)}, beyond 2 "
        f"{sum(z > 2 for z in zs)} (max {max(zs):.2f}); centre beyond 3 {sum(z > 3 for z in zc)} "
        f"(max {max(zc):.2f})"
    )
    for wall in ("bright", "similar"):
        ss = [s for s in seeds if b[s]["wall"] == wall]
        differ = [
            s
            for s in ss
            if b[s].get("cal", b[s].get("error")) != m[s].get("cal", m[s].get("error"))
        ]
        print(f"C2 {wall}: {len(ss) - len(differ)} of {len(ss)} identical")
        for s in differ:
            print(f"   {s} grain {b[s]['grain_px']} px: branch {show(b[s])} | main {show(m[s])}")
    rays = [s for s in acc if b[s]["bias"] == 0.5 and "n_edge_points=" in b[s]["cal"]]
    rays = [s for s in rays if int(b[s]["cal"].split("n_edge_points=")[1].split(",")[0]) > 100]
    print(
        f"D2 rays taken (over 100 points) {len(rays)}: max stated sd_r "
        f"{max(b[s]['sd_r'] for s in rays):.3f} px"
    )
    sc = [b[s]["sd_r"] / b[s]["R_px"] * 100 for s in acc]
    print(
        f"   stated scale error of accepted dark walls: median {statistics.median(sc):.3f} %, "
        f"max {max(sc):.3f} %"
    )
    for s in acc:
        if abs(b[s]["z_r"]) > 2 or b[s]["zc"] > 3 or b[s]["bias"] > 0.5:
            print(f"   {s} grain {b[s]['grain_px']} px: branch {show(b[s])} | main {show(m[s])}")
    print("newly accepted:", [s for s in acc if refused(m[s])])
    print("still refused:", [(s, b[s]["error"][18:90]) for s in dark if refused(b[s])])


if __name__ == "__main__":
    main()

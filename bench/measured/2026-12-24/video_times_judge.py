"""Judge `video_times_criteria.md` on the rows of `video_times.py read` (branch and main).

python video_times_judge.py BRANCH_ROWS MAIN_ROWS
"""

from __future__ import annotations

import json
import sys

import numpy as np


def rows(path: str) -> dict[tuple[int, str], dict]:
    out = {}
    for line in open(path):
        r = json.loads(line)
        out[(r["seed"], r["variant"])] = r
    return out


def frozen(r: dict) -> bool:
    return any("omega0 may be off by more than omega0_err" in w for w in r.get("warnings") or [])


def main() -> None:
    b, m = rows(sys.argv[1]), rows(sys.argv[2])
    ok1 = ok2 = True
    n_beyond = n_valid = 0
    print("seed variant kind | branch: beyond3 z_rms omega0_z | main: beyond3 z_rms | verdict")
    for (seed, var), r in sorted(b.items()):
        whole = b[(seed, "full")]
        mm = m[(seed, var)]
        if r.get("error"):
            print(seed, var, "REFUSED", r["error"])
            ok1 = False
            continue
        bad = []
        n_miss = [w for w in r["warnings"] if "missing from the video's frame times" in w]
        fps_w = [w for w in r["warnings"] if "the video container says" in w]
        if var == "full":
            if n_miss:
                bad.append("whole film warns of missing frames")
                ok2 = False
        else:
            want = {"drop1": "1 frame(s) missing", "drop3": "3 frame(s) missing"}[var]
            if len(n_miss) != 1 or want not in n_miss[0]:
                bad.append(f"missing-frames warning {n_miss}")
                ok2 = False
            if fps_w:
                bad.append("fps warning")
                ok2 = False
            if r["beyond3"] > 0.05:
                bad.append("beyond 5 %")
                ok1 = False
            if r["z_rms"] > 1.3 * whole["z_rms"] + 0.2:
                bad.append(f"z_rms {r['z_rms']:.2f} > {1.3 * whole['z_rms'] + 0.2:.2f}")
                ok1 = False
            z0 = r["omega0_z"]
            if z0 is not None and np.isfinite(z0) and abs(z0) > 3 and not frozen(r):
                bad.append(f"omega0 z {z0:.2f}")
                ok1 = False
            n_beyond += round(r["beyond3"] * r["valid"])
            n_valid += r["valid"]
        print(
            f"{seed} {var:5s} {r['kind']:6s} | {r['beyond3']:.3f} {r['z_rms']:.2f} "
            f"{r['omega0_z']:+.2f}{' (frozen)' if frozen(r) else ''} | "
            f"{mm.get('beyond3', float('nan')):.3f} {mm.get('z_rms', float('nan')):.2f} | "
            f"{'ok' if not bad else '; '.join(bad)}"
        )
    pooled = n_beyond / max(n_valid, 1)
    print(f"pooled beyond 3 sigma over damaged videos: {pooled:.4f} ({n_beyond} of {n_valid})")
    ok1 = ok1 and pooled <= 0.02
    print("criterion 1:", "holds" if ok1 else "FAILS")
    print("criterion 2:", "holds" if ok2 else "FAILS")
    for var in ("drop1", "drop3"):
        read = {k: r for k, r in m.items() if k[1] == var and r.get("beyond3") is not None}
        mb = [r["beyond3"] for r in read.values()]
        mz = [r["z_rms"] for r in read.values()]
        moving = [r for r in read.values() if r["kind"] != "still"]
        refused = sum(1 for k, r in m.items() if k[1] == var and r.get("error"))
        print(
            f"main, {var}: beyond 3 sigma {min(mb):.3f}-{max(mb):.3f}, z_rms "
            f"{min(mz):.2f}-{max(mz):.2f}; moving films over 5 %: "
            f"{sum(r['beyond3'] > 0.05 for r in moving)} of {len(moving)}; refused: {refused}"
        )


if __name__ == "__main__":
    main()

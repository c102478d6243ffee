"""Judge `codec_slow_decide.py`'s rows against `codec_slow_criteria.md` (criteria 1-4).

python codec_slow_judge.py ROWS.jsonl
"""

from __future__ import annotations

import json
import sys

import numpy as np


def main() -> None:
    rows = [json.loads(line) for line in open(sys.argv[1])]
    for mode in ("h264", "mp4v", "h264-still"):
        sel = [x for x in rows if x["mode"] == mode and "main" in x]
        if not sel:
            continue
        refused = [x["seed"] for x in rows if x["mode"] == mode and "error" in x]
        print(f"{mode}: {len(sel)} films read, refused {refused}")
        for who in ("main", "branch"):
            b3 = [x[who]["beyond3"] or 0.0 for x in sel]
            zr = [x[who]["z_rms"] for x in sel if x[who]["z_rms"] is not None]
            z0 = [abs(x[who]["omega0_z"]) for x in sel]
            print(
                f"  {who:6s} over 5 %: {sum(b > 0.05 for b in b3)}, max beyond {max(b3):.3f}, "
                f"ring RMS z median {np.median(zr):.2f} max {max(zr):.2f}, max |omega0 z| "
                f"{max(z0):.2f}"
            )
        share = [x["branch"]["codec_slow_rings"] / max(x["main"]["valid"], 1) for x in sel]
        worst = max(range(len(sel)), key=lambda i: share[i])
        print(
            f"  rings removed: median share {np.median(share):.3f}, largest {share[worst]:.3f} "
            f"(film {sel[worst]['seed']}, r {sel[worst]['branch']['slow_r'][:3]}...), "
            f"films losing any {sum(s > 0 for s in share)}"
        )
        b3 = [x["branch"]["beyond3"] or 0.0 for x in sel]
        if mode == "h264":
            ok1 = sum(b > 0.05 for b in b3) == 0
            ok2 = np.median(share) <= 0.15
            v1, v2 = ("holds" if ok else "FAILS" for ok in (ok1, ok2))
            print(f"  criterion 1: {v1}; criterion 2: {v2}")
        elif mode == "mp4v":
            print(f"  criterion 3: {'holds' if sum(b > 0.05 for b in b3) == 0 else 'FAILS'}")
        else:
            print(f"  criterion 4: {'holds' if max(share) <= 0.02 else 'FAILS'}")


if __name__ == "__main__":
    main()

"""Judge `gop_blocks_decide.py`'s rows against `gop_blocks_criteria.md` (criteria 1 and 2).

python gop_blocks_judge.py ROWS.jsonl
"""

from __future__ import annotations

import json
import sys

import numpy as np


def summary(rows: list[dict], who: str) -> dict:
    r = [x[who] for x in rows]
    return dict(
        films=len(r),
        over_5pct=sum(x["beyond3"] > 0.05 for x in r),
        z_rms_median=float(np.median([x["z_rms"] for x in r])),
        z_rms_max=float(max(x["z_rms"] for x in r)),
        omega0_abs_z_max=float(max(abs(x["omega0_z"]) for x in r)),
        factor_applied=sum(x["factor"] > 1 for x in r),
    )


def main() -> None:
    rows = [json.loads(line) for line in open(sys.argv[1])]
    for mode in ("still", "moving"):
        sel = [x for x in rows if x["mode"] == mode and "main" in x]
        refused = [x["seed"] for x in rows if x["mode"] == mode and "error" in x]
        if not sel:
            continue
        m, b = summary(sel, "main"), summary(sel, "branch")
        ratio = float(np.median([x["branch"]["err_median"] / x["main"]["err_median"] for x in sel]))
        print(f"{mode}: {len(sel)} films read, refused {refused}")
        print(f"  main   {m}")
        print(f"  branch {b}")
        print(f"  median omega_err ratio branch / main {ratio:.3f}")
        if mode == "still":
            ok = b["over_5pct"] == 0 and b["z_rms_max"] <= 1.25 and b["omega0_abs_z_max"] <= 3
            print(f"  criterion 1: {'holds' if ok else 'FAILS'}")
        else:
            ok = b["over_5pct"] == 0 and ratio <= 1.25
            print(f"  criterion 2: {'holds' if ok else 'FAILS'}")


if __name__ == "__main__":
    main()

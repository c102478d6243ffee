"""Judge `codec_hidden_decide.py`'s rows against `codec_hidden_criteria.md` (criteria 1-3).

python codec_hidden_judge.py ROWS.jsonl
"""

from __future__ import annotations

import json
import sys

import numpy as np


def main() -> None:
    rows = [json.loads(line) for line in open(sys.argv[1])]
    sets = [("H2", "h264", "23"), ("Z2", "h264-still", "23"), ("M2", "mp4v", None)]
    sets.append(("C2", "h264", "28"))
    for name, mode, crf in sets:
        sel = [
            x
            for x in rows
            if x["mode"] == mode and "main" in x and (crf is None or x.get("crf") == crf)
        ]
        if not sel:
            continue
        refused = [x["seed"] for x in rows if x["mode"] == mode and "error" in x]
        print(f"{name} ({mode}, CRF {crf}): {len(sel)} films read, refused {refused}")
        for who in ("main", "branch"):
            b3 = [x[who]["beyond3"] or 0.0 for x in sel]
            zr = [x[who]["z_rms"] for x in sel if x[who]["z_rms"] is not None]
            z0 = [abs(x[who]["omega0_z"]) for x in sel]
            print(
                f"  {who:6s} over 5 %: {sum(b > 0.05 for b in b3)}, max beyond {max(b3):.3f}, "
                f"ring RMS z median {np.median(zr):.2f} max {max(zr):.2f}, "
                f"max |omega0 z| {max(z0):.2f}"
            )
        ratio = float(np.median([x["branch"]["err_median"] / x["main"]["err_median"] for x in sel]))
        took = sum(x["branch"]["codec_hidden_rings"] > 0 for x in sel)
        kept = all(x["branch"]["valid"] == x["main"]["valid"] for x in sel)
        print(
            f"  omega_err ratio median {ratio:.3f}; films with the term {took}; rings kept {kept}"
        )
        b3 = [x["branch"]["beyond3"] or 0.0 for x in sel]
        zr = [x["branch"]["z_rms"] for x in sel]
        if name == "H2":
            print(f"  criterion 1: {'holds' if sum(b > 0.05 for b in b3) == 0 else 'FAILS'}")
        elif name == "Z2":
            print(f"  criterion 2: {'holds' if kept and max(zr) <= 1.2 else 'FAILS'}")
        elif name == "M2":
            ok = sum(b > 0.05 for b in b3) == 0 and ratio <= 1.25
            print(f"  criterion 3: {'holds' if ok else 'FAILS'}")


if __name__ == "__main__":
    main()

"""Judge `disk_frozen_decide.py`'s rows against `disk_frozen_criteria.md`.

python disk_frozen_judge.py ROWS.jsonl [...]
"""

from __future__ import annotations

import json
import sys

import numpy as np


def main() -> None:
    rows = [json.loads(line) for p in sys.argv[1:] for line in open(p)]
    rows = [r for r in rows if "z" in r["main"] and "z" in r["branch"]]
    small = [r for r in rows if r["grain_px"] < 5.5]
    large = [r for r in rows if r["grain_px"] >= 5.5]
    print(
        f"{len(rows)} films: {len(small)} with grains under 5.5 px, {len(large)} at 5.5 px or more"
    )
    for name, sel in (("under 5.5 px", small), ("5.5 px or more", large), ("all", rows)):
        for who in ("main", "branch"):
            z = np.array([r[who]["z"] for r in sel])
            print(
                f"  {name:14s} {who:6s} RMS z {np.sqrt(np.mean(z**2)):.2f}, "
                f"beyond 3 sigma {int(np.sum(np.abs(z) > 3))}, largest |z| {np.abs(z).max():.2f}"
            )
        ratio = np.array([r["branch"]["err_rel"] / r["main"]["err_rel"] for r in sel])
        print(
            f"  {name:14s} omega0_err ratio (branch / main): median {np.median(ratio):.3f}, "
            f"range {ratio.min():.3f}-{ratio.max():.3f}, changed on {int(np.sum(ratio != 1))}"
        )
    for r in rows:
        for who in ("main", "branch"):
            if abs(r[who]["z"]) > 3:
                print(
                    f"  beyond 3 sigma ({who}): {r['seed']}, {r['grain_px']:.1f} px grains, "
                    f"disk moves {r['disk_move_px']:.3f} px, off {100 * r[who]['o0_rel']:+.1f} %, "
                    f"z {r[who]['z']:+.2f}"
                )


if __name__ == "__main__":
    main()

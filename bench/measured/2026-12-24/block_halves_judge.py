"""Judge the halves test's deciding rows against `block_halves_criteria.md`.

python block_halves_judge.py ROWS.jsonl [...]
"""

from __future__ import annotations

import json
import sys

import numpy as np


def main() -> None:
    for path in sys.argv[1:]:
        rows = [json.loads(line) for line in open(path)]
        rows = [r for r in rows if "main" in r and "error" not in r["main"]]
        if not rows:
            continue
        trips = sum(r.get("factor", 1.0) != 1.0 for r in rows)
        print(f"{path}: {len(rows)} films, factor applied on {trips}")
        for who in ("main", "branch"):
            zr = np.array([r[who]["z_rms"] for r in rows])
            b3 = np.array([r[who]["beyond3"] for r in rows])
            z0 = np.array([r[who]["omega0_z"] for r in rows], dtype=float)
            print(
                f"  {who:6s} ring RMS z median {np.median(zr):.2f} (max {zr.max():.2f}); "
                f"films over 5 % beyond 3 sigma {(b3 > 0.05).sum()} (max {b3.max():.3f}); "
                f"max |omega0 z| {np.nanmax(np.abs(z0)):.2f}"
            )
        ratio = np.array([r["err_ratio_median"] for r in rows if r.get("err_ratio_median")])
        q = np.array([r["q"] for r in rows], dtype=float)
        print(
            f"  omega_err ratio (branch / main), median over films {np.median(ratio):.3f} "
            f"(range {ratio.min():.3f}-{ratio.max():.3f}); Q median {np.nanmedian(q):.2f} "
            f"(range {np.nanmin(q):.2f}-{np.nanmax(q):.2f})"
        )


if __name__ == "__main__":
    main()

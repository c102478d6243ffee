"""Development probe of `zone_gaps_criteria.md`: R_s and delta z against the share of missing rings.

    python zone_gaps_probe.py SEED N

erf profiles on 0.5 mm rings (R_s 40-70 mm, delta 4-12 mm, noise 0.003 with its errors), a share
of the rings not valid at random, N draws a share. Run 2026-12-24 with ``11 200`` on main
(8856ac3's code), which gave the criteria's first table.
"""

from __future__ import annotations

import sys

import numpy as np
from zone_gaps_decide import draw


def main() -> None:
    rng = np.random.default_rng(int(sys.argv[1]))
    n = int(sys.argv[2])
    for frac in (0.0, 0.2, 0.3, 0.4, 0.5, 0.6):
        zr, zd = [], []
        for _ in range(n):
            rs, d, _, z = draw(rng, frac)
            if np.isfinite(z.R_s_mm):
                zr.append((z.R_s_mm - rs) / z.R_s_err_mm)
                zd.append((z.delta_mm - d) / z.delta_err_mm)
        zr, zd = np.array(zr), np.array(zd)
        print(
            f"{frac:.1f}: finite {zr.size}/{n}; R_s RMS z {np.sqrt(np.mean(zr**2)):.2f} "
            f"beyond3 {np.mean(abs(zr) > 3):.3f}; delta RMS z {np.sqrt(np.mean(zd**2)):.2f} "
            f"beyond3 {np.mean(abs(zd) > 3):.3f}",
            flush=True,
        )


if __name__ == "__main__":
    main()

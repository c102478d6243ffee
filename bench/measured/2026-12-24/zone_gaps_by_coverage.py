"""Development probe of `zone_gaps_criteria.md`'s second rule: R_s and delta z by coverage.

    python zone_gaps_by_coverage.py SEED N

As `zone_gaps_probe.py` at 30-70 % of the rings missing, N draws a share, on the code on
PYTHONPATH; the finite results are binned by the share of rings within R_s +- 2 sigma that
were measured. Run 2026-12-24 with ``11 200`` on the first rule (the gap rule, uncommitted).
"""

from __future__ import annotations

import sys

import numpy as np
from zone_gaps_decide import R, draw


def main() -> None:
    rng = np.random.default_rng(int(sys.argv[1]))
    n = int(sys.argv[2])
    rows = []
    for frac in (0.3, 0.4, 0.5, 0.6, 0.7):
        for _ in range(n):
            rs, d, valid, z = draw(rng, frac)
            if not np.isfinite(z.R_s_mm):
                continue
            sig = z.delta_mm / np.sqrt(2)
            win = (R > z.R_s_mm - 2 * sig) & (R < z.R_s_mm + 2 * sig)
            zr = (z.R_s_mm - rs) / z.R_s_err_mm
            rows.append((valid[win].mean(), zr, (z.delta_mm - d) / z.delta_err_mm))
    a = np.array(rows)
    for lo, hi in ((0, 0.4), (0.4, 0.5), (0.5, 0.6), (0.6, 0.7), (0.7, 1.01)):
        m = (a[:, 0] >= lo) & (a[:, 0] < hi)
        if m.any():
            rz, dz = a[m, 1], a[m, 2]
            print(
                f"coverage {lo}-{hi}: n {m.sum()} R_s RMS z {np.sqrt(np.mean(rz**2)):.2f} "
                f"b3 {np.mean(abs(rz) > 3):.3f} delta RMS z {np.sqrt(np.mean(dz**2)):.2f} "
                f"b3 {np.mean(abs(dz) > 3):.3f}"
            )


if __name__ == "__main__":
    main()

"""Development probe of `zone_gaps_criteria.md`: R_s and delta z by the largest gap near the peak.

    python zone_gaps_by_gap.py SEED N

As `zone_gaps_probe.py` at 30-60 % of the rings missing, N draws a share; the results are binned
by the largest gap between used rings whose midpoint lies within R_s +- 2 sigma (sigma = delta /
sqrt 2), in sigmas and in ring spacings. Run 2026-12-24 with ``12 150`` on main (8856ac3's
code), which gave the criteria's second table.
"""

from __future__ import annotations

import sys

import numpy as np
from zone_gaps_decide import R, draw


def main() -> None:
    rng = np.random.default_rng(int(sys.argv[1]))
    n = int(sys.argv[2])
    rows = []
    for frac in (0.3, 0.4, 0.5, 0.6):
        for _ in range(n):
            rs, d, valid, z = draw(rng, frac)
            if not np.isfinite(z.R_s_mm):
                continue
            sig = z.delta_mm / np.sqrt(2)
            ru = R[valid == 1]
            gaps, mids = np.diff(ru), 0.5 * (ru[1:] + ru[:-1])
            near = np.abs(mids - z.R_s_mm) < 2 * sig
            g = gaps[near].max() if near.any() else np.inf
            zr = (z.R_s_mm - rs) / z.R_s_err_mm
            rows.append((g / sig, g, zr, (z.delta_mm - d) / z.delta_err_mm))
    a = np.array(rows)

    def line(m: np.ndarray, what: str) -> None:
        rz, dz = a[m, 2], a[m, 3]
        print(
            f"max gap {what}: n {m.sum()} R_s RMS z {np.sqrt(np.mean(rz**2)):.2f} beyond3 "
            f"{np.mean(abs(rz) > 3):.3f} delta RMS z {np.sqrt(np.mean(dz**2)):.2f} "
            f"beyond3 {np.mean(abs(dz) > 3):.3f}"
        )

    for lo, hi in ((0, 0.3), (0.3, 0.5), (0.5, 0.75), (0.75, 1.0), (1.0, 9)):
        m = (a[:, 0] >= lo) & (a[:, 0] < hi)
        if m.any():
            line(m, f"{lo}-{hi} sigma")
    for lo, hi in ((1.5, 2.5), (2.5, 3.5), (3.5, 9)):
        m = (a[:, 1] / 0.5 >= lo) & (a[:, 1] / 0.5 < hi)
        if m.any():
            line(m, f"{lo}-{hi} spacings")


if __name__ == "__main__":
    main()

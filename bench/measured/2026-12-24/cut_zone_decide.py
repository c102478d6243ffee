"""Deciding runs of `cut_zone_criteria.md` (criteria 1 and 2).

    python cut_zone_decide.py sweep            # criterion 1, on the code on PYTHONPATH
    python cut_zone_decide.py unclipped OUT    # criterion 2's rows, to compare two codes

``sweep``: noiseless erf profiles on 0.5 mm rings (0.25-99.75 mm), delta 3, 5, 8, 15, 30 mm, R_s
stepped in 0.25 delta towards the wall and towards the 5 mm inner end of the default
``r_range_mm``; one JSON row per profile with the estimate and its relative errors.
``unclipped``: R_s 30-70 mm, delta 3-12 mm, amplitude 1 and 0.03, noise 0.002 (seeded), with
errors; the rows are written as JSON, to be compared between main and the branch.
"""

from __future__ import annotations

import json
import math
import sys

import numpy as np

from shearzone.compare import erf_profile, shear_rate_zone

R = np.arange(0.25, 100.0, 0.5)


def sweep() -> None:
    for delta in (3.0, 5.0, 8.0, 15.0, 30.0):
        centres = [99.75 - k * delta for k in np.arange(-0.5, 3.01, 0.25)]
        centres += [5.0 + k * delta for k in np.arange(-0.5, 3.01, 0.25)]
        for rs in centres:
            z = shear_rate_zone(R, erf_profile(R, rs, delta, 1.0))
            row = dict(delta=delta, R_s=float(rs), R_s_read=z.R_s_mm, delta_read=z.delta_mm)
            row.update(
                delta_rel=(z.delta_mm - delta) / delta,
                R_s_off_delta=(z.R_s_mm - rs) / delta,
                note=z.note[:60],
            )
            print(json.dumps(row))


def unclipped(out: str) -> None:
    rng = np.random.default_rng(12200)
    rows = []
    for rs in (30.0, 45.0, 60.0, 70.0):
        for delta in (3.0, 6.0, 12.0):
            for amp in (1.0, 0.03):
                w = erf_profile(R, rs, delta, amp) + rng.normal(0, 0.002, R.size)
                z = shear_rate_zone(R, w, omega_norm_err=np.full(R.size, 0.002))
                rows.append([rs, delta, amp, z.R_s_mm, z.delta_mm, z.R_s_err_mm, z.delta_err_mm])
    with open(out, "w") as f:
        json.dump(
            [[None if isinstance(v, float) and math.isnan(v) else v for v in r] for r in rows], f
        )


if __name__ == "__main__":
    if sys.argv[1] == "sweep":
        sweep()
    else:
        unclipped(sys.argv[2])

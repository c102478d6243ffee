"""Deciding runs of `zone_gaps_criteria.md`, on the code on PYTHONPATH.

    python zone_gaps_decide.py SEED N OUT.json

erf profiles on 0.5 mm rings (R_s 40-70 mm, delta 4-12 mm, noise 0.003 with its errors), a share
of 0-60 % of the rings not valid at random, N a share: per share the finite count, RMS z and the
share beyond 3 sigma of R_s and delta. The 0 % rows' (R_s, delta, errors) go to OUT.json, to be
compared between main and the branch.
"""

from __future__ import annotations

import json
import sys

import numpy as np

from shearzone.compare import erf_profile, shear_rate_zone

R = np.arange(0.25, 100.0, 0.5)


def draw(rng: np.random.Generator, frac: float):
    """One draw: an erf profile (R_s 40-70 mm, delta 4-12 mm, noise 0.003 with its errors) with
    a share `frac` of its rings not valid at random, and its shear-rate zone.

    Returns ``(R_s, delta, valid, zone)``.
    """
    rs, d = rng.uniform(40, 70), rng.uniform(4, 12)
    w = erf_profile(R, rs, d, 1.0) + rng.normal(0, 0.003, R.size)
    valid = (rng.random(R.size) >= frac).astype(int)
    return rs, d, valid, shear_rate_zone(R, w, valid=valid, omega_norm_err=np.full(R.size, 0.003))


def main() -> None:
    rng = np.random.default_rng(int(sys.argv[1]))
    n = int(sys.argv[2])
    full = []
    for frac in (0.0, 0.2, 0.3, 0.4, 0.5, 0.6):
        zr, zd = [], []
        for _ in range(n):
            rs, d, _, z = draw(rng, frac)
            if frac == 0.0:
                full.append([z.R_s_mm, z.delta_mm, z.R_s_err_mm, z.delta_err_mm])
            if np.isfinite(z.R_s_mm):
                zr.append((z.R_s_mm - rs) / z.R_s_err_mm)
                zd.append((z.delta_mm - d) / z.delta_err_mm)
        zr, zd = np.array(zr), np.array(zd)
        row = dict(missing=frac, finite=len(zr), n=n)
        row.update(
            R_s_rms_z=float(np.sqrt(np.mean(zr**2))),
            R_s_beyond3=float(np.mean(np.abs(zr) > 3)),
            delta_rms_z=float(np.sqrt(np.mean(zd**2))),
            delta_beyond3=float(np.mean(np.abs(zd) > 3)),
        )
        print(json.dumps(row), flush=True)
    with open(sys.argv[3], "w") as f:
        json.dump(np.nan_to_num(np.array(full), nan=-999.0).tolist(), f)


if __name__ == "__main__":
    main()

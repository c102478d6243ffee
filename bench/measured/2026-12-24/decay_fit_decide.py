"""Deciding runs of `decay_fit_criteria.md` (criteria 2 and 3), on the code on PYTHONPATH.

    python decay_fit_decide.py OUT.json

x = 0.1-0.6 in 8 points, omega0 = 0.5 exp(-6 x), absolute noise sigma = 0.002, 0.005, 0.01,
0.02, 600 draws each (seed 4, the probe's draws): with errors, the table of RMS z, mean z and
the share beyond 3 sigma; without errors, every (alpha, alpha_err), written to OUT.json to be
compared between main and the branch.
"""

from __future__ import annotations

import json
import sys

import numpy as np

from shearzone.compare import fit_exponential_decay


def main() -> None:
    rng = np.random.default_rng(4)
    x = np.linspace(0.1, 0.6, 8)
    y = 0.5 * np.exp(-6 * x)
    no_err = []
    for sig in (0.002, 0.005, 0.01, 0.02):
        al, ae = [], []
        for _ in range(600):
            yn = y + rng.normal(0, sig, x.size)
            f = fit_exponential_decay(x, yn, omega0_err=np.full(x.size, sig))
            al.append(f.alpha)
            ae.append(f.alpha_err)
            g = fit_exponential_decay(x, yn)
            no_err.append([g.alpha, g.alpha_err, g.amplitude, g.n_used])
        al, ae = np.array(al), np.array(ae)
        ok = np.isfinite(al) & np.isfinite(ae)
        z = (al[ok] - 6.0) / ae[ok]
        row = dict(sigma=sig, finite=int(ok.sum()), alpha_median=float(np.median(al[ok])))
        row.update(
            rms_z=float(np.sqrt(np.mean(z * z))),
            mean_z=float(z.mean()),
            beyond3=float(np.mean(np.abs(z) > 3)),
        )
        print(json.dumps(row))
    with open(sys.argv[1], "w") as f:
        json.dump(np.nan_to_num(np.array(no_err), nan=-999.0).tolist(), f)


if __name__ == "__main__":
    main()

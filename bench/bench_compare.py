"""Speed and accuracy of the shear-zone estimators of ``shearzone.compare``, pushed to failure.

Profiles: the erf of the paper (R_s = 60 mm, delta = 8 mm) on 0.5 mm rings with Gaussian noise of
increasing size, up to where the estimators break. Methods:

- ``naive``: argmax of np.gradient and the plain variance of the unsmoothed, unclipped shear rate
  over the whole profile (the straightforward baseline; timings are ratios to it);
- ``shear_rate``: :func:`shearzone.compare.shear_rate_zone` without ring errors;
- ``shear_rate+errors``: the same given the ring errors, which also resamples for its own error
  and answers NaN where it becomes unstable;
- ``erf_fit``: :func:`shearzone.compare.fit_erf`.

Accuracy: RMS error of R_s and of delta over seeds, and the fraction of NaN answers (an honest
"cannot tell"), per noise level.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _timing import markdown, median_time, save

from shearzone.compare import erf_profile, fit_erf, shear_rate_zone

R = np.arange(0.25, 100.0, 0.5)
TRUE_RS, TRUE_DELTA = 60.0, 8.0


def naive(r: np.ndarray, w: np.ndarray, noise: float = 0.0) -> tuple[float, float]:
    s = -np.gradient(w, r)
    rs = float(r[np.argmax(s)])
    tot = s.sum()
    mean = float(np.sum(s * r) / tot)
    var = float(np.sum(s * (r - mean) ** 2) / tot)
    return rs, math.sqrt(2 * var) if var > 0 else math.nan


def shear(r: np.ndarray, w: np.ndarray, noise: float) -> tuple[float, float]:
    z = shear_rate_zone(r, w)
    return z.R_s_mm, z.delta_mm


def shear_guarded(r: np.ndarray, w: np.ndarray, noise: float) -> tuple[float, float]:
    z = shear_rate_zone(r, w, omega_norm_err=np.full(r.size, max(noise, 1e-6)))
    return z.R_s_mm, z.delta_mm


def erf(r: np.ndarray, w: np.ndarray, noise: float) -> tuple[float, float]:
    f = fit_erf(r, w)
    return f.R_s_mm, f.delta_mm


METHODS = {
    "naive": naive,
    "shear_rate": shear,
    "shear_rate+errors": shear_guarded,
    "erf_fit": erf,
}


def main(quick: bool = False) -> str:
    seeds = 30 if quick else 200
    noises = [0.0, 0.0005, 0.0015, 0.005, 0.02, 0.05]
    clean = erf_profile(R, TRUE_RS, TRUE_DELTA, 1.0)
    base_t = median_time(lambda: naive(R, clean), repeats=20 if quick else 100)
    # Every method's clean-profile time, and each (method, noise) accuracy over `seeds` seeds.
    rows = []
    for name, fn in METHODS.items():
        t = median_time(lambda fn=fn: fn(R, clean, 0.0015), repeats=5 if quick else 20)
        for noise in noises:
            rng = np.random.default_rng(1)
            res = np.array(
                [
                    fn(R, clean + rng.normal(0, noise, R.size), noise)
                    for _ in range(seeds if noise else 1)
                ]
            )
            ok = np.isfinite(res).all(axis=1)
            err = res[ok] - [TRUE_RS, TRUE_DELTA]
            rms = np.sqrt(np.mean(err**2, axis=0)) if ok.any() else [math.nan, math.nan]
            rows.append(
                {
                    "method": name,
                    "noise": noise,
                    "seconds": t,
                    "time_vs_naive": t / base_t,
                    "rms_R_s_mm": float(rms[0]),
                    "rms_delta_mm": float(rms[1]),
                    "nan_fraction": float(1 - ok.mean()),
                }
            )
    save("compare", rows)
    return markdown(rows)


if __name__ == "__main__":
    print(main(quick="--quick" in sys.argv))

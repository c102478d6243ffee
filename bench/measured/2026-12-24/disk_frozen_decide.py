"""Deciding runs of `disk_frozen_criteria.md`: each slow-disk film read with both disk terms.

    python disk_frozen_decide.py SEED0 SEED1

The films are ``slow_disk.drawn_case(seed, 0.02, 1.0)`` (the ``draws`` mode). Each is rendered
once and read twice with the code of branch ``disk-frozen``: with main's
``SamplingScatter.disk`` (its rings' errors combined as independent, copied below) and with
the branch's (one error the rings share). One JSON row per film.
"""

from __future__ import annotations

import json
import shutil
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve()
sys.path.insert(0, str(HERE.parent))
import numpy as np  # noqa: E402
import slow_disk as SD  # noqa: E402

import shearzone.piv.halves as H  # noqa: E402
from shearzone.piv.uncertainty import disk_error  # noqa: E402

F = SD.F


def main_disk(self, kappa):
    """main's (9a2b10d) ``SamplingScatter.disk``, word for word but for the names."""
    kappa = np.asarray(kappa, dtype=float)
    inner = np.flatnonzero(kappa > 0)
    if inner.size == 0 or kappa.sum() <= 0:
        return 0.0
    pool = np.arange(min(int(inner.max()) + H.POOL_RINGS + 1, len(self.variance)))
    pool = pool[np.isfinite(self.variance[pool])]
    if pool.size == 0:
        return 0.0
    k_b = self.variance[pool] * self.pixels_r2[pool]
    k_mean = float(np.mean(k_b))
    k_sd = float(np.sqrt(np.sum((self.variance_sd[pool] * self.pixels_r2[pool]) ** 2)))
    if not k_mean > H.MIN_SIGNIFICANCE * k_sd / pool.size:
        return 0.0
    return disk_error(np.sqrt(k_mean / self.pixels_r2), kappa)


def main() -> None:
    s0, s1 = int(sys.argv[1]), int(sys.argv[2])
    tmp = Path(tempfile.mkdtemp(prefix="disk_frozen_"))
    branch_disk = H.SamplingScatter.disk
    for seed in range(s0, s1):
        c, move = SD.drawn_case(seed, 0.02, 1.0)
        folder = tmp / f"d{seed}"
        truth = F.render_case(c, folder)
        row = dict(seed=seed, mmpp=c.mm_per_px, grain_px=c.grain_diameter_mm / c.mm_per_px)
        row.update(frames=c.n_frames, disk_move_px=move)
        for name, disk in (("main", main_disk), ("branch", branch_disk)):
            H.SamplingScatter.disk = disk
            try:
                row[name] = SD.omega0_row(folder, truth)
            except Exception as e:  # a refusal is an outcome
                row[name] = {"error": f"{type(e).__name__}: {str(e)[:160]}"}
        H.SamplingScatter.disk = branch_disk
        print(json.dumps(row, default=float), flush=True)
        shutil.rmtree(folder, ignore_errors=True)
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()

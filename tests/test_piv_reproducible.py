"""The same frames give the same numbers, bit for bit, on every run."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from shearzone.data_synthetic import Camera, synthesize

#: Prints the run's omega and omega_err as hex bytes: equal strings are equal bits.
_RUN = (
    "import sys, numpy as np, warnings; from shearzone.piv import run_piv\n"
    "warnings.simplefilter('ignore')\n"
    "ds = run_piv(sys.argv[1], progress=False)\n"
    "sys.stdout.write(np.concatenate([ds.omega.values, ds.omega_err.values]).tobytes().hex())"
)


@pytest.mark.slow
def test_same_bits_whether_numba_compiles_or_loads_its_cache(tmp_path):
    # numba compiles on a fresh install's first run and loads its cache afterwards. The
    # accumulation kernel, compiled with parallel=True, gave results up to 1.8e-5 (relative)
    # apart in the two cases (2026-12-24): a user rerunning a command got other digits.
    folder = synthesize(
        tmp_path / "film", n_frames=12, camera=Camera(size_px=(300, 300)), seed=3, progress=False
    )
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba_cache")}

    def run() -> str:
        out = subprocess.run(
            [sys.executable, "-c", _RUN, str(folder)],
            env=env,
            capture_output=True,
            text=True,
            check=True,
        )
        return out.stdout

    compiled = run()
    cached = run()
    assert compiled and compiled == cached

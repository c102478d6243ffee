"""The wall's centre: its stated error must be the error it makes (trackpy style).

The centre of the wall's circle was stated as the sectors' scatter over sqrt(n/2): 0.02-0.07 px,
while it was off by up to 0.32 px (3 px beads) on data_synthetic and 0.11 px on the independent
renderer, in the lamp's direction mostly (the beads against the wall are lit on one side of the
cell and shaded on the other, and the circle takes that as a shift of its centre): RMS of
error / stated error 2.0-2.2 over 80 components (``bench/bench_wall_bias.py``, seeds 1-4).
The stated error now adds the lamp's shading (``AXIS_SHADING_PX2`` over the grain size in px).
Seeds here (21-23) are none of those it was fitted on.
"""

from __future__ import annotations

import math
from pathlib import Path

import independent_footage as IF  # the renderer beside this file (tests/)
import numpy as np
import pytest

from shearzone.data_synthetic import Camera, Scene, render_frames
from shearzone.piv import FrameSequence
from shearzone.piv.calibration import find_wall, wall_center_error


def _synth(grain_px: float, seed: int):
    cam = Camera(size_px=(400, 400))
    mmpp = cam.scale(Scene())
    frames = render_frames(
        n_frames=None,
        frame_indices=[0, 7, 14, 22, 29],
        scene=Scene(grain_diameter_mm=grain_px * mmpp),
        camera=cam,
        seed=seed,
    )
    return np.stack([np.asarray(f, dtype=np.float32) for f in frames]), cam.center()


def _indep(tmp_path: Path, seed: int):
    mmpp = 100.0 / (0.44 * 480)
    c = IF.Case(
        size_px=(480, 480),
        mm_per_px=mmpp,
        center_offset_px=(2.3, -1.7),
        n_frames=5,
        grain_diameter_mm=4.0 * mmpp,
        wall="bright",
        seed=seed,
    )
    d = tmp_path / f"i{seed}"
    truth = IF.render_case(c, d)
    fr = FrameSequence(d)
    return np.stack([np.asarray(fr[i], dtype=np.float32) for i in range(len(fr))]), truth.center_px


@pytest.mark.slow
def test_wall_centre_error_is_the_error_it_makes(tmp_path) -> None:
    """Over 9 cases (data_synthetic at 3.6 and 6 px grains, the independent renderer at 4 px;
    3 seeds each), the RMS of each centre component's error over its stated error lies within
    0.45-1.6. For honest errors it is 1 with a sampling spread of about 1/sqrt(2 x 18) = 0.17:
    0.45-1.6 is about three of those each side, widened above for the stated error's own
    scatter (the low harmonics it is read from have 8 degrees of freedom). The scatter alone
    gave 2.0-2.2 on such cases, so an understated error fails here (measured: 0.72, the scatter
    alone 2.15)."""
    z, plain = [], []
    for seed in (21, 22, 23):
        cases = [_synth(3.6, seed), _synth(6.0, seed), _indep(tmp_path, seed)]
        for stack, (cx, cy) in cases:
            w = find_wall(stack)
            err = wall_center_error(w, stack)
            old = w.fit_rms_px / math.sqrt(w.n_points / 2)
            for e in (w.center_px[0] - cx, w.center_px[1] - cy):
                z.append(e / err)
                plain.append(e / old)
    rms = math.sqrt(np.mean(np.square(z)))
    assert 0.45 <= rms <= 1.6, (rms, math.sqrt(np.mean(np.square(plain))))

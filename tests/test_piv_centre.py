"""The axis checked against the flow: an off-centre grid shows as a first harmonic of the shift."""

from __future__ import annotations

import numpy as np
import pytest

from shearzone.data_synthetic import Camera, ErfProfile, synthesize
from shearzone.piv import FrameSequence, check_center

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def frames(tmp_path_factory) -> FrameSequence:
    out = tmp_path_factory.mktemp("centre") / "v"
    synthesize(
        out, ErfProfile(R_s_mm=60.0, delta_mm=8.0), n_frames=24, camera=Camera(size_px=(400, 400))
    )
    return FrameSequence(out)


def test_true_axis_is_left_alone(frames: FrameSequence) -> None:
    # measured offset 0.17-0.25 px (grain highlights that face the lamp), below the 1.5 px at
    # which the flow is trusted over the wall
    chk = check_center(frames, (199.5, 199.5), 0.55, fps=30.0)
    assert not chk.refined
    assert np.hypot(*chk.offset_px) < 1.0
    assert chk.center_px == (199.5, 199.5)


@pytest.mark.parametrize("offset", [(3.0, 0.0), (-2.0, 2.5)])
def test_gross_offset_is_found_and_removed(frames: FrameSequence, offset) -> None:
    # measured: the refined axis within 0.13 and 0.24 px of the truth; bound 0.6 px
    start = (199.5 + offset[0], 199.5 + offset[1])
    chk = check_center(frames, start, 0.55, fps=30.0)
    assert chk.refined and chk.significant
    assert np.hypot(chk.center_px[0] - 199.5, chk.center_px[1] - 199.5) < 0.6
    np.testing.assert_allclose(chk.offset_px, offset, atol=0.6)

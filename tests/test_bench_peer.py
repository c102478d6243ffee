"""The OpenPIV-to-omega(r) conversion of ``bench/bench_piv_peer.py`` on rigid rotation."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("openpiv")

sys.path.insert(0, str(Path(__file__).parents[1] / "bench"))

import bench_piv_peer as peer

from shearzone.data_synthetic import Camera, ErfProfile, render_frames

FPS, OMEGA = 30.0, 0.13
CENTER = (290.3, 240.6)  # off the frame centre, so a y flip would show
MM_PER_PX = 0.44


@pytest.mark.parametrize("sense", ["ccw", "cw"])
def test_omega_from_vectors_exact_rotation(sense: str) -> None:
    y, x = np.mgrid[0:500:8, 0:560:8].astype(float)
    phi = OMEGA / FPS * 3  # image angle turned in 3 frames; ccw on screen is negative
    phi = -phi if sense == "ccw" else phi
    dx, dy = x - CENTER[0], y - CENTER[1]
    u = np.cos(phi) * dx - np.sin(phi) * dy - dx
    v = np.sin(phi) * dx + np.cos(phi) * dy - dy
    kw = dict(center_px=CENTER, mm_per_px=MM_PER_PX, dt_s=3 / FPS, omega_drive=OMEGA)
    r, w = peer.omega_from_vectors(x, y, u, v, rotation_sense=sense, **kw)
    ok = r > 0
    # the chord's tangential part is r sin(phi), so exactly sin(phi)/phi
    np.testing.assert_allclose(w[ok], np.sin(phi) / phi, rtol=1e-9)
    w0 = peer.rigid_fit_omega(x, y, u, v, rotation_sense=sense, **kw)
    assert w0 == pytest.approx(np.sin(phi) / phi, rel=1e-9)


def test_openpiv_on_rigid_rotation_footage() -> None:
    cam = Camera(size_px=(560, 500), center_px=CENTER, mm_per_px=MM_PER_PX, fps=FPS)
    lag = 4
    a, b = (
        np.asarray(f, np.float32)
        for f in render_frames(
            ErfProfile(R_s_mm=500.0, delta_mm=1.0), frame_indices=[0, lag], camera=cam, seed=3
        )
    )
    kw = dict(center_px=CENTER, mm_per_px=MM_PER_PX, dt_s=lag / FPS, omega_drive=OMEGA)
    bounds = np.c_[np.arange(5.0, 95.0, 5.0), np.arange(10.0, 100.0, 5.0)]
    by_name = {s.name: s for s in peer.SETTINGS}
    best = peer.openpiv_field(a, b, by_name["openpiv windef 64-32-16 50%"])
    ring, n = peer.ring_average(*peer.omega_from_vectors(*best, **kw), bounds)
    assert (n > 0).all()
    np.testing.assert_allclose(ring, 1.0, atol=0.02)
    assert peer.rigid_fit_omega(*best, radius_mm=10.0, **kw) == pytest.approx(1.0, abs=0.03)
    single = peer.openpiv_field(a, b, by_name["openpiv 1-pass 32px 50%"])
    ring1, _ = peer.ring_average(*peer.omega_from_vectors(*single, **kw), bounds)
    # single pass is biased low near the axis (OpenPIV's own), but turns the right way
    assert np.all((ring1 > 0.8) & (ring1 < 1.05))

"""Point-sampled footage: the jump check, and honest errors where the texture hardly moved.

A camera that samples hard-edged grains at pixel centres records an edge only as the pixel
centre it crossed, so a sub-pixel shift is known only through the few edges that crossed one
(``shearzone.piv.quantised``). The unit tests draw discs at exact sub-pixel positions, sampled
at points and over the pixel's area; the slow tests measure point-sampled footage of
``shearzone.data_synthetic`` on a smooth bottom (the texture moves under 1 px in the film).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from test_piv_helpers import evaluate

from shearzone.data_synthetic import Camera, ErfProfile, Look, synthesize
from shearzone.piv import run_piv
from shearzone.piv.quantised import quantisation_error, texture_jumps

SIZE = 240
CENTER = (119.6, 120.3)


def _discs(rng: np.random.Generator, n: int = 900) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Disc centres (polar, px) and grey levels of a random texture about CENTER."""
    r = np.sqrt(rng.uniform(4.0**2, 110.0**2, n))
    phi = rng.uniform(0, 2 * np.pi, n)
    level = rng.uniform(60, 200, n)
    return r, phi, level


def _render(r, phi, level, turn_rad: float, *, supersample: int, radius_px: float = 2.2):
    """Hard-edged discs, turned rigidly by `turn_rad`, sampled at pixel centres
    (``supersample=1``) or averaged over each pixel's area (``supersample`` points a side)."""
    s = supersample
    big = np.full((SIZE * s, SIZE * s), 30.0)
    # sample (i, j) of the fine grid sits at pixel coordinate (j + 0.5) / s - 0.5
    xc = (CENTER[0] + r * np.cos(phi + turn_rad) + 0.5) * s - 0.5
    yc = (CENTER[1] + r * np.sin(phi + turn_rad) + 0.5) * s - 0.5
    rad = radius_px * s
    for x0, y0, g in zip(xc, yc, level, strict=True):
        i0, i1 = int(max(y0 - rad - 1, 0)), int(min(y0 + rad + 2, SIZE * s))
        j0, j1 = int(max(x0 - rad - 1, 0)), int(min(x0 + rad + 2, SIZE * s))
        yy, xx = np.mgrid[i0:i1, j0:j1]
        patch = big[i0:i1, j0:j1]
        patch[(xx - x0) ** 2 + (yy - y0) ** 2 <= rad**2] = g
    return big.reshape(SIZE, s, SIZE, s).mean(axis=(1, 3)).astype(np.float32)


def _film(rng, *, supersample: int, replace: float = 0.0, n: int = 9, turn: float = 0.002):
    """`n` frames of the disc texture turning rigidly by `turn` rad a frame (0.03 px a frame at
    r = 15 px to 0.22 px at 110 px), with 1 % sensor noise; `replace`: the share of discs that
    hop to a new place nearby in each frame, up to a diameter away (grains that rearrange:
    their pixels change either way)."""
    r, phi, level = _discs(rng)
    noise = np.random.default_rng(1)
    out = []
    for t in range(n):
        if replace:
            hop = noise.random(level.shape) < replace
            r = np.where(hop, r + noise.uniform(-4.4, 4.4, r.shape), r)
            phi = np.where(hop, phi + noise.uniform(-4.4, 4.4, r.shape) / r, phi)
        img = _render(r, phi, level, turn * t, supersample=supersample)
        out.append(img + noise.normal(0, 1.0, img.shape).astype(np.float32))
    return out


def _check(frames, turn: float = 0.002):
    rings = np.arange(0.5, 110)
    return texture_jumps(
        frames,
        center_px=CENTER,
        mm_per_px=1.0,
        r_mm=rings,
        omega_img=np.full(rings.shape, turn),
        dt_s=1.0,
        r_max_mm=110.0,
    )


@pytest.mark.parametrize("supersample, expected", [(1, True), (6, False)])
def test_jumps_tell_point_sampling_from_area_sampling(rng, supersample, expected) -> None:
    got = _check(_film(rng, supersample=supersample))
    assert got.n_checked > 10_000
    assert got.point_sampled is expected
    if expected:
        # an edge that crossed a pixel centre changes it the way the motion moves the texture
        assert got.agreement > 0.9
    else:
        # 6 x 6 samples a pixel step an edge's change in 1/36 of the step: far below a jump
        assert got.n_jumps <= 2


def test_jumps_of_rearranging_grains_are_not_point_sampling(rng) -> None:
    # area-sampled discs of which 0.5 % hop every frame: many jumps (about 300), of either
    # sense about equally (the null of the sense test: 0.5, give or take 3 binomial sigmas)
    got = _check(_film(rng, supersample=6, replace=0.005))
    assert got.n_jumps >= 100
    assert abs(got.agreement - 0.5) < 3 * 0.5 / np.sqrt(got.n_jumps)
    assert not got.point_sampled


def test_point_sampled_grains_that_rearrange_are_found(rng) -> None:
    # the same hops on point-sampled discs: the crossings still dominate
    got = _check(_film(rng, supersample=1, replace=0.005))
    assert got.point_sampled


def test_quantisation_error_is_the_binomial_bound() -> None:
    # 0.5 / sqrt(N) px over the film: N = 2 (2 pi r / d) w edge crossings (w the ring's width
    # in pixel rows, at least 1); at r = 100 px, d = 5 px, w = 1 px, 2 s: N = 251, 0.0316 px,
    # 1.58e-4 rad/s
    err = quantisation_error(
        np.array([100.0]), mm_per_px=1.0, grain_px=5.0, ring_width_mm=1.0, span_s=2.0
    )
    assert err[0] == pytest.approx(0.5 / np.sqrt(4 * np.pi * 20) / 200.0, rel=1e-12)
    # a ring 4 pixel rows wide holds 4 times the crossings, whatever the grain size
    for grain_px in (2.0, 5.0, 20.0):
        one = quantisation_error(
            np.array([100.0]), mm_per_px=1.0, grain_px=grain_px, ring_width_mm=1.0, span_s=2.0
        )
        four = quantisation_error(
            np.array([100.0]), mm_per_px=1.0, grain_px=grain_px, ring_width_mm=4.0, span_s=2.0
        )
        assert four[0] == pytest.approx(one[0] / 2.0, rel=1e-12)


SMOOTH = ErfProfile(R_s_mm=30.0, delta_mm=15.0, amplitude=0.03)


@pytest.mark.slow
@pytest.mark.parametrize("sharp", [True, False])
def test_point_sampled_smooth_bottom_is_honest(tmp_path: Path, sharp: bool) -> None:
    """Sharp grains on a smooth bottom: the texture moves under 1.2 px in the film. Without the
    point-sampling terms the rings read RMS z 3.0-3.7 and omega0 up to 13 sigma off (seeds
    801-806); the blurred footage is not touched by them."""
    out = tmp_path / "f"
    synthesize(
        out,
        SMOOTH,
        n_frames=100,
        camera=Camera(size_px=(400, 400)),
        look=Look(sharp=sharp),
        seed=811,
        progress=False,
    )
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        ds = run_piv(out, progress=False)
    truth = xr.open_dataset(out / "truth.nc")
    assert ds.attrs["texture_point_sampled"] == int(sharp)
    assert ds.attrs["rotation_sense_on_screen"] == truth.attrs["rotation_sense_on_screen"]
    m = evaluate(ds, truth, lo=2.0)
    # with honest errors the RMS z of ~90 rings is near 1 (0.69-1.06 on seeds 901-906)
    assert np.sqrt(np.mean(m["z"] ** 2)) < 1.5
    if sharp:
        # the disk moves 0.08 px in its lag of 64 frames: peak locked, not measured, and said
        assert np.isnan(float(ds.omega0)) and ds.attrs["omega0_peak_locked"] == 1
        text = " ".join(str(w.message) for w in said)
        assert "change in jumps" in text and "omega0 is not measured" in text
    else:
        assert abs(m["omega0_z"]) < 3.0
        assert not said


@pytest.mark.slow
def test_point_sampled_long_film_measures_omega0(tmp_path: Path) -> None:
    """120 frames of sharp grains on a rough bottom: the disk moves 2.5 px in its lag, past
    the peak locking, and omega0 is measured (-1.2 .. +3.9 %, z -0.5 .. +1.4 on seeds
    706-736 and 901-903)."""
    out = tmp_path / "f"
    synthesize(
        out,
        ErfProfile(R_s_mm=60.0, delta_mm=8.0),
        n_frames=120,
        camera=Camera(size_px=(400, 400)),
        look=Look(sharp=True),
        seed=812,
        progress=False,
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the jump check's
        ds = run_piv(out, progress=False)
    m = evaluate(ds, xr.open_dataset(out / "truth.nc"), lo=2.0)
    assert ds.attrs["texture_point_sampled"] == 1 and ds.attrs["omega0_peak_locked"] == 0
    assert abs(m["omega0_z"]) < 3.0
    assert np.mean(np.abs(m["z"]) > 3) <= 0.05

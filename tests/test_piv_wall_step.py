"""The wall's step fitted in all sectors at once is the per-sector least-squares fit."""

from __future__ import annotations

import numpy as np
import pytest

from shearzone.piv import wall_edge


def test_batched_step_fit_matches_least_squares(rng: np.random.Generator) -> None:
    """Steps of random edge, blur (0.3-2.5 px, one at the 4 px bound's side), height and slope
    in noise: the batched projected Levenberg-Marquardt reaches the minimum scipy's
    least_squares (the per-sector reference, ``_fit_step``) finds, to 1e-4 px in radius and
    blur (measured 2e-6 px; the batch stops after 60 steps, which moved a real wall's circle by
    2e-4 px against 200)."""
    x = np.arange(260.0, 280.0, 0.25)
    y = []
    for _ in range(40):
        p = np.array(
            [
                270 + rng.normal(0, 1.0),
                rng.uniform(0.3, 2.5),
                rng.uniform(1.0, 5.0),
                rng.normal(0, 0.05),
                rng.uniform(0.0, 1.0),
            ]
        )
        y.append(wall_edge._step_model(p, x) + 0.05 * rng.standard_normal(len(x)))
    y = np.array(y)
    r_b, s_b = wall_edge._fit_steps(x, y, 270.0)
    ref = np.array([wall_edge._fit_step(x, row, 270.0)[:2] for row in y])
    assert np.max(np.abs(r_b - ref[:, 0])) < 1e-4
    assert np.max(np.abs(s_b - ref[:, 1])) < 1e-4


def test_nanmedian_columns_is_numpys(rng: np.random.Generator) -> None:
    # the one-sort column median of the texture profile against numpy's (which loops in
    # Python over columns longer than 600): the same values, bit for bit
    from shearzone.piv._circle import nanmedian_columns

    for shape in [(720, 40), (801, 3), (6, 5), (1, 4)]:
        x = rng.random(shape)
        x[rng.random(shape) < 0.3] = np.nan
        x[0] = rng.random(shape[1])  # every column holds a finite value
        np.testing.assert_array_equal(nanmedian_columns(x), np.nanmedian(x, axis=0))


def _grain_disc(
    rng: np.random.Generator, *, r_grains: float, r_wall: float, gap_px: float
) -> np.ndarray:
    """A 500 px frame about (250, 250): grains to `r_grains` px (bright blobs about 3 px across
    on dark gaps: thresholded smoothed noise, supersampled 4x), then `gap_px` of the gaps'
    level, a grain-grey wall of fine texture to `r_wall`, and a flat table beyond."""
    import cv2

    n, ss = 500, 4
    blobs = cv2.GaussianBlur(rng.normal(0, 1, (n * ss, n * ss)), (0, 0), 0.9 * ss)
    cover = cv2.resize(
        (blobs > 0.1 * blobs.std()).astype(np.float32), (n, n), interpolation=cv2.INTER_AREA
    )
    yy, xx = np.mgrid[0:n, 0:n].astype(np.float64)
    rr = np.hypot(xx - 250.0, yy - 250.0)
    img = np.where(rr < r_grains, 0.1 + 0.5 * cover, 0.1)
    wall = (rr >= r_grains + gap_px) & (rr < r_wall)
    fine = cv2.GaussianBlur(rng.normal(0, 1, (n, n)), (0, 0), 1.2)
    img[wall] = 0.45 + 0.05 * fine[wall] / fine.std()
    img[rr >= r_wall] = 0.25
    return cv2.GaussianBlur(img, (0, 0), 1.0).astype(np.float32)


def test_inner_ring_sees_the_gaps_at_a_wall_inside_the_edge(rng: np.random.Generator) -> None:
    """Drawn to exact geometry: grains to 200 px, a 2 px gap, a grain-textured wall to 225 px.
    An edge found at the wall's outer edge (225 px) has the ring of gaps 23-25 px inside it,
    deep enough for find_wall's rule to refuse the edge; one found at the inner edge (201 px)
    has no ring inside it that the rule would take."""
    from shearzone.piv.calibration import INNER_RING_DEPTH_MIN, INNER_RING_Z_MIN

    img = _grain_disc(rng, r_grains=200.0, r_wall=225.0, gap_px=2.0)
    outer = wall_edge.Wall((250.0, 250.0), 225.0, 0.2, 100, blur_px=1.0)
    ring = wall_edge.inner_ring(img, outer, grain_px=3.0)
    assert ring is not None
    assert 199.0 <= ring.radius_px <= 203.0  # the gap's ring, within its 2 px and the blur
    # the gap is 0.1 against grains of 0.1-0.6 covering half the surface: about 40 % deep,
    # all round; its z (12-58 over four draws) varies with the band's robust scatter
    assert ring.depth_rel > 0.3 and ring.worst_eighth_rel > 0.25 * ring.depth_rel
    assert ring.z >= INNER_RING_Z_MIN and ring.depth_rel >= INNER_RING_DEPTH_MIN
    inner = wall_edge.Wall((250.0, 250.0), 201.0, 0.2, 100, blur_px=1.0)
    ring = wall_edge.inner_ring(img, inner, grain_px=3.0)
    assert ring is not None
    # a random packing has no concentric ring: its deepest dip is its noise's (2.1-3.4 over
    # the four draws; the independent renderer's right walls read at most 4.9)
    assert ring.z < INNER_RING_Z_MIN


@pytest.mark.parametrize("grain_mm", [0.0, -1.0, float("nan"), 150.0])
def test_calibrate_refuses_an_impossible_grain_size(grain_mm: float) -> None:
    # the grain size sizes the gap at a dark wall and the inner-ring check's band: a size
    # that is not a positive length below the cell's radius is an input error, not a guess
    from shearzone.errors import InputError
    from shearzone.piv.calibration import calibrate

    with pytest.raises(InputError, match="grain_diameter_mm"):
        calibrate(np.zeros((64, 64), np.float32), cell_radius_mm=100.0, grain_diameter_mm=grain_mm)

"""The wall's step fitted in all sectors at once is the per-sector least-squares fit."""

from __future__ import annotations

import numpy as np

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

"""The peak search batched over a ring's lags gives the numbers of lag by lag, bit for bit."""

from __future__ import annotations

import numpy as np

from shearzone.piv import PivParams
from shearzone.piv.correlation import correlation_peak, correlation_peaks
from shearzone.piv.rings import lag_estimate, lag_estimates


def _cross(rng: np.random.Generator, n_lags: int, n_blocks: int, nk: int) -> np.ndarray:
    """Cross-spectra of a texture shifted by a different angle per lag and block, plus noise."""
    k = np.arange(nk)
    shift = 0.01 * (1 + np.arange(n_lags))[:, None, None] + 1e-3 * rng.standard_normal(
        (n_lags, n_blocks, 1)
    )
    power = np.exp(-k / 40.0)
    noise = rng.standard_normal((n_lags, n_blocks, nk)) + 1j * rng.standard_normal(
        (n_lags, n_blocks, nk)
    )
    return power * np.exp(-1j * k * shift) + 0.05 * noise


def test_batched_peaks_equal_one_by_one(rng: np.random.Generator) -> None:
    p = PivParams()
    for nk in (17, 150, 401):
        c = _cross(rng, 6, 8, nk)
        w = (np.arange(nk) >= 1).astype(float)
        npairs = np.full((6, 8), 5)
        npairs[2, 3] = 0  # a block without pairs
        npairs[4] = 0  # a lag without pairs
        power = float(np.sum(w * np.exp(-np.arange(nk) / 40.0) ** 2))
        total = c.sum(axis=1)
        norms = npairs.sum(axis=1) * power + 1.0
        batch = correlation_peaks(total, w, norms)
        for li in range(6):
            assert batch[li] == correlation_peak(total[li], w, float(norms[li]))
        ests = lag_estimates(c, npairs, w, power, p)
        for li in range(6):
            one = lag_estimate(c[li], npairs[li], w, power, p)
            assert np.array_equal(
                [ests[li].shift, ests[li].err, ests[li].strength, ests[li].ratio],
                [one.shift, one.err, one.strength, one.ratio],
                equal_nan=True,
            )
            assert ests[li].ok == one.ok
        assert not ests[4].ok and np.isnan(ests[4].shift)
        assert any(e.ok for e in ests)  # the test exercises valid peaks too

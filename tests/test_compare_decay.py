"""The exponential tail of omega0 against H or P."""

from __future__ import annotations

import math

import numpy as np
import pytest

from shearzone.compare.decay import fit_exponential_decay


def test_exact_exponential_recovered():
    x = np.linspace(0.1, 0.5, 9)
    fit = fit_exponential_decay(x, 0.03 * np.exp(-7.0 * x))
    assert fit.alpha == pytest.approx(7.0, rel=1e-10)
    assert fit.amplitude == pytest.approx(0.03, rel=1e-10)


def test_zero_points_dropped_and_tail_selected():
    x = np.array([0.0, 0.1, 0.2, 0.3, 0.4, 0.5])
    y = np.array([5.0, 0.02, 0.02 * math.exp(-1.0), 0.02 * math.exp(-2.0), 0.0, -1e-4])
    fit = fit_exponential_decay(x, y, x_min=0.05)
    assert fit.n_used == 3  # x=0 is before the tail; 0 and negative cannot enter a log fit
    assert fit.alpha == pytest.approx(10.0, rel=1e-10)


def test_stated_error_matches_scatter(rng):
    """With given errors the alpha error must match the spread over repeated noisy data."""
    x = np.linspace(0.1, 0.5, 8)
    truth = 0.03 * np.exp(-6.0 * x)
    err = 0.05 * truth
    alphas, errs, chis = [], [], []
    for _ in range(400):
        fit = fit_exponential_decay(x, truth + rng.normal(0, err), omega0_err=err)
        alphas.append(fit.alpha)
        errs.append(fit.alpha_err)
        chis.append(fit.reduced_chi2)
    # 400 repeats: the standard deviation is known to ~4 % (1/sqrt(2*400)); allow 12 %.
    assert np.std(alphas) == pytest.approx(np.median(errs), rel=0.12)
    assert np.mean(chis) == pytest.approx(1.0, abs=0.1)


def test_a_tail_down_in_its_errors_is_fitted_without_bias(rng):
    # the tail (0.0137) is below its error (0.02): a fit of ln omega0 weighted by
    # (omega0 / err)^2 read alpha 5.31 for 6 here (mean z -1.18, 8.5 % beyond 3 sigma), as noise
    # that pushes a point up makes it weigh more, and one that pushes it below 0 drops it
    x = np.linspace(0.1, 0.6, 8)
    truth = 0.5 * np.exp(-6.0 * x)
    err = np.full(x.size, 0.02)
    z = []
    for _ in range(300):
        fit = fit_exponential_decay(x, truth + rng.normal(0, err), omega0_err=err)
        assert fit.n_used == x.size  # zero and negative values count: omega0 is small there
        z.append((fit.alpha - 6.0) / fit.alpha_err)
    z = np.array(z)
    # 300 draws: RMS z known to ~4 %, its mean to ~0.06
    assert math.sqrt(np.mean(z**2)) == pytest.approx(1.0, abs=0.2)
    assert abs(np.mean(z)) < 0.3


def test_too_few_points_is_nan():
    fit = fit_exponential_decay(np.array([0.1, 0.2]), np.array([0.01, 0.0]))
    assert math.isnan(fit.alpha) and fit.n_used == 1

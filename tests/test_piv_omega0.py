"""omega0's error parts, checked against the errors they say they cover (drawn, not footage).

The disk's peak is a weighted mean of its rings (``DiskPeak.kappa``), so each error part can be
drawn exactly: rings with independent Gaussian errors of known size, many times over, and the
stated error compared with the scatter it produces. Tolerances are set by the number of draws.
"""

from __future__ import annotations

import numpy as np
import pytest

from shearzone.piv.halves import SamplingScatter
from shearzone.piv.omega0 import correction_gain, nonrigid_correction
from shearzone.piv.uncertainty import disk_error

EDGES = np.arange(0.0, 12.0, 1.0)  # 1 mm rings, as PivParams' default
R = 0.5 * (EDGES[:-1] + EDGES[1:])
#: the peak's weights: texture energy ~ r^2 times the disk's taper (4-6 mm), as disk_peak does
KAPPA = R**2 * np.clip((6.0 - R) / 2.0, 0.0, 1.0)
#: ring errors growing towards the axis, as a ring's pixels fall (1/r)
SIGMA = 0.01 / R
#: polar samples times r^2 (px^2) at 0.4 mm/px: two rows of one sample per px of circumference
PIXELS_R2 = 2 * (2 * np.pi * R / 0.4) * (R / 0.4) ** 2
N_DRAWS = 4000  # the variance of N_DRAWS draws is known to sqrt(2 / N_DRAWS) = 2.2 %


def _draws(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Per draw: the disk's peak (the kappa-weighted mean) and its non-rigid correction."""
    w = KAPPA / KAPPA.sum()
    valid = np.ones(len(R), dtype=int)
    peak, corr = np.empty(N_DRAWS), np.empty(N_DRAWS)
    for k in range(N_DRAWS):
        omega = 1.0 + SIGMA * rng.standard_normal(len(R))
        peak[k] = w @ omega
        corr[k] = nonrigid_correction(EDGES, omega, SIGMA, valid, KAPPA)[0]
    return peak, corr


def test_correction_is_its_influence_on_the_rings():
    # the correction is linear in the rings' omega: influence @ omega, to rounding
    rng = np.random.default_rng(1)
    omega = 1.0 + 0.1 * R**2 / 100 + 0.01 * rng.standard_normal(len(R))
    valid = np.ones(len(R), dtype=int)
    valid[-1] = 0
    corr, _, influence = nonrigid_correction(EDGES, omega, SIGMA, valid, KAPPA)
    assert influence[-1] == 0.0
    assert corr == pytest.approx(float(influence @ np.where(valid == 1, omega, 0.0)), abs=1e-12)
    # a rigid centre needs no correction: the influence sums to zero over the rings
    assert float(influence.sum()) == pytest.approx(0.0, abs=1e-9)


def test_omega0_error_with_the_correction_is_the_error_it_makes():
    """peak + correction scatters as the peak's variance times correction_gain; the peak's and
    the correction's variances added as if independent understate it (the test can tell)."""
    peak, corr = _draws(np.random.default_rng(2))
    valid = np.ones(len(R), dtype=int)
    _, corr_err, influence = nonrigid_correction(EDGES, np.ones(len(R)), SIGMA, valid, KAPPA)
    var_peak = disk_error(SIGMA, KAPPA) ** 2
    assert float(np.var(peak)) == pytest.approx(var_peak, rel=0.08)  # 3.5 sigma of the draws
    actual = float(np.var(peak + corr))
    gain = correction_gain(KAPPA, influence, SIGMA**2)
    assert actual == pytest.approx(var_peak * gain, rel=0.08)
    assert actual > 1.15 * (var_peak + corr_err**2)
    # the ratio needs only the rings' relative errors
    assert correction_gain(KAPPA, influence, 7.0 * SIGMA**2) == pytest.approx(gain, rel=1e-12)
    assert correction_gain(KAPPA, np.zeros(len(R)), SIGMA**2) == 1.0


def test_disk_sampling_error_pools_rings_in_pixel_units():
    # exact draws: var(omega) N r^2 the same K on every ring -> each ring's error, and the
    # disk's is their weighted mean (one error the rings share)
    pixels_r2 = PIXELS_R2
    k_true = 3e-3
    var = k_true / pixels_r2
    ss = SamplingScatter(np.zeros(len(R)), var, 0.01 * var, pixels_r2)
    w = KAPPA / KAPPA.sum()
    inner = KAPPA > 0
    want = float(np.sum(w[inner] * np.sqrt(k_true / pixels_r2[inner])))
    assert ss.disk(KAPPA) == pytest.approx(want, rel=1e-12)
    # not clear of its noise: 0, as a ring's
    assert SamplingScatter(np.zeros(len(R)), var, 10 * var, pixels_r2).disk(KAPPA) == 0.0
    # a ring whose draw is missing (one polar row) leaves the pool, not the disk
    var_nan = var.copy()
    var_nan[2] = np.nan
    ss_nan = SamplingScatter(np.zeros(len(R)), var_nan, 0.01 * var_nan, pixels_r2)
    assert ss_nan.disk(KAPPA) == pytest.approx(want, rel=1e-12)


def test_disk_sampling_error_covers_the_error_it_makes():
    """The disk's rings share their sampling error (the grains' frozen texture): one Gaussian
    draw a disk, each ring's share its own size. Each ring's one-draw variance estimate (the
    square of an independent draw of the same size, as the even-minus-odd rows give) feeds the
    pool. Over many discs the peak's error over the stated one: RMS near 1 and at most 5 %
    beyond 3 (the rule); the pool of 9 draws makes z t-like. Were the rings' errors
    independent instead, the stated error is conservative (RMS z well under 1)."""
    rng = np.random.default_rng(3)
    pixels_r2 = PIXELS_R2
    sd = np.sqrt(2e-3 / pixels_r2)
    w = KAPPA / KAPPA.sum()
    z, z_indep = np.empty(N_DRAWS), np.empty(N_DRAWS)
    for k in range(N_DRAWS):
        shared = sd * rng.standard_normal()
        indep = sd * rng.standard_normal(len(R))
        draw = (sd * rng.standard_normal(len(R))) ** 2
        ss = SamplingScatter(np.zeros(len(R)), draw, 1e-3 * draw, pixels_r2)
        z[k] = (w @ shared) / ss.disk(KAPPA)
        z_indep[k] = (w @ indep) / ss.disk(KAPPA)
    # the pooled draw's square root is biased low a little (Jensen): RMS a few % over 1
    assert 0.9 < np.sqrt(np.mean(z**2)) < 1.2
    assert np.mean(np.abs(z) > 3) < 0.05
    # independent rings: the shared error overstates the disk's by about sqrt(N_eff)
    assert np.sqrt(np.mean(z_indep**2)) < 0.8


def test_a_disk_that_barely_moved_is_flagged_and_a_still_one_is_not() -> None:
    """omega0_frozen: the disk's texture moved under FROZEN_DISK_PX over the film while omega0
    is clear of 0. 0.2 mm/px, a 10 s film: omega0 = 2e-4 rad/s moves the 5 mm edge by
    2e-4 * 10 * 5 / 0.2 = 0.05 px."""
    from types import SimpleNamespace

    from shearzone.piv.profile import FROZEN_DISK_PX, _frozen_disk

    kw = dict(span_s=10.0, mm_per_px=0.2, radius_mm=5.0)
    moved = _frozen_disk(SimpleNamespace(omega0=2e-4, omega0_err=2e-5), **kw)
    assert moved == pytest.approx(0.05)
    # the same disk at rest within its error (|omega0| < 2 errors): a still disk makes no
    # frozen error, so no flag; nor where the texture moved FROZEN_DISK_PX or more
    assert _frozen_disk(SimpleNamespace(omega0=2e-4, omega0_err=1.5e-4), **kw) is None
    fast = FROZEN_DISK_PX / (10.0 * 5.0 / 0.2)  # rad/s that moves the edge FROZEN_DISK_PX
    assert _frozen_disk(SimpleNamespace(omega0=1.01 * fast, omega0_err=1e-6), **kw) is None
    assert _frozen_disk(SimpleNamespace(omega0=0.99 * fast, omega0_err=1e-6), **kw) is not None
    assert _frozen_disk(SimpleNamespace(omega0=float("nan"), omega0_err=1e-6), **kw) is None

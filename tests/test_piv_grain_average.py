"""The radial average over a grain (shearzone.piv.grain_average) on ring estimates built from its
model: each ring reads the grains it cuts turning at ``omega r_g / r``, chord-weighted."""

from __future__ import annotations

import numpy as np
import pytest

from shearzone.piv import PivParams
from shearzone.piv.grain_average import grain_average, grain_kernel


def _rings(n: int = 90, w: float = 1.0):
    edges = np.arange(n + 1) * w + 5.0
    return edges, 0.5 * (edges[:-1] + edges[1:])


def _chord_readings(r: np.ndarray, d: float, seed: int) -> np.ndarray:
    """omega/Omega each ring reads on rigid rotation (omega = 1) when its texture is the chords
    of randomly placed grains of diameter d that translate with their centres."""
    rng = np.random.default_rng(seed)
    lo, hi = r[0] - d, r[-1] + d
    num = np.zeros(len(r))
    den = np.zeros(len(r))
    for _ in range(8):  # angular positions do not matter to a ring: only the grains' radii
        r_g = rng.uniform(lo, hi, size=int(3 * (hi - lo) / d))
        t = rng.uniform(0.5, 1.5, size=len(r_g))  # each grain's texture contrast
        x = (r[:, None] - r_g[None, :]) / (d / 2)
        c = np.sqrt(np.clip(1 - x**2, 0, None)) * t[None, :]
        num += (c * (r_g[None, :] / r[:, None])).sum(axis=1)
        den += c.sum(axis=1)
    return num / den


def test_identity_for_grains_up_to_two_rings_wide():
    edges, r = _rings()
    om = 1 + 0.01 * np.sin(r)
    valid = np.ones(len(r), dtype=np.int8)
    ga = grain_average(edges, om, 0.01 * np.ones(len(r)), valid, grain_diameter_mm=2.0)
    # the neighbours at +-w get the weight sqrt(1 - 1) = 0: nothing changes, exactly
    assert ga.kernel_mm == 0.0
    np.testing.assert_array_equal(ga.omega, om)
    np.testing.assert_array_equal(ga.noise_gain, 1.0)


def test_kernel_rows_sum_to_one_over_valid_rings():
    _, r = _rings(20)
    valid = np.ones(20, dtype=np.int8)
    valid[7] = 0
    k = grain_kernel(r, valid, 6.0)
    np.testing.assert_allclose(k[valid == 1].sum(axis=1), 1.0)
    assert not k[:, 7].any() and not k[7].any()  # a ring not measured neither gives nor gets


def test_a_parabola_is_kept_in_the_interior():
    edges, r = _rings()
    om = 0.9 + 2e-3 * (r - 40) - 3e-4 * (r - 40) ** 2
    valid = np.ones(len(r), dtype=np.int8)
    ga = grain_average(edges, om, np.zeros(len(r)), valid, grain_diameter_mm=6.0)
    # beyond the kernel's half width (3 mm) and the parabola's window (6 mm) from the ends the
    # kernel's bias c sum(K x^2) is removed exactly (round-off of sums of ~10 terms of order 1)
    inner = (r > r[0] + 9) & (r < r[-1] - 9)
    np.testing.assert_allclose(ga.omega[inner], om[inner], atol=1e-12)
    # near the ends the narrowed kernel's curvature varies from ring to ring, so the fitted c
    # is a little off: measured 3.1e-5, 0.3 % of c d^2 (1.1e-2 here); 1e-4 allows 1 %
    np.testing.assert_allclose(ga.omega, om, atol=1e-4)


@pytest.mark.parametrize("d", [4.0, 6.0, 9.0])
def test_the_chord_sawtooth_mostly_cancels(d):
    edges, r = _rings()
    valid = np.ones(len(r), dtype=np.int8)
    before, after = [], []
    for seed in range(4):
        om = _chord_readings(r, d, seed)
        ga = grain_average(edges, om, np.zeros(len(r)), valid, grain_diameter_mm=d)
        before.append(np.sqrt(np.mean((om - 1) ** 2)))
        after.append(np.sqrt(np.mean((ga.omega - 1) ** 2)))
    # measured on this model: the average leaves 0.49-0.68 of the sawtooth's RMS (seeds 0-3);
    # 0.8 is above that and clearly below no effect (1)
    assert np.mean(after) < 0.8 * np.mean(before), (before, after)


def test_the_parameter_turns_it_off():
    assert PivParams().grain_average is True
    assert PivParams(grain_average=False).as_attrs()["piv_grain_average"] == 0

"""The error terms the block scatter cannot see (:mod:`shearzone.piv.uncertainty`)."""

from __future__ import annotations

import numpy as np

from shearzone.piv.uncertainty import grain_sampling_error


def test_grain_sampling_slope_at_the_edge_of_the_measured_rings() -> None:
    """At the inner edge of the measured part of a tail where omega halves across each 1 mm
    ring (fast motion: the inner rings are beyond the search range), the slope is the local one,
    not one flattened by filling the unmeasured rings with the first measured value (issue 9: the
    first valid rings read 3.5 sigma off; the old slope there was 4 times too small)."""
    edges = np.arange(0.0, 101.0, 1.0)
    r = 0.5 * (edges[:-1] + edges[1:])
    k = np.log(2.0)  # omega halves per mm
    omega = np.exp(-k * (r - 75.0))
    valid = (r > 75).astype(float)
    d = 2.0
    err = grain_sampling_error(edges, omega, valid, grain_diameter_mm=d)
    first = int(np.argmax(valid))
    sl = slice(first, first + 3)
    # the documented scatter of the mean radius a ring sees: (w + d) / sqrt(12 N)
    n = 0.8 * ((edges[1:] + d / 2) ** 2 - (edges[:-1] - d / 2) ** 2) / (d * d / 4)
    expected = k * omega * (1.0 + d) / np.sqrt(12 * n)
    # a parabola through 3 samples of a convex exponential on one side reads the slope at the
    # edge 0.9-1.3 times the true one; the flattened slope of before gave 0.2-0.5
    ratio = err[sl] / expected[sl]
    assert np.all(ratio > 0.7) and np.all(ratio < 1.6), ratio
    assert np.all(np.isnan(err[valid == 0]))

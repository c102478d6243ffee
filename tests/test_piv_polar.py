"""Polar unwrapping, the sub-pixel peak, and the bias of the interpolation (measured here)."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
import scipy.fft

from shearzone.piv import correlation_peak, polar_grid, ring_spectra, unwrap_polar
from shearzone.piv.accumulate import accumulate_pairs, lag_schedule


def _blobs(rng: np.random.Generator, size: int, center: tuple[float, float], n: int = 2500):
    """Gaussian blobs (sigma 1.5-3 px) at polar positions: renderable exactly at any rotation."""
    rad = np.sqrt(rng.uniform(0, (0.45 * size) ** 2, n))
    ang = rng.uniform(0, 2 * np.pi, n)
    sig = rng.uniform(1.5, 3.0, n)
    amp = rng.uniform(0.5, 1.0, n)

    def render(alpha: float) -> np.ndarray:
        img = np.zeros((size, size), np.float32)
        x = center[0] + rad * np.cos(ang + alpha)
        y = center[1] + rad * np.sin(ang + alpha)
        for xi, yi, si, ai in zip(x, y, sig, amp, strict=True):
            x0, y0 = int(xi) - 16, int(yi) - 16
            xx = np.arange(x0, x0 + 33)
            yy = np.arange(y0, y0 + 33)
            g = ai * np.exp(-((xx[None, :] - xi) ** 2 + (yy[:, None] - yi) ** 2) / (2 * si * si))
            img[max(y0, 0) : y0 + 33, max(x0, 0) : x0 + 33] += g[max(-y0, 0) :, max(-x0, 0) :]
        return img

    return render


@pytest.mark.parametrize("frac", [0.0, 0.1, 0.25, 0.5, 0.77])
def test_peak_is_exact_for_a_circular_shift(frac: float, rng: np.random.Generator) -> None:
    """Newton on the correlation polynomial has no peak-shape bias at any sub-sample offset."""
    n = 256
    sig = scipy.fft.irfft(
        scipy.fft.rfft(rng.standard_normal(n)) * np.exp(-np.arange(n // 2 + 1) / 30), n
    )
    shift = 3 + frac  # samples
    k = np.arange(n // 2 + 1)
    a = scipy.fft.rfft(sig)
    b = a * np.exp(-2j * np.pi * k * shift / n)
    w = ((k >= 1) & (k < n // 2)).astype(float)
    cross = np.conj(a) * b
    pk = correlation_peak(cross, w, float(np.sum(w * np.abs(a) ** 2)))
    assert pk.converged and not pk.at_edge
    assert pk.shift_rad == pytest.approx(2 * np.pi * shift / n, abs=1e-10)
    assert pk.strength == pytest.approx(1.0, abs=1e-9)


def test_peak_flags_edge_and_ambiguity() -> None:
    n = 64
    k = np.arange(n // 2 + 1)
    w = ((k >= 1) & (k < n // 2)).astype(float)
    # a shift of almost half a turn is outside a quarter-turn search range
    cross = np.exp(-2j * np.pi * k * 0.45)
    pk = correlation_peak(cross, w, float(w.sum()), max_shift_fraction=0.25)
    assert pk.at_edge
    # a texture periodic at 4 samples has four equal peaks
    cross = np.zeros(n // 2 + 1, complex)
    cross[16] = 1.0
    pk = correlation_peak(cross, w, 1.0)
    assert pk.ratio > 0.99


def test_lag_schedule() -> None:
    sched = lag_schedule(60, n_blocks=8, min_pairs_per_block=2, pair_step_fraction=1 / 8)
    lags = [s[0] for s in sched]
    assert lags == [1, 2, 4, 8, 16, 32]
    assert all(n >= 16 for _, _, n in sched)
    assert lag_schedule(10, n_blocks=8, min_pairs_per_block=2) == []


def test_grid_geometry() -> None:
    g = polar_grid((50.0, 40.0), 0.5, np.arange(0, 11.0, 1.0), (81, 101))
    assert g.n_rings == 10
    assert np.all(g.inside)
    img = np.fromfunction(lambda y, x: x + 0 * y, (81, 101), dtype=np.float32)
    strips = unwrap_polar(img, g)
    # x along a row of ring 3 follows cx + r cos(theta) (pixel-centre convention)
    row = strips[3][0]
    r = g.row_radius_px[g.ring_rows(3)][0]
    theta = 2 * np.pi * np.arange(len(row)) / len(row)
    np.testing.assert_allclose(row, 50.0 + r * np.cos(theta), atol=1e-3)
    g2 = polar_grid((5.0, 40.0), 0.5, np.arange(0, 11.0, 1.0), (81, 101))
    assert not g2.inside[-1]


def test_every_ring_of_the_measurement_has_two_rows() -> None:
    # 1 mm rings at 0.5 mm/px are 2 px wide, under 2.25 row spacings of 1.5 px: one row each
    # unless two are asked for, as the measurement does (profile.MIN_ROWS_PER_RING), so that the
    # even and odd rows can measure the sampling scatter (halves.py)
    from shearzone.piv.profile import MIN_ROWS_PER_RING

    edges = np.arange(0, 11.0, 1.0)
    one = polar_grid((50.0, 40.0), 0.5, edges, (81, 101), row_spacing_px=1.5)
    two = polar_grid((50.0, 40.0), 0.5, edges, (81, 101), row_spacing_px=1.5, min_rows=2)
    assert MIN_ROWS_PER_RING == 2
    assert np.all(one.n_rows == 1) and np.all(two.n_rows == 2)
    # the two rows split the ring evenly: at a quarter and three quarters of its width
    for i in range(two.n_rings):
        rr = two.row_radius_px[two.ring_rows(i)] * 0.5  # mm
        np.testing.assert_allclose(rr, edges[i] + np.array([0.25, 0.75]), atol=1e-9)
    # rings wide enough for two rows or more are not touched
    wide = polar_grid((50.0, 40.0), 0.25, edges, (161, 201), row_spacing_px=1.5, min_rows=2)
    base = polar_grid((50.0, 40.0), 0.25, edges, (161, 201), row_spacing_px=1.5)
    np.testing.assert_array_equal(wide.n_rows, base.n_rows)


def _relative_errors(render, grid, alpha, interpolation, min_wavelength_px, rings):
    a_img, b_img = render(0.0), render(alpha)

    def spec(img):
        out = np.empty(grid.n_spec, np.complex64)
        for i, st in enumerate(unwrap_polar(img, grid, interpolation=interpolation)):
            nk = int(grid.n_k[i])
            o = int(grid.spec_offset[grid.row_start[i]])
            out[o : o + st.shape[0] * nk] = scipy.fft.rfft(st, axis=1)[:, :nk].ravel()
        return out

    nrs = int(grid.ring_offset[-1])
    acc = np.zeros((1, nrs), complex)
    store = np.stack([spec(a_img), spec(b_img)])
    accumulate_pairs(acc, np.zeros(nrs), store, [0], [0], 1, grid)
    acc = acc[0]
    errs = []
    for i in rings:
        c = acc[grid.ring_offset[i] : grid.ring_offset[i + 1]]
        k = np.arange(len(c))
        rc = grid.centers_mm[i] / grid.mm_per_px
        w = ((k >= 1) & (k <= 2 * np.pi * rc / min_wavelength_px)).astype(float)
        errs.append(correlation_peak(c, w, 1.0).shift_rad / alpha - 1)
    return np.array(errs)


def test_interpolation_bias_measured(rng: np.random.Generator) -> None:
    """Exact rotations of a blob texture, unwrapped by bilinear and by OpenCV's bicubic remap.

    Measured here (300 px frame, shifts of 0.25 px at r = 100 px): relative errors of the shift
    of a few 1e-4 with bilinear sampling and the 5 px band used by default, and bicubic no
    better (so the default stays bilinear, which is faster): RMS 6.0e-4 and 7.6e-4 with 11-smooth
    ring lengths, 5.9e-4 and 5.6e-4 with the 5-smooth ones used since (the order of the two
    flips with the angular sampling; bicubic never gains more than a few %). The bounds are
    about 3x the measured values.
    """
    size = 300
    center = (149.3, 150.4)
    render = _blobs(rng, size, center)
    grid = polar_grid(center, 0.5, np.arange(5.0, 66.0, 5.0), (size, size), min_wavelength_px=5)
    alpha = 0.25 / 100.0
    rings = list(range(grid.n_rings))
    lin = _relative_errors(render, grid, alpha, cv2.INTER_LINEAR, 5.0, rings)
    cub = _relative_errors(render, grid, alpha, cv2.INTER_CUBIC, 3.0, rings)
    assert np.sqrt(np.mean(lin**2)) < 2e-3
    assert np.abs(lin).max() < 5e-3
    assert np.sqrt(np.mean(cub**2)) > 0.8 * np.sqrt(np.mean(lin**2))


def test_ring_spectra_layout(rng: np.random.Generator) -> None:
    g = polar_grid((30.0, 30.0), 1.0, np.arange(0, 25.0, 4.0), (61, 61))
    img = rng.random((61, 61)).astype(np.float32)
    spec = ring_spectra(img, g)
    strips = unwrap_polar(img, g)
    i = 3
    o = int(g.spec_offset[g.row_start[i]])
    nk = int(g.n_k[i])
    want = np.fft.rfft(strips[i], axis=1)[:, :nk]
    np.testing.assert_allclose(
        spec[o : o + want.size].reshape(want.shape), want, rtol=1e-4, atol=1e-3
    )


def test_prefilter_chosen_by_grain_size_without_a_spectrum() -> None:
    from shearzone.piv import PivParams

    p = PivParams()
    assert p.prefilter_for(5.0) == pytest.approx(0.9)  # 5-7 px grains: pixel locking
    assert p.prefilter_for(9.0) == 0.0  # our 1000 px footage: unchanged
    assert PivParams(prefilter_sigma_px=0.0).prefilter_for(5.0) == 0.0


def test_prefilter_chosen_from_the_measured_spectrum(rng) -> None:
    import cv2

    from shearzone.piv import PivParams
    from shearzone.piv.spectrum import measure_texture_spectrum

    p = PivParams()
    spots = np.zeros((300, 300))
    pts = rng.integers(0, 300, (2, 2000))
    spots[pts[0], pts[1]] = 1.0
    # soft blobs (sigma 3 px): nothing under 4 px wavelength, so no prefilter whatever the
    # nominal grain size says
    soft = measure_texture_spectrum(cv2.GaussianBlur(spots, (0, 0), 3.0), (150, 150), radius_px=500)
    assert p.prefilter_for(5.0, soft) == 0.0
    # hard-edged blobs (sigma 0.5 px): much power under 4 px, so a prefilter even for a nominal
    # 20 px grain; a sigma given by the user wins
    sharp = measure_texture_spectrum(
        cv2.GaussianBlur(spots, (0, 0), 0.5), (150, 150), radius_px=500
    )
    assert 0.6 <= p.prefilter_for(20.0, sharp) <= 0.9
    assert PivParams(prefilter_sigma_px=0.2).prefilter_for(20.0, sharp) == 0.2


def test_texture_error_grows_for_small_grains() -> None:
    from shearzone.piv import PivParams

    p = PivParams()
    assert p.texture_error_for(9.0) == pytest.approx(p.texture_error)  # as calibrated
    assert p.texture_error_for(20.0) == pytest.approx(p.texture_error)  # never below
    # measured on independent footage: 2.3-2.7e-2 at 5 px grains
    assert 1.8e-2 < p.texture_error_for(5.0) < 2.5e-2
    assert p.texture_error_for(3.0) == p.texture_error_for(5.0)  # capped


def _reference_accumulation(store, pairs, grid, n_targets, odd_only=False):
    """Plain numpy: per ring, sum over its rows of conj(A) B (only the odd rows: the second of
    every two, with `odd_only`), and of |B|^2 of the later frames."""
    nrs = int(grid.ring_offset[-1])
    cross = np.zeros((n_targets, nrs), complex)
    power = np.zeros(nrs)
    for a_slot, target, b_slot in pairs:
        for i in range(grid.n_rings):
            nk = int(grid.n_k[i])
            o = int(grid.ring_offset[i])
            for row in range(int(grid.row_start[i]), int(grid.row_start[i + 1])):
                if odd_only and (row - int(grid.row_start[i])) % 2 == 0:
                    continue
                s = int(grid.spec_offset[row])
                a = store[a_slot, s : s + nk].astype(complex)
                b = store[b_slot, s : s + nk].astype(complex)
                cross[target, o : o + nk] += np.conj(a) * b
    for b_slot in sorted({p[2] for p in pairs}):
        for i in range(grid.n_rings):
            nk = int(grid.n_k[i])
            o = int(grid.ring_offset[i])
            for row in range(int(grid.row_start[i]), int(grid.row_start[i + 1])):
                s = int(grid.spec_offset[row])
                power[o : o + nk] += np.abs(store[b_slot, s : s + nk].astype(complex)) ** 2
    return cross, power


def test_production_kernel_matches_numpy(rng: np.random.Generator) -> None:
    """The fastmath kernel that runs in production (accumulate_pairs) against plain numpy.

    Several pairs sharing their later frame, some into the same target row, on random spectra
    of a real grid. fastmath reorders the sums in float32 products accumulated in complex128:
    agreement to 1e-5 relative to the largest value is what float32 inputs allow.
    """
    g = polar_grid((40.2, 39.7), 0.5, np.arange(0, 18.0, 1.5), (81, 81))
    imgs = rng.random((4, 81, 81)).astype(np.float32)
    store = np.stack([ring_spectra(im, g) for im in imgs])
    nrs = int(g.ring_offset[-1])
    got_c = np.zeros((3, nrs), complex)
    got_p = np.zeros(nrs)
    accumulate_pairs(got_c, got_p, store, [0, 1, 2], [0, 2, 2], 3, g)
    accumulate_pairs(got_c, got_p, store, [0], [1], 2, g)
    want_c, want_p = _reference_accumulation(
        store, [(0, 0, 3), (1, 2, 3), (2, 2, 3), (0, 1, 2)], g, 3
    )
    scale = np.abs(want_c).max()
    np.testing.assert_allclose(got_c, want_c, rtol=0, atol=1e-5 * scale)
    np.testing.assert_allclose(got_p, want_p, rtol=0, atol=1e-5 * want_p.max())
    assert np.abs(got_c[1]).max() > 0 and np.abs(got_c[2]).max() > 0  # every target was hit


def test_odd_rows_are_accumulated_alone(rng: np.random.Generator) -> None:
    """The odd rows' accumulator (the halves of halves.py) holds the same sums over the second
    of every two rows of each ring, and the whole-ring accumulator is unchanged by it (same
    float32 tolerance as above)."""
    g = polar_grid((40.2, 39.7), 0.5, np.arange(0, 18.0, 1.5), (81, 81))
    assert np.any(np.diff(g.row_start) >= 2)  # rings with two rows or more: halves exist
    imgs = rng.random((3, 81, 81)).astype(np.float32)
    store = np.stack([ring_spectra(im, g) for im in imgs])
    nrs = int(g.ring_offset[-1])
    got_c, got_odd, got_p = np.zeros((2, nrs), complex), np.zeros((2, nrs), complex), np.zeros(nrs)
    accumulate_pairs(got_c, got_p, store, [0, 1], [0, 1], 2, g, cross_odd=got_odd)
    pairs = [(0, 0, 2), (1, 1, 2)]
    want_c, _ = _reference_accumulation(store, pairs, g, 2)
    want_odd, _ = _reference_accumulation(store, pairs, g, 2, odd_only=True)
    scale = np.abs(want_c).max()
    np.testing.assert_allclose(got_c, want_c, rtol=0, atol=1e-5 * scale)
    np.testing.assert_allclose(got_odd, want_odd, rtol=0, atol=1e-5 * scale)
    assert 0 < np.abs(got_odd).max() < np.abs(got_c).max()


def test_padded_table_and_direct_fft_match_plain_numpy(rng: np.random.Generator) -> None:
    """The sample table padded to FFT_LANES rows per ring, and pocketfft called directly
    (rfft_rows), against plain numpy on random data.

    Per ring the stored spectra equal ``np.fft.rfft`` of the ring's own rows in float64 (the
    float32 transform's rounding: 1e-6 of the largest value allows that and nothing more);
    ``rfft_rows`` equals ``scipy.fft.rfft`` bit for bit.
    """
    from shearzone.piv.polar import FFT_LANES, rfft_rows

    g = polar_grid((40.3, 41.1), 0.5, np.arange(0, 19.0, 1.5), (83, 81), row_spacing_px=1.3)
    img = rng.random((83, 81)).astype(np.float32)
    assert np.all(g.n_rows_table % FFT_LANES == 0) and np.all(g.n_rows_table >= g.n_rows)
    assert np.any(g.n_rows_table > g.n_rows)  # some rings are padded
    assert any(len(blk[4]) > 1 for blk in g.fft_blocks)  # rings of 2 rows go in pairs
    spec = ring_spectra(img, g)
    strips = unwrap_polar(img, g)
    for i, st in enumerate(strips):
        nr, nk = st.shape[0], int(g.n_k[i])
        o = int(g.spec_offset[g.row_start[i]])
        got = spec[o : o + nr * nk].reshape(nr, nk)
        want = np.fft.rfft(st.astype(np.float64), axis=1)[:, :nk]
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-6 * np.abs(want).max())
        block = np.zeros((int(g.n_rows_table[i]), st.shape[1]), np.float32)
        block[:nr] = st
        np.testing.assert_array_equal(rfft_rows(block), scipy.fft.rfft(block, axis=1))
    for a, b, nrt, nt, rings in g.fft_blocks:  # every FFT block lies inside the sample table
        assert b <= g.map_x.size and b - a == nrt * nt
        assert sum(nr for _, nr, _, _ in rings) <= nrt < sum(nr for _, nr, _, _ in rings) + 4


def test_block_refinement_and_lobe_kernel_match_the_plain_path(rng: np.random.Generator) -> None:
    """refine_peaks_grid (every block of every lag in one numba call) against refine_peak block
    by block, and the numba lobe walk of correlation_peak against a plain numpy walk, on random
    spectra.

    Same operations in the same order, no fastmath: equal to the last bit (tolerance 0).
    """
    from shearzone.piv.correlation import _outside_lobe_max, refine_peak, refine_peaks_grid

    nk = 120
    k = np.arange(nk)
    shifts = np.array([0.013, 0.026])  # two lags, each started from its own peak
    base = np.exp(-2j * np.pi * k[None, None, :] * shifts[:, None, None]) * np.exp(-k / 40.0)
    blocks = base + 0.3 * (rng.standard_normal((2, 8, nk)) + 1j * rng.standard_normal((2, 8, nk)))
    w = ((k >= 1) & (k < 100)).astype(float)
    use = np.ones((2, 8), dtype=bool)
    use[1, 3] = False  # a block without pairs is not refined
    dphi = 2 * np.pi / (8 * nk)
    phi, ok = refine_peaks_grid(blocks, w, 2 * np.pi * shifts, use, dphi)
    for li in range(2):
        for b in range(8):
            if not use[li, b]:
                assert np.isnan(phi[li, b]) and not ok[li, b]
                continue
            want = refine_peak(blocks[li, b], w, 2 * np.pi * shifts[li], dphi)
            assert (phi[li, b], bool(ok[li, b])) == want
    for _ in range(20):
        f = np.cumsum(rng.standard_normal(256))
        j = int(np.argmax(f))
        lo = hi = j
        while f[(lo - 1) % 256] < f[lo] and (lo - 1) % 256 != j:
            lo = (lo - 1) % 256
        while f[(hi + 1) % 256] < f[hi] and (hi + 1) % 256 != j:
            hi = (hi + 1) % 256
        lobe = np.zeros(256, bool)
        lobe[[(j + d) % 256 for d in range((hi - j) % 256 + 1)]] = True
        lobe[[(j - d) % 256 for d in range((j - lo) % 256 + 1)]] = True
        best, n_rest = _outside_lobe_max(f, j)
        assert n_rest == (~lobe).sum()
        assert best == (f[~lobe].max() if n_rest else -np.inf)


@pytest.mark.parametrize("sigma", [0.0, 0.9])
def test_ring_spectra_of_counts_equal_those_of_float(sigma, rng: np.random.Generator) -> None:
    # the prefilter reads 8-bit counts directly (two float32 passes) instead of a float32 copy
    # blurred by cv2.GaussianBlur: the same kernel, so the spectra agree to float32 rounding
    # (1e-6 relative per sample, summed over a ring of ~150 samples: 1e-5 of the largest mode)
    g = polar_grid((30.0, 30.0), 1.0, np.arange(0, 25.0, 4.0), (61, 61), prefilter_sigma_px=sigma)
    img = rng.integers(0, 255, (61, 61), dtype=np.uint8)
    want = ring_spectra(img.astype(np.float32), g)
    got = ring_spectra(img, g)
    scale = np.abs(want).max()
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-5 * scale)
    if sigma > 0:  # and the float32 path is OpenCV's own Gaussian blur
        k = 2 * int(np.ceil(3 * sigma)) + 1
        blurred = cv2.GaussianBlur(img.astype(np.float32), (k, k), sigma)
        g0 = polar_grid((30.0, 30.0), 1.0, np.arange(0, 25.0, 4.0), (61, 61))
        np.testing.assert_allclose(want, ring_spectra(blurred, g0), rtol=0, atol=1e-5 * scale)

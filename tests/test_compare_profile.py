"""R_s and delta from a profile: shear-rate peak/variance and the error-function fit."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr
from scipy.signal import lfilter
from scipy.special import ndtr

from shearzone.compare.profile import band_end_deviations, erf_profile, fit_erf, shear_rate_zone
from shearzone.compare.summary import zone_summary

R = np.arange(0.25, 100.0, 0.5)  # ring centres every 0.5 mm, as a PIV run with 0.5 mm rings


@pytest.mark.parametrize("R_s, delta", [(60.0, 8.0), (70.0, 3.0), (45.0, 15.0)])
@pytest.mark.parametrize("amplitude", [1.0, 0.03])
def test_shear_rate_zone_recovers_erf_parameters(R_s, delta, amplitude):
    zone = shear_rate_zone(R, erf_profile(R, R_s, delta, amplitude))
    # Peak: the parabolic refinement of a sampled Gaussian is good to a few 1e-3 of the spacing.
    assert zone.R_s_mm == pytest.approx(R_s, abs=0.01)
    # Width: a 4-sigma window keeps 99.7 % of the variance (-0.13 % in delta); the Savitzky-Golay
    # smoothing preserves second moments; sampling at 0.5 mm adds < 0.1 % for delta >= 3 mm.
    assert zone.delta_mm == pytest.approx(delta, rel=0.004)


def test_fit_erf_recovers_parameters_and_reports_residual():
    w = erf_profile(R, 61.0, 7.5, 0.97)
    fit = fit_erf(R, w)
    assert fit.R_s_mm == pytest.approx(61.0, abs=1e-6)
    assert fit.delta_mm == pytest.approx(7.5, rel=1e-6)
    assert fit.amplitude == pytest.approx(0.97, rel=1e-6)
    assert fit.residual_rms < 1e-9


def test_noisy_profile_errors_are_honest(rng):
    """The fit's stated one-sigma errors cover the true parameters at the expected rate."""
    sigma = 0.002
    pulls = []
    for _ in range(40):
        w = erf_profile(R, 60.0, 8.0, 1.0) + rng.normal(0, sigma, R.size)
        fit = fit_erf(R, w, omega_norm_err=np.full(R.size, sigma))
        pulls.append((fit.R_s_mm - 60.0) / fit.R_s_err_mm)
        pulls.append((fit.delta_mm - 8.0) / fit.delta_err_mm)
    # 80 pulls of unit variance: the RMS lies within 0.75..1.3 with > 99 % probability.
    assert 0.75 < np.sqrt(np.mean(np.square(pulls))) < 1.3


def test_shear_rate_zone_on_noisy_profile(rng):
    w = erf_profile(R, 60.0, 8.0, 1.0) + rng.normal(0, 0.0015, R.size)
    zone = shear_rate_zone(R, w)
    # Noise 0.0015 on 0.5 mm rings, measured over 300 seeds: R_s 60.005 +- 0.22 mm, delta
    # 7.986 +- 0.091 mm (bias -0.2 %, spread 1.1 %). Four sigma of each, plus the bias.
    assert zone.R_s_mm == pytest.approx(60.0, abs=0.9)
    assert zone.delta_mm == pytest.approx(8.0, rel=0.05)


def test_asymmetric_zone_differs_from_erf_fit():
    """A skewed zone: the shear-rate estimator follows the peak, the erf fit the mean."""
    s = np.where(R < 60, np.exp(-0.5 * ((R - 60) / 3.0) ** 2), np.exp(-0.5 * ((R - 60) / 9.0) ** 2))
    w = 1 - np.cumsum(s) / s.sum()
    zone = shear_rate_zone(R, w)
    fit = fit_erf(R, w)
    # The peak smoothing trades noise for a pull toward the long tail: +0.63 mm here (see
    # shear_rate_zone); the erf fit is pulled by over 2 mm.
    assert zone.R_s_mm == pytest.approx(60.6, abs=0.1)
    assert fit.R_s_mm > 62.0  # pulled toward the long outer tail
    assert fit.residual_rms > 0.005  # and the erf shape does not fit


def test_no_zone_gives_nan():
    flat = np.zeros_like(R)
    assert math.isnan(shear_rate_zone(R, flat).R_s_mm)
    assert math.isnan(fit_erf(R, flat).R_s_mm)


@pytest.mark.parametrize("end", ["wall", "axis"])
def test_a_zone_cut_by_the_end_of_the_profile_is_nan_and_the_erf_fit_sees_it(end):
    # the variance is taken over R_s +- 4 sigma (sigma = delta / sqrt 2); cut by the profile's
    # last ring (99.75 mm) or by the 5 mm inner end of r_range_mm it used to read delta low
    # without a word (6.08 +- 0.07 mm for a true 8 at R_s = 95)
    delta = 8.0

    def at(k):  # R_s k widths from that end
        return 99.75 - k * delta if end == "wall" else 5.0 + k * delta

    cut = shear_rate_zone(R, erf_profile(R, at(1.5), delta, 1.0))
    assert math.isnan(cut.R_s_mm) and math.isnan(cut.delta_mm)
    assert "reaches the end of the profile" in cut.note and "error-function fit" in cut.note
    fit = fit_erf(R, erf_profile(R, at(1.5), delta, 1.0))
    assert fit.delta_mm == pytest.approx(delta, rel=1e-4)
    # just inside (the window cut at 2.5 widths, 3.5 sigma): kept, and right; the cut alone
    # makes a Gaussian zone's width 0.2 % low, within the 1 % the rule allows
    inside = shear_rate_zone(R, erf_profile(R, at(2.5), delta, 1.0))
    assert inside.delta_mm == pytest.approx(delta, rel=0.01)
    assert inside.R_s_mm == pytest.approx(at(2.5), abs=0.01 * delta)


def test_invalid_rings_are_ignored():
    w = erf_profile(R, 60.0, 8.0, 1.0)
    valid = np.ones(R.size, int)
    valid[::7] = 0
    w_bad = w.copy()
    w_bad[::7] = 5.0  # garbage where invalid
    zone = shear_rate_zone(R, w_bad, valid=valid)
    assert zone.R_s_mm == pytest.approx(60.0, abs=0.05)


@pytest.mark.slow
@pytest.mark.parametrize("noise", [0.0015, 0.005])
def test_shear_rate_zone_error_matches_scatter(noise):
    """The resampled errors must be the errors the estimator actually makes."""
    est, stated = [], []
    for seed in range(60):
        w = erf_profile(R, 60.0, 8.0, 1.0) + np.random.default_rng(seed).normal(0, noise, R.size)
        z = shear_rate_zone(R, w, omega_norm_err=np.full(R.size, noise), seed=seed)
        est.append((z.R_s_mm, z.delta_mm))
        stated.append((z.R_s_err_mm, z.delta_err_mm))
    actual = np.std(est, axis=0)
    # 60 seeds know a spread to ~9 % and each stated error comes from 32 copies (~13 %); the
    # resampling adds its noise to the data's, so it may overstate by up to ~20 % (measured:
    # 0.195 vs 0.202 mm and 0.096 vs 0.089 mm at 0.0015). Allow a factor 0.7..1.45.
    ratio = np.median(stated, axis=0) / actual
    assert np.all((ratio > 0.7) & (ratio < 1.45)), ratio


def test_shear_rate_zone_says_nan_where_noise_swamps_it(rng):
    # Measured over 80 seeds: at noise 0.02 it answers about half the time, with honest errors
    # (stated/actual 1.0 in R_s, 1.2 in delta; without errors, unguarded, the estimate is off by
    # 5 mm RMS); at noise 0.05 it never answers, where the unguarded R_s is 17.6 mm RMS off.
    for seed in range(5):
        noisy = np.random.default_rng(seed).normal(0, 0.05, R.size)
        w = erf_profile(R, 60.0, 8.0, 1.0) + noisy
        z = shear_rate_zone(R, w, omega_norm_err=np.full(R.size, 0.05))
        assert math.isnan(z.R_s_mm) and math.isnan(z.delta_mm)


def test_noisy_axis_rings_do_not_capture_the_peak():
    """A PIV ring at the axis holds few pixels: its jump must not be taken for the zone."""
    r = np.arange(0.5, 100.0, 1.0)
    w = erf_profile(r, 70.0, 6.5, 1.0)
    w[0] = 1.23  # measured: the 0.5 mm ring of a 500 px demo frame, error 0.135
    err = np.full(r.size, 5e-4)
    err[:5] = [0.135, 0.041, 0.022, 0.017, 0.007]
    z = shear_rate_zone(r, w, omega_norm_err=err)
    assert z.R_s_mm == pytest.approx(70.0, abs=0.05)
    # Without the errors, the default range r >= 5 mm still keeps the axis ring out.
    assert shear_rate_zone(r, w).R_s_mm == pytest.approx(70.0, abs=0.05)


def test_exact_zero_errors_keep_their_rings():
    """A model profile's error is exactly 0 where every band agrees; those rings stay in."""
    r = np.arange(0.0, 100.0, 2.0)
    w = erf_profile(r, 70.7, 1.8, 1.0)
    err = np.where((w > 1e-6) & (w < 1 - 1e-6), 1e-3, 0.0)
    z = shear_rate_zone(r, w, omega_norm_err=err)
    assert z.R_s_mm == pytest.approx(70.7, abs=0.3)  # a zone of one lattice cell (2 mm)


def test_errors_growing_with_shear_rate_keep_the_zone(rng):
    """PIV errors grow with |d omega/dr|: the zone's rings must not be taken for outliers."""
    r = np.arange(0.5, 100.0, 1.0)
    w = erf_profile(r, 60.0, 8.0, 1.0)
    s = np.exp(-(((r - 60.0) / 8.0) ** 2))
    err = 2e-4 + 3.3e-3 * s  # measured shape: 2e-4 off the zone, 3.5e-3 at its centre
    z = shear_rate_zone(r, w + rng.normal(0, 1, r.size) * err, omega_norm_err=err)
    # A global outlier rule drops the zone's rings here: R_s 58.1 +- 1.7 mm for a true 60.
    assert z.R_s_mm == pytest.approx(60.0, abs=3 * z.R_s_err_mm)
    assert z.R_s_err_mm < 0.8 and z.delta_mm == pytest.approx(8.0, rel=0.03)


# ---------------------------------------------------------------- model profiles: bands
def _band_profile(rng, *, closed, mu=60.0, sd=6.0, n_bands=20_000, rho=0.95, dr=1.0):
    """A model-like surface profile from a chain of bands, with an exact truth.

    Each band is closed (no surface turns) with probability `closed`, else it ends at a
    Gaussian radius N(mu, sd) and the surface turns inside it; consecutive bands are correlated
    (AR(1) latent variables, autocorrelation time about (1 + rho)/(1 - rho) bands), as a
    model's chain is. The profile is the fraction of bands turning each column, its error by
    batch means. Truth: the shear rate is (1 - closed) times the Gaussian density, so
    R_s = mu and delta = sqrt(2) sd exactly.
    """
    r = np.arange(0.5 * dr, 100.0, dr)
    a = math.sqrt(1 - rho**2)

    def ar1():
        eps = rng.standard_normal(n_bands)
        eps[0] /= a  # stationary start
        return lfilter([a], [1.0, -rho], eps)

    is_open = ndtr(ar1()) >= closed
    end = np.where(is_open, mu + sd * ar1(), -1.0)
    turns = r[None, :] < end[:, None]
    batches = turns.reshape(50, -1, r.size).mean(axis=1)
    return r, turns.mean(axis=0), batches.std(axis=0, ddof=1) / math.sqrt(50)


def test_band_end_deviations_have_the_covariance_of_band_ends(rng):
    """Copies of a profile of N independent bands vary as an empirical survival function."""
    r = np.arange(0.5, 100.0, 1.0)
    n_bands, open_frac = 400, 0.4
    surv = open_frac * (1 - ndtr((r - 60.0) / 6.0))
    err = np.sqrt(surv * (1 - surv) / n_bands)
    dev = band_end_deviations(surv, err, 4000, rng)
    i, j = np.searchsorted(r, [55.0, 62.0])
    exact = (surv[j] - surv[i] * surv[j]) / n_bands  # Cov(S(r_i), S(r_j)), r_i < r_j
    # 4000 copies: the sample (co)variances scatter by about sqrt(2/4000) = 2 % relative.
    assert np.cov(dev[:, i], dev[:, j])[0, 1] == pytest.approx(exact, rel=0.1)
    assert dev[:, i].std() == pytest.approx(err[i], rel=0.05)
    # Inside the zone no band ends (S changes by 5e-12): every copy is flat there too.
    k, m = np.searchsorted(r, [10.0, 20.0])
    np.testing.assert_allclose(dev[:, k], dev[:, m], rtol=0, atol=1e-10)


@pytest.mark.parametrize("closed", [0.5, 0.9])
def test_partial_slip_model_profiles_have_a_zone_and_honest_errors(rng, closed):
    """omega0 = 0.5 and 0.1: R_s and delta finite, within their errors of the exact truth."""
    found = []
    for k in range(8):
        r, w, err = _band_profile(rng, closed=closed)
        z = shear_rate_zone(r, w, omega_norm_err=err, error_structure="band_ends", seed=k)
        assert math.isfinite(z.R_s_mm) and math.isfinite(z.delta_mm), z.note
        found.append((z.R_s_mm, z.delta_mm, z.R_s_err_mm, z.delta_err_mm))
    a = np.array(found)
    scatter, stated = a[:, :2].std(axis=0, ddof=1), a[:, 2:].mean(axis=0)
    truth = np.array([60.0, 6.0 * math.sqrt(2)])
    # The mean of 8 estimates lies within 3 of its standard errors (from the scatter) plus
    # 0.3 mm for the estimator's own bias on 1 mm columns.
    assert np.all(np.abs(a[:, :2].mean(axis=0) - truth) < 3 * scatter / math.sqrt(8) + 0.3)
    # Stated errors are neither too small nor wildly large. Eight realisations estimate a
    # scatter to about +-25 %. Copies of independent bands are rougher than a correlated
    # chain's profile, so the stated R_s errors are conservative: 1.5-2.5 times the scatter
    # on such chains, delta's 0.9-1.5 times (20 realisations each, bench_compare_model.py;
    # 0.9-1.3 times for independent bands).
    assert np.all(stated > 0.6 * scatter) and np.all(stated < 4.0 * scatter)


def test_independent_and_band_end_resampling_agree_without_correlation():
    """Exact zero errors give zero spreads either way; bad structures are refused."""
    r = np.arange(0.5, 100.0, 1.0)
    w = erf_profile(r, 60.0, 8.0, 0.4)
    z = shear_rate_zone(r, w, omega_norm_err=np.zeros(r.size), error_structure="band_ends")
    assert z.R_s_err_mm == 0.0 and z.R_s_mm == shear_rate_zone(r, w).R_s_mm
    with pytest.raises(Exception, match="error_structure"):
        shear_rate_zone(r, w, omega_norm_err=np.zeros(r.size), error_structure="chains")


def _model_dataset(r, w, err):
    return xr.Dataset(
        {
            "omega_norm": ("r", w, {"units": "1", "long_name": "surface omega / Omega"}),
            "omega_norm_err": ("r", err, {"units": "1", "long_name": "its error"}),
        },
        coords={"r": ("r", r, {"units": "mm", "long_name": "radius"})},
        attrs={"variant": "fluctuating", "fill_height_mm": 20.25, "pressure_ratio": 0.0},
    )


def test_compare_rows_of_model_profiles_are_finite_or_say_why(rng):
    r, w, err = _band_profile(rng, closed=0.6)
    row = zone_summary(_model_dataset(r, w, err))
    assert math.isfinite(row["R_s_mm"]) and math.isfinite(row["R_s_err_mm"]), row["notes"]
    assert row["R_s_mm"] == pytest.approx(60.0, abs=4 * row["R_s_err_mm"])
    assert row["notes"] == ""
    closed = zone_summary(_model_dataset(r, np.zeros(r.size), np.zeros(r.size)))
    assert math.isnan(closed["R_s_mm"]) and "does not decrease" in closed["notes"]


def test_model_profile_with_too_few_bands_is_nan_and_says_what_to_do():
    """Open bands 0.5 %, about one effective open band: the zone is not resolved."""
    # Fixed seed: of seeds 0-9, nine give NaN; one finds R_s = 60.1 mm with its error.
    r, w, err = _band_profile(np.random.default_rng(0), closed=0.995, rho=0.99)
    row = zone_summary(_model_dataset(r, w, err))
    assert math.isnan(row["R_s_mm"]) and math.isnan(row["delta_mm"])
    assert "more --bands" in row["notes"]

"""Statistical errors of correlated band sequences."""

from __future__ import annotations

import numpy as np
import scipy.fft as sp_fft


def integrated_autocorr_times(x: np.ndarray, *, c: float = 5.0) -> np.ndarray:
    """Integrated autocorrelation time of each column of `x` (steps, i.e. bands).

    ``tau = 1 + 2 sum_{t=1}^{M} rho(t)`` with Sokal's automatic window: the smallest M with
    ``M >= c * tau(M)``. ``tau = 1`` for uncorrelated samples; NaN for a constant column. The
    estimate is biased low unless the series is much longer than tau (say 50 tau).
    """
    x = np.asarray(x, dtype=float)
    if x.ndim == 1:
        x = x[:, None]
    n = x.shape[0]
    out = np.full(x.shape[1], np.nan)
    if n < 2:
        return out
    y = x - x.mean(axis=0)
    var = np.einsum("ij,ij->j", y, y) / n
    live = var > 1e-300
    if not live.any():
        return out
    nfft = sp_fft.next_fast_len(2 * n, real=True)
    f = sp_fft.rfft(y[:, live], nfft, axis=0)
    acf = sp_fft.irfft(f * np.conj(f), nfft, axis=0)[:n]
    acf /= acf[0]
    taus = 2.0 * np.cumsum(acf, axis=0) - 1.0
    ok = np.arange(n)[:, None] >= c * taus
    idx = np.where(ok.any(axis=0), np.argmax(ok, axis=0), n - 1)
    out[live] = np.maximum(taus[idx, np.arange(taus.shape[1])], 1.0 / n)
    return out


def integrated_autocorr_time(x: np.ndarray, *, c: float = 5.0) -> float:
    """Integrated autocorrelation time of the series `x` (see :func:`integrated_autocorr_times`)."""
    return float(integrated_autocorr_times(np.asarray(x, dtype=float).ravel(), c=c)[0])


def mean_and_error(x: np.ndarray) -> tuple[float, float, float]:
    """``(mean, standard error, tau)`` of a correlated series; error 0 for a constant series."""
    x = np.asarray(x, dtype=float)
    tau = integrated_autocorr_time(x)
    if not np.isfinite(tau):
        return float(x.mean()), 0.0, float("nan")
    return float(x.mean()), float(np.sqrt(x.var() * tau / x.size)), tau


def means_and_errors(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Column-wise :func:`mean_and_error` of a (steps, columns) array."""
    x = np.asarray(x, dtype=float)
    tau = integrated_autocorr_times(x)
    err = np.where(np.isfinite(tau), np.sqrt(x.var(axis=0) * np.nan_to_num(tau) / x.shape[0]), 0)
    return x.mean(axis=0), err, tau

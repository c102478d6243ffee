"""Statistical errors of correlated band sequences."""

from __future__ import annotations

import numpy as np


def integrated_autocorr_time(x: np.ndarray, *, c: float = 5.0) -> float:
    """Integrated autocorrelation time of the series `x`, in steps (bands).

    ``tau = 1 + 2 sum_{t=1}^{M} rho(t)`` with Sokal's automatic window: the smallest M with
    ``M >= c * tau(M)``. ``tau = 1`` for uncorrelated samples; NaN for a constant series.
    """
    x = np.asarray(x, dtype=float)
    n = x.size
    if n < 2:
        return float("nan")
    y = x - x.mean()
    var = float(np.dot(y, y)) / n
    if var <= 1e-300:
        return float("nan")
    nfft = 1 << int(np.ceil(np.log2(2 * n)))
    f = np.fft.rfft(y, nfft)
    acf = np.fft.irfft(f * np.conj(f), nfft)[:n]
    acf /= acf[0]
    taus = 2.0 * np.cumsum(acf) - 1.0
    m = np.arange(n)
    ok = m >= c * taus
    idx = int(np.argmax(ok)) if ok.any() else n - 1
    return float(max(taus[idx], 1.0 / n))


def mean_and_error(x: np.ndarray) -> tuple[float, float, float]:
    """``(mean, standard error, tau)`` of a correlated series; error 0 for a constant series."""
    x = np.asarray(x, dtype=float)
    tau = integrated_autocorr_time(x)
    if not np.isfinite(tau):
        return float(x.mean()), 0.0, float("nan")
    return float(x.mean()), float(np.sqrt(x.var() * tau / x.size)), tau

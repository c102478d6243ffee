"""Shared pieces of the model benchmarks: readings of the fluctuating band, zone statistics."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np

from shearzone.model import (
    FluctuatingBand,
    FluctuationParameters,
    ModelParameters,
    StrengthDistribution,
    fluctuating_band,
)

RC_MM = 75.0


@dataclass(frozen=True)
class Reading:
    """A modelling reading of the fluctuating band: P(mu) and the renewal set."""

    name: str
    distribution: StrengthDistribution
    renewal_radius: int  # 0: the band's grains only

    def fluct(self, bands: int, *, seed: int = 0, chains: int = 4) -> FluctuationParameters:
        return FluctuationParameters(
            bands=bands,
            burn_in=max(200, bands // 10),
            seed=seed,
            chains=chains,
            distribution=self.distribution,
            renewal="neighbours" if self.renewal_radius else "path",
            renewal_radius=max(self.renewal_radius, 1),
        )


#: The literal reading of the paper and of Török et al. (2007): uniform strengths, the band's
#: grains renewed.
LITERAL = Reading("literal: uniform[0,1), band renewed", StrengthDistribution(kind="uniform"), 0)


def gamma_reading(shape: float, radius: int) -> Reading:
    """A reading of the gamma family (mean 1) with renewal radius `radius` grains."""
    return Reading(
        f"gamma(k={shape:g}), radius {radius}",
        StrengthDistribution(kind="gamma", shape=shape, mean=1.0),
        radius,
    )


@dataclass(frozen=True)
class ZoneStats:
    """Surface statistics of a fluctuating-band run (mm where a length)."""

    omega0: float
    omega0_err: float
    open_fraction: float
    R_s_mm: float  # mean radius where the open bands meet the surface
    R_s_err_mm: float
    delta_mm: float  # sqrt(2) x their standard deviation (the erf width of a Gaussian spread)
    delta_err_mm: float
    tau_bands: float
    bands_per_tau: float
    seconds: float


def zone_stats(res: FluctuatingBand, seconds: float) -> ZoneStats:
    """Zone statistics of `res` with errors from the integrated autocorrelation time."""
    rs = res.surface_radii_mm()
    n = res.n_bands
    tau = res.tau_surface_radius if math.isfinite(res.tau_surface_radius) else 1.0
    tau = max(tau, 1.0)
    if rs.size >= 10:
        neff = max(rs.size / tau, 1.0)
        sd = float(rs.std())
        R_s, R_err = float(rs.mean()), sd / math.sqrt(neff)
        delta, d_err = math.sqrt(2.0) * sd, math.sqrt(2.0) * sd / math.sqrt(2.0 * neff)
    else:
        R_s = R_err = delta = d_err = math.nan
    return ZoneStats(
        omega0=res.omega0_norm,
        omega0_err=res.omega0_norm_err,
        open_fraction=1.0 - res.closed_fraction,
        R_s_mm=R_s,
        R_s_err_mm=R_err,
        delta_mm=delta,
        delta_err_mm=d_err,
        tau_bands=tau,
        bands_per_tau=n / tau / max(len(res.end_columns), 1),
        seconds=seconds,
    )


def solve(params: ModelParameters, reading: Reading, bands: int, *, seed: int = 0) -> ZoneStats:
    """Run the fluctuating band for `reading` and return its zone statistics."""
    t0 = time.perf_counter()
    res = fluctuating_band(params, reading.fluct(bands, seed=seed), progress=False)
    return zone_stats(res, time.perf_counter() - t0)


def params_for(
    h_ratio: float, pressure_ratio: float, mu_rel: float, refine: int | None, stencil: int, **kw
) -> ModelParameters:
    """The paper's cell (R = 100, R_c = 75 mm, d = 2 mm unless given) at H = h_ratio R_c."""
    base = ModelParameters(
        fill_height_mm=round(h_ratio * RC_MM, 2),
        pressure_ratio=pressure_ratio,
        mu_rel=mu_rel,
        refine=refine,
        stencil=stencil,
    )
    return replace(base, **kw) if kw else base


def agree(a: float, b: float, ea: float, eb: float, tol: float) -> bool:
    """True when `a` and `b` differ by at most `tol` plus twice their combined error (or both
    are NaN: nothing to compare, e.g. no open band in either)."""
    if math.isnan(a) and math.isnan(b):
        return True
    if math.isnan(a) or math.isnan(b):
        return False
    return abs(a - b) <= tol + 2.0 * math.hypot(ea, eb)


def rounded(x: float, nd: int = 4) -> float:
    return float(np.round(x, nd)) if math.isfinite(x) else math.nan

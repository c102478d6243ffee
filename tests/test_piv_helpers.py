"""Helpers for the PIV accuracy tests: compare a piv dataset with the generator's truth.nc."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr


def ring_truth(ds: xr.Dataset, truth: xr.Dataset) -> np.ndarray:
    """The exact omega/Omega averaged over each ring (area weighted), from truth.nc."""
    rt = truth.r.values
    wt = truth.omega_norm.values
    out = []
    for a, b in ds.r_bounds.values:
        m = (rt >= a) & (rt <= b)
        out.append(np.sum(wt[m] * rt[m]) / np.sum(rt[m]) if m.sum() > 1 else np.interp(a, rt, wt))
    return np.array(out)


def ring_z(ds: xr.Dataset, folder: Path) -> tuple[np.ndarray, np.ndarray]:
    """Valid mask and (measured - true) / stated error per ring, against `folder`/truth.nc."""
    truth = xr.open_dataset(folder / "truth.nc")
    om = abs(ds.attrs["omega_drive"])
    z = (ds.omega_norm.values - ring_truth(ds, truth)) / (ds.omega_err.values / om)
    return ds.valid.values == 1, z


def beyond_3_sigma(ds: xr.Dataset, folder: Path) -> float:
    """The share of valid rings whose error exceeds 3 stated sigma."""
    ok, z = ring_z(ds, folder)
    return float(np.mean(np.abs(z[ok]) > 3))


def evaluate(ds: xr.Dataset, truth: xr.Dataset, lo: float = 5.0, hi: float = 95.0) -> dict:
    """RMS error of omega/Omega over lo..hi mm, valid share, omega0 error, z-scores, calibration."""
    sel = ((ds.r >= lo) & (ds.r <= hi)).values
    ok = ds.valid.values == 1
    om = abs(float(ds.attrs["omega_drive"]))
    err = ds.omega_norm.values - ring_truth(ds, truth)
    z = err / (ds.omega_err.values / om)
    t0 = float(truth.omega0_norm)
    return {
        "rms": float(np.sqrt(np.nanmean(err[sel & ok] ** 2))),
        "valid": float(ok[sel].mean()),
        "omega0_abs": float(ds.omega0_norm) - t0,
        "omega0_rel": (float(ds.omega0_norm) - t0) / t0 if t0 else np.nan,
        "omega0_z": (float(ds.omega0_norm) - t0) / (float(ds.omega0_err) / om),
        "z": z[sel & ok],
        "dcx": ds.attrs["center_px_x"] - float(truth.center_px_x),
        "dcy": ds.attrs["center_px_y"] - float(truth.center_px_y),
        "dscale": ds.attrs["mm_per_px"] / float(truth.mm_per_px) - 1,
    }

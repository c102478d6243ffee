"""The noise floor: error of omega(r) and omega0 against sensor noise, beside the bound it sets.

Synthetic footage from :mod:`shearzone.data_synthetic` at 1000 x 1000 px (500 x 500 with
``--quick``), 1 % flicker, read noise 0-4 % of full scale (plus the default shot noise), for three
bottoms at a fixed number of frames: ``rough`` (R_s = 60 mm, delta = 8 mm, 60 frames), ``smooth``
(R_s = 30 mm, delta = 15 mm, A = 0.03 so omega0 = 0.03 Omega, 400 frames) and ``still`` (A = 0, 60
frames), as ``bench_piv``. For each: the RMS of omega/Omega minus the ring-averaged truth over the
valid rings with centres in 5..95 mm and the error of omega0, for

- ours (:func:`shearzone.piv.run_piv`, axis and scale given);
- a plain ring cross-correlation of the same frames (:func:`plain_ring_xcorr`): each frame
  unwrapped with ``cv2.warpPolar``, every ring's angular strip cross-correlated by FFT with the
  frame ``lag`` later (one lag for all rings: about 4 px at the fastest ring, at most half the
  frames), the peak refined by a three-point Gaussian fit, averaged over all pairs;
- the bound (:func:`oracle_bound`): the Cramer-Rao bound of a rigid rotation of each ring, for an
  observer who knows the noise-free texture's gradient and the noise, and who estimates the
  texture too (so the information is ``sum_t (t - mean t)^2`` times the texture's angular
  gradient energy over the pixel variance; ``var(omega) >= 1 / (sum_p (r g_theta)^2 / sigma_p^2
  * sum_t (t - tbar)^2)`` per ring, ``g_theta`` the tangential image gradient, ``sigma_p^2`` the
  read, shot and 8-bit quantisation variance of pixel p). It is the floor for the noise alone: it
  leaves out the grain-sampling and texture-change terms that ours adds to ``omega_err``, and
  the flicker (one gain per frame, negligible information). The gradient is taken by FFT
  (:func:`spectral_gradient`), as the band-limited image's own.

The bound counts only the pixels whose centres lie in the ring. :func:`oracle_estimate` checks
it: an efficient estimator that knows the texture, run on the same frames, scatters at the bound
(still frames, 1000 px, 2 % noise, seeds 302-307: RMS of error over bound 0.98 +- 0.03 over the
rings). Read one pixel more each side and it scatters at 0.82 of it: bilinear sampling and a
prefilter read pixels just outside a ring, so an unbiased estimator may undercut this bound a
little. The RMS over the rings 5..95 mm is dominated by the innermost rings, whose bound is
largest (errors grow as r^-1.5 inwards), so one seed's RMS scatters by 10-30 %; the ring-by-ring
ratio to the bound (``*_over_bound_rms``) is the steadier measure of efficiency.

Targets (issue 9): at 2 % noise and 1 % flicker on 1000 x 1000 px, smooth bottom RMS <= 5e-5,
still frames <= 1e-4, and clearly ahead of the plain ring cross-correlation. The chart goes to
``bench/results/noise_floor.png``, the rows to ``bench/results/noise_floor.json``.

``--still-study`` (:func:`still_study`) runs the still case on six seeds beside slow rigid
rotations (omega/Omega = 1e-3 and 1e-2) to tell a locked peak (biased towards zero shift) from an
efficient one; rows in ``bench/results/noise_floor_still_study*.json``.
"""

from __future__ import annotations

import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import xarray as xr

sys.path.insert(0, str(Path(__file__).parent))

from _timing import RESULTS, markdown, save
from bench_piv import _ring_truth

from shearzone.compare.figures import save_figure
from shearzone.data_synthetic import Camera, ErfProfile, Look, render_frames, synthesize
from shearzone.piv import FrameSequence, run_piv

NOISES = (0.0, 0.01, 0.02, 0.03, 0.04)
FLICKER = 0.01
CASES = {
    "rough": (ErfProfile(R_s_mm=60.0, delta_mm=8.0), 60),
    "smooth": (ErfProfile(R_s_mm=30.0, delta_mm=15.0, amplitude=0.03), 400),
    "still": (ErfProfile(amplitude=0.0), 60),
}
OMEGA0_RADIUS_MM = 5.0


def oracle_bound(
    clean: np.ndarray,
    look: Look,
    *,
    center_px: tuple[float, float],
    mm_per_px: float,
    r_bounds: np.ndarray,
    n_frames: int,
    fps: float,
    omega_drive: float,
    bit_depth: int = 8,
) -> tuple[np.ndarray, float]:
    """Cramer-Rao standard error of omega/Omega per ring, and of omega0 (module docstring).

    Parameters
    ----------
    clean : ndarray
        A noise- and flicker-free frame (counts), the texture the oracle knows.
    look : Look
        Its read and shot noise set the pixel variance (fractions of full scale).
    """
    _, r_g, var, r_px = _texture_rotation(clean, look, center_px, bit_depth)
    info_px = r_g**2 / var
    r_mm = r_px * mm_per_px
    t = np.arange(n_frames, dtype=np.float64)
    st = float(np.sum((t - t.mean()) ** 2))  # frames^2
    out = np.full(len(r_bounds), np.nan)
    for i, (a, b) in enumerate(r_bounds):
        info = float(info_px[(r_mm >= a) & (r_mm < b)].sum()) * st
        if info > 0:
            out[i] = fps / np.sqrt(info) / abs(omega_drive)  # rad/frame -> omega/Omega
    info0 = float(info_px[r_mm < OMEGA0_RADIUS_MM].sum()) * st
    return out, fps / np.sqrt(info0) / abs(omega_drive)


def _texture_rotation(
    clean: np.ndarray, look: Look, center_px: tuple[float, float], bit_depth: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """What both oracles know of the texture: the clean image (fraction of full scale), r times
    its tangential gradient (per rad of rotation), each pixel's noise variance (read, shot and
    quantisation) and each pixel's radius (px)."""
    full = 2.0**bit_depth - 1
    img = clean.astype(np.float64) / full
    gy, gx = spectral_gradient(img)
    h, w = img.shape
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float64)
    dx, dy = xx - center_px[0], yy - center_px[1]
    r_g = dx * gy - dy * gx
    var = look.read_noise**2 + look.shot_noise * np.clip(img, 0, None) + 1.0 / (12 * full**2)
    return img, r_g, var, np.hypot(dx, dy)


def spectral_gradient(img: np.ndarray, pad: int = 32) -> tuple[np.ndarray, np.ndarray]:
    """d/dy and d/dx of a band-limited image by FFT (mirror-padded against edge ringing).

    Central differences would underestimate the gradient of texture near the Nyquist limit
    (by sin(k)/k: 0.64 at a 4 px wavelength), and so overstate the bound.
    """
    big = np.pad(img, pad, mode="symmetric")
    f = np.fft.rfft2(big)
    ky = 2j * np.pi * np.fft.fftfreq(big.shape[0])[:, None]
    kx = 2j * np.pi * np.fft.rfftfreq(big.shape[1])[None, :]
    gy = np.fft.irfft2(f * ky, s=big.shape)[pad:-pad, pad:-pad]
    gx = np.fft.irfft2(f * kx, s=big.shape)[pad:-pad, pad:-pad]
    return gy, gx


def oracle_estimate(
    frames: np.ndarray,
    clean: np.ndarray,
    look: Look,
    *,
    center_px: tuple[float, float],
    mm_per_px: float,
    r_bounds: np.ndarray,
    fps: float,
    omega_drive: float,
    widen_px: float = 0.0,
    bit_depth: int = 8,
) -> np.ndarray:
    """omega/Omega per ring of an efficient estimator that knows the texture: the bound's check.

    Per ring (the pixels whose centres lie in ``[a - widen_px, b + widen_px)``, in px) and frame
    t, a weighted least-squares fit of the frame to ``g_t clean + theta_t r g_theta`` (weights
    1 / pixel variance, as :func:`oracle_bound`) gives the frame's gain g_t and small rotation
    theta_t (rad); omega is the least-squares slope of theta_t over t. For rigid motion that is
    small against a grain this estimator is unbiased and its variance is the bound's, so on
    still frames ``RMS(error / bound)`` over the rings is 1 if the bound is right; with
    ``widen_px > 0`` it shows how much an estimator that also reads the pixels just outside a
    ring (as bilinear sampling and a prefilter do) may undercut the bound of the ring's own.

    Parameters
    ----------
    frames : ndarray, shape (n_frames, rows, columns)
        The frames (counts).
    clean : ndarray
        The noise- and flicker-free frame 0 (counts), the texture the estimator knows.
    look : Look
        Sets the pixel variance (fractions of full scale).
    center_px, mm_per_px, r_bounds, fps, omega_drive
        As :func:`oracle_bound` (px, mm/px, mm, 1/s, rad/s).
    widen_px : float
        Pixels read beyond each ring edge (px).

    Returns
    -------
    ndarray
        omega/Omega per ring (1), sense of the image's angle (clockwise on screen).
    """
    full = 2.0**bit_depth - 1
    img, r_g, var, r_px = _texture_rotation(clean, look, center_px, bit_depth)
    n = frames.shape[0]
    t = np.arange(n, dtype=np.float64) - (n - 1) / 2.0
    out = np.full(len(r_bounds), np.nan)
    for i, (a, b) in enumerate(r_bounds):
        m = (r_px >= a / mm_per_px - widen_px) & (r_px < b / mm_per_px + widen_px)
        if m.sum() < 3:
            continue
        sw = 1.0 / np.sqrt(var[m])
        design = np.stack([img[m] * sw, r_g[m] * sw], axis=1)
        obs = (frames[:, m].astype(np.float64) / full * sw[None, :]).T
        coef = np.linalg.lstsq(design, obs, rcond=None)[0]
        # d/dtheta of the texture turned by theta (image sense) is -r g_theta: hence the sign
        theta = -coef[1] / coef[0]  # rad, image sense, relative to frame 0
        out[i] = np.sum(t * theta) / np.sum(t * t) * fps / abs(omega_drive)
    return out


def _rms_over_bound(err: np.ndarray, bound: np.ndarray, mask: np.ndarray) -> float:
    """RMS over the rings in `mask` of the error in units of the bound (1: efficient)."""
    m = mask & np.isfinite(err) & np.isfinite(bound) & (bound > 0)
    return float(np.sqrt(np.mean((err[m] / bound[m]) ** 2))) if m.any() else float("nan")


def _weighted_mean(name: str, err: np.ndarray, bound: np.ndarray, mask: np.ndarray) -> dict:
    """Mean error over the rings in `mask` weighted by 1 / bound^2, and its standard error."""
    m = mask & np.isfinite(err) & np.isfinite(bound) & (bound > 0)
    w = 1.0 / bound[m] ** 2
    return {
        f"{name}_wmean_err": float(np.sum(w * err[m]) / np.sum(w)),
        f"{name}_wmean_se": float(1.0 / np.sqrt(np.sum(w))),
    }


def _gauss_peak(c: np.ndarray) -> float:
    """Sub-sample position of the largest value of circular `c` (three-point Gaussian fit)."""
    k = int(np.argmax(c))
    a, b, d = c[k - 1], c[k], c[(k + 1) % len(c)]
    if min(a, b, d) > 0:
        la, lb, ld = np.log(a), np.log(b), np.log(d)
        den = la - 2 * lb + ld
        off = 0.5 * (la - ld) / den if den != 0 else 0.0
    else:  # parabola when a value is not positive
        den = a - 2 * b + d
        off = 0.5 * (a - d) / den if den != 0 else 0.0
    s = k + off
    return s - len(c) if s > len(c) / 2 else s


def plain_ring_xcorr(
    frames: FrameSequence,
    *,
    center_px: tuple[float, float],
    mm_per_px: float,
    r_bounds: np.ndarray,
    fps: float,
    omega_drive: float,
    rotation_sense: str,
    lag: int,
) -> tuple[np.ndarray, float]:
    """omega/Omega per ring and omega0/Omega of the plain ring cross-correlation (docstring)."""
    r_max_px = float(r_bounds[-1, 1]) / mm_per_px
    n_r = int(np.ceil(r_max_px))
    n_theta = 1 << int(np.ceil(np.log2(2 * np.pi * r_max_px)))
    cols = [
        np.arange(int(a / mm_per_px / r_max_px * n_r), max(int(b / mm_per_px / r_max_px * n_r), 1))
        for a, b in r_bounds
    ]
    cols0 = np.arange(1, int(OMEGA0_RADIUS_MM / mm_per_px / r_max_px * n_r))
    ringsets = [*cols, cols0]

    def spectra(frame: np.ndarray) -> list[np.ndarray]:
        polar = cv2.warpPolar(
            frame,
            (n_r, n_theta),
            center_px,
            r_max_px,
            cv2.WARP_POLAR_LINEAR | cv2.INTER_LINEAR,
        )  # rows: image angle 0..2 pi, columns: radius
        out = []
        for c in ringsets:
            strip = polar[:, c].astype(np.float64)
            strip -= strip.mean(axis=0)
            out.append(np.fft.rfft(strip, axis=0))
        return out

    n = len(frames)
    lag = int(min(max(1, lag), n - 1))
    cache: dict[int, list[np.ndarray]] = {}
    shifts = np.zeros((n - lag, len(ringsets)))
    for t in range(n - lag):
        for k in (t, t + lag):
            if k not in cache:
                cache[k] = spectra(frames[k])
        for j, (f1, f2) in enumerate(zip(cache[t], cache[t + lag], strict=True)):
            c = np.fft.irfft(np.sum(np.conj(f1) * f2, axis=1), n=n_theta)
            shifts[t, j] = _gauss_peak(c)
        cache.pop(t)
    sign = -1.0 if rotation_sense == "ccw" else 1.0
    omega = sign * shifts.mean(axis=0) * 2 * np.pi / n_theta / (lag / fps) / abs(omega_drive)
    return omega[:-1], float(omega[-1])


def run_case(
    case: str,
    noise: float,
    size: tuple[int, int],
    tmp: Path,
    seed: int,
    *,
    profile: ErfProfile | None = None,
    oracle: bool = False,
) -> dict[str, Any]:
    """One row: ours, the plain correlation and the bound on one synthetic footage.

    Parameters
    ----------
    case : str
        A key of :data:`CASES` (its profile and frame count), or any label with `profile`.
    noise : float
        Read noise (fraction of full scale).
    size : (int, int)
        Frame size (px).
    tmp : Path
        Where the footage is written.
    seed : int
        Seed of the footage.
    profile : ErfProfile, optional
        The surface profile instead of the case's (60 frames unless the case has its own).
    oracle : bool
        Also run :func:`oracle_estimate` (rigid motion only; reads all frames into memory).

    Returns
    -------
    dict
        RMS errors of omega/Omega over the valid rings 5..95 mm (``*_rms``), the same in units
        of the bound ring by ring (``*_over_bound_rms``, 1: efficient; the plain RMS is
        dominated by the innermost rings, whose bound is largest, so it scatters more from seed to
        seed than this), mean errors (``*_mean_err``), omega0 errors, lags and times.
    """
    base, n = CASES.get(case, (None, 60))
    profile = profile or base
    look = Look(read_noise=noise, flicker=FLICKER)
    cam = Camera(size_px=size)
    folder = tmp / f"{case}_{noise:g}_{seed}"
    synthesize(folder, profile, n_frames=n, camera=cam, look=look, seed=seed, progress=False)
    truth = xr.open_dataset(folder / "truth.nc")
    t0 = time.perf_counter()
    ds = run_piv(folder, progress=False)
    t_ours = time.perf_counter() - t0
    om = abs(float(ds.attrs["omega_drive"]))
    r = ds.r.values
    sel = (r >= 5) & (r <= 95)
    ok = (ds.valid.values == 1) & sel
    ring_true = _ring_truth(ds, truth)
    err = ds.omega_norm.values - ring_true
    center = (float(truth.center_px_x), float(truth.center_px_y))
    mmpp = float(truth.mm_per_px)
    fps = float(truth.attrs["fps"])
    # the oracle's texture: frame 0 without noise or flicker (same seed: the same grains)
    clean_look = Look(read_noise=0.0, shot_noise=0.0, flicker=0.0)
    clean = next(render_frames(profile, frame_indices=[0], camera=cam, look=clean_look, seed=seed))
    bound, bound0 = oracle_bound(
        clean,
        look,
        center_px=center,
        mm_per_px=mmpp,
        r_bounds=ds.r_bounds.values,
        n_frames=n,
        fps=fps,
        omega_drive=om,
    )
    # plain baseline: one lag, about 4 px at the fastest ring, at most half the footage
    v_px = np.abs(truth.omega_norm.values) * truth.r.values * om / mmpp / fps
    lag = int(min(n // 2, max(1, round(4.0 / max(float(v_px.max()), 1e-12)))))
    t0 = time.perf_counter()
    plain, plain0 = plain_ring_xcorr(
        FrameSequence(folder),
        center_px=center,
        mm_per_px=mmpp,
        r_bounds=ds.r_bounds.values,
        fps=fps,
        omega_drive=om,
        rotation_sense=str(truth.attrs["rotation_sense_on_screen"]),
        lag=lag,
    )
    t_plain = time.perf_counter() - t0
    e_plain = plain - ring_true
    fin = np.isfinite(e_plain) & sel
    tr0 = float(truth.omega0_norm)
    extra: dict[str, Any] = {}
    if oracle:
        frames = np.stack([np.asarray(f) for f in FrameSequence(folder)])
        kw = dict(center_px=center, mm_per_px=mmpp, r_bounds=ds.r_bounds.values, fps=fps)
        sense = -1.0 if str(truth.attrs["rotation_sense_on_screen"]) == "ccw" else 1.0
        for wid, name in ((0.0, "oracle"), (1.0, "oracle_widened_1px")):
            est = sense * oracle_estimate(frames, clean, look, omega_drive=om, widen_px=wid, **kw)
            e_or = est - ring_true
            extra[f"{name}_rms"] = float(np.sqrt(np.nanmean(e_or[sel] ** 2)))
            extra[f"{name}_over_bound_rms"] = _rms_over_bound(e_or, bound, sel)
        del frames
    return {
        "case": case,
        "noise": noise,
        "frames": n,
        "seed": seed,
        "ours_rms": float(np.sqrt(np.mean(err[ok] ** 2))),
        "ours_valid": float(ok.sum() / sel.sum()),
        "plain_rms": float(np.sqrt(np.mean(e_plain[fin] ** 2))),
        "bound_rms": float(np.sqrt(np.nanmean(bound[sel] ** 2))),
        "ours_over_bound": float(np.sqrt(np.mean(err[ok] ** 2) / np.nanmean(bound[ok] ** 2))),
        "ours_over_bound_rms": _rms_over_bound(err, bound, ok),
        "plain_over_bound_rms": _rms_over_bound(e_plain, bound, fin),
        "ours_mean_err": float(np.mean(err[ok])),
        "plain_mean_err": float(np.mean(e_plain[fin])),
        **_weighted_mean("ours", err, bound, ok),
        **_weighted_mean("plain", e_plain, bound, fin),
        **extra,
        "ours_omega0_err": float(ds.omega0_norm) - tr0,
        "ours_omega0_stated": float(ds.omega0_err) / om,
        "plain_omega0_err": plain0 - tr0,
        "bound_omega0": bound0,
        "plain_lag": lag,
        "ours_seconds": t_ours,
        "plain_seconds": t_plain,
    }


STUDY_AMPLITUDES = (0.0, 1e-3, 1e-2)
STUDY_SEEDS = (302, 303, 304, 305, 306, 307)


def still_study(
    size: tuple[int, int] = (1000, 1000),
    seeds: tuple[int, ...] = STUDY_SEEDS,
    amplitudes: tuple[float, ...] = STUDY_AMPLITUDES,
    n_motion_seeds: int = 3,
) -> list[dict[str, Any]]:
    """Still frames over several seeds, and slow rigid rotations: is the bound right, and does
    either estimator lock on zero shift?

    At 2 % noise, 60 frames: amplitude 0 (still, with :func:`oracle_estimate`) on every seed of
    `seeds`, and rigid rotations at omega/Omega = each other amplitude (``ErfProfile`` with R_s
    far outside the cell: at 1e-3 the shift per 32-frame lag is 0.003 px at 5 mm and 0.06 px at
    95 mm) on the first `n_motion_seeds`. A correlation locked on zero shift would read a slow
    rotation low: ``*_wmean_err / amplitude`` (inverse-variance weighted over the rings) is that
    relative bias, with ``*_wmean_se / amplitude`` its standard error.
    """
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench_still_") as tmp:
        for amp in amplitudes:
            prof = ErfProfile(amplitude=0.0) if amp == 0 else ErfProfile(2000.0, 10.0, amp)
            for seed in seeds if amp == 0 else seeds[:n_motion_seeds]:
                label = "still" if amp == 0 else f"rigid_{amp:g}"
                row = run_case(label, 0.02, size, Path(tmp), seed, profile=prof, oracle=amp == 0)
                row["amplitude"] = amp
                for k in ("ours", "plain"):
                    row[f"{k}_rel_bias"] = row[f"{k}_wmean_err"] / amp if amp else float("nan")
                    row[f"{k}_rel_bias_se"] = row[f"{k}_wmean_se"] / amp if amp else float("nan")
                rows.append(row)
                print(row, file=sys.stderr, flush=True)
                shutil.rmtree(Path(tmp) / f"{label}_0.02_{seed}", ignore_errors=True)
    return rows


def study_summary(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per amplitude: RMS pooled over seeds (root of the mean square), the mean over seeds of the
    ring-by-ring RMS in units of the bound (with its standard error), and the relative bias."""
    out = []
    for amp in dict.fromkeys(r["amplitude"] for r in rows):
        rs = [r for r in rows if r["amplitude"] == amp]
        row: dict[str, Any] = {"amplitude": amp, "seeds": len(rs)}
        names = ["ours", "plain", "bound"] + (["oracle", "oracle_widened_1px"] if amp == 0 else [])
        for k in names:
            v = np.array([r[f"{k}_rms"] for r in rs])
            row[f"{k}_rms_pooled"] = float(np.sqrt(np.mean(v**2)))
            row[f"{k}_rms_seed_sd"] = float(np.std(v, ddof=1)) if len(v) > 1 else float("nan")
            if k != "bound":
                q = np.array([r[f"{k}_over_bound_rms"] for r in rs])
                row[f"{k}_over_bound"] = float(q.mean())
                row[f"{k}_over_bound_se"] = (
                    float(q.std(ddof=1) / np.sqrt(len(q))) if len(q) > 1 else float("nan")
                )
        if amp:
            for k in ("ours", "plain"):
                row[f"{k}_rel_bias"] = float(np.mean([r[f"{k}_rel_bias"] for r in rs]))
                row[f"{k}_rel_bias_se"] = float(
                    np.sqrt(np.sum([r[f"{k}_rel_bias_se"] ** 2 for r in rs])) / len(rs)
                )
        out.append(row)
    return out


def plot(rows: list[dict[str, Any]]):
    from matplotlib.figure import Figure

    cases = list(dict.fromkeys(r["case"] for r in rows))
    fig = Figure(figsize=(4 * len(cases), 6.5))
    axs = fig.subplots(2, len(cases), squeeze=False)
    for j, case in enumerate(cases):
        rs = [r for r in rows if r["case"] == case]
        x = [100 * r["noise"] for r in rs]
        ax = axs[0, j]
        ax.plot(x, [r["ours_rms"] for r in rs], "o-", label="ours")
        ax.plot(x, [r["plain_rms"] for r in rs], "s--", label="plain ring x-corr")
        ax.plot(x, [r["bound_rms"] for r in rs], "k:", label="bound (oracle CRB)")
        if case in ("smooth", "still"):
            ax.axhline(5e-5 if case == "smooth" else 1e-4, c="r", lw=0.8, label="target")
        ax.set_yscale("log")
        ax.set_title(f"{case}, {rs[0]['frames']} frames", fontsize=9)
        ax.set_ylabel("RMS error of omega/Omega (rings 5-95 mm)", fontsize=8)
        ax = axs[1, j]
        ax.plot(x, [abs(r["ours_omega0_err"]) for r in rs], "o-", label="ours |error|")
        ax.plot(x, [r["ours_omega0_stated"] for r in rs], "o:", c="C0", label="ours stated")
        ax.plot(x, [abs(r["plain_omega0_err"]) for r in rs], "s--", label="plain |error|")
        ax.plot(x, [r["bound_omega0"] for r in rs], "k:", label="bound")
        ax.set_yscale("log")
        ax.set_xlabel("read noise (% of full scale), 1 % flicker")
        ax.set_ylabel("omega0/Omega error", fontsize=8)
    axs[0, 0].legend(fontsize=7)
    axs[1, 0].legend(fontsize=7)
    return fig


def main(quick: bool = False) -> str:
    """Run the noise sweep; save rows and the chart; return the table."""
    size = (500, 500) if quick else (1000, 1000)
    noises = (0.0, 0.02, 0.04) if quick else NOISES
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench_noise_") as tmp:
        for i, case in enumerate(CASES):
            for noise in noises:
                rows.append(run_case(case, noise, size, Path(tmp), seed=300 + i))
                print(rows[-1], file=sys.stderr, flush=True)
    RESULTS.mkdir(exist_ok=True)
    save_figure(plot(rows), RESULTS / "noise_floor.png")
    save("noise_floor", rows)
    return markdown(rows)


def main_study(quick: bool = False) -> str:
    """Run :func:`still_study`; save its rows and summary; return the summary table."""
    size = (500, 500) if quick else (1000, 1000)
    rows = still_study(size, seeds=STUDY_SEEDS[:3] if quick else STUDY_SEEDS)
    summary = study_summary(rows)
    save("noise_floor_still_study", rows)
    save("noise_floor_still_study_summary", summary)
    keys = list(dict.fromkeys(k for r in summary for k in r))
    return markdown([{k: r.get(k, float("nan")) for k in keys} for r in summary])


if __name__ == "__main__":
    if "--still-study" in sys.argv:
        print(main_study(quick="--quick" in sys.argv))
    else:
        print(main(quick="--quick" in sys.argv))

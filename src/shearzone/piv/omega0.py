"""omega0: the angular velocity of the surface within 5 mm of the axis (the paper's red circle).

It is measured as the rigid rotation of the central disk (:func:`disk_peak`): the ensemble
cross-spectra of all rings inside the disk (weighted by a linear taper one grain wide about its
edge) are summed at equal angular wavenumber and one peak is taken. Why: the rings there hold
few pixels (a 1 mm ring at r = 1 mm has ~150 at 0.2 mm/px) and few grains, so their own peaks
are noisy, and an area-weighted mean of ring values inherits the worst of them through 1/r. The
disk as one rigid body uses every pixel with the weight that minimises the error (each row
counts by its angular texture energy, which grows as r^2), so its error is set by the outer,
best-resolved part of the disk.

It equals the area-weighted mean whenever omega is uniform over the disk, which holds in every
profile where the shear zone lies well outside 5 mm (R_s - 5 mm >> delta: the central region
turns rigidly, as in the paper's Fig. 1b); where omega varies inside the disk it weights the
outer part more. That difference is corrected with a smooth fit of the ring profile near the
axis (:func:`nonrigid_correction`), which is zero within its error on a rigid centre and
removes the bias where the shear zone reaches the disk
(``tests/test_piv_profile.py::test_omega0_when_the_centre_is_sheared``). :func:`measure_omega0`
chains both and adds the texture error and, where the disk's texture hardly moves over the
film, the disk's sampling scatter (:meth:`~shearzone.piv.halves.SamplingScatter.disk`), which
the correction reads too (:func:`correction_gain`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._params import PivParams
from .accumulate import RingAccumulator
from .halves import SamplingScatter
from .quantised import LOCK_SHIFT_PX, lag_shift_px
from .rings import consistent_lag, lag_estimate
from .texture import RingTexture
from .uncertainty import combined_texture_error, disk_error

__all__ = [
    "DiskPeak",
    "Omega0",
    "correction_gain",
    "disk_peak",
    "measure_omega0",
    "nonrigid_correction",
]


@dataclass(frozen=True)
class DiskPeak:
    """The rigid-disk peak of the central disk (image sense).

    Attributes
    ----------
    omega_img : float
        Angular velocity (rad/s, image sense); NaN when not measured.
    omega_err : float
        Its standard error from the scatter of the blocks (rad/s).
    lag : int
        Lag used (frames of the sequence; 0: none).
    strength : float
        Peak height at that lag.
    kappa : ndarray, shape (n_rings,)
        Weight of each ring in the peak: the curvature of its correlation at zero lag.
    contrast : float
        Contrast of the disk over its pixels (1).
    """

    omega_img: float
    omega_err: float
    lag: int
    strength: float
    kappa: np.ndarray
    contrast: float


def disk_peak(
    acc: RingAccumulator, tex: RingTexture, *, dt_s: float, params: PivParams | None = None
) -> DiskPeak:
    """The central disk as one rigid body: one peak of its summed ring cross-spectra.

    Parameters
    ----------
    acc : RingAccumulator
    tex : RingTexture
        Band weights, texture and contrast of the rings
        (:func:`~shearzone.piv.texture.ring_texture`).
    dt_s : float
        Time between consecutive frames of the sequence (s).
    params : PivParams, optional

    Returns
    -------
    DiskPeak
    """
    p = params or PivParams()
    g = acc.grid
    n = g.n_rings
    rc = g.centers_mm
    weights = tex.weights
    # rings of the disk, with a linear taper of width omega0_taper_mm about its edge
    r0, tap = p.omega0_radius_mm, p.omega0_taper_mm
    if tap > 0:
        taper = np.clip((r0 + tap / 2 - rc) / tap, 0.0, 1.0)
    else:
        taper = (g.edges_mm[1:] <= r0 + 1e-9).astype(float)
    disk = [i for i in range(n) if taper[i] > 0]
    # weight of each ring in the rigid-disk peak: the curvature of its correlation at zero lag
    kappa = np.zeros(n)
    for i in disk:
        o0, o1 = int(g.ring_offset[i]), int(g.ring_offset[i + 1])
        k = np.arange(o1 - o0, dtype=float)
        kappa[i] = taper[i] * float(np.dot(weights[i] * k * k, acc.power[o0:o1]))
    # the disk's contrast, over its pixels: a texture-free centre gives no omega0
    npix = np.array([g.n_rows[i] * g.n_theta[i] for i in range(n)], dtype=float)
    texture, contrast = tex.texture, tex.contrast
    tex_disk = sum(taper[i] * npix[i] * texture[i] for i in disk)
    msq_disk = sum(taper[i] * npix[i] * texture[i] / max(contrast[i], 1e-12) ** 2 for i in disk)
    disk_contrast = math.sqrt(tex_disk / msq_disk) if msq_disk > 0 else 0.0
    gain0 = float(np.mean([tex.floor_gain[i] for i in disk])) if disk else 1.0
    none = DiskPeak(np.nan, np.nan, 0, np.nan, kappa, disk_contrast)
    if not (disk and all(g.inside[i] for i in disk) and disk_contrast >= p.min_contrast * gain0):
        return none
    nk0 = max(int(g.n_k[i]) for i in disk)
    w0 = np.zeros(nk0)
    w0[1:] = 1.0
    pw0 = 0.0
    cb = np.zeros((len(acc.lags), acc.cross.shape[1], nk0), dtype=np.complex128)
    for i in disk:
        o0, o1 = int(g.ring_offset[i]), int(g.ring_offset[i + 1])
        cb[:, :, : o1 - o0] += acc.cross[:, :, o0:o1] * (weights[i] * taper[i])
        pw0 += taper[i] * float(np.dot(weights[i], acc.power[o0:o1]))
    ests = [lag_estimate(cb[li], acc.n_pairs[li], w0, pw0, p) for li in range(len(acc.lags))]
    ch = consistent_lag(ests, acc.lags, dt_s, p.max_lag_disagreement)
    if ch is None:
        return none
    li, err = ch
    return DiskPeak(
        ests[li].shift / (acc.lags[li] * dt_s),
        err,
        int(acc.lags[li]),
        ests[li].strength,
        kappa,
        disk_contrast,
    )


def nonrigid_correction(
    edges_mm: np.ndarray,
    omega: np.ndarray,
    omega_err: np.ndarray,
    valid: np.ndarray,
    kappa: np.ndarray,
    *,
    radius_mm: float = 5.0,
    fit_radius_mm: float = 11.0,
) -> tuple[float, float, np.ndarray]:
    """What to add to the rigid-disk omega0 to make it the area-weighted mean over the disk.

    The rigid-disk peak weights each ring by `kappa` (its angular texture energy, growing as
    r^2 or faster); omega0 is defined with area weights. A smooth even polynomial
    ``a + b r^2 + c r^4`` fitted (weights 1/omega_err^2) to the rings inside `fit_radius_mm`
    gives both weighted means; their difference is the correction, and the fit's covariance its
    error. On a rigidly turning centre the correction is zero within its (small) error.

    Returns
    -------
    correction, error : float
        In the units of `omega`; (0, 0) when fewer than four rings can be fitted.
    influence : ndarray, shape (n_rings,)
        The correction's derivative with respect to each ring's omega (1; 0 outside the fit):
        the correction is ``influence @ omega``, so an error ``e_i`` of the rings moves it by
        ``influence @ e``.
    """
    r = 0.5 * (edges_mm[:-1] + edges_mm[1:])
    none = (0.0, 0.0, np.zeros(len(r)))
    ok = (valid == 1) & (r < fit_radius_mm) & np.isfinite(omega) & (omega_err > 0)
    if ok.sum() < 4 or kappa.sum() <= 0:
        return none
    basis = np.column_stack([np.ones_like(r), r**2, r**4])
    wts = 1.0 / omega_err[ok] ** 2
    a = basis[ok] * np.sqrt(wts)[:, None]
    cov = np.linalg.pinv(a.T @ a)
    inner = edges_mm[1:] <= radius_mm + 1e-9
    area = np.where(inner, edges_mm[1:] ** 2 - edges_mm[:-1] ** 2, 0.0)
    if area.sum() <= 0:
        return none
    g = (area / area.sum() - kappa / kappa.sum()) @ basis  # linear functional on the coefficients
    influence = np.zeros(len(r))
    influence[ok] = (basis[ok] @ (cov @ g)) * wts  # g @ coef, coef = cov A^T W omega
    return (
        float(influence[ok] @ omega[ok]),
        float(np.sqrt(max(g @ cov @ g, 0.0))),
        influence,
    )


def correction_gain(kappa: np.ndarray, influence: np.ndarray, ring_var: np.ndarray) -> float:
    """How much the non-rigid correction multiplies the variance of the rigid-disk peak.

    The peak is the weighted mean ``w @ omega`` of its rings (``w = kappa / sum(kappa)``) and
    the correction ``influence @ omega`` (:func:`nonrigid_correction`), so omega0 is
    ``(w + influence) @ omega``. With independent ring errors of variance `ring_var` its
    variance is ``sum((w + influence)^2 ring_var)``: the peak's ``sum(w^2 ring_var)`` times
    the ratio returned here. Only the rings' relative errors enter, so the ratio holds for the
    peak's own error (its blocks and texture terms), whatever the rings' absolute level.

    Returns
    -------
    float
        The ratio (1); 1 without weights or without a correction.
    """
    kappa = np.asarray(kappa, dtype=float)
    ok = np.isfinite(ring_var) & np.isfinite(influence)
    if kappa.sum() <= 0 or not np.any(influence[ok]):
        return 1.0
    w = kappa / kappa.sum()
    peak = float(np.sum(w[ok] ** 2 * ring_var[ok]))
    if peak <= 0:
        return 1.0
    return float(np.sum((w[ok] + influence[ok]) ** 2 * ring_var[ok])) / peak


@dataclass(frozen=True)
class Omega0:
    """omega0 in the driving sense, and its parts.

    Attributes
    ----------
    omega0 : float
        Mean angular velocity within ``omega0_radius_mm`` of the axis (rad/s); NaN if not measured.
    omega0_err : float
        Its standard error (rad/s): the peak's blocks and texture terms, the non-rigid
        correction's, (point-sampled footage) the disk's quantisation error and the excess of
        the disk's sampling scatter over the texture term, that one times
        :func:`correction_gain` (the correction reads the same rings), in quadrature.
    lag : int
        Lag of the rigid-disk peak (frames of the sequence).
    correction, correction_err : float
        The non-rigid correction added to the rigid-disk peak, and its error (rad/s).
    peak : DiskPeak
    peak_locked : bool
        Not measured (NaN) because point-sampled frames lock the disk's peak
        (:data:`~shearzone.piv.quantised.LOCK_SHIFT_PX`).
    """

    omega0: float
    omega0_err: float
    lag: int
    correction: float
    correction_err: float
    peak: DiskPeak
    peak_locked: bool = False


def measure_omega0(
    acc: RingAccumulator,
    tex: RingTexture,
    *,
    dt_s: float,
    sense: int,
    omega: np.ndarray,
    omega_err: np.ndarray,
    valid: np.ndarray,
    grain_diameter_mm: float,
    texture_fraction: float,
    texture_grain_mm: float | None = None,
    quantisation_err: np.ndarray | None = None,
    sampling: SamplingScatter | None = None,
    calibration_err: np.ndarray | None = None,
    block_factor: float = 1.0,
    codec_err: float = 0.0,
    params: PivParams | None = None,
) -> Omega0:
    """omega0 from the rigid-disk peak, corrected to the area-weighted mean of the disk.

    Parameters
    ----------
    acc : RingAccumulator
    tex : RingTexture
    dt_s : float
        Time between consecutive frames of the sequence (s).
    sense : int
        +1 or -1: the driving sense in the image (:func:`~shearzone.piv.rings.rotation_sense`).
    omega, omega_err : ndarray
        Ring profile in the driving sense and its full error (rad/s).
    valid : ndarray
        1 where a ring is measured.
    grain_diameter_mm : float
        Mean grain diameter (mm): the taper of the fit and the texture error.
    texture_fraction : float
        ``PivParams.texture_error_for`` the grain size in px.
    texture_grain_mm : float, optional
        Grain diameter (mm) of the chord texture term (the one the measured texture scale
        implies); default `grain_diameter_mm`.
    quantisation_err : ndarray, optional
        Per ring, the binomial error of point-sampled footage (rad/s,
        :func:`~shearzone.piv.quantised.quantisation_error`); the disk's, its rings weighed as
        in the peak, is added, with the peak locking at the disk's lag
        (:func:`~shearzone.piv.quantised.peak_lock_error`). None: the frames change smoothly.
    sampling : SamplingScatter, optional
        The rings' sampling scatter, from their even and odd polar rows
        (:func:`~shearzone.piv.halves.sampling_scatter`). The disk's
        (:meth:`~shearzone.piv.halves.SamplingScatter.disk`) adds its excess over the texture
        term, as a ring's does. None: not measured.
    calibration_err : ndarray, optional
        The part of `omega_err` common to all rings (the calibration's), left out of the
        rings' independent errors in :func:`correction_gain`. None: all of it independent.
    block_factor : float
        Factor on the disk peak's block error (1; sqrt(Q) where the blocks of pairs share
        errors, :func:`~shearzone.piv.rings.block_halves`).
    codec_err : float
        The motion an inter-frame encoder may have hidden in the disk (rad/s; 0: none), added
        in quadrature.
    params : PivParams, optional

    Returns
    -------
    Omega0
    """
    p = params or PivParams()
    pk = disk_peak(acc, tex, dt_s=dt_s, params=p)
    corr, corr_err, influence = nonrigid_correction(
        acc.grid.edges_mm,
        omega,
        omega_err,
        valid,
        pk.kappa,
        radius_mm=p.omega0_radius_mm,
        fit_radius_mm=p.omega0_radius_mm + 3 * grain_diameter_mm,
    )
    omega0 = sense * pk.omega_img + corr
    r0_eff = 0.8 * p.omega0_radius_mm  # the texture error's radius: the disk's outer part
    # the disk's outer rings, as a ring of the profile (uncertainty.ring_errors)
    e_tex = float(
        combined_texture_error(
            omega0,
            r0_eff,
            grain_diameter_mm,
            texture_fraction,
            ring_width_mm=p.ring_width_mm,
            chord_kappa=p.texture_chord_error,
            texture_grain_mm=texture_grain_mm,
        )
    )
    # where the disk's texture hardly moves over the film its pixels' error is the same in
    # every block; the halves see it, and also the chords the texture term models, so only its
    # excess over that term is added (as for a ring, profile._with_sampling)
    e_samp = 0.0 if sampling is None else sampling.disk(pk.kappa)
    excess2 = max(e_samp**2 - e_tex**2, 0.0)
    e_q = 0.0
    if quantisation_err is not None:
        # point-sampled: a disk whose texture moves under LOCK_SHIFT_PX in its lag is peak
        # locked, pulled towards zero by a part of omega0 no error can say (measured 4-62 %
        # low at 0.25 px): not measured. Otherwise the rings' binomial term, as in the peak.
        shift = float(
            lag_shift_px(pk.omega_img, r0_eff, pk.lag * dt_s, mm_per_px=acc.grid.mm_per_px)
        )
        if shift < LOCK_SHIFT_PX:
            return Omega0(np.nan, np.nan, pk.lag, corr, corr_err, pk, peak_locked=True)
        e_q = disk_error(quantisation_err, pk.kappa)
    # the excess is an error of the disk's rings, which the correction reads too: omega0 is
    # sum_i (w_i + influence_i) omega_i, so it enters as the peak's times correction_gain (the
    # rings' relative errors; their calibration part is common to all rings and does not move
    # the correction). The other terms are as they were measured: the correction's error alone.
    gain = 1.0
    if excess2 > 0:
        ind = omega_err**2
        if calibration_err is not None:
            ind = np.maximum(ind - calibration_err**2, 0.0)
        gain = correction_gain(pk.kappa, influence, ind)
    e_blocks = pk.omega_err * block_factor
    err = float(
        np.sqrt(e_blocks**2 + e_tex**2 + corr_err**2 + e_q**2 + excess2 * gain + codec_err**2)
    )
    return Omega0(omega0, err, pk.lag, corr, corr_err, pk)

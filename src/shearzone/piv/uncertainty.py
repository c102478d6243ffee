"""Uncertainty: the error terms of omega that the scatter of the blocks of pairs cannot see.

The block scatter (:mod:`~shearzone.piv.rings`) sees noise and decorrelation, which change from
block to block. These errors are the same in every block and are added in quadrature:

- grain sampling (:func:`grain_sampling_error`): a ring sees the grains that overlap it, whose
  mean radius scatters about the ring centre, so omega scatters by its slope times that; and
  those grains reach beyond the ring, so where omega is curved their average is off
  (:func:`curvature_error`); the two make ``RingErrors.grains``;
- grain texture (:func:`texture_error`): grains cut at a ring's edges are seen in part, and a
  grain's lamp-facing highlight translates with it instead of turning (``PivParams.texture_error``);
  for grains wider than a ring it is the chords of a few grains (:func:`chord_texture_error`,
  ``PivParams.texture_chord_error``), and the larger of the two is taken;
- calibration (:func:`calibration_error`): the uncertainty of the scale and of the axis.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "RingErrors",
    "calibration_error",
    "chord_texture_error",
    "combined_texture_error",
    "curvature_error",
    "disk_error",
    "grain_sampling_error",
    "ring_errors",
    "shared_disk_error",
    "texture_error",
]


def disk_error(ring_err: np.ndarray, kappa: np.ndarray) -> float:
    """The error of the central disk's rigid peak made by errors independent from ring to ring.

    The peak weighs its rings by `kappa` (:attr:`~shearzone.piv.omega0.DiskPeak.kappa`), so an
    error ``ring_err`` (rad/s per ring) that is independent between rings (each samples its own
    pixels) enters as the weighted mean's: ``sqrt(sum(w_i^2 e_i^2))`` with
    ``w = kappa / sum(kappa)``. Rings with a NaN error do not count; 0 without weights.
    """
    k, e = _disk_weights(ring_err, kappa)
    if k.sum() <= 0:
        return 0.0
    wts = k / k.sum()
    return float(np.sqrt(np.sum((wts * e) ** 2)))


def shared_disk_error(ring_err: np.ndarray, kappa: np.ndarray) -> float:
    """The error of the central disk's rigid peak made by one error its rings share.

    An error common to the disk's rings (the grains' frozen texture) is not averaged down by
    the peak: it enters as the weighted mean ``sum(w_i e_i)``, with the weights and the rule
    for NaN of :func:`disk_error`.
    """
    k, e = _disk_weights(ring_err, kappa)
    return float(np.sum(k * e) / k.sum()) if k.sum() > 0 else 0.0


def _disk_weights(ring_err: np.ndarray, kappa: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The peak's ring weights `kappa` and the rings' errors, both 0 where the error is NaN."""
    ok = np.isfinite(ring_err)
    return np.where(ok, np.asarray(kappa, dtype=float), 0.0), np.where(ok, ring_err, 0.0)


def texture_error(omega, r_mm, grain_diameter_mm: float, fraction: float):
    """The grain-texture error ``fraction * |omega| * d / r`` (units of `omega`)."""
    return fraction * np.abs(omega) * grain_diameter_mm / r_mm


def chord_texture_error(
    omega, r_mm, grain_diameter_mm: float, ring_width_mm: float, kappa: float
) -> np.ndarray:
    """The texture error of a ring that samples chords of a few grains (units of `omega`).

    A grain's texture (its shading and lamp-facing highlight) keeps its orientation in the lab
    while the grain is carried round the axis: it translates instead of turning. Against a
    rigid turn that is a counter-spin of the grain about its own centre, which moves the part of
    the grain a ring samples tangentially by ``omega dt`` times that part's offset from the
    grain's centre. A ring narrower than the grain samples one chord of it, offset by up to
    ``d / 2``, so each grain reads omega off by a fraction of order ``kappa * d / r`` with a
    sign of its own, and the ring averages ``N = 2 pi r / d`` such grains round its
    circumference:

        ``err = kappa * |omega| * (d / r) * sqrt(d / (2 pi r)) * min(1, sqrt(2) d / w)``

    The last factor is for rings wider than the grains (w > d): only the grains cut by the
    ring's two edges are seen in part, 2 of the ``w / d`` rows of grains in the ring. The same
    grains are in every block of pairs and in neighbouring rings narrower than a grain, so the
    block scatter cannot see this error.

    Parameters
    ----------
    omega : array_like
        Angular velocity (any unit; the result has the same unit).
    r_mm : array_like
        Ring centre radius (mm).
    grain_diameter_mm : float
        Grain diameter d (mm).
    ring_width_mm : float
        Ring width w (mm).
    kappa : float
        Relative error of one grain's chord per ``d / r`` (1): ``PivParams.texture_chord_error``.

    Returns
    -------
    ndarray
        The error per ring (units of `omega`).
    """
    d = float(grain_diameter_mm)
    r = np.asarray(r_mm, dtype=float)
    rows = min(1.0, math.sqrt(2.0) * d / float(ring_width_mm))
    return kappa * np.abs(omega) * (d / r) * np.sqrt(d / (2.0 * math.pi * r)) * rows


def combined_texture_error(
    omega,
    r_mm,
    grain_diameter_mm: float,
    fraction: float,
    *,
    ring_width_mm: float,
    chord_kappa: float = 0.0,
    texture_grain_mm: float | None = None,
):
    """The texture term of omega's error: :func:`texture_error` and, when ``chord_kappa > 0``,
    :func:`chord_texture_error`, the larger of the two (two descriptions of one error, texture
    that does not turn: not both). Units of `omega`.

    `texture_grain_mm` is the grain diameter (mm) of the chord term, the one the measured
    texture scale implies (default `grain_diameter_mm`).
    """
    err = texture_error(omega, r_mm, grain_diameter_mm, fraction)
    if chord_kappa > 0:
        d_tex = grain_diameter_mm if texture_grain_mm is None else texture_grain_mm
        err = np.maximum(err, chord_texture_error(omega, r_mm, d_tex, ring_width_mm, chord_kappa))
    return err


@dataclass(frozen=True)
class RingErrors:
    """Standard errors of omega per ring (rad/s).

    Attributes
    ----------
    blocks : ndarray
        From the scatter of blocks of pairs.
    grains : ndarray
        From the grains the ring sees: their finite number and the curvature of omega over
        them (NaN where not valid).
    texture : ndarray
        From the grains' texture (the larger of the highlight and the chord terms).
    calibration : ndarray
        From the uncertainty of the axis and the scale.
    total : ndarray
        The four in quadrature.
    """

    blocks: np.ndarray
    grains: np.ndarray
    texture: np.ndarray
    calibration: np.ndarray
    total: np.ndarray


def ring_errors(
    edges_mm: np.ndarray,
    omega: np.ndarray,
    err_blocks: np.ndarray,
    valid: np.ndarray,
    *,
    grain_diameter_mm: float,
    texture_fraction: float,
    mm_per_px: float = 1.0,
    scale_rel_err: float = 0.0,
    axis_err_px: float = 0.0,
    chord_kappa: float = 0.0,
    texture_grain_mm: float | None = None,
    blur_mm: float = 0.0,
) -> RingErrors:
    """All error terms of omega per ring (see the module notes); units of `omega`.

    Parameters
    ----------
    edges_mm : ndarray, shape (n + 1,)
        Ring edges (mm).
    omega, err_blocks : ndarray, shape (n,)
        Measured angular velocity and its block-scatter error (the result has their unit).
    valid : ndarray, shape (n,)
        1 where `omega` is measured.
    grain_diameter_mm : float
        Nominal grain diameter (mm): grain sampling, calibration slope, highlight texture term.
    texture_fraction : float
        ``PivParams.texture_error_for`` the grain size in px (1).
    mm_per_px : float
        Scale (mm/px).
    scale_rel_err : float
        Standard error of the scale, relative (1).
    axis_err_px : float
        Standard error of the axis, each component (px).
    chord_kappa : float
        ``PivParams.texture_chord_error`` (1); 0 leaves the chord term out.
    texture_grain_mm : float, optional
        Grain diameter (mm) of the chord term: the one the measured texture scale implies;
        default `grain_diameter_mm`.
    blur_mm : float
        The prefilter's sigma (mm), for the curvature term (:func:`curvature_error`).
    """
    r_c = 0.5 * (edges_mm[:-1] + edges_mm[1:])
    w = np.diff(edges_mm)
    err_grain = np.hypot(
        grain_sampling_error(edges_mm, omega, valid, grain_diameter_mm=grain_diameter_mm),
        curvature_error(
            edges_mm, omega, valid, grain_diameter_mm=grain_diameter_mm, blur_mm=blur_mm
        ),
    )
    err_texture = combined_texture_error(
        omega,
        r_c,
        grain_diameter_mm,
        texture_fraction,
        ring_width_mm=float(np.median(w)),
        chord_kappa=chord_kappa,
        texture_grain_mm=texture_grain_mm,
    )
    err_cal = calibration_error(
        edges_mm,
        omega,
        valid,
        grain_diameter_mm=grain_diameter_mm,
        mm_per_px=mm_per_px,
        scale_rel_err=scale_rel_err,
        axis_err_px=axis_err_px,
    )
    total = np.sqrt(err_blocks**2 + err_grain**2 + err_texture**2 + err_cal**2)
    return RingErrors(err_blocks, err_grain, err_texture, err_cal, total)


def _parabola(
    edges_mm: np.ndarray, omega: np.ndarray, ok: np.ndarray, d: float
) -> tuple[np.ndarray, np.ndarray]:
    """Slope and half the curvature of omega at each ring, over about a grain diameter.

    At each ring, the least-squares parabola ``a + b x + c x**2`` (x the radius from the ring's
    centre) through the measured rings within ``kern`` ring widths of it (``kern`` the grain
    diameter in ring widths, at least 1) gives b (d omega / dr) and c (half of d2 omega / dr2).
    In the interior b is the symmetric difference over the window; a ring at the edge of the
    measured part of the profile gets one-sided values at its own radius. Filling the unmeasured
    rings by flat extrapolation, as before, flattened the slope there (issue 9: the first valid
    rings of a fast outer tail, where omega halves across a 1 mm ring, read 3.5 sigma off with a
    grain-sampling error 4 times too small). With fewer than three measured rings in reach, the
    two nearest measured rings give b, and c is 0.
    """
    r = 0.5 * (edges_mm[:-1] + edges_mm[1:])
    n = len(r)
    w = float(np.median(np.diff(edges_mm)))
    kern = max(1, round(d / w))
    half = kern * w * (1 + 1e-6)
    okf = ok.astype(float)
    y = np.where(ok, omega, 0.0)
    # normal equations of the weighted parabola at every ring at once: sums over the rings
    # within +-kern places (rings are equally wide, so those are the ones within `half`)
    mom = np.zeros((5, n))
    rhs = np.zeros((3, n))
    for off in range(-kern, kern + 1):
        lo, hi = max(0, -off), min(n, n - off)
        i = np.arange(lo, hi)
        j = i + off
        x = r[j] - r[i]
        m = okf[j] * (np.abs(x) <= half)
        xp = np.ones_like(x)
        for k in range(5):
            mom[k, i] += m * xp
            if k < 3:
                rhs[k, i] += m * xp * y[j]
            xp = xp * x
    count = mom[0]
    slope = np.zeros(n)
    curv = np.zeros(n)
    full = count >= 3
    if full.any():
        a_mat = np.stack(
            [
                np.stack([mom[0], mom[1], mom[2]], -1),
                np.stack([mom[1], mom[2], mom[3]], -1),
                np.stack([mom[2], mom[3], mom[4]], -1),
            ],
            -2,
        )[full]
        coef = np.linalg.solve(a_mat, rhs.T[full][..., None])[..., 0]
        slope[full], curv[full] = coef[:, 1], coef[:, 2]
    rv, ov = r[ok], omega[ok]
    for i in np.flatnonzero(~full):
        # fewer than three measured rings in reach: the line through the two nearest ones
        near = np.argsort(np.abs(rv - r[i]))[:2]
        if len(near) == 2 and rv[near[1]] != rv[near[0]]:
            slope[i] = (ov[near[1]] - ov[near[0]]) / (rv[near[1]] - rv[near[0]])
    return slope, curv


def _slope(edges_mm: np.ndarray, omega: np.ndarray, ok: np.ndarray, d: float) -> np.ndarray:
    """d omega / dr at each ring over about a grain diameter (:func:`_parabola`)."""
    return _parabola(edges_mm, omega, ok, d)[0]


def curvature_error(
    edges_mm: np.ndarray,
    omega: np.ndarray,
    valid: np.ndarray,
    *,
    grain_diameter_mm: float,
    blur_mm: float = 0.0,
) -> np.ndarray:
    """The bias of omega from its curvature over the grains a ring sees (units of `omega`).

    A ring does not average omega over its own area, as a ring-averaged profile does, but over
    the grains that overlap it, each turning rigidly at omega of its centre and weighted by the
    texture it puts into the ring's rows: a window wider than the ring by a grain's radial
    texture profile (for a disc of texture, weight by chord length, variance ``d**2 / 16``) and
    by the blur of the sampling (the prefilter, variance ``blur_mm**2``). Where omega is curved
    that wider average is off by ``c s**2`` (c half the curvature, s**2 the extra variance):
    in the outer tail of the shear zone, where omega halves across a 1 mm ring, 2 mm grains read
    about 10 % high (issue 9, 1024 px a frame: 11-12 % measured at r = 81.5 mm, where this gives
    10 %). The same grains are seen in every block, so the block scatter cannot see it; it is
    given as an error, not subtracted, since the texture profile of real grains (chord-weighted,
    or rim-weighted with variance up to ``d**2 / 4``) is not known.

    Parameters
    ----------
    edges_mm : ndarray, shape (n + 1,)
        Ring edges (mm).
    omega : ndarray, shape (n,)
        Measured angular velocity (the result has its unit).
    valid : ndarray, shape (n,)
        1 where `omega` is measured.
    grain_diameter_mm : float
        Mean grain diameter d (mm).
    blur_mm : float
        Standard deviation of the blur of the sampling (mm): the prefilter's sigma.

    Returns
    -------
    ndarray, shape (n,)
        The error per ring (NaN where not valid).
    """
    ok = valid == 1
    out = np.full(len(omega), np.nan)
    if ok.sum() < 3:
        return out
    _, curv = _parabola(edges_mm, omega, ok, grain_diameter_mm)
    extra_var = grain_diameter_mm**2 / 16.0 + blur_mm**2
    out[ok] = np.abs(curv[ok]) * extra_var
    return out


#: Error of omega per pixel of axis error, in units of ``|omega / r_px + d omega / d r_px|`` (the
#: coefficient of the first harmonic an axis off by ``a`` px puts into each ring's shift, see
#: ``piv/centre.py``): its texture-weighted average over the ring is what the ring reads wrong.
#: Measured (issue 9, ``bench/measured/2026-12-23/axis_gain_criteria.md``, seed 2001) as the RMS
#: change of the rings over ``a |omega / r_px|`` for axes 0.5-4 px off, at 3-50 mm: 0.14-0.5 for
#: 3.6 px grains, 0.08-0.18 at 4.5 px, 0.03-0.14 from 7 to 18 px (data_synthetic and the
#: independent renderer, rough bottom). Sampled grains under about 6 px alias and change more, so
#: the gain is ``AXIS_ERROR_GAIN`` from ``AXIS_GAIN_GRAIN_PX`` px on and grows as
#: ``(AXIS_GAIN_GRAIN_PX / d_px)**3`` below it, to at most ``AXIS_ERROR_GAIN_MAX`` (the 0.5 measured
#: at 400 px with 3.6 px grains, the former constant).
AXIS_ERROR_GAIN = 0.1
AXIS_GAIN_GRAIN_PX = 6.2
AXIS_ERROR_GAIN_MAX = 0.5


def axis_error_gain(grain_px: float) -> float:
    """The axis term's gain for grains `grain_px` px across (:data:`AXIS_ERROR_GAIN`)."""
    if not grain_px > 0:
        return AXIS_ERROR_GAIN_MAX
    small = AXIS_ERROR_GAIN * (AXIS_GAIN_GRAIN_PX / grain_px) ** 3
    return float(min(AXIS_ERROR_GAIN_MAX, max(AXIS_ERROR_GAIN, small)))


def calibration_error(
    edges_mm: np.ndarray,
    omega: np.ndarray,
    valid: np.ndarray,
    *,
    grain_diameter_mm: float,
    mm_per_px: float,
    scale_rel_err: float,
    axis_err_px: float,
) -> np.ndarray:
    """The error of omega that the calibration's uncertainty puts into each ring.

    A scale off by a fraction e puts each ring at a radius off by ``e r``, so omega is read
    off by ``|d omega / dr| e r`` (it matters in the shear zone; angles do not depend on the
    scale). An axis off by ``a`` px shifts each ring by ``a |omega / r_px + d omega / d r_px|``
    times the cosine of the angle to the offset; the ring reads the texture-weighted mean of
    that, ``G a |omega / r_px + d omega / d r_px|`` with ``G`` from :func:`axis_error_gain` (the
    first term in the rigid core, the second in the shear zone) and ``a = sqrt(2)`` times the
    error of each component.

    Parameters
    ----------
    edges_mm : ndarray, shape (n + 1,)
        Ring edges (mm).
    omega : ndarray, shape (n,)
        Measured angular velocity (the result has its unit).
    valid : ndarray, shape (n,)
        1 where `omega` is measured.
    grain_diameter_mm : float
        Mean grain diameter (mm): the scale of the slope, and (in px) of the axis term's gain.
    mm_per_px : float
        Scale (mm/px).
    scale_rel_err : float
        Standard error of the scale, relative (1).
    axis_err_px : float
        Standard error of the axis, each component (px).

    Returns
    -------
    ndarray, shape (n,)
        The error per ring (0 where not valid).
    """
    ok = valid == 1
    out = np.zeros(len(omega))
    if ok.sum() < 3 or (scale_rel_err == 0 and axis_err_px == 0):
        return out
    r = 0.5 * (edges_mm[:-1] + edges_mm[1:])
    slope = _slope(edges_mm, omega, ok, grain_diameter_mm)
    e_scale = np.abs(slope) * r * scale_rel_err
    r_px = r / mm_per_px
    gain = axis_error_gain(grain_diameter_mm / mm_per_px)
    # the offset's size is sqrt(2) times the error of each component
    e_axis = gain * np.sqrt(2.0) * axis_err_px * np.abs(omega / r_px + slope * mm_per_px)
    out[ok] = np.hypot(e_scale[ok], e_axis[ok])
    return out


def grain_sampling_error(
    edges_mm: np.ndarray,
    omega: np.ndarray,
    valid: np.ndarray,
    *,
    grain_diameter_mm: float,
    packing_fraction: float = 0.8,
) -> np.ndarray:
    """The part of the error of omega that comes from which grains a ring happens to see.

    A ring does not see the flow at its centre radius but the grains that overlap it, whose
    centres lie up to half a grain diameter beyond its edges, each turning at omega of its own
    radius. With N grains overlapping a ring of width w, the mean radius of what the ring sees
    scatters about the ring centre by about ``(w + d) / sqrt(12 N)``, so omega scatters by
    ``|d omega / dr|`` times that. The same grains are seen in every block of pairs (unless they
    rearrange), so the block scatter cannot see this error; it is added in quadrature.

    Parameters
    ----------
    edges_mm : ndarray, shape (n + 1,)
        Ring edges (mm).
    omega : ndarray, shape (n,)
        Measured angular velocity (any unit; the result has the same unit).
    valid : ndarray, shape (n,)
        1 where `omega` is measured.
    grain_diameter_mm : float
        Mean grain diameter d (mm).
    packing_fraction : float
        Area fraction of the surface covered by grains (1).

    Returns
    -------
    ndarray, shape (n,)
        The error per ring (0 where the profile is flat; NaN where not valid).
    """
    r = 0.5 * (edges_mm[:-1] + edges_mm[1:])
    w = np.diff(edges_mm)
    d = grain_diameter_mm
    ok = valid == 1
    out = np.full(len(r), np.nan)
    if ok.sum() < 3:
        return out
    slope = _slope(edges_mm, omega, ok, d)
    outer = edges_mm[1:] + d / 2
    inner = np.maximum(edges_mm[:-1] - d / 2, 0.0)
    n_grains = np.maximum(packing_fraction * (outer**2 - inner**2) / (d * d / 4), 1.0)
    sig_r = (w + d) / np.sqrt(12.0 * n_grains)
    out[ok] = np.abs(slope[ok]) * sig_r[ok]
    return out

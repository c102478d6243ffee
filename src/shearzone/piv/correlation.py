"""The sub-pixel peak of an ensemble angular cross-correlation (accumulated in :mod:`.accumulate`).

For a ring, the cross-power spectrum of frames a and b summed over its polar rows,
``C(k) = sum_rows conj(A(k)) B(k)``, is accumulated over many pairs of the same lag (the ensemble
correlation) before any peak is taken. The correlation as a function of the angle phi,

    f(phi) = sum_k w(k) Re[C(k) exp(i k phi)],

is a trigonometric polynomial. Its maximum is found on a grid and then refined by Newton's method
on the polynomial itself: there is no fit of a model peak shape to three samples, so there is no
peak-shape bias (for a pure rotation f is symmetric about the true shift at every sub-pixel
offset). This is the "refine around the current shift" idea taken to its limit.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numba
import numpy as np
import scipy.fft

__all__ = [
    "PeakResult",
    "correlation_peak",
    "correlation_peaks",
    "refine_peak",
    "refine_peaks_grid",
]


@dataclass(frozen=True)
class PeakResult:
    """The correlation peak of one ensemble cross-spectrum.

    Attributes
    ----------
    shift_rad : float
        Angular shift of the later frame's texture relative to the earlier one (rad, image sense:
        clockwise on screen). NaN when no peak was found.
    strength : float
        Normalized peak height (correlation coefficient, -1..1).
    ratio : float
        Second-highest peak over the highest (ambiguity, 0..1).
    at_edge : bool
        The peak lies at the edge of the search range.
    converged : bool
        Newton's refinement converged on a maximum.
    """

    shift_rad: float
    strength: float
    ratio: float
    at_edge: bool
    converged: bool


#: Terms between exact cos/sin evaluations in :func:`_newton`'s rotation recurrence: its rounding
#: grows by about 1e-16 a term, so phases stay within ~1e-14 of the exact ones.
_RESYNC = 32


@numba.njit(cache=True, nogil=True)
def _newton(cr, ci, phi, dphi):  # pragma: no cover - numba
    """Refine a maximum of f(phi) = sum_k cr[k] cos(k phi) - ci[k] sin(k phi) near `phi`
    (k = 0, 1, 2, ...: the index).

    cos(k phi) and sin(k phi) come from rotating by phi term by term (a complex multiply
    instead of two transcendental calls; 5-10 times faster at the ring lengths used), re-anchored
    on exact values every ``_RESYNC`` terms.
    """
    step = 1.0
    n = len(cr)
    for _ in range(30):
        d1 = 0.0
        d2 = 0.0
        c1 = np.cos(phi)
        s1 = np.sin(phi)
        c = 1.0
        s = 0.0
        for j in range(n):
            if j % _RESYNC == 0:
                c = np.cos(j * phi)
                s = np.sin(j * phi)
            d1 += j * (-cr[j] * s - ci[j] * c)
            d2 += j * j * (-cr[j] * c + ci[j] * s)
            c, s = c * c1 - s * s1, s * c1 + c * s1
        if not d2 < 0:
            return phi, False
        step = -d1 / d2
        step = max(-dphi, min(dphi, step))
        phi += step
        if abs(step) < 1e-13:
            return phi, True
    return phi, abs(step) < 1e-9


@numba.njit(cache=True, nogil=True)
def _outside_lobe_max(f, j):  # pragma: no cover - numba
    """Highest value of the periodic grid `f` outside the main lobe around its maximum `j`
    (walked downhill both ways), and how many points lie outside it."""
    m = len(f)
    lo = j
    for _ in range(m):
        nxt = (lo - 1) % m
        if f[nxt] < f[lo]:
            lo = nxt
        else:
            break
    hi = j
    for _ in range(m):
        nxt = (hi + 1) % m
        if f[nxt] < f[hi]:
            hi = nxt
        else:
            break
    lobe = np.zeros(m, dtype=np.bool_)
    idx = j
    while True:
        lobe[idx] = True
        if idx == hi:
            break
        idx = (idx + 1) % m
    idx = j
    while True:
        lobe[idx] = True
        if idx == lo:
            break
        idx = (idx - 1) % m
    best = -np.inf
    n_rest = 0
    for i in range(m):
        if not lobe[i]:
            n_rest += 1
            if f[i] > best:
                best = f[i]
    return best, n_rest


@numba.njit(cache=True, nogil=True)
def _newton_grid(cr, ci, phi0, use, dphi):  # pragma: no cover - numba
    """:func:`_newton` on every row ``[l, b]`` of ``cr + i ci`` (shape (n_l, n_b, n_k)) where
    ``use[l, b]``, from ``phi0[l]``; NaN and False elsewhere."""
    n_l, n_b = cr.shape[0], cr.shape[1]
    phi = np.full((n_l, n_b), np.nan)
    ok = np.zeros((n_l, n_b), dtype=np.bool_)
    for a in range(n_l):
        for b in range(n_b):
            if use[a, b]:
                phi[a, b], ok[a, b] = _newton(cr[a, b], ci[a, b], phi0[a], dphi)
    return phi, ok


def refine_peaks_grid(
    cross: np.ndarray, weights: np.ndarray, phi0: np.ndarray, use: np.ndarray, dphi: float
):
    """:func:`refine_peak` on every row ``cross[l, b]`` (shape (n_l, n_b, n_k)) where
    ``use[l, b]``, started at ``phi0[l]``, in one call; the same numbers as row by row.

    Returns ``(phi, converged)``, arrays of shape (n_l, n_b) (NaN and False where not used).
    """
    wc = weights * cross
    return _newton_grid(
        np.ascontiguousarray(wc.real),
        np.ascontiguousarray(wc.imag),
        np.asarray(phi0, dtype=float),
        np.asarray(use, dtype=np.bool_),
        float(dphi),
    )


def refine_peak(cross: np.ndarray, weights: np.ndarray, phi0: float, dphi: float):
    """Newton refinement of the maximum of the weighted correlation polynomial near `phi0`.

    Returns ``(phi, converged)``.
    """
    wc = weights * cross
    phi, ok = _newton(
        np.ascontiguousarray(wc.real), np.ascontiguousarray(wc.imag), float(phi0), float(dphi)
    )
    return float(phi), bool(ok)


@numba.njit(cache=True, nogil=True)
def _in_range_argmax(f, outside):  # pragma: no cover - numba
    """Index of the largest `f` where not `outside` (the first if tied), and the largest `f`
    where `outside` (-inf if none)."""
    j = -1
    best = -np.inf
    out_max = -np.inf
    for i in range(len(f)):
        if outside[i]:
            if f[i] > out_max:
                out_max = f[i]
        elif j < 0 or f[i] > best:
            best = f[i]
            j = i
    return max(j, 0), out_max


@numba.njit(cache=True, nogil=True)
def _value(cr, ci, phi):  # pragma: no cover - numba
    """f(phi) = sum_k cr[k] cos(k phi) - ci[k] sin(k phi), k the index."""
    v = 0.0
    for j in range(len(cr)):
        v += cr[j] * np.cos(j * phi) - ci[j] * np.sin(j * phi)
    return v


@functools.lru_cache(maxsize=512)
def _grid(m: int, lim: float) -> tuple[np.ndarray, np.ndarray]:
    """The coarse grid's angles (rad, in [-pi, pi)) and the mask of those beyond `lim`."""
    phis = np.arange(m) * (2 * np.pi / m)
    phis[phis >= np.pi] -= 2 * np.pi
    phis.flags.writeable = False
    outside = np.abs(phis) > lim
    outside.flags.writeable = False
    return phis, outside


def correlation_peak(
    cross: np.ndarray,
    weights: np.ndarray,
    norm: float,
    *,
    max_shift_fraction: float = 0.25,
    oversample: int = 4,
) -> PeakResult:
    """Find the correlation peak of an ensemble cross-spectrum.

    Parameters
    ----------
    cross : ndarray of complex, shape (n_k,)
        ``sum conj(A(k)) B(k)`` over rows and pairs, k = 0 .. n_k - 1 (cycles per turn).
    weights : ndarray of float, shape (n_k,)
        Spectral weights (0 outside the band used; k = 0 should have weight 0).
    norm : float
        ``sum_k w(k) P(k)`` with P the power of one frame times the number of pairs; the peak
        height divided by it is the correlation coefficient.
    max_shift_fraction : float
        Search range: |shift| <= this fraction of a full turn.
    oversample : int
        Grid density of the coarse search relative to the band's Nyquist spacing.

    Returns
    -------
    PeakResult
    """
    return correlation_peaks(
        cross[None, :],
        weights,
        np.array([norm], dtype=float),
        max_shift_fraction=max_shift_fraction,
        oversample=oversample,
    )[0]


def correlation_peaks(
    cross: np.ndarray,
    weights: np.ndarray,
    norm: np.ndarray,
    *,
    max_shift_fraction: float = 0.25,
    oversample: int = 4,
) -> list[PeakResult]:
    """:func:`correlation_peak` of every row of `cross` (shape (n, n_k)), one inverse FFT for
    all; `norm` has shape (n,). The same numbers as row by row."""
    n, nk = cross.shape
    wc = weights * cross
    # a 5-smooth grid length: an arbitrary 8 n_k can hold a large prime factor, which made the
    # inverse FFT several times slower (half the peak search's time at 2000 px)
    m = scipy.fft.next_fast_len(max(64, 2 * oversample * nk), real=True)
    m += m % 2
    spec = np.zeros((n, m // 2 + 1), dtype=complex)
    spec[:, :nk] = wc
    # = sum_k w Re(C e^{i k phi}) for k >= 1 terms
    f_all = scipy.fft.irfft(spec, n=m, axis=1) * (m / 2.0)
    dphi = 2 * np.pi / m
    lim = max_shift_fraction * 2 * np.pi
    phis, outside = _grid(m, lim)
    cr_all, ci_all = np.ascontiguousarray(wc.real), np.ascontiguousarray(wc.imag)
    out = []
    for row in range(n):
        f = f_all[row]
        j, out_max = _in_range_argmax(f, outside)
        fmax = f[j]
        if not (fmax > 0 and np.isfinite(fmax) and norm[row] > 0):
            out.append(PeakResult(np.nan, np.nan, np.nan, False, False))
            continue
        best, n_rest = _outside_lobe_max(f, j)
        ratio = float(max(best, 0.0) / fmax) if n_rest else 0.0
        cr, ci = cr_all[row], ci_all[row]
        phi, ok = _newton(cr, ci, float(phis[j]), dphi)
        # at the edge: the in-range maximum sits on the range's edge, or the highest peak of
        # the whole turn lies beyond the range (then what is in range is a side lobe)
        at_edge = abs(phis[j]) >= lim - dphi or abs(phi) > lim or out_max > fmax
        peak = _value(cr, ci, phi)
        out.append(PeakResult(float(phi), peak / norm[row], ratio, bool(at_edge), bool(ok)))
    return out

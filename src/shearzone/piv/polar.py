"""Polar unwrapping about the cell axis: one shared remap table, rings of polar rows.

The rings tile the radius from the axis outwards. Each ring is sampled on ``n_rows`` polar rows
(one every ``sample_spacing_px`` of radius) of ``n_theta`` angles (about one sample per
``sample_spacing_px`` along its outer edge, rounded up to an FFT-friendly length). All samples of
all rings sit in one flat remap table, so a frame is unwrapped by a single ``cv2.remap`` call with
precomputed maps and bilinear interpolation (``INTER_LINEAR``; OpenCV's bicubic kernel is no
more accurate and slower, see the measurement in ``tests/test_piv_polar.py``).

Each ring's rows are transformed as a block of a multiple of :data:`FFT_LANES` rows: pocketfft
(``scipy.fft``) transforms that many rows at once in SIMD registers, and a ring of 3 rows falls
back to one row at a time. The extra rows of a block are the samples that follow the ring in the
table (the next ring's, or blank ones at the end), transformed and dropped; each row is
transformed on its own, so the ring's spectra are bit-identical. Measured on the 99 rings of a
1000 x 1000 px frame: the angular FFTs take 3.0 ms per frame with 4 rows per ring against 5.1 ms
with 3.

Angles follow the image coordinates: theta = atan2(y - cy, x - cx) with x = column and y = row,
so increasing theta turns clockwise on screen (first row at the top).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import cv2
import numpy as np
import scipy.fft

from shearzone.errors import InputError

try:  # pocketfft's own entry point: the same transform as scipy.fft.rfft, less dispatch
    from scipy.fft._pocketfft.pypocketfft import r2c as _r2c
except ImportError:  # pragma: no cover - another scipy layout
    _r2c = None

__all__ = [
    "FFT_LANES",
    "RingGrid",
    "polar_grid",
    "rfft_rows",
    "ring_edges",
    "ring_spectra",
    "unwrap_polar",
]

_MAP_WIDTH = 4096

#: Rows per ring in the sample table are padded to a multiple of this (see the module notes):
#: the float32 SIMD width of pocketfft in the scipy wheels (4: 3 rows cost as much as 4, and 8
#: twice as much as 4, measured).
FFT_LANES = 4

#: Sampling kernels. Measured on exact rotations of a blob texture (``tests/test_piv_polar.py``,
#: shift 0.25 px, band down to 5 px wavelength): relative shift error RMS 6e-4 bilinear (mean
#: 1e-4), 2.5e-4 Lanczos-4 (about 10x slower), 7.6e-4 bicubic with a bias of -4e-4 towards zero
#: (-1.7e-3 with the band down to 3 px); with the 5-smooth ring lengths used since 2026-12-18,
#: 5.9e-4 bilinear and 5.6e-4 bicubic (band to 3 px): bicubic is not better.
INTERPOLATION = {
    "linear": cv2.INTER_LINEAR,
    "lanczos4": cv2.INTER_LANCZOS4,
    "cubic": cv2.INTER_CUBIC,
}


def ring_edges(r_max_mm: float, ring_width_mm: float) -> np.ndarray:
    """Ring edges (mm) from the axis to `r_max_mm` in steps of `ring_width_mm`."""
    n = math.floor(r_max_mm / ring_width_mm + 1e-9)
    if n < 1:
        raise InputError(f"r_max_mm ({r_max_mm}) is smaller than one ring ({ring_width_mm} mm)")
    return np.arange(n + 1) * ring_width_mm


@dataclass(frozen=True, eq=False)
class RingGrid:
    """Where each ring's polar samples lie in the frame, and how its spectrum is stored.

    Attributes
    ----------
    center_px : (float, float)
        Axis (x, y) in pixel-centre coordinates (px).
    mm_per_px : float
        Scale (mm/px).
    edges_mm : ndarray, shape (n_rings + 1,)
        Ring edges (mm).
    n_rows, n_theta, n_k : ndarray of int, shape (n_rings,)
        Polar rows, angles per row, and stored angular wavenumbers (k = 0 .. n_k - 1) per ring.
    n_rows_table : ndarray of int, shape (n_rings,)
        Rows of each ring's FFT block: `n_rows` rounded up to a multiple of :data:`FFT_LANES`
        (the extra rows are the samples that follow in the table, dropped).
    row_radius_px : ndarray, shape (n_rows_total,)
        Radius of every polar row (px).
    row_ring : ndarray of int
        Ring of every polar row.
    row_start : ndarray of int, shape (n_rings + 1,)
        First polar row of each ring.
    sample_offset : ndarray of int, shape (n_rings + 1,)
        Start of each ring's samples in the flat sample array (the table holds blank samples
        beyond the last ring, so that every ring's FFT block lies inside it).
    spec_offset : ndarray of int, shape (n_rows_total + 1,)
        Start of each row's stored spectrum in the flat spectrum array.
    ring_offset : ndarray of int, shape (n_rings + 1,)
        Start of each ring's row-summed spectrum in the flat ring-spectrum array.
    inside : ndarray of bool, shape (n_rings,)
        True where every sample of the ring lies inside the frame.
    map_x, map_y : ndarray of float32
        The remap tables (shape (m, 4096)).
    interpolation : int
        OpenCV interpolation flag used by :func:`unwrap_polar` by default.
    prefilter_sigma_px : float
        Gaussian prefilter applied to each frame before sampling (px; 0: none).
    """

    center_px: tuple[float, float]
    mm_per_px: float
    edges_mm: np.ndarray
    n_rows: np.ndarray
    n_theta: np.ndarray
    n_k: np.ndarray
    n_rows_table: np.ndarray
    row_radius_px: np.ndarray
    row_ring: np.ndarray
    row_start: np.ndarray
    sample_offset: np.ndarray
    spec_offset: np.ndarray
    ring_offset: np.ndarray
    inside: np.ndarray
    map_x: np.ndarray
    map_y: np.ndarray
    interpolation: int = cv2.INTER_LINEAR
    prefilter_sigma_px: float = 0.0

    @property
    def n_rings(self) -> int:
        """Number of rings."""
        return len(self.n_rows)

    @property
    def centers_mm(self) -> np.ndarray:
        """Ring centre radii (mm)."""
        return 0.5 * (self.edges_mm[:-1] + self.edges_mm[1:])

    @property
    def n_samples(self) -> int:
        """Polar samples per frame."""
        return int(self.sample_offset[-1])

    @property
    def n_spec(self) -> int:
        """Stored complex spectrum values per frame."""
        return int(self.spec_offset[-1])

    @functools.cached_property
    def layout(self) -> list[tuple[int, int, int, int]]:
        """Per ring ``(start, end, n_rows_table, n_theta)`` of its FFT block in the sample table."""
        return [
            (int(a), int(a + r * t), int(r), int(t))
            for a, r, t in zip(
                self.sample_offset[:-1], self.n_rows_table, self.n_theta, strict=True
            )
        ]

    @functools.cached_property
    def spec_layout(self) -> list[tuple[int, int, int]]:
        """Per ring ``(n_rows, n_k, start)`` of its rows' spectra in the flat spectrum array."""
        return [
            (int(r), int(k), int(self.spec_offset[s]))
            for r, k, s in zip(self.n_rows, self.n_k, self.row_start[:-1], strict=True)
        ]

    def ring_rows(self, i: int) -> slice:
        """The polar rows of ring `i` (a slice into the row arrays)."""
        return slice(int(self.row_start[i]), int(self.row_start[i + 1]))


def polar_grid(
    center_px: tuple[float, float],
    mm_per_px: float,
    edges_mm: np.ndarray,
    shape: tuple[int, int],
    *,
    sample_spacing_px: float = 1.0,
    min_wavelength_px: float = 3.0,
    row_spacing_px: float | None = None,
    interpolation: str = "linear",
    prefilter_sigma_px: float = 0.0,
) -> RingGrid:
    """Build the shared remap table of a set of rings.

    Parameters
    ----------
    center_px : (float, float)
        Axis (x = column, y = row), pixel-centre coordinates (px).
    mm_per_px : float
        Scale (mm/px).
    edges_mm : array_like, shape (n_rings + 1,)
        Increasing ring edges (mm); the first may be 0.
    shape : (int, int)
        Frame (rows, columns).
    sample_spacing_px : float
        Radial spacing of the polar rows and angular spacing at each ring's outer edge (px).
    min_wavelength_px : float
        Shortest texture wavelength kept (px along the ring centre); fixes the stored `n_k`.
    row_spacing_px : float, optional
        Radial spacing of the polar rows (px); default `sample_spacing_px`.
    interpolation : {"linear", "lanczos4", "cubic"}
        Sampling kernel (see :data:`INTERPOLATION`).
    prefilter_sigma_px : float
        Gaussian prefilter of each frame before sampling (px; 0: none). Grains a few pixels
        across have texture up to the Nyquist limit, where bilinear sampling locks the shift
        to the pixel grid; a sigma of about 1 px removes it (see PivParams).

    Returns
    -------
    RingGrid
    """
    edges = np.asarray(edges_mm, dtype=float)
    cx, cy = float(center_px[0]), float(center_px[1])
    n_rings = len(edges) - 1
    n_rows = np.empty(n_rings, dtype=np.int64)
    n_theta = np.empty(n_rings, dtype=np.int64)
    n_k = np.empty(n_rings, dtype=np.int64)
    inside = np.empty(n_rings, dtype=bool)
    radii: list[np.ndarray] = []
    xs: list[np.ndarray] = []
    ys: list[np.ndarray] = []
    h, w = shape
    for i in range(n_rings):
        r0, r1 = edges[i] / mm_per_px, edges[i + 1] / mm_per_px
        nr = max(1, round((r1 - r0) / (row_spacing_px or sample_spacing_px)))
        rr = r0 + (np.arange(nr) + 0.5) * (r1 - r0) / nr
        # 5-smooth lengths: pocketfft's real transform has radix 2, 3, 4 and 5 passes only (with
        # 7 and 11 in the length it was 20 % slower per frame for 1.5 % fewer samples)
        nt = scipy.fft.next_fast_len(
            max(16, int(np.ceil(2 * np.pi * r1 / sample_spacing_px))), real=True
        )
        nt += nt % 2
        rc = 0.5 * (r0 + r1)
        kmax = int(np.floor(2 * np.pi * rc / min_wavelength_px))
        n_k[i] = int(np.clip(kmax + 1, 2, nt // 2))
        theta = 2 * np.pi * np.arange(nt) / nt
        x = cx + rr[:, None] * np.cos(theta)[None, :]
        y = cy + rr[:, None] * np.sin(theta)[None, :]
        inside[i] = bool(x.min() >= 0 and y.min() >= 0 and x.max() <= w - 1 and y.max() <= h - 1)
        n_rows[i], n_theta[i] = nr, nt
        radii.append(rr)
        xs.append(x.ravel())
        ys.append(y.ravel())
    n_rows_table = -(-n_rows // FFT_LANES) * FFT_LANES
    sample_offset = np.concatenate([[0], np.cumsum(n_rows * n_theta)]).astype(np.int64)
    row_radius = np.concatenate(radii)
    row_ring = np.repeat(np.arange(n_rings), n_rows)
    row_k = np.repeat(n_k, n_rows)
    spec_offset = np.concatenate([[0], np.cumsum(row_k)]).astype(np.int64)
    ring_offset = np.concatenate([[0], np.cumsum(n_k)]).astype(np.int64)
    total = int(sample_offset[-1])
    # blank samples (outside the frame) after the last ring, so every FFT block fits
    end = int(np.max(sample_offset[:-1] + n_rows_table * n_theta))
    m = -(-end // _MAP_WIDTH)
    map_x = np.full(m * _MAP_WIDTH, -10.0, dtype=np.float32)
    map_y = np.full(m * _MAP_WIDTH, -10.0, dtype=np.float32)
    map_x[:total] = np.concatenate(xs)
    map_y[:total] = np.concatenate(ys)
    return RingGrid(
        center_px=(cx, cy),
        mm_per_px=float(mm_per_px),
        edges_mm=edges,
        n_rows=n_rows,
        n_theta=n_theta,
        n_k=n_k,
        n_rows_table=n_rows_table,
        row_radius_px=row_radius,
        row_ring=row_ring,
        row_start=np.concatenate([[0], np.cumsum(n_rows)]).astype(np.int64),
        sample_offset=sample_offset,
        spec_offset=spec_offset,
        ring_offset=ring_offset,
        inside=inside,
        map_x=map_x.reshape(m, _MAP_WIDTH),
        map_y=map_y.reshape(m, _MAP_WIDTH),
        interpolation=INTERPOLATION[interpolation],
        prefilter_sigma_px=float(prefilter_sigma_px),
    )


def rfft_rows(x: np.ndarray) -> np.ndarray:
    """``scipy.fft.rfft(x, axis=1)`` of a C-contiguous float32 block of rows, bit for bit.

    Called once per ring and frame; scipy.fft's dispatch costs about 9 us a call (0.9 ms per
    1000 x 1000 px frame, measured), so pocketfft is called directly where scipy ships it.
    ``tests/test_piv_polar.py`` checks that both give the same bits.
    """
    if _r2c is None:  # pragma: no cover - another scipy layout
        return scipy.fft.rfft(x, axis=1)
    return _r2c(x, (1,), True, 0, None, 1)


@functools.lru_cache(maxsize=8)
def _gaussian_kernel(sigma_px: float) -> np.ndarray:
    """The prefilter's 1-D Gaussian (float32, unit sum) to +-3 sigma.

    OpenCV's own choice for float images reaches +-4.4 sigma: 9 taps at 0.9 px instead of 7,
    1.6 times the time, for 0.1 % of the kernel's weight.
    """
    k = 2 * math.ceil(3.0 * sigma_px) + 1
    kernel = cv2.getGaussianKernel(k, sigma_px, cv2.CV_32F)
    kernel.flags.writeable = False
    return kernel


def _sample(frame: np.ndarray, grid: RingGrid, interpolation: int | None, work: np.ndarray | None):
    """Prefilter `frame` and sample it on the whole table (one ``cv2.remap``); returns `work`."""
    if work is None:
        work = np.empty(grid.map_x.shape, dtype=np.float32)
    if grid.prefilter_sigma_px > 0:
        # the Gaussian as two 1-D passes that read the frame in its own type and write float32:
        # on an 8-bit frame 0.72 ms instead of 0.13 ms to convert and 0.90 ms to blur (1000 px),
        # the same values as cv2.GaussianBlur of the float32 frame to 1e-6 of a count
        kernel = _gaussian_kernel(grid.prefilter_sigma_px)
        src = cv2.sepFilter2D(np.ascontiguousarray(frame), cv2.CV_32F, kernel, kernel)
    else:
        src = np.ascontiguousarray(frame, dtype=np.float32)
    cv2.remap(
        src,
        grid.map_x,
        grid.map_y,
        grid.interpolation if interpolation is None else interpolation,
        dst=work,
        borderMode=cv2.BORDER_CONSTANT,
        borderValue=0.0,
    )
    return work


def unwrap_polar(
    frame: np.ndarray,
    grid: RingGrid,
    *,
    interpolation: int | None = None,
    work: np.ndarray | None = None,
) -> list[np.ndarray]:
    """Sample `frame` on the polar rows of every ring.

    Parameters
    ----------
    frame : ndarray, shape (rows, columns)
        A grey frame: float32, or the camera's 8- or 16-bit counts (the prefilter reads those
        directly, which is faster than converting them first).
    grid : RingGrid
    interpolation : int, optional
        OpenCV interpolation flag; default the grid's (bilinear unless chosen otherwise).
    work : ndarray of float32, shape ``grid.map_x.shape``, optional
        Buffer to sample into (saves an allocation per frame).

    Returns
    -------
    list of ndarray
        Per ring an array of shape (n_rows, n_theta), float32 (views into one buffer); samples
        outside the frame are 0.
    """
    flat = _sample(frame, grid, interpolation, work).ravel()
    out = []
    for i in range(grid.n_rings):
        a, b = grid.sample_offset[i], grid.sample_offset[i + 1]
        out.append(flat[a:b].reshape(int(grid.n_rows[i]), int(grid.n_theta[i])))
    return out


def ring_spectra(
    frame: np.ndarray | list[np.ndarray],
    grid: RingGrid,
    *,
    out: np.ndarray | None = None,
    work: np.ndarray | None = None,
) -> np.ndarray:
    """The stored angular spectra of every polar row of `frame` (one flat complex64 array).

    Row ``j`` of ring ``i`` holds the FFT along the angle of its samples at wavenumbers
    ``k = 0 .. n_k[i] - 1`` (cycles per turn) at ``grid.spec_offset[j]``. Rows of a ring share
    the angular wavenumber, so their cross-spectra add up to the ring's.

    Parameters
    ----------
    frame : ndarray or list of ndarray
        Grey frame (float32, or 8- or 16-bit counts), or its strips from :func:`unwrap_polar`.
    grid : RingGrid
    out : ndarray of complex64, shape (grid.n_spec,), optional
        Where to write the result.
    work : ndarray of float32, optional
        Sampling buffer, shape ``grid.map_x.shape`` (saves an allocation per frame).

    Returns
    -------
    ndarray of complex64, shape (grid.n_spec,)
    """
    if out is None:
        out = np.empty(grid.n_spec, dtype=np.complex64)
    if isinstance(frame, list):
        blocks = frame
    else:
        flat = _sample(frame, grid, None, work).ravel()
        blocks = [flat[a:b].reshape(nrt, nt) for a, b, nrt, nt in grid.layout]
    for strip, (nr, nk, a) in zip(blocks, grid.spec_layout, strict=True):
        # a block of n_rows_table rows per call (SIMD); the ring's own rows are stored
        out[a : a + nr * nk].reshape(nr, nk)[...] = rfft_rows(strip)[:nr, :nk]
    return out

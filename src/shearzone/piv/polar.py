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
with 3. Rings of fewer rows than that are grouped instead (4 rings of 3 rows, 2 of 2, 4 of 1;
:func:`_fft_groups`) and sampled at the length of the group's outermost ring, so their rows
fill the SIMD blocks with no padding: 1.87 ms against 2.34 ms of FFTs a 1000 px frame (3 rows a
ring; 3 % more samples; 2026-12-18). Rings of 4 rows or more are not grouped (7 rows padded to
8 were no faster in groups of 4).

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
        Rows of the FFT block that holds each ring: the rows of its group's rings
        (`fft_group`) rounded up to a multiple of :data:`FFT_LANES` (the extra rows are the
        samples that follow in the table, dropped).
    fft_group : ndarray of int, shape (n_rings,)
        The FFT block of each ring: consecutive rings of fewer rows than :data:`FFT_LANES` are
        transformed together, at one length (see the module notes).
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
    fft_group: np.ndarray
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
    def fft_blocks(self) -> list[tuple[int, int, int, int, list[tuple[int, int, int, int]]]]:
        """The FFT blocks of the sample table, in order.

        Each is ``(start, end, n_rows_block, n_theta, rings)``: its samples
        ``[start, end)``, transformed as ``n_rows_block`` rows of ``n_theta``, and per ring of
        the block ``(first_row_in_block, n_rows, n_k, spec_start)`` of the rows it stores.
        """
        blocks: list[tuple[int, int, int, int, list[tuple[int, int, int, int]]]] = []
        for i in range(self.n_rings):
            nr, nk = int(self.n_rows[i]), int(self.n_k[i])
            spec = int(self.spec_offset[self.row_start[i]])
            if i and self.fft_group[i] == self.fft_group[i - 1]:
                rings = blocks[-1][4]
                row0 = rings[-1][0] + rings[-1][1]
                rings.append((row0, nr, nk, spec))
                continue
            a, nrt, nt = int(self.sample_offset[i]), int(self.n_rows_table[i]), int(self.n_theta[i])
            blocks.append((a, a + nrt * nt, nrt, nt, [(0, nr, nk, spec)]))
        return blocks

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


def _fft_groups(n_rows: np.ndarray) -> list[tuple[int, int]]:
    """Consecutive rings whose rows are transformed as one block, as ``(first, end)`` ranges.

    A ring of fewer rows than :data:`FFT_LANES` would pad its block with rows that are
    transformed and dropped (3 rows: a third more work); the smallest run of such rings of the
    same row count whose rows fill whole SIMD blocks (4 rings of 3 rows, 2 of 2) is transformed
    together instead, at the length of its outermost ring. Rings of `FFT_LANES` rows or more
    are transformed alone (7 rows pad to 8: grouping 4 of them measured no faster).
    """
    out = []
    i, n = 0, len(n_rows)
    while i < n:
        nr = int(n_rows[i])
        size = 1 if nr >= FFT_LANES else FFT_LANES // math.gcd(nr, FFT_LANES)
        j = i + 1
        while j < n and j - i < size and int(n_rows[j]) == nr:
            j += 1
        out.append((i, j))
        i = j
    return out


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
    min_rows: int = 1,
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
    min_rows : int
        Fewest polar rows a ring holds; a ring narrower than that many row spacings gets its
        rows closer together.

    Returns
    -------
    RingGrid
    """
    edges = np.asarray(edges_mm, dtype=float)
    cx, cy = float(center_px[0]), float(center_px[1])
    n_rings = len(edges) - 1
    r0 = edges[:-1] / mm_per_px
    r1 = edges[1:] / mm_per_px
    n_rows = np.maximum(
        max(1, int(min_rows)), np.round((r1 - r0) / (row_spacing_px or sample_spacing_px))
    ).astype(np.int64)
    # 5-smooth lengths: pocketfft's real transform has radix 2, 3, 4 and 5 passes only (with
    # 7 and 11 in the length it was 20 % slower per frame for 1.5 % fewer samples)
    n_theta = np.array(
        [
            scipy.fft.next_fast_len(max(16, int(np.ceil(2 * np.pi * r / sample_spacing_px))), True)
            for r in r1
        ],
        dtype=np.int64,
    )
    n_theta += n_theta % 2
    group = _fft_groups(n_rows)
    for g0, g1 in group:  # rings transformed together share the outermost one's length
        n_theta[g0:g1] = n_theta[g1 - 1]
    rc = 0.5 * (r0 + r1)
    n_k = np.clip(
        np.floor(2 * np.pi * rc / min_wavelength_px).astype(np.int64) + 1, 2, n_theta // 2
    )
    inside = np.empty(n_rings, dtype=bool)
    radii: list[np.ndarray] = []
    xs: list[np.ndarray] = []
    ys: list[np.ndarray] = []
    h, w = shape
    for i in range(n_rings):
        nr, nt = int(n_rows[i]), int(n_theta[i])
        rr = r0[i] + (np.arange(nr) + 0.5) * (r1[i] - r0[i]) / nr
        theta = 2 * np.pi * np.arange(nt) / nt
        x = cx + rr[:, None] * np.cos(theta)[None, :]
        y = cy + rr[:, None] * np.sin(theta)[None, :]
        inside[i] = bool(x.min() >= 0 and y.min() >= 0 and x.max() <= w - 1 and y.max() <= h - 1)
        radii.append(rr)
        xs.append(x.ravel())
        ys.append(y.ravel())
    sample_offset = np.concatenate([[0], np.cumsum(n_rows * n_theta)]).astype(np.int64)
    # each group's FFT block: its rings' rows, rounded up to a multiple of FFT_LANES
    group_of = np.empty(n_rings, dtype=np.int64)
    n_rows_table = np.empty(n_rings, dtype=np.int64)
    for gi, (g0, g1) in enumerate(group):
        group_of[g0:g1] = gi
        n_rows_table[g0:g1] = -(-int(n_rows[g0:g1].sum()) // FFT_LANES) * FFT_LANES
    row_radius = np.concatenate(radii)
    row_ring = np.repeat(np.arange(n_rings), n_rows)
    row_k = np.repeat(n_k, n_rows)
    spec_offset = np.concatenate([[0], np.cumsum(row_k)]).astype(np.int64)
    ring_offset = np.concatenate([[0], np.cumsum(n_k)]).astype(np.int64)
    total = int(sample_offset[-1])
    # blank samples (outside the frame) after the last ring, so every FFT block fits
    first = np.array([g0 for g0, _ in group], dtype=np.int64)
    end = int(np.max(sample_offset[first] + n_rows_table[first] * n_theta[first]))
    m = -(-max(end, total) // _MAP_WIDTH)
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
        fft_group=group_of,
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
    if not isinstance(frame, list):
        flat = _sample(frame, grid, None, work).ravel()
        for a, b, nrt, nt, rings in grid.fft_blocks:
            # a block of a multiple of FFT_LANES rows per call (SIMD); the rings' rows stored
            spec = rfft_rows(flat[a:b].reshape(nrt, nt))
            for row0, nr, nk, o in rings:
                out[o : o + nr * nk].reshape(nr, nk)[...] = spec[row0 : row0 + nr, :nk]
        return out
    for strip, (nr, nk, a) in zip(frame, grid.spec_layout, strict=True):
        out[a : a + nr * nk].reshape(nr, nk)[...] = rfft_rows(strip)[:nr, :nk]
    return out

"""Footage of a real photograph turned exactly by a known omega(r), with exact kinematic truth.

A companion of ``tests/independent_footage.py`` (whose kinematics, exposure integral and sensor
model it follows) for real texture: instead of rendered spheres, the surface is a photograph of
``tests/data/`` (see its README for sources and licences). What it models:

- Surface: the photograph as a continuous image, its cubic B-spline interpolant (exact at the
  photo's pixels, smooth in between, evaluated in double precision: no fixed-point remap table
  whose 1/32 px steps would move with the pixel grid), mirrored beyond its edges, magnified by
  ``zoom`` frame px per photo px. The texture at radius r turns rigidly at omega(r): the point
  seen at (r, theta) at time t is the photo's point at (r, theta - s omega(r) t), so every ring
  of the surface turns exactly by ``omega(r) t`` (a sheared photograph, as a granular surface
  whose grains keep their radius).
- Kinematics: ``omega(r) = Omega A erfc((r - R_s) / delta) / 2`` (``omega_norm_true`` of
  ``independent_footage``).
- Optics and sensor: 4 x 4 supersampled pixels, each sub-sample at its own instant inside the
  exposure (stratified), Gaussian read noise and a per-frame global flicker, 8-bit
  quantisation.
- Files: ``frame1.png ... frameN.png`` and ``experiment.toml`` with the axis and the scale (the
  photographs show no cell wall to calibrate on).

:func:`render_photo_case` writes a folder and returns a :class:`independent_footage.Truth`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import cv2
import numba
import numpy as np
from independent_footage import Truth, omega_norm_true, write_experiment_and_truth
from scipy import ndimage

__all__ = ["DATA", "PhotoCase", "load_photo", "render_photo_case"]

#: The photographs (tests/data/README.md says where each comes from and its licence).
DATA = Path(__file__).parent / "data"


def load_photo(name: str) -> np.ndarray:
    """The grey photograph ``tests/data/<name>.png`` as float64 in [0, 1]."""
    img = cv2.imread(str(DATA / f"{name}.png"), cv2.IMREAD_GRAYSCALE)
    if img is None:
        raise FileNotFoundError(f"{DATA / name}.png: no such photograph")
    return img.astype(np.float64) / 255.0


@dataclass
class PhotoCase:
    """Everything that defines one piece of photo footage (units in the names)."""

    photo: str = "gravel"
    size_px: int = 480  # square frames, width = height
    zoom: float = 1.0  # frame px per photo px
    mm_per_px: float = 0.2
    center_offset_px: tuple[float, float] = (3.3, -2.6)  # axis minus image centre (x, y)
    n_frames: int = 30
    fps: float = 30.0
    omega_drive: float = 0.3  # rad/s; Omega
    amplitude: float = 1.0  # omega/Omega on the axis
    R_s_mm: float = 30.0
    delta_mm: float = 8.0
    sense: str = "cw"  # on screen (first row at the top)
    grain_diameter_mm: float = 2.0  # nominal, written to experiment.toml
    supersample: int = 4  # sub-samples per pixel along each axis
    exposure_frac: float = 0.5  # exposure time / frame interval
    read_noise: float = 0.01  # Gaussian, fraction of full scale
    flicker: float = 0.005  # per-frame global gain, relative RMS
    seed: int = 11


@numba.njit(cache=True)
def _bspline3(t):  # pragma: no cover (numba)
    """The cubic B-spline kernel at offset t."""
    a = abs(t)
    if a < 1.0:
        return 2.0 / 3.0 - a * a + 0.5 * a * a * a
    if a < 2.0:
        b = 2.0 - a
        return b * b * b / 6.0
    return 0.0


@numba.njit(cache=True)
def _render(coef, pcx, pcy, r_photo, th, om, tk, out):  # pragma: no cover (numba)
    """Mean over sub-samples of the B-spline interpolant with coefficients `coef`.

    r_photo, th, om: (n_px, S) radius (photo px), angle (rad) and signed angular velocity
    (rad/s) of each sub-sample; tk: (S,) its instant (s); out: (n_px,) the pixel values.
    """
    h, w = coef.shape
    n_px, S = r_photo.shape
    for p in range(n_px):
        tot = 0.0
        for k in range(S):
            a = th[p, k] - om[p, k] * tk[k]
            x = pcx + r_photo[p, k] * math.cos(a)
            y = pcy + r_photo[p, k] * math.sin(a)
            ix = int(math.floor(x))  # noqa: RUF046 (numba)
            iy = int(math.floor(y))  # noqa: RUF046 (numba)
            acc = 0.0
            for dy in range(-1, 3):
                wy = _bspline3(y - (iy + dy))
                yy = min(max(iy + dy, 0), h - 1)
                for dx in range(-1, 3):
                    wx = _bspline3(x - (ix + dx))
                    xx = min(max(ix + dx, 0), w - 1)
                    acc += wy * wx * coef[yy, xx]
            tot += acc
        out[p] = tot / S


def _padded_coefficients(photo: np.ndarray, radius_px: float) -> tuple[np.ndarray, float]:
    """B-spline coefficients of the photo mirrored out to `radius_px` about its centre, and
    the offset (photo px) of the original photo's origin in the padded array."""
    h, w = photo.shape
    pad = max(0, math.ceil(radius_px - min(h, w) / 2) + 4)
    big = np.pad(photo, pad, mode="symmetric")
    return ndimage.spline_filter(big, order=3, mode="mirror"), float(pad)


def render_photo_case(c: PhotoCase, folder: str | Path) -> Truth:
    """Render `c` into `folder` (frames + experiment.toml) and return the exact truth."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(c.seed)
    photo = load_photo(c.photo)
    n = c.size_px
    cx = (n - 1) / 2 + c.center_offset_px[0]
    cy = (n - 1) / 2 + c.center_offset_px[1]
    ss = c.supersample
    S = ss * ss
    g = (np.arange(ss) + 0.5) / ss - 0.5
    yy, xx = np.mgrid[0:n, 0:n].astype(np.float64)
    gy, gx = np.meshgrid(g, g, indexing="ij")
    sx = xx[..., None] + gx.ravel()[None, None, :]  # (n, n, S) sub-sample positions (px)
    sy = yy[..., None] + gy.ravel()[None, None, :]
    dx, dy = sx - cx, sy - cy
    r_px = np.hypot(dx, dy)
    th = np.arctan2(dy, dx)
    r_mm = r_px * c.mm_per_px
    sgn = 1.0 if c.sense == "cw" else -1.0  # image angle atan2(y, x) grows clockwise on screen
    om = c.omega_drive * omega_norm_true(r_mm, c.amplitude, c.R_s_mm, c.delta_mm)
    coef, off = _padded_coefficients(photo, float(r_px.max()) / c.zoom)
    # the photo's centre sits on the axis
    pcx = off + (photo.shape[1] - 1) / 2
    pcy = off + (photo.shape[0] - 1) / 2
    dt = 1.0 / c.fps
    r_photo = (r_px / c.zoom).reshape(n * n, S)
    th = th.reshape(n * n, S)
    om = (sgn * om).reshape(n * n, S)
    out = np.empty(n * n)
    for f in range(c.n_frames):
        # each sub-sample at its own instant in the exposure (a fresh stratified permutation)
        tk = f * dt + c.exposure_frac * dt * ((rng.permutation(S) + rng.random(S)) / S - 0.5)
        _render(coef, pcx, pcy, r_photo, th, om, tk, out)
        sig = out.reshape(n, n)
        sig = sig * (1 + c.flicker * rng.normal()) + rng.normal(0, c.read_noise, sig.shape)
        img = np.clip(np.round(sig * 255), 0, 255).astype(np.uint8)
        name = folder / f"frame{f + 1}.png"
        if not cv2.imwrite(str(name), img):
            raise OSError(f"cannot write {name}")
    lines = [
        f"fps = {c.fps!r}",
        f"omega_drive = {c.omega_drive!r}",
        f"grain_diameter_mm = {c.grain_diameter_mm!r}",
        f"center_px = [{cx!r}, {cy!r}]",
        f"mm_per_px = {c.mm_per_px!r}",
    ]
    return write_experiment_and_truth(folder, c, (cx, cy), lines, n_grains=0)

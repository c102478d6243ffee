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
- Cell wall (optional, ``wall`` other than ``"none"``): the photograph is the grain surface
  only inside r < R (``cell_radius_mm``); from R to R + W (``wall_width_mm``) a stationary ring,
  beyond it the table, with the levels of ``independent_footage``'s walls (``bright``: ring
  0.85 with a 2 % fine texture, table 0.04; ``dark``: ring 0.07, table 0.45 with 2 %;
  ``similar``: ring 0.42 with 6 %, table 0.25; the fine texture is Gaussian noise smoothed
  over 1.2 px, static). The photograph is cut at R: grains are not whole there, as a real
  photograph cut by a wall of radius R shows the parts of the grains inside it. The edge is
  area-sampled (each sub-sample is either photo or wall), so R is exact in pixel-centre
  coordinates. Without a wall the photograph fills the frame, as before.
- Optics and sensor: 4 x 4 supersampled pixels, each sub-sample at its own instant inside the
  exposure (stratified), an optional Gaussian lens blur (``psf_sigma_px``), Gaussian read
  noise and a per-frame global flicker, 8-bit quantisation.
- Files: ``frame1.png ... frameN.png`` and ``experiment.toml``, with the axis and the scale
  unless ``write_calibration`` is False (then PIV must find them from the wall).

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
    wall: str = "none"  # none | bright | dark | similar (levels of independent_footage)
    cell_radius_mm: float = 100.0  # R: where the photograph ends and the wall begins
    wall_width_mm: float = 8.0  # the ring's visible width (then the table)
    write_calibration: bool = True  # False: no center_px / mm_per_px in experiment.toml
    psf_sigma_px: float = 0.0  # Gaussian lens blur (px); 0: none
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


#: The walls' grey levels (fractions of full scale): ring, its fine texture's relative RMS,
#: table beyond; those of ``independent_footage._static_layers``.
WALL_LEVELS = {
    "bright": (0.85, 0.02, 0.04),
    "dark": (0.07, 0.0, 0.45),
    "similar": (0.42, 0.06, 0.25),
}


@numba.njit(cache=True)
def _render(coef, pcx, pcy, r_photo, th, om, tk, r_lim, out):  # pragma: no cover (numba)
    """Sum over sub-samples, divided by their number, of the B-spline interpolant `coef`.

    r_photo, th, om: (n_px, S) radius (photo px), angle (rad) and signed angular velocity
    (rad/s) of each sub-sample; tk: (S,) its instant (s); r_lim: sub-samples at r_photo >=
    r_lim (the wall) add nothing; out: (n_px,) the pixel values.
    """
    h, w = coef.shape
    n_px, S = r_photo.shape
    for p in range(n_px):
        tot = 0.0
        for k in range(S):
            if r_photo[p, k] >= r_lim:
                continue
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


def _wall_image(c: PhotoCase, r_px: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """The static wall and table, area-sampled: (n, n) sums over sub-samples at r >= R, / S.

    r_px: (n, n, S) sub-sample radii (px). Zero where the photograph covers the pixel.
    """
    if c.wall == "none":
        return np.zeros(r_px.shape[:2])
    if c.wall not in WALL_LEVELS:
        raise ValueError(f"unknown wall {c.wall!r}")
    ring, fine_rms, table = WALL_LEVELS[c.wall]
    n = r_px.shape[0]
    fine = cv2.GaussianBlur(rng.normal(0, 1, (n, n)), (0, 0), 1.2)
    fine /= fine.std() + 1e-12
    r_in = c.cell_radius_mm / c.mm_per_px
    r_out = (c.cell_radius_mm + c.wall_width_mm) / c.mm_per_px
    f_ring = ((r_px >= r_in) & (r_px < r_out)).mean(axis=2)
    f_table = (r_px >= r_out).mean(axis=2)
    return f_ring * ring * (1 + fine_rms * fine) + f_table * table * (1 + 0.02 * fine)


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
    wall = _wall_image(c, r_px, rng)
    r_lim = np.inf if c.wall == "none" else c.cell_radius_mm / c.mm_per_px / c.zoom
    out = np.empty(n * n)
    for f in range(c.n_frames):
        # each sub-sample at its own instant in the exposure (a fresh stratified permutation)
        tk = f * dt + c.exposure_frac * dt * ((rng.permutation(S) + rng.random(S)) / S - 0.5)
        _render(coef, pcx, pcy, r_photo, th, om, tk, r_lim, out)
        sig = out.reshape(n, n) + wall
        if c.psf_sigma_px > 0:
            sig = cv2.GaussianBlur(sig, (0, 0), c.psf_sigma_px)
        sig = sig * (1 + c.flicker * rng.normal()) + rng.normal(0, c.read_noise, sig.shape)
        img = np.clip(np.round(sig * 255), 0, 255).astype(np.uint8)
        name = folder / f"frame{f + 1}.png"
        if not cv2.imwrite(str(name), img):
            raise OSError(f"cannot write {name}")
    lines = [
        f"fps = {c.fps!r}",
        f"omega_drive = {c.omega_drive!r}",
        f"grain_diameter_mm = {c.grain_diameter_mm!r}",
        f"cell_radius_mm = {c.cell_radius_mm!r}",
    ]
    if c.write_calibration:
        lines += [f"center_px = [{cx!r}, {cy!r}]", f"mm_per_px = {c.mm_per_px!r}"]
    return write_experiment_and_truth(folder, c, (cx, cy), lines, n_grains=0)

"""An independent renderer of top-view split-bottom Couette footage, with exact kinematic truth.

Written for QA of ``shearzone.piv`` and deliberately unrelated to ``shearzone.data_synthetic``
(which it does not import). What it models:

- Packing: a hexagonal lattice of spacing ``1.04 d`` in a random orientation, each site jittered
  (Gaussian, 0.06 d), a few percent vacancies, diameters ``d (1 + U(-p, p))``; only grains that
  lie wholly inside r < R are kept (R is where the grains end).
- Kinematics: every grain turns rigidly on its circle, ``theta_i(t) = theta_i0 + s omega(r_i) t``
  with ``omega(r) = Omega A erfc((r - R_s) / delta) / 2`` (exact truth); the grain's own
  orientation turns with it (it matters for textured beads).
- Optics: each grain is a sphere under a lamp at azimuth/elevation: Lambertian shading of the
  sphere's normal plus a Gaussian specular spot at the half-vector position (fixed towards the
  lamp, not turning with the grain), an optional internal pattern (textured beads), a per-grain
  albedo. Pixels are 4 x 4 supersampled and each sub-sample is taken at its own instant inside
  the exposure (stratified), so anti-aliasing and exposure motion blur come from the same
  integral. A Gaussian lens PSF, a static lamp gradient and vignetting about the *image* centre,
  a static pixel response non-uniformity (PRNU), a slow global brightness drift, Poisson shot
  noise plus Gaussian read noise, 8- or 16-bit quantisation.
  The 4 x 4 sub-samples sit at the same offsets in every frame. A grain edge then changes a
  frame only as it crosses one, so where the texture moves under about a quarter pixel over the
  whole film, the frames carry a random error frozen over the film, larger than a camera's.
  It is not a bias (2026-12-24: film 10307's scene, its packing redrawn, read omega0 high and
  low alike on 4 x 4 and 8 x 8 grids, at RMS z 1.49 and 1.37;
  ``bench/measured/2026-12-24/sub_pixel_steps_redraw.py``).
- Wall: ``dark`` (a dark ring with bright bolt heads on a mid-grey table), ``similar`` (a ring of
  about the grains' mean brightness with a fine static texture), ``bright`` (bright ring, dark
  beyond) or ``none`` (the camera sees only the inner part; no wall in the frame).
- Files: ``frame1.png ... frameN.png`` (no zero padding: natural sort matters), PNG/TIFF grey or
  colour JPEG, and ``experiment.toml`` per interface.md, with or without the calibration.

:func:`render_case` writes a folder and returns a :class:`Truth`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import cv2
import numba
import numpy as np
from scipy import integrate, special

__all__ = ["Case", "Truth", "omega_norm_true", "render_case"]


@dataclass
class Case:
    """Everything that defines one piece of footage (units in the names)."""

    size_px: tuple[int, int] = (1024, 768)  # width, height
    mm_per_px: float = 0.3
    center_offset_px: tuple[float, float] = (23.4, -17.8)  # axis minus image centre (x, y)
    n_frames: int = 40
    fps: float = 25.0
    omega_drive: float = 0.15  # rad/s; Omega
    amplitude: float = 1.0  # omega/Omega on the axis (rough 1, smooth 0.02-0.05, still 0)
    R_s_mm: float = 62.0
    delta_mm: float = 8.0
    sense: str = "cw"  # on screen (first row at the top)
    cell_radius_mm: float = 100.0
    split_radius_mm: float = 75.0
    grain_diameter_mm: float = 2.0
    polydispersity: float = 0.12
    vacancy: float = 0.04
    wall: str = "dark"  # dark | similar | bright | none
    wall_width_mm: float = 9.0
    grains: str = "sphere"  # sphere | textured | flat (uniform grey, no texture)
    lamp_azimuth_deg: float = 210.0
    lamp_elevation_deg: float = 50.0
    specular: float = 0.5
    ambient: float = 0.12  # 1 = no shading (only albedo and texture)
    exposure_frac: float = 0.5  # exposure time / frame interval
    psf_sigma_px: float = 0.5
    lamp_gradient: float = 0.12
    vignetting: float = 0.25
    prnu: float = 0.01
    drift: float = 0.06  # relative brightness change over the video
    full_well_e: float = 12000.0
    read_noise_e: float = 12.0
    bit_depth: int = 8
    fmt: str = "png"  # png | tif | jpg (colour) | mp4 (one colour video, footage.mp4)
    write_calibration: bool = False
    seed: int = 7
    extra: dict = field(default_factory=dict)


@dataclass
class Truth:
    """The exact truth of a rendered case."""

    center_px: tuple[float, float]
    mm_per_px: float
    omega_drive: float
    amplitude: float
    R_s_mm: float
    delta_mm: float
    omega0_norm: float
    sense: str
    n_grains: int
    folder: str

    def omega_norm(self, r_mm: np.ndarray) -> np.ndarray:
        """omega/Omega at radius r (exact)."""
        return omega_norm_true(r_mm, self.amplitude, self.R_s_mm, self.delta_mm)


def omega_norm_true(r_mm, amplitude: float, R_s_mm: float, delta_mm: float):
    """The error-function profile omega/Omega = A erfc((r - R_s) / delta) / 2."""
    return amplitude * 0.5 * special.erfc((np.asarray(r_mm, dtype=float) - R_s_mm) / delta_mm)


def _omega0_norm(amplitude: float, R_s_mm: float, delta_mm: float, r0: float = 5.0) -> float:
    """Area-weighted mean of omega/Omega over r < r0: int omega r dr / int r dr."""
    num, _ = integrate.quad(
        lambda r: float(omega_norm_true(r, amplitude, R_s_mm, delta_mm)) * r,
        0.0,
        r0,
        epsabs=1e-14,
        epsrel=1e-13,
    )
    return num / (0.5 * r0 * r0)


def _packing(c: Case, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Grain centres (polar: r mm, theta rad) and radii (mm) of a jittered hexagonal packing."""
    d = c.grain_diameter_mm
    s = 1.04 * d
    R = c.cell_radius_mm
    n = int(R / s) + 3
    i, j = np.meshgrid(np.arange(-n, n + 1), np.arange(-2 * n, 2 * n + 1), indexing="ij")
    x = s * (i + 0.5 * (j % 2))
    y = s * (math.sqrt(3) / 2) * j
    phi = rng.uniform(0, 2 * np.pi)
    x, y = x * math.cos(phi) - y * math.sin(phi), x * math.sin(phi) + y * math.cos(phi)
    x = x.ravel() + rng.normal(0, 0.06 * d, x.size) + rng.uniform(-s / 2, s / 2)
    y = y.ravel() + rng.normal(0, 0.06 * d, y.size) + rng.uniform(-s / 2, s / 2)
    a = 0.5 * d * (1 + rng.uniform(-c.polydispersity, c.polydispersity, x.size))
    r = np.hypot(x, y)
    keep = (r + a <= R) & (rng.random(x.size) >= c.vacancy)
    return np.column_stack([r[keep], np.arctan2(y[keep], x[keep])]), a[keep]


@numba.njit(cache=True)
def _splat(acc, cov, xc, yc, ang, a, alb, tex, ox, oy, light, spec):  # pragma: no cover
    """Add every grain's supersampled, motion-blurred sphere image into acc/cov.

    xc, yc, ang: (n, S) centre (px) and orientation (rad) of grain i at sub-sample k's instant;
    a: radius (px); alb: albedo; tex: (n, 6) pattern (amplitude, kx, ky, phase, kx2, ky2);
    ox, oy: (S,) sub-pixel offsets; light: (lx, ly, lz, ambient); spec: (hx, hy, amp, sigma).
    """
    h, w = acc.shape
    n, S = xc.shape
    lx, ly, lz, amb = light[0], light[1], light[2], light[3]
    hx, hy, samp, ssig = spec[0], spec[1], spec[2], spec[3]
    inv2s2 = 1.0 / (2.0 * ssig * ssig)
    wgt = 1.0 / S
    for i in range(n):
        ai = a[i]
        x0 = xc[i, 0]
        x1 = xc[i, 0]
        y0 = yc[i, 0]
        y1 = yc[i, 0]
        for k in range(S):
            x0 = min(x0, xc[i, k])
            x1 = max(x1, xc[i, k])
            y0 = min(y0, yc[i, k])
            y1 = max(y1, yc[i, k])
        c0 = max(0, int(math.floor(x0 - ai - 1)))  # noqa: RUF046 (numba)
        c1 = min(w - 1, int(math.ceil(x1 + ai + 1)))  # noqa: RUF046 (numba)
        r0 = max(0, int(math.floor(y0 - ai - 1)))  # noqa: RUF046 (numba)
        r1 = min(h - 1, int(math.ceil(y1 + ai + 1)))  # noqa: RUF046 (numba)
        ta, tkx, tky, tph, tkx2, tky2 = (
            tex[i, 0],
            tex[i, 1],
            tex[i, 2],
            tex[i, 3],
            tex[i, 4],
            tex[i, 5],
        )
        for py in range(r0, r1 + 1):
            for px in range(c0, c1 + 1):
                sacc = 0.0
                scov = 0.0
                for k in range(S):
                    dx = px + ox[k] - xc[i, k]
                    dy = py + oy[k] - yc[i, k]
                    q = (dx * dx + dy * dy) / (ai * ai)
                    if q >= 1.0:
                        continue
                    nx = dx / ai
                    ny = dy / ai
                    nz = math.sqrt(1.0 - q)
                    lam = nx * lx + ny * ly + nz * lz
                    if lam < 0.0:
                        lam = 0.0
                    v = alb[i] * (amb + (1.0 - amb) * lam)
                    if ta != 0.0:
                        ca = math.cos(ang[i, k])
                        sa = math.sin(ang[i, k])
                        u = nx * ca + ny * sa
                        t = -nx * sa + ny * ca
                        v *= 1.0 + ta * (
                            0.6 * math.cos(tkx * u + tky * t + tph)
                            + 0.4 * math.sin(tkx2 * u + tky2 * t)
                        )
                    ex = nx - hx
                    ey = ny - hy
                    v += samp * math.exp(-(ex * ex + ey * ey) * inv2s2)
                    sacc += v
                    scov += 1.0
                acc[py, px] += sacc * wgt
                cov[py, px] += scov * wgt


def _static_layers(c: Case, cx: float, cy: float, rng: np.random.Generator):
    """Background beyond the grains, illumination field and PRNU (all static)."""
    w, h = c.size_px
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float64)
    rr = np.hypot(xx - cx, yy - cy) * c.mm_per_px  # mm from the axis
    R, W = c.cell_radius_mm, c.wall_width_mm
    gap = 0.10  # shadowed gaps between grains (and between grains and the wall)
    bg = np.full((h, w), gap)
    ring = (rr >= R) & (rr < R + W)
    out = rr >= R + W
    fine = cv2.GaussianBlur(rng.normal(0, 1, (h, w)), (0, 0), 1.2)
    fine /= fine.std() + 1e-12
    if c.wall == "dark":
        bg[ring] = 0.07
        bg[out] = 0.45 + 0.02 * fine[out]
        tt = np.arctan2(yy - cy, xx - cx)
        for kb in range(16):  # bolt heads: bright discs of 3 mm on the ring
            tb = 2 * np.pi * kb / 16 + 0.1
            bx = cx + (R + W / 2) / c.mm_per_px * math.cos(tb)
            by = cy + (R + W / 2) / c.mm_per_px * math.sin(tb)
            db = np.hypot(xx - bx, yy - by) * c.mm_per_px
            bg = np.where(db < 1.5, 0.55 + 0.2 * np.cos(3 * tt), bg)
    elif c.wall == "similar":
        bg[ring] = 0.42 + 0.06 * fine[ring]
        bg[out] = 0.25
    elif c.wall == "bright":
        bg[ring] = 0.85 + 0.02 * fine[ring]
        bg[out] = 0.04
    elif c.wall != "none":
        raise ValueError(f"unknown wall {c.wall!r}")
    az = math.radians(c.lamp_azimuth_deg)
    lamp = 1 + c.lamp_gradient * ((xx - cx) * math.cos(az) + (yy - cy) * math.sin(az)) / (
        R / c.mm_per_px
    )
    rho2 = ((xx - (w - 1) / 2) ** 2 + (yy - (h - 1) / 2) ** 2) / ((w / 2) ** 2 + (h / 2) ** 2)
    illum = lamp * (1 - c.vignetting * rho2)
    prnu = 1 + c.prnu * rng.normal(0, 1, (h, w))
    return bg, illum, prnu, rr


def render_case(c: Case, folder: str | Path) -> Truth:
    """Render `c` into `folder` (frames + experiment.toml) and return the exact truth."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(c.seed)
    w, h = c.size_px
    cx = (w - 1) / 2 + c.center_offset_px[0]
    cy = (h - 1) / 2 + c.center_offset_px[1]
    pol, a_mm = _packing(c, rng)
    r_i, th0 = pol[:, 0], pol[:, 1]
    # keep grains that can be seen (with a margin)
    half_diag = math.hypot(max(cx, w - cx), max(cy, h - cy)) * c.mm_per_px + 3
    sel = r_i < half_diag
    r_i, th0, a_mm = r_i[sel], th0[sel], a_mm[sel]
    n = len(r_i)
    om = c.omega_drive * omega_norm_true(r_i, c.amplitude, c.R_s_mm, c.delta_mm)
    sgn = 1.0 if c.sense == "cw" else -1.0  # image angle atan2(y, x) grows clockwise on screen
    alb = rng.uniform(0.65, 1.0, n)
    tex = np.zeros((n, 6))
    if c.grains == "textured":
        tex[:, 0] = rng.uniform(0.25, 0.45, n)
        tex[:, 1:3] = rng.normal(0, 4.0, (n, 2))
        tex[:, 3] = rng.uniform(0, 2 * np.pi, n)
        tex[:, 4:6] = rng.normal(0, 6.0, (n, 2))
    el = math.radians(c.lamp_elevation_deg)
    az = math.radians(c.lamp_azimuth_deg)
    L = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
    H = L + np.array([0.0, 0.0, 1.0])
    H /= np.linalg.norm(H)
    light = np.array([L[0], L[1], L[2], c.ambient])
    spec = np.array([H[0], H[1], c.specular, 0.12])
    ss = 4
    S = ss * ss
    g = (np.arange(ss) + 0.5) / ss - 0.5
    ox, oy = (v.ravel().astype(np.float64) for v in np.meshgrid(g, g))
    bg, illum, prnu, _ = _static_layers(c, cx, cy, rng)
    a_px = a_mm / c.mm_per_px
    dt = 1.0 / c.fps
    vmax = 2**c.bit_depth - 1
    dn_per_e = 0.9 * vmax / c.full_well_e
    # colour tint of the beads and the scene (B, G, R) for colour JPEG
    tint = np.array([0.92, 1.0, 0.97])
    video = None
    if c.fmt == "mp4":
        video = cv2.VideoWriter(
            str(folder / "footage.mp4"), cv2.VideoWriter_fourcc(*"mp4v"), c.fps, (w, h)
        )
        if not video.isOpened():
            raise OSError("cannot open an mp4 writer")
    for f in range(c.n_frames):
        # each sub-sample at its own instant in the exposure (a fresh stratified permutation)
        tk = f * dt + c.exposure_frac * dt * ((rng.permutation(S) + rng.random(S)) / S - 0.5)
        th = th0[:, None] + sgn * om[:, None] * tk[None, :]
        xc = cx + (r_i / c.mm_per_px)[:, None] * np.cos(th)
        yc = cy + (r_i / c.mm_per_px)[:, None] * np.sin(th)
        acc = np.zeros((h, w))
        cov = np.zeros((h, w))
        if c.grains == "flat":
            sig = np.where(_disk_mask(h, w, cx, cy, c), 0.5, bg)
        else:
            _splat(acc, cov, xc, yc, th, a_px, alb, tex, ox, oy, light, spec)
            covc = np.minimum(cov, 1.0)
            sig = acc / np.maximum(cov, 1.0) + bg * (1.0 - covc)
        if c.psf_sigma_px > 0:
            sig = cv2.GaussianBlur(sig, (0, 0), c.psf_sigma_px)
        gain = 1 + c.drift * (f / max(c.n_frames - 1, 1) - 0.5)
        sig = np.clip(sig * illum * prnu * gain, 0, 1.1)
        e = rng.poisson(sig * c.full_well_e) + rng.normal(0, c.read_noise_e, sig.shape)
        dn = np.clip(np.round(e * dn_per_e), 0, vmax)
        img = dn.astype(np.uint16 if c.bit_depth == 16 else np.uint8)
        name = folder / f"frame{f + 1}.{c.fmt}"
        if video is not None:
            col = np.clip(np.round(dn[:, :, None] * tint[None, None, :]), 0, 255).astype(np.uint8)
            video.write(col)
            continue
        if c.fmt == "jpg":
            col = np.clip(np.round(dn[:, :, None] * tint[None, None, :]), 0, 255).astype(np.uint8)
            ok = cv2.imwrite(str(name), col, [cv2.IMWRITE_JPEG_QUALITY, 92])
        else:
            ok = cv2.imwrite(str(name), img)
        if not ok:
            raise OSError(f"cannot write {name}")
    if video is not None:
        video.release()
    lines = [
        f"fps = {c.fps!r}",
        f"omega_drive = {c.omega_drive!r}",
        f"cell_radius_mm = {c.cell_radius_mm!r}",
        f"split_radius_mm = {c.split_radius_mm!r}",
        f"grain_diameter_mm = {c.grain_diameter_mm!r}",
    ]
    if c.write_calibration:
        lines += [f"center_px = [{cx!r}, {cy!r}]", f"mm_per_px = {c.mm_per_px!r}"]
    return write_experiment_and_truth(folder, c, (cx, cy), lines, n_grains=n)


def write_experiment_and_truth(
    folder: Path, c, center_px: tuple[float, float], toml_lines: list[str], *, n_grains: int
) -> Truth:
    """Write `toml_lines` as the folder's experiment.toml and return the exact truth of the
    footage case `c` (any case with the fields of :class:`Truth`'s profile: fps, omega_drive,
    mm_per_px, amplitude, R_s_mm, delta_mm, sense)."""
    (folder / "experiment.toml").write_text("\n".join(toml_lines) + "\n")
    return Truth(
        center_px=center_px,
        mm_per_px=c.mm_per_px,
        omega_drive=c.omega_drive,
        amplitude=c.amplitude,
        R_s_mm=c.R_s_mm,
        delta_mm=c.delta_mm,
        omega0_norm=_omega0_norm(c.amplitude, c.R_s_mm, c.delta_mm),
        sense=c.sense,
        n_grains=n_grains,
        folder=str(folder),
    )


def _disk_mask(h: int, w: int, cx: float, cy: float, c: Case) -> np.ndarray:
    yy, xx = np.mgrid[0:h, 0:w]
    return np.hypot(xx - cx, yy - cy) * c.mm_per_px < c.cell_radius_mm


def case_dict(c: Case) -> dict:
    """The case as a plain dict (for the benchmark's JSON)."""
    return asdict(c)

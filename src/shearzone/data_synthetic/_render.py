"""Rendering: grains as smooth analytic intensity profiles evaluated at pixel centres.

Each bead of radius a (px) centred at the float position (x0, y0) contributes, at a pixel centre
(x, y) with d = |(x, y) - (x0, y0)|, u = (x - x0)/a, v = (y - y0)/a:

- coverage ``m = (erfc((d - a) / (sqrt(2) sigma)) - erfc((d + a) / (sqrt(2) sigma))) / 2``: the
  edge of a disc blurred by a Gaussian of standard deviation sigma = ``Look.blur_px``, made even
  in d so that it is smooth at the centre too (no cone tip when sigma is not small against a),
  or ``d < a`` when ``Look.sharp``;
- body ``albedo * (AMBIENT + DIFFUSE * g (Lz + Lx u + Ly v))`` with the Gaussian dome
  ``g = exp(-(u^2 + v^2) / (2 w^2))``: a bead lit from the lamp direction L, smooth (no high
  frequencies) and bounded outside the disc, so that the soft edge's tail carries no weight;
- a specular highlight and a weaker refracted caustic: Gaussians at fixed offsets from the centre
  along the lamp direction (they translate with the grain but do not turn with it), their widths
  widened by the blur.

Everything is a smooth function of (x - x0, y - y0) with a Gaussian edge spectrum, so sampled
intensities move faithfully with sub-pixel shifts (no peak locking from the renderer); the
``sharp`` mode is deliberately aliased. Contributions are summed per pixel as coverage C, body
B and highlight S, which makes the result independent of the order of the grains and identical
between the engines; overlaps (small after packing) are blended:
``I = bg - (bg - g) k + B min(C,1)/C + S`` with ``k = min(C, w)``: the beads hide only the layer
they lie on, the gaps (level g, weight w = its blurred share of the pixel; inside the cell
g = bg and w = 1, so ``I = bg (1 - min(C,1)) + ...``). Blurring is linear, so a bead touching
the wall whose blurred edge spills over it adds its light there without hiding the wall's:
the wall keeps its blurred share ``Phi`` (hiding the blurred background under the blurred bead
instead would leave the wall ``Phi (1 - C)``, a quarter instead of a half at the edge, which
read the wall's edge 0.2-0.3 px outwards at 3.6 px beads against a linear camera's image).

Two engines: ``"numba"`` (``_kernel``: a compiled loop splatting each grain within its bounding
circle, the grains sorted by position so that memory is touched in order) and ``"numpy"``
(``_numpy_engine``: the same arithmetic, vectorised over chunks of grains with ``np.bincount``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy import special

from shearzone.errors import InputError

Engine = Literal["auto", "numba", "numpy"]

# Lamp above-left of the frame (image coordinates: x to the right, y down); unit vector.
_L = np.array([-0.45, -0.55, 1.0])
LAMP = _L / np.linalg.norm(_L)
_H = LAMP + np.array([0.0, 0.0, 1.0])
HALF = _H / np.linalg.norm(_H)  # half vector: where the specular normal points
AMBIENT = 0.18
DIFFUSE = 0.34
DOME_WIDTH = 0.6  # the lit dome is a Gaussian of this width (in grain radii): smooth and bounded
DOME_W = 1.0 / (2.0 * DOME_WIDTH**2)
SPEC_PEAK = 0.55
SPEC_WIDTH = 0.14  # in units of the grain radius
CAUSTIC_PEAK = 0.10
CAUSTIC_WIDTH = 0.30
CAUSTIC_OFFSET = -0.45  # along the half vector, in units of the radius (opposite the lamp)
EDGE_REACH = 4.0  # pixels farther than a + EDGE_REACH * sigma from the centre are skipped
# The blurred edge erfc(z)/2 is tabulated and linearly interpolated (both engines): the
# interpolation error is below (h^2/8) max|f''| = 2e-6 for h = 1/256.
EDGE_ZMAX = 6.0
EDGE_Z = np.linspace(-EDGE_ZMAX, EDGE_ZMAX, int(2 * EDGE_ZMAX * 256) + 1)
EDGE_TABLE = 0.5 * special.erfc(EDGE_Z)


def resolve_engine(engine: str) -> str:
    """Return ``"numba"`` or ``"numpy"`` for `engine` (``"auto"`` prefers numba)."""
    if engine not in ("auto", "numba", "numpy"):
        raise InputError(f"engine (--engine) must be 'auto', 'numba' or 'numpy', got {engine!r}")
    if engine == "numpy":
        return "numpy"
    try:
        import numba  # noqa: F401
    except ImportError:
        if engine == "numba":
            raise InputError("engine 'numba' requested but numba is not installed") from None
        return "numpy"
    return "numba"


@dataclass(frozen=True, eq=False)
class GrainConstants:
    """Per-grain constants of the bead profile, in the order the kernels take them.

    Attributes
    ----------
    half : numpy.ndarray
        Half side of the box of pixels each grain touches (px, int64).
    reach : numpy.ndarray
        Radius beyond which a grain adds nothing (px).
    spec_w2, caus_w2 : numpy.ndarray
        Squared widths of the highlight and the caustic, widened by the blur (px^2).
    spec_amp, caus_amp : numpy.ndarray
        Their peak amplitudes (fractions of full scale).
    """

    half: np.ndarray
    reach: np.ndarray
    spec_w2: np.ndarray
    caus_w2: np.ndarray
    spec_amp: np.ndarray
    caus_amp: np.ndarray

    def kernel_args(self) -> tuple[np.ndarray, ...]:
        """The arrays as the kernels' positional arguments."""
        return (self.half, self.reach, self.spec_w2, self.caus_w2, self.spec_amp, self.caus_amp)


def _grain_constants(radius_px: np.ndarray, sigma: float, sharp: bool) -> GrainConstants:
    """Per-grain half box (px), reach (px), highlight widths^2 (px^2) and amplitudes."""
    a = np.asarray(radius_px, dtype=np.float64)
    reach = a + (0.0 if sharp else EDGE_REACH * sigma)
    half = np.ceil(reach).astype(np.int64) + 1
    s2 = 0.0 if sharp else sigma * sigma
    spec_w2 = (SPEC_WIDTH * a) ** 2 + s2
    caus_w2 = (CAUSTIC_WIDTH * a) ** 2 + s2
    # keep the integrated highlight constant when the blur widens it
    spec_amp = SPEC_PEAK * (SPEC_WIDTH * a) ** 2 / spec_w2
    caus_amp = CAUSTIC_PEAK * (CAUSTIC_WIDTH * a) ** 2 / caus_w2
    return GrainConstants(half, reach, spec_w2, caus_w2, spec_amp, caus_amp)


def splat(
    x_px: np.ndarray,
    y_px: np.ndarray,
    radius_px: np.ndarray,
    albedo: np.ndarray,
    *,
    shape: tuple[int, int],
    sigma: float,
    sharp: bool,
    engine: str = "auto",
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Accumulate coverage, body and highlight images (float64, shape (H, W)) of the grains.

    Parameters
    ----------
    x_px, y_px : numpy.ndarray
        Grain centres in pixel-centre coordinates (px): x = column, y = row.
    radius_px : numpy.ndarray
        Grain radii (px).
    albedo : numpy.ndarray
        Relative brightness of each grain (1).
    shape : (int, int)
        (H, W) of the image (px).
    sigma : float
        Gaussian blur (px); ignored when `sharp`.
    sharp : bool
        Hard-edged, point-sampled grains.
    engine : {"auto", "numba", "numpy"}
    """
    x = np.asarray(x_px, dtype=np.float64).ravel()
    y = np.asarray(y_px, dtype=np.float64).ravel()
    a = np.asarray(radius_px, dtype=np.float64).ravel()
    alb = np.asarray(albedo, dtype=np.float64).ravel()
    h, w = shape
    # grains whose reach does not touch the frame are skipped
    margin = a + (0.0 if sharp else EDGE_REACH * sigma) + 1.0
    keep = (x > -margin) & (x < w - 1 + margin) & (y > -margin) & (y < h - 1 + margin)
    if not keep.all():
        x, y, a, alb = x[keep], y[keep], a[keep], alb[keep]
    # visit grains in raster order (bands of 8 rows): the sums do not depend on the order, but
    # memory is touched in sequence, which makes the compiled loop several times faster
    order = np.lexsort((x, np.floor(y / 8.0)))
    x, y, a, alb = (np.ascontiguousarray(v[order]) for v in (x, y, a, alb))
    consts = _grain_constants(a, sigma, sharp)
    if resolve_engine(engine) == "numba":
        from ._kernel import splat_numba

        cover = np.zeros((h, w))
        body = np.zeros((h, w))
        spec = np.zeros((h, w))
        splat_numba(
            cover,
            body,
            spec,
            x,
            y,
            a,
            alb,
            *consts.kernel_args(),
            *_shading_constants(sigma, sharp),
            EDGE_TABLE,
            EDGE_ZMAX,
        )
        return cover, body, spec
    from ._numpy_engine import splat_numpy

    return splat_numpy(x, y, a, alb, *consts.kernel_args(), shape=shape, sigma=sigma, sharp=sharp)


def _shading_constants(sigma: float, sharp: bool) -> tuple[float | bool, ...]:
    inv = 0.0 if sharp else 1.0 / (math.sqrt(2.0) * sigma)
    return (
        float(inv),
        bool(sharp),
        float(LAMP[0]),
        float(LAMP[1]),
        float(LAMP[2]),
        float(HALF[0]),
        float(HALF[1]),
        AMBIENT,
        DIFFUSE,
        CAUSTIC_OFFSET,
        DOME_W,
    )


def composite(
    cover: np.ndarray,
    body: np.ndarray,
    spec: np.ndarray,
    background: np.ndarray,
    under: tuple[np.ndarray, float] | None = None,
) -> np.ndarray:
    """Blend the accumulated grain images over `background` (see module docstring).

    `under` is the layer the beads lie on, as (its share of each pixel (1), its level
    (fraction of full scale)); None: all of `background` (a uniform one, :func:`render_grains`).
    """
    if under is None:
        k = np.minimum(cover, 1.0)
        val = background * (1.0 - k) + spec
    else:
        share, level = under
        k = np.minimum(cover, share)
        val = background * (1.0 - k) + (background - level) * k + spec
    val += body * np.divide(
        np.minimum(cover, 1.0), cover, out=np.zeros_like(cover), where=cover > 0
    )
    return val


def finish(
    cover: np.ndarray,
    body: np.ndarray,
    spec: np.ndarray,
    *,
    background: np.ndarray,
    under: tuple[np.ndarray, float],
    lamp: np.ndarray,
    glare: np.ndarray | None,
    gain: float,
    contrast: float,
    pivot: float,
    read_noise: float,
    shot_noise: float,
    noise: np.ndarray | None,
    bit_depth: int,
    engine: str,
) -> np.ndarray:
    """Composite, apply contrast, lamp field, flicker gain, glare and noise; quantise.

    `under` is the gaps' layer the beads hide, (its share of each pixel (1), its level): see
    :func:`composite`.

    ``I = ((pivot + contrast (composite - pivot)) lamp gain + glare``, then
    ``+ sqrt(read^2 + shot max(I, 0)) * noise``, then ``floor(I (2^b - 1) + 0.5)`` clipped.
    """
    top = float(2**bit_depth - 1)
    dtype = np.uint8 if bit_depth == 8 else np.uint16
    if resolve_engine(engine) == "numba":
        from ._kernel import finish_numba

        out = np.empty(cover.shape, dtype=dtype)
        empty = np.zeros((0, 0))
        finish_numba(
            out,
            cover,
            body,
            spec,
            background,
            under[0],
            float(under[1]),
            lamp,
            empty if glare is None else glare,
            float(gain),
            float(contrast),
            float(pivot),
            float(read_noise) ** 2,
            float(shot_noise),
            empty.astype(np.float32) if noise is None else noise,
            top,
        )
        return out
    val = composite(cover, body, spec, background, under)
    val = pivot + contrast * (val - pivot)
    val = val * (lamp * gain)
    if glare is not None:
        val += glare
    if noise is not None:
        val += np.sqrt(read_noise**2 + shot_noise * np.maximum(val, 0.0)) * noise
    q = np.clip(val * top + 0.5, 0.0, top)
    return q.astype(dtype)


def render_grains(
    x_px: np.ndarray,
    y_px: np.ndarray,
    radius_px: np.ndarray,
    *,
    shape: tuple[int, int],
    albedo: np.ndarray | None = None,
    blur_px: float = 0.8,
    sharp: bool = False,
    background: float = 0.0,
    engine: Engine = "auto",
) -> np.ndarray:
    """Render beads at exact float positions on a uniform background, without any nuisance.

    Parameters
    ----------
    x_px, y_px : array_like
        Grain centres in pixel-centre coordinates (px): x = column, y = row, (0, 0) = centre of
        the first pixel.
    radius_px : array_like
        Grain radii (px), broadcast against `x_px`.
    shape : (int, int)
        (H, W) of the image (px).
    albedo : array_like, optional
        Relative brightness of each grain (1); default 1.
    blur_px : float
        Gaussian optical blur (px), >= 0.3.
    sharp : bool
        Hard-edged, point-sampled (aliased) grains instead.
    background : float
        Grey level between grains (fraction of full scale).
    engine : {"auto", "numba", "numpy"}

    Returns
    -------
    numpy.ndarray
        Float64 image of shape `shape`, intensities as fractions of full scale.
    """
    x = np.atleast_1d(np.asarray(x_px, dtype=float))
    y = np.atleast_1d(np.asarray(y_px, dtype=float))
    if x.shape != y.shape:
        raise InputError(f"x_px and y_px differ in shape: {x.shape} and {y.shape}")
    a = np.broadcast_to(np.asarray(radius_px, dtype=float), x.shape)
    if np.any(~(a > 0)):
        raise InputError("radius_px must be > 0")
    if not sharp and not blur_px >= 0.3:
        raise InputError(f"blur_px must be >= 0.3 px (or sharp=True), got {blur_px}")
    alb = np.ones_like(x) if albedo is None else np.broadcast_to(np.asarray(albedo, float), x.shape)
    h, w = (int(v) for v in shape)
    cover, body, spec = splat(
        x, y, a, alb, shape=(h, w), sigma=float(blur_px), sharp=sharp, engine=engine
    )
    return composite(cover, body, spec, np.full((h, w), float(background)))

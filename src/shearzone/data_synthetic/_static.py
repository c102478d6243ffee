"""What does not move over a video: the gaps and the wall behind the beads, the lamp, the glare."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage, special

from ._params import Look, Scene

# Grey levels of the scene (fractions of full scale, before lamp, contrast and noise).
GAP_LEVEL = 0.08  # deep, shadowed gaps between top-layer beads
WALL_LEVEL = 0.62  # the stationary rim beyond R (textured)
WALL_TEXTURE = 0.12  # relative amplitude of the rim's stationary texture
OUTSIDE_LEVEL = 0.03  # beyond the rim
LAMP_ANGLE_DEG = 35.0  # direction of the lamp's brightness gradient across the frame


@dataclass(frozen=True)
class FrameGeometry:
    """Where the cell sits in the frame.

    Attributes
    ----------
    shape : (int, int)
        (H, W) of a frame (px).
    center_px : (float, float)
        The axis (x, y) in pixel-centre coordinates (px).
    mm_per_px : float
        Image scale (mm/px).
    sense : float
        +1 when the surface turns counter-clockwise on screen, -1 when clockwise.
    """

    shape: tuple[int, int]
    center_px: tuple[float, float]
    mm_per_px: float
    sense: float


@dataclass(frozen=True, eq=False)
class StaticField:
    """The images every frame shares (shape (H, W), fractions of full scale).

    Attributes
    ----------
    background : numpy.ndarray
        Seen where no bead covers: dark gaps inside R, the textured bright rim, dark beyond.
    gap_share : numpy.ndarray
        The gaps' (blurred) share of each pixel (1): the layer the beads lie on and hide (1
        inside the cell, 0 on the rim; at level ``GAP_LEVEL``).
    lamp : numpy.ndarray
        Multiplicative lamp field (1): a linear gradient times vignetting.
    glare : numpy.ndarray or None
        Additive stationary top-plate reflection; None when ``Look.glare`` is 0.
    """

    background: np.ndarray
    gap_share: np.ndarray
    lamp: np.ndarray
    glare: np.ndarray | None


def static_field(
    geometry: FrameGeometry, scene: Scene, look: Look, rng: np.random.Generator
) -> StaticField:
    """Draw the background, lamp field and glare of a video.

    Parameters
    ----------
    geometry : FrameGeometry
    scene : Scene
        Cell radius R and visible wall width (mm), grain diameter (mm, the rim texture's size).
    look : Look
        Blur (px), illumination gradient, vignetting, glare.
    rng : numpy.random.Generator
        Draws the rim texture, then the glare's place and orientation.
    """
    h, w = geometry.shape
    cx, cy = geometry.center_px
    mm_per_px = geometry.mm_per_px
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float64)
    rad = np.hypot(xx - cx, yy - cy) * mm_per_px  # mm
    big_r = scene.cell_radius_mm
    outer = big_r + scene.wall_width_mm
    sig_mm = (look.blur_px if not look.sharp else 0.0) * mm_per_px

    def step(edge_mm: float) -> np.ndarray:
        if sig_mm == 0:
            return (rad >= edge_mm).astype(np.float64)
        return 0.5 * special.erfc((edge_mm - rad) / (math.sqrt(2) * sig_mm))

    # stationary texture of the rim: smoothed noise, about a grain in size
    tex = rng.standard_normal((h, w))
    tex = ndimage.gaussian_filter(tex, sigma=max(0.25 * scene.grain_diameter_mm / mm_per_px, 0.7))
    tex /= max(tex.std(), 1e-12)
    wall = WALL_LEVEL * (1.0 + WALL_TEXTURE * tex)
    inside, beyond = step(big_r), step(outer)
    background = GAP_LEVEL * (1 - inside) + wall * (inside - beyond) + OUTSIDE_LEVEL * beyond
    # lamp: linear gradient across the frame, times vignetting about the frame centre
    half_diag = math.hypot(w / 2, h / 2)
    ang = math.radians(LAMP_ANGLE_DEG)
    u = ((xx - (w - 1) / 2) * math.cos(ang) + (yy - (h - 1) / 2) * math.sin(ang)) / (half_diag)
    lamp = 1.0 - look.illumination_gradient * u
    rho2 = ((xx - (w - 1) / 2) ** 2 + (yy - (h - 1) / 2) ** 2) / half_diag**2
    lamp *= 1.0 - look.vignetting * rho2
    glare = None
    if look.glare > 0:
        # a stationary elongated reflection of the lamp in the top plate
        big_r_px = big_r / mm_per_px
        where = rng.uniform(0, 2 * math.pi)
        gx = cx + 0.35 * big_r_px * math.cos(where)
        gy = cy + 0.35 * big_r_px * math.sin(where)
        t = rng.uniform(0, math.pi)  # orientation of the streak
        a_ = (xx - gx) * math.cos(t) + (yy - gy) * math.sin(t)
        b_ = -(xx - gx) * math.sin(t) + (yy - gy) * math.cos(t)
        glare = look.glare * np.exp(
            -0.5 * ((a_ / (0.30 * big_r_px)) ** 2 + (b_ / (0.06 * big_r_px)) ** 2)
        )
    return StaticField(background, 1.0 - inside, lamp, glare)

"""A dense random packing of polydisperse discs: the top layer of beads, seen from above.

No dynamics: random positions at the target area fraction, then a few sweeps that push
overlapping pairs apart (cKDTree neighbour pairs) and keep every disc inside r < R. The result
is amorphous (no lattice, so no spurious periodic correlation peaks) and covers the surface.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from ._params import Scene


@dataclass(frozen=True, eq=False)
class Packing:
    """Grains of the top layer at t = 0 (polar coordinates about the axis).

    Attributes
    ----------
    r_mm : numpy.ndarray
        Radius of each grain centre (mm).
    phi0 : numpy.ndarray
        Polar angle of each grain centre at t = 0 (rad), counted in the drive's sense.
    radius_mm : numpy.ndarray
        Grain radius (mm).
    albedo : numpy.ndarray
        Relative brightness of each bead (1), around 1.
    """

    r_mm: np.ndarray
    phi0: np.ndarray
    radius_mm: np.ndarray
    albedo: np.ndarray

    def __len__(self) -> int:
        return int(self.r_mm.size)


def _relax(
    xy: np.ndarray, rad: np.ndarray, true_rad: np.ndarray, big_r: float, sweeps: int
) -> None:
    """Push overlapping discs (radii `rad`) apart in place; keep true discs inside r < R.

    Neighbour pairs are found once (with a skin of half a mean radius) and reused for all sweeps.
    """
    n = xy.shape[0]
    pairs = cKDTree(xy).query_pairs(2 * rad.max() + 0.5 * rad.mean(), output_type="ndarray")
    limit = big_r - true_rad
    for _ in range(sweeps):
        if pairs.size:
            i, j = pairs[:, 0], pairs[:, 1]
            sep = xy[j] - xy[i]
            dist = np.hypot(sep[:, 0], sep[:, 1])
            overlap = rad[i] + rad[j] - dist
            hit = overlap > 0
            if not hit.any():
                return
            i, j, sep, dist, overlap = i[hit], j[hit], sep[hit], dist[hit], overlap[hit]
            push = (0.5 * overlap / np.maximum(dist, 1e-9))[:, None] * sep
            for k in (0, 1):
                xy[:, k] += np.bincount(j, push[:, k], n) - np.bincount(i, push[:, k], n)
        r = np.hypot(xy[:, 0], xy[:, 1])
        out = r > limit
        xy[out] *= (limit[out] / r[out])[:, None]


def pack_grains(
    scene: Scene, *, rng: np.random.Generator, sweeps: int = 30, grow_steps: int = 12
) -> Packing:
    """Pack polydisperse discs into the disc r < R at ``scene.packing_fraction``.

    Parameters
    ----------
    scene : Scene
        Cell radius (mm), grain diameter (mm), polydispersity and packing fraction.
    rng : numpy.random.Generator
        The only source of randomness.
    sweeps : int
        Overlap-relaxation sweeps per growth step.
    grow_steps : int
        Steps in which the discs grow from a loose packing to their full size.

    Returns
    -------
    Packing
    """
    big_r = scene.cell_radius_mm
    d = scene.grain_diameter_mm
    p = scene.polydispersity
    mean_area = np.pi * (d / 2) ** 2 * (1 + p * p / 3)
    n = max(round(scene.packing_fraction * np.pi * big_r**2 / mean_area), 1)
    radius = 0.5 * d * rng.uniform(1 - p, 1 + p, size=n)
    # uniform in the disc of radius R - a_i
    rr = (big_r - radius) * np.sqrt(rng.uniform(0, 1, size=n))
    ang = rng.uniform(0, 2 * np.pi, size=n)
    xy = np.column_stack([rr * np.cos(ang), rr * np.sin(ang)])
    # grow the discs from a loose start to full size, removing overlaps at every step, so that
    # the packing stays homogeneous (no holes left where random clusters were pushed apart)
    start = min(1.0, math.sqrt(0.5 / scene.packing_fraction))
    for scale in np.linspace(start, 1.0, grow_steps):
        _relax(xy, radius * scale, radius, big_r, sweeps)
    _relax(xy, radius, radius, big_r, 2 * sweeps)
    r_mm = np.hypot(xy[:, 0], xy[:, 1])
    phi0 = np.arctan2(xy[:, 1], xy[:, 0])
    albedo = rng.uniform(0.8, 1.2, size=n)
    return Packing(r_mm=r_mm, phi0=phi0, radius_mm=radius, albedo=albedo)

"""The (r, h) lattice of the model: sites, K-stencil, strength cells, edge costs, absorbing set.

Placement
---------
Grains: ``n_c = round(R_c / d)`` across the split and ``n_h = round(H / d)`` layers, so the grain
width is ``d_r = R_c / n_c`` and the layer height ``d_h = H / n_h`` (both within half a grain over
R_c or H of d). The path lattice refines them m = ``refine`` times: columns ``i = 0 .. ni`` at
``r = i * dr`` with ``dr = d_r / m``, so that the axis ``r = 0`` is column 0 and the split
``(R_c, 0)`` is a site; the last column is the one nearest to ``R``. Rows ``j = 0 .. nh`` at
``h = j * dh`` with ``dh = d_h / m``: the bottom is row 0 and the free surface ``h = H`` row ``nh``.
Edge lengths use the true spacings.

Strengths
---------
The random strengths live on cells: with ``strength_field="grain"`` on the grains (see
:mod:`._geometry`: cell columns centred on ``r = I d_r``, cell rows the layers); a move pays the
exact dissipation integral of each grain it crosses. With ``strength_field="site"`` (the paper's
lattice, m = 1) on the lattice sites themselves, as follows.

Site weights (``site`` field)
-----------------------------
Site strength ``m = mu * f``. With ``boundary_rule="site"``, ``f = mu_rel`` on the bottom row,
``wall_mu_rel`` on the last column (their product in the corner), 1 elsewhere. With the default
``boundary_rule="edge"``, ``f = 1`` and instead the cost of a move along the bottom row (both ends
at h = 0) is multiplied by mu_rel, that of a move along the wall column by wall_mu_rel.
The load is ``p(h) = (H - h) + hP`` with ``hP = pressure_ratio * H``.
The cost of the edge A -> B is the dissipation integral along the straight segment,
``|AB| * integral_0^1 m(t) r(t)**2 p(t) dt``, with ``r`` and ``p`` exact along the segment and
``m`` interpolated linearly between ``m_A`` and ``m_B`` (``edge_rule="exact"``, the default;
3-point Gauss-Legendre, exact for this quartic). ``edge_rule="trapezoid"`` uses
``|AB| * (w_A + w_B) / 2`` with the site weight ``w = m r**2 p``. Either way the cost is
``m_A * cA[A, k] + m_B * cB[A, k]`` with geometric tables cA, cB.

With P = 0 the surface sites have p = 0 and the axis sites r = 0. The trapezoid rule then makes the
last move of a band to the surface cost ``|AB| w_A / 2`` whatever its horizontal offset, so moves
(+1, 2) and (-1, 2) tie exactly and the end column is decided by the heap order; the exact rule
has no such tie (the move toward the axis is cheaper, as in the continuum).

Absorbing set: the axis column ``i = 0`` and the surface row ``j = nh``. They are never expanded: a
band ends at the first absorbing site it settles (otherwise it would run along the unloaded surface
for free).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from shearzone.contract import OMEGA0_RADIUS_MM

from .params import VERIFIED_SITES_ACROSS_SPLIT, ModelParameters


def stencil_offsets(k: int) -> np.ndarray:
    """Offsets (di, dj) with max(|di|, |dj|) <= k and gcd(|di|, |dj|) = 1, shape (S, 2).

    ``k = 1`` gives the 8 king moves, ``k = 2`` 16, ``k = 3`` 32, ``k = 5`` 80 directions.
    """
    out = [
        (di, dj)
        for dj in range(-k, k + 1)
        for di in range(-k, k + 1)
        if (di, dj) != (0, 0) and math.gcd(abs(di), abs(dj)) == 1
    ]
    return np.array(out, dtype=np.int64)


@dataclass(frozen=True)
class Lattice:
    """A built lattice (see the module docstring for the placement and weights).

    Attributes
    ----------
    params : ModelParameters
    ni, nh : int
        Index of the last column (r ~ R) and of the surface row (h = H).
    dr_mm, dh_mm : float
        Column and row spacing of the path lattice.
    i_split : int
        Column of the split (the source site is ``(i_split, 0)``).
    """

    params: ModelParameters
    ni: int
    nh: int
    dr_mm: float
    dh_mm: float
    i_split: int

    @classmethod
    def build(cls, params: ModelParameters) -> Lattice:
        """Lay out the lattice for `params` (a warning when it is coarser than verified)."""
        if params.coarse_lattice:
            warnings.warn(
                f"the path lattice has {params.sites_across_split:.1f} sites across the split "
                f"radius (grain_diameter_mm {params.grain_diameter_mm:g}, refine "
                f"{params.nodes_per_grain}); the band's surface radius is verified within 0.01 "
                f"R_c only from {VERIFIED_SITES_ACROSS_SPLIT:g} sites (measured 0.012 R_c off at "
                "10-20): raise refine (--refine) for a finer lattice",
                stacklevel=3,
            )
        d = params.grain_diameter_mm
        m = params.nodes_per_grain
        n_c = round(params.split_radius_mm / d)
        dr = params.split_radius_mm / n_c / m
        ni = round(params.cell_radius_mm / dr)
        nh = max(round(params.fill_height_mm / d), 2) * m
        return cls(params, ni, nh, dr, params.fill_height_mm / nh, n_c * m)

    @property
    def ni1(self) -> int:
        """Number of columns."""
        return self.ni + 1

    @property
    def nh1(self) -> int:
        """Number of rows."""
        return self.nh + 1

    @property
    def n_sites(self) -> int:
        """Number of sites; site index ``s = j * ni1 + i``."""
        return self.ni1 * self.nh1

    @property
    def source(self) -> int:
        """Site index of the split (R_c, 0)."""
        return self.i_split

    @property
    def grains(self) -> bool:
        """True for the strength fields on grains (``grain`` and ``smooth``)."""
        return self.params.strength_field != "site"

    @cached_property
    def r_mm(self) -> np.ndarray:
        """Column radii (mm)."""
        return np.arange(self.ni1) * self.dr_mm

    @cached_property
    def h_mm(self) -> np.ndarray:
        """Row heights (mm)."""
        return np.arange(self.nh1) * self.dh_mm

    @cached_property
    def offsets(self) -> np.ndarray:
        """Stencil offsets (S, 2) as (di, dj)."""
        return stencil_offsets(self.params.stencil)

    @cached_property
    def direction_index(self) -> np.ndarray:
        """(2K + 1, 2K + 1) table: ``[dj + K, di + K]`` -> stencil direction, -1 if none."""
        k = self.params.stencil
        lut = np.full((2 * k + 1, 2 * k + 1), -1, dtype=np.int64)
        for n, (di, dj) in enumerate(self.offsets):
            lut[dj + k, di + k] = n
        return lut

    @cached_property
    def load_mm(self) -> np.ndarray:
        """p(h) = (H - h) + hP per row (mm); exactly hP on the surface row."""
        p = self.params
        load = (p.fill_height_mm - self.h_mm) + p.top_load_mm
        load[-1] = p.top_load_mm
        return load

    @property
    def cell_shape(self) -> tuple[int, int]:
        """(rows, columns) of the strength cells (grains, or the sites themselves)."""
        if not self.grains:
            return self.nh1, self.ni1
        m = self.params.nodes_per_grain
        if self.params.strength_field == "smooth":
            return self.nh // m + 1, -(-self.ni // m) + 1
        return self.nh // m, int(np.floor(self.ni / m + 0.5)) + 1

    @property
    def n_cells(self) -> int:
        """Number of strength cells; cell index ``J * columns + I``."""
        rows, cols = self.cell_shape
        return rows * cols

    @cached_property
    def site_factor(self) -> np.ndarray:
        """Friction factor f per site (mu_rel on the bottom row, wall_mu_rel on the last column)."""
        f = np.ones((self.nh1, self.ni1))
        if self.params.boundary_rule == "site":
            f[0, :] *= self.params.mu_rel
            f[:, -1] *= self.params.wall_mu_rel
        return np.ascontiguousarray(f.ravel())

    @cached_property
    def cell_factor(self) -> np.ndarray:
        """Friction factor per strength cell: a cell weighs ``mu * cell_factor``.

        ``site`` field: :attr:`site_factor`. ``grain`` field: mu_rel on the bottom grain layer
        with ``boundary_rule="site"``, 1 elsewhere (with the default ``edge`` rule, mu_rel is in
        the edge weights of moves along the plate instead).
        """
        if not self.grains:
            return self.site_factor
        rows, cols = self.cell_shape
        f = np.ones((rows, cols))
        if self.params.boundary_rule == "site":
            f[0, :] *= self.params.mu_rel
            f[:, -1] *= self.params.wall_mu_rel
        return np.ascontiguousarray(f.ravel())

    @cached_property
    def site_weight(self) -> np.ndarray:
        """``r**2 * p(h)`` per site (mm^3), flat."""
        return np.ascontiguousarray((self.load_mm[:, None] * (self.r_mm**2)[None, :]).ravel())

    @cached_property
    def absorbing(self) -> np.ndarray:
        """Boolean mask of absorbing sites (axis column and surface row), flat."""
        a = np.zeros((self.nh1, self.ni1), dtype=np.bool_)
        a[:, 0] = True
        a[-1, :] = True
        return a.ravel()

    @cached_property
    def neighbours(self) -> np.ndarray:
        """Neighbour site per (site, direction), -1 outside the lattice; shape (n_sites, S)."""
        off = self.offsets
        i = np.arange(self.ni1)[None, :, None] + off[None, None, :, 0]
        j = np.arange(self.nh1)[:, None, None] + off[None, None, :, 1]
        ok = (i >= 0) & (i < self.ni1) & (j >= 0) & (j < self.nh1)
        nb = np.where(ok, j * self.ni1 + i, -1).reshape(self.n_sites, len(off))
        return np.ascontiguousarray(nb, dtype=np.int64)

    @cached_property
    def edge_tables(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(cnt, cell, w)``: the cells move k out of site a pays and their weights.

        Shapes (n_sites, S) and (n_sites, S, C). The cost of the move is
        ``sum(strength[cell[a, k, e]] * w[a, k, e] for e < cnt[a, k])`` (mm^4 per unit
        strength), with ``strength = mu * cell_factor``.
        """
        if self.grains:
            return self._grain_tables()
        return self._site_tables()

    def _grain_tables(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        from ._geometry import grain_edge_tables, smooth_edge_tables

        p = self.params
        m = p.nodes_per_grain
        k = p.stencil
        rows, cols = self.cell_shape
        plate = p.mu_rel if p.boundary_rule == "edge" else 1.0
        wall = p.wall_mu_rel if p.boundary_rule == "edge" else 1.0
        max_cells = 4 * (k // m + 3)
        if p.strength_field == "smooth":
            cnt, cell, w = smooth_edge_tables(
                self.ni1, self.nh1, self.dr_mm, self.dh_mm, m, self.offsets, self.load_mm,
                cols, plate, wall, 2 * max_cells,
            )  # fmt: skip
        else:
            cnt, cell, w = grain_edge_tables(
                self.ni1, self.nh1, self.dr_mm, self.dh_mm, m, self.offsets, self.load_mm,
                cols, rows, plate, wall, max_cells,
            )  # fmt: skip
        used = max(int(cnt.max()), 1)
        return cnt, np.ascontiguousarray(cell[:, :, :used]), np.ascontiguousarray(w[:, :, :used])

    def _site_tables(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        off = self.offsets
        i0 = np.arange(self.ni1)[None, :, None]
        j0 = np.arange(self.nh1)[:, None, None]
        i = i0 + off[None, None, :, 0]
        j = j0 + off[None, None, :, 1]
        ok = (i >= 0) & (i < self.ni1) & (j >= 0) & (j < self.nh1)
        length = np.hypot(off[:, 0] * self.dr_mm, off[:, 1] * self.dh_mm)[None, None, :]
        ra = (i0 * self.dr_mm).astype(float)
        rb = np.clip(i, 0, self.ni) * self.dr_mm
        pa = self.load_mm[j0]
        pb = self.load_mm[np.clip(j, 0, self.nh)]
        if self.params.edge_rule == "trapezoid":
            ca = 0.5 * length * ra**2 * pa * np.ones(ok.shape)
            cb = 0.5 * length * rb**2 * pb
        else:
            x, wq = np.polynomial.legendre.leggauss(3)
            ca = np.zeros(ok.shape)
            cb = np.zeros(ok.shape)
            for t, wt in zip(0.5 * (x + 1.0), 0.5 * wq, strict=True):
                f = wt * length * (ra + t * (rb - ra)) ** 2 * (pa + t * (pb - pa))
                ca += (1.0 - t) * f
                cb += t * f
        if self.params.boundary_rule == "edge":
            fac = np.ones(ok.shape)
            fac = np.where((j0 == 0) & (j == 0), self.params.mu_rel, fac)
            fac = np.where((i0 == self.ni) & (i == self.ni), fac * self.params.wall_mu_rel, fac)
            ca = ca * fac
            cb = cb * fac
        n_dir = len(off)
        cnt = np.where(ok, 2, 0).reshape(self.n_sites, n_dir).astype(np.int64)
        cell = np.zeros((self.n_sites, n_dir, 2), dtype=np.int64)
        cell[:, :, 0] = np.arange(self.n_sites)[:, None]
        cell[:, :, 1] = np.maximum(self.neighbours, 0)
        w = np.zeros((self.n_sites, n_dir, 2))
        w[:, :, 0] = np.where(ok, ca, 0.0).reshape(self.n_sites, n_dir)
        w[:, :, 1] = np.where(ok, cb, 0.0).reshape(self.n_sites, n_dir)
        return cnt, cell, w

    @cached_property
    def edges(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Directed edges ``(src, dst, cell, w)`` out of every non-absorbing site (for csgraph);
        `cell` and `w` are (E, C) with zero weights past each edge's cell count."""
        nb = self.neighbours
        cnt, cell, w = self.edge_tables
        src = np.repeat(np.arange(self.n_sites), nb.shape[1])
        dst = nb.ravel()
        keep = (dst >= 0) & ~self.absorbing[src]
        c = cell.reshape(-1, cell.shape[2])[keep]
        ww = w.reshape(-1, w.shape[2])[keep]
        live = np.arange(cell.shape[2])[None, :] < cnt.ravel()[keep][:, None]
        return src[keep], dst[keep], np.where(live, c, 0), np.where(live, ww, 0.0)

    def cell_ring(self, radius: int) -> np.ndarray:
        """Cells within Chebyshev `radius` of each cell (itself first), -1 outside the field;
        shape (n_cells, (2 radius + 1)**2). Used by the ``neighbours`` renewal."""
        rows, cols = self.cell_shape
        rng = range(-radius, radius + 1)
        off = np.array([(0, 0)] + [(a, b) for b in rng for a in rng if (a, b) != (0, 0)])
        i = np.arange(cols)[None, :, None] + off[None, None, :, 0]
        j = np.arange(rows)[:, None, None] + off[None, None, :, 1]
        ok = (i >= 0) & (i < cols) & (j >= 0) & (j < rows)
        return np.ascontiguousarray(
            np.where(ok, j * cols + i, -1).reshape(rows * cols, len(off)), dtype=np.int64
        )

    def ij(self, site: np.ndarray | int) -> tuple[np.ndarray, np.ndarray]:
        """Column and row of site indices."""
        site = np.asarray(site)
        return site % self.ni1, site // self.ni1

    @cached_property
    def omega0_weights(self) -> np.ndarray:
        """Area weights of the surface columns for omega0 (r < OMEGA0_RADIUS_MM), summing to 1.

        Column i stands for the ring [r_i - dr/2, r_i + dr/2] (clipped to [0, 5 mm], the contract's
        omega0 radius).
        """
        r0 = OMEGA0_RADIUS_MM
        lo = np.clip(self.r_mm - 0.5 * self.dr_mm, 0.0, r0)
        hi = np.clip(self.r_mm + 0.5 * self.dr_mm, 0.0, r0)
        a = hi**2 - lo**2
        return a / a.sum()

"""Continuum reference: the Euler-Lagrange solution of the band functional for uniform mu.

In units R_c = 1, the narrow band minimises ``E = integral r**2 p(h) ds`` with
``p(h) = (H - h) + hP`` from the split (1, 0) to the absorbing set (the surface h = H or the axis
r = 0). This is Fermat's principle with the index ``n = r**2 p``; its rays obey, in arc length s
with the tangent angle theta,

    dr/ds = cos(theta),  dh/ds = sin(theta),
    dtheta/ds = (-n_r sin(theta) + n_h cos(theta)) / n = -2 sin(theta) / r - cos(theta) / p(h).

The index vanishes on the absorbing set when P = 0 (p = 0 on the surface, r = 0 on the axis), so
shooting from the split is singular there. The rays are therefore shot *backwards* from the end:

- open branch: from the surface point (r_e, H), where the regular solution is
  ``r = r_e + y**2 / (2 r_e) + O(y**4)`` with ``y = H - h`` (P = 0), or leaves perpendicularly with
  ``dr/dy = 0`` (P > 0, the transversality condition);
- closed branch (a dome): from the axis point (0, h_a), where ``h = h_a - r**2 / (6 p(h_a))``;
- bottom slide: along h = 0 from 1 to 0 at cost ``mu_rel (H + hP) / 3``.

The end point (r_e or h_a) is found by root finding so that the ray passes through (1, 0); the
band is the branch of least E. This solver shares no code with the lattice.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from shearzone.errors import InputError


@dataclass(frozen=True)
class ContinuumBand:
    """The continuum band, in units of R_c.

    Attributes
    ----------
    branch : {"open", "dome", "slide"}
        Which branch has the least dissipation.
    r_end : float
        Surface radius / R_c (NaN unless open).
    energy : float
        Dissipation of the band (units mu R_c^4 rho g).
    energies : dict
        Least dissipation per branch (``inf`` when the branch does not exist).
    path_r, path_h : numpy.ndarray
        The band from the split to its end (units R_c).
    """

    branch: str
    r_end: float
    energy: float
    energies: dict
    path_r: np.ndarray
    path_h: np.ndarray

    @property
    def closed(self) -> bool:
        """True when no part of the surface turns (dome or bottom slide)."""
        return self.branch != "open"


def _rhs(H: float, hp: float):
    def f(s, y):
        r, h, th, _ = y
        p = H - h + hp
        return [np.cos(th), np.sin(th), -2.0 * np.sin(th) / r - np.cos(th) / p, r * r * p]

    return f


def _shoot(H: float, hp: float, y0: list[float], s_max: float):
    """Integrate a ray from state y0 until it reaches the bottom; return (r_bottom, sol) or None."""

    def bottom(s, y):
        return y[1]

    bottom.terminal = True
    bottom.direction = -1

    def axis(s, y):
        return y[0] - 1e-9

    axis.terminal = True
    axis.direction = -1

    def top(s, y):
        return H - 1e-12 - y[1]

    top.terminal = True
    top.direction = -1

    sol = solve_ivp(
        _rhs(H, hp),
        (0.0, s_max),
        y0,
        method="DOP853",
        rtol=1e-10,
        atol=1e-12,
        events=(bottom, axis, top),
        dense_output=True,
    )
    if sol.t_events[0].size:
        return float(sol.y_events[0][0][0]), sol
    return None


def _open_start(H: float, hp: float, r_e: float):
    """State a small depth below the surface point (r_e, H) on the regular open ray."""
    yy = 1e-4 * min(H, r_e)
    if hp > 0:
        slope = (yy * yy + 2 * hp * yy) / (r_e * (yy + hp))  # dr/dy, -> 0 at the surface
        r0 = r_e + 0.5 * slope * yy
        e0 = r_e**2 * (hp * yy + 0.5 * yy * yy)
    else:
        slope = yy / r_e
        r0 = r_e + yy * yy / (2 * r_e)
        e0 = r_e**2 * yy * yy / 2
    th0 = np.arctan2(-1.0, slope)  # moving down (h decreasing), r increasing
    return [r0, H - yy, th0, e0]


def _dome_start(H: float, hp: float, h_a: float):
    """State a small distance from the axis point (0, h_a) on the regular dome ray."""
    pa = H - h_a + hp
    x = 1e-4
    return [x, h_a - x * x / (6 * pa), np.arctan(-x / (3 * pa)), pa * x**3 / 3]


def _solve_branch(H: float, hp: float, kind: str, n_scan: int = 80):
    """Least-E ray of a branch through (1, 0): (energy, end parameter, sol) or (inf, nan, None)."""
    if kind == "open":
        grid = np.linspace(0.02, 1.0, n_scan)
        start = _open_start
    else:
        top = H if hp > 0 else H * (1 - 1e-6)
        grid = np.linspace(0.02 * H, top, n_scan)
        start = _dome_start
    s_max = 20.0

    def miss(x: float) -> float:
        res = _shoot(H, hp, start(H, hp, x), s_max)
        return np.nan if res is None else res[0] - 1.0

    vals = np.array([miss(x) for x in grid])
    best = (np.inf, np.nan, None)
    for k in range(len(grid) - 1):
        a, b = vals[k], vals[k + 1]
        if np.isfinite(a) and np.isfinite(b) and a * b <= 0:
            x = brentq(miss, grid[k], grid[k + 1], xtol=1e-12) if a != b else grid[k]
            _, sol = _shoot(H, hp, start(H, hp, x), s_max)
            energy = float(sol.y_events[0][0][3])
            if energy < best[0]:
                best = (energy, x, sol)
    return best


def continuum_band(
    height_ratio: float,
    *,
    pressure_ratio: float = 0.0,
    mu_rel: float = 1.0,
    branches: tuple[str, ...] = ("open", "dome", "slide"),
) -> ContinuumBand:
    """Solve the continuum narrow band for uniform bulk mu.

    Parameters
    ----------
    height_ratio : float
        H / R_c (> 0).
    pressure_ratio : float
        P / P0; the top load is hP = pressure_ratio * H.
    mu_rel : float
        Bottom friction factor (only the slide branch depends on it).
    branches : tuple of str
        Branches to consider (default all three).

    Returns
    -------
    ContinuumBand
        The branch of least dissipation. The side wall is not modelled (valid while the band
        stays inside R).
    """
    H = float(height_ratio)
    if not H > 0:
        raise InputError(f"height_ratio must be positive, got {height_ratio}")
    if pressure_ratio < 0 or mu_rel < 0:
        raise InputError("pressure_ratio and mu_rel must be >= 0")
    hp = pressure_ratio * H
    energies: dict[str, float] = {}
    sols = {}
    ends = {}
    for kind in ("open", "dome"):
        if kind in branches:
            e, x, sol = _solve_branch(H, hp, kind)
            energies[kind], ends[kind], sols[kind] = e, x, sol
        else:
            energies[kind] = np.inf
    energies["slide"] = mu_rel * (H + hp) / 3.0 if "slide" in branches else np.inf
    branch = min(energies, key=energies.get)
    if branch == "slide":
        pr, ph = np.array([1.0, 0.0]), np.array([0.0, 0.0])
    else:
        sol = sols[branch]
        s = np.linspace(0.0, sol.t_events[0][0], 400)
        yy = sol.sol(s)
        pr, ph = yy[0][::-1], yy[1][::-1]  # from the split to the end
        if branch == "open":
            pr = np.append(pr, ends["open"])
            ph = np.append(ph, H)
        else:
            pr = np.append(pr, 0.0)
            ph = np.append(ph, ends["dome"])
    r_end = float(ends["open"]) if branch == "open" else float("nan")
    return ContinuumBand(branch, r_end, float(energies[branch]), energies, pr, ph)


def continuum_transition(*, pressure_ratio: float = 0.0, bracket=(0.65, 0.8)) -> float:
    """H / R_c at which the open band and the dome have equal dissipation (open below)."""

    def gap(H: float) -> float:
        hp = pressure_ratio * H
        e_open = _solve_branch(H, hp, "open")[0]
        e_dome = _solve_branch(H, hp, "dome")[0]
        if not np.isfinite(e_open):
            return 1.0
        if not np.isfinite(e_dome):
            return -1.0
        return e_open - e_dome

    return float(brentq(gap, *bracket, xtol=1e-4))

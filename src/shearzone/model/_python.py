"""The ``python`` engine: scipy.sparse.csgraph Dijkstra on a graph rebuilt every band.

This is the straightforward implementation (and the benchmark baseline): every band builds the
CSR matrix of edge weights from the current strengths, runs a full single-source Dijkstra (no
early exit; absorbing sites have no outgoing edges, so no path runs through one), and takes the
absorbing site of least cost. Recording and renewal are the pure-Python forms (``py_func``) of the
numba kernels, so both engines consume the random draws identically.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from ._kernels import record_path
from .lattice import Lattice

_record_path = record_path.py_func


def shortest_path(lat: Lattice, m: np.ndarray) -> tuple[np.ndarray, float]:
    """The band in site strengths `m`: ``(path sites from the split, cost)``."""
    src, dst, ca, cb = lat.edges
    data = m[src] * ca + m[dst] * cb
    # explicit zeros (mu_rel = 0) must stay edges: csgraph drops them, so use a tiny positive floor
    data = np.where(data > 0, data, np.finfo(float).tiny)
    graph = csr_matrix((data, (src, dst)), shape=(lat.n_sites, lat.n_sites))
    dist, pred = dijkstra(graph, directed=True, indices=lat.source, return_predecessors=True)
    ab = np.flatnonzero(lat.absorbing)
    target = int(ab[np.argmin(dist[ab])])
    path = [target]
    while path[-1] != lat.source:
        path.append(int(pred[path[-1]]))
    return np.array(path[::-1], dtype=np.int64), float(dist[target])


def run_bands(
    lat: Lattice,
    n_bands: int,
    record: bool,
    mu: np.ndarray,
    m: np.ndarray,
    draws: np.ndarray,
    pos: int,
    need: int,
    renew_ring: bool,
    count: np.ndarray,
    diff: np.ndarray,
    end_col: np.ndarray,
    t0: int,
    stamp: np.ndarray,
) -> tuple[int, int]:
    """Same contract as :func:`._kernels.run_bands` (see there)."""
    f = lat.site_factor
    ring = lat.ring_neighbours
    n_sites = lat.n_sites
    t = 0
    while t < n_bands:
        if draws.shape[0] - pos < need:
            break
        path, _ = shortest_path(lat, m)
        if record:
            end_col[t0 + t] = _record_path(path, path.size, lat.ni1, lat.nh, count, diff)
        tag = stamp[n_sites] + 1
        stamp[n_sites] = tag
        for s in path:
            sites = [u for u in ring[s] if u >= 0] if renew_ring else [s]
            for u in sites:
                if stamp[u] != tag:
                    stamp[u] = tag
                    mu[u] = draws[pos]
                    m[u] = mu[u] * f[u]
                    pos += 1
        t += 1
    return t, pos

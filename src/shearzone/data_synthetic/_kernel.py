"""The numba engine: the arithmetic of ``_numpy_engine.splat_numpy`` and of ``_render.finish``.

Imported only when the numba engine is used, so numba stays optional at run time.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True, nogil=True)
def splat_numba(
    cover: np.ndarray,
    body: np.ndarray,
    spec: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
    a: np.ndarray,
    alb: np.ndarray,
    half: np.ndarray,
    reach: np.ndarray,
    spec_w2: np.ndarray,
    caus_w2: np.ndarray,
    spec_amp: np.ndarray,
    caus_amp: np.ndarray,
    inv: float,
    sharp: bool,
    lx: float,
    ly: float,
    lz: float,
    hx: float,
    hy: float,
    ambient: float,
    diffuse: float,
    caustic_offset: float,
    dome_w: float,
    edge_table: np.ndarray,
    zmax: float,
) -> None:  # pragma: no cover - compiled
    h, w = cover.shape
    if x.size == 0:
        return
    k_max = 2 * half.max() + 1
    gs_c = np.empty(k_max)
    gc_c = np.empty(k_max)
    gu_c = np.empty(k_max)
    scale = (edge_table.size - 1) / (2.0 * zmax)
    for g in range(x.size):
        x0 = x[g]
        y0 = y[g]
        ai = a[g]
        hs = half[g]
        cx = math.floor(x0 + 0.5)
        cy = math.floor(y0 + 0.5)
        r0 = max(cy - hs, 0)
        r1 = min(cy + hs, h - 1)
        c0 = max(cx - hs, 0)
        c1 = min(cx + hs, w - 1)
        if r0 > r1 or c0 > c1:
            continue
        inva = 1.0 / ai
        shx = hx * ai
        shy = hy * ai
        chx = caustic_offset * hx * ai
        chy = caustic_offset * hy * ai
        sw = 1.0 / (2.0 * spec_w2[g])
        cw = 1.0 / (2.0 * caus_w2[g])
        sa = spec_amp[g]
        ca = caus_amp[g]
        al = alb[g]
        rc2 = reach[g] * reach[g]
        # the highlight Gaussians are separable: column factors once per grain
        for col in range(c0, c1 + 1):
            dx = col - x0
            ex = dx - shx
            gs_c[col - c0] = math.exp(-ex * ex * sw)
            ex = dx - chx
            gc_c[col - c0] = math.exp(-ex * ex * cw)
            ex = dx * inva
            gu_c[col - c0] = math.exp(-ex * ex * dome_w)
        for row in range(r0, r1 + 1):
            dy = row - y0
            dy2 = dy * dy
            if dy2 > rc2:
                continue
            span = math.sqrt(rc2 - dy2)
            ca0 = max(c0, math.ceil(x0 - span) - 1)
            ca1 = min(c1, math.floor(x0 + span) + 1)
            ey = dy - shy
            gs_r = sa * math.exp(-ey * ey * sw)
            ey = dy - chy
            gc_r = ca * math.exp(-ey * ey * cw)
            v = dy * inva
            gv_r = diffuse * math.exp(-v * v * dome_w)
            for col in range(ca0, ca1 + 1):
                dx = col - x0
                d2 = dx * dx + dy2
                if d2 > rc2:
                    continue
                d = math.sqrt(d2)
                if sharp:
                    m = 1.0 if d < ai else 0.0
                else:
                    # m = (erfc((d - a) k) - erfc((d + a) k)) / 2: even in d, smooth at d = 0
                    z = (d - ai) * inv
                    if z <= -zmax:
                        m = 1.0
                    elif z >= zmax:
                        m = 0.0
                    else:
                        t = (z + zmax) * scale
                        i = int(t)
                        m = edge_table[i] + (t - i) * (edge_table[i + 1] - edge_table[i])
                    z = (d + ai) * inv
                    if z < zmax:
                        t = (z + zmax) * scale
                        i = int(t)
                        m -= edge_table[i] + (t - i) * (edge_table[i + 1] - edge_table[i])
                u = dx * inva
                k = col - c0
                shade = ambient + gv_r * gu_c[k] * (lz + lx * u + ly * v)
                cover[row, col] += m
                body[row, col] += m * al * shade
                spec[row, col] += gs_r * gs_c[k] + gc_r * gc_c[k]


@numba.njit(cache=True, nogil=True)
def finish_numba(
    out: np.ndarray,
    cover: np.ndarray,
    body: np.ndarray,
    spec: np.ndarray,
    background: np.ndarray,
    under_share: np.ndarray,
    under_level: float,
    lamp: np.ndarray,
    glare: np.ndarray,
    gain: float,
    contrast: float,
    pivot: float,
    read2: float,
    shot: float,
    noise: np.ndarray,
    top: float,
) -> None:  # pragma: no cover - compiled
    h, w = cover.shape
    use_noise = noise.shape[0] == h
    use_glare = glare.shape[0] == h
    for i in range(h):
        for j in range(w):
            c = cover[i, j]
            # the beads hide only the gaps' layer they lie on (share under_share, level
            # under_level); inside the cell that is all of the background
            k = min(c, under_share[i, j])
            bg = background[i, j]
            val = bg * (1.0 - k) + (bg - under_level) * k + spec[i, j]
            if c > 0:
                val += body[i, j] * (min(c, 1.0) / c)
            val = pivot + contrast * (val - pivot)
            val = val * (lamp[i, j] * gain)
            if use_glare:
                val += glare[i, j]
            if use_noise:
                val += math.sqrt(read2 + shot * max(val, 0.0)) * noise[i, j]
            q = val * top + 0.5
            q = min(max(q, 0.0), top)
            out[i, j] = int(q)

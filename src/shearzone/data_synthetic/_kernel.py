"""The numba engine: the arithmetic of ``_render._splat_numpy``, one grain at a time.

Imported only when the numba engine is used, so numba stays optional at run time.
"""

from __future__ import annotations

import math

import numba
import numpy as np

EXP_CUT = 30.0  # exp(-30) ~ 1e-13: skipped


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
    reach: np.ndarray,
) -> None:  # pragma: no cover - compiled
    h, w = cover.shape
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
        for row in range(r0, r1 + 1):
            dy = row - y0
            for col in range(c0, c1 + 1):
                dx = col - x0
                d2 = dx * dx + dy * dy
                if d2 > rc2:
                    continue
                d = math.sqrt(d2)
                if sharp:
                    m = 1.0 if d < ai else 0.0
                else:
                    m = 0.5 * math.erfc((d - ai) * inv)
                u = dx * inva
                v = dy * inva
                shade = ambient + diffuse * (lx * u + ly * v + lz * (1.0 - u * u - v * v))
                ex = dx - shx
                ey = dy - shy
                q = (ex * ex + ey * ey) * sw
                sp = sa * math.exp(-q) if q < EXP_CUT else 0.0
                ex = dx - chx
                ey = dy - chy
                q = (ex * ex + ey * ey) * cw
                if q < EXP_CUT:
                    sp += ca * math.exp(-q)
                cover[row, col] += m
                body[row, col] += m * al * shade
                spec[row, col] += sp

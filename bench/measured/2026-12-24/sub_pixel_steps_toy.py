"""Does a fixed K x K supersampling grid bias a small shift? A toy, no shearzone code.

    python sub_pixel_steps_toy.py K [SEED]

Random sharp-edged shaded disks (2.8 px across, packing 0.8) on a 200 x 200 px background,
rendered by averaging K x K sub-samples at fixed offsets, blurred (Gaussian, 1.15 px: film
10307's lens), no noise; shifted by d px along x. The shift is read by least squares on the
image gradient, over the whole frame and over patches of a small ring's size (68 x 3 px). The
ratio read / true carries np.gradient's own bias (the same for every K; 1.10-1.13 here), so K
is judged against K = 16, not against 1.

Run 2026-12-24 19:00 UTC, K = 4 and 16, seed 1:
- whole frame, d = 0.03-0.5 px: 1.100-1.129 (K = 4) against 1.100-1.132 (K = 16): no bias;
- patches at d = 0.17 px: mean 1.122 (K = 4) and 1.127 (K = 16), scatter 0.047 and 0.025: the
  coarse grid adds a random error, frozen over the film, not a bias.
"""

from __future__ import annotations

import sys

import numpy as np
from scipy.ndimage import gaussian_filter

H = W = 200
A = 1.4  # disk radius (px)


def render(d: float, k: int, xc, yc, alb) -> np.ndarray:
    g = (np.arange(k) + 0.5) / k - 0.5
    img = np.zeros((H, W))
    for oy in g:
        for ox in g:
            x = np.arange(W)[None, :] + ox
            y = np.arange(H)[:, None] + oy
            val = np.full((H, W), 0.1)
            for i in range(xc.size):
                x0 = xc[i] + d
                c0, c1 = int(max(0, np.floor(x0 - A - 1))), int(min(W, np.ceil(x0 + A + 2)))
                r0, r1 = int(max(0, np.floor(yc[i] - A - 1))), int(min(H, np.ceil(yc[i] + A + 2)))
                if c0 >= c1 or r0 >= r1:
                    continue
                q = ((x[:, c0:c1] - x0) ** 2 + (y[r0:r1, :] - yc[i]) ** 2) / (A * A)
                sub = val[r0:r1, c0:c1]
                m = q < 1
                sub[m] = alb[i] * (0.3 + 0.7 * np.sqrt(np.clip(1 - q[m], 0, 1)))
            img += val
    return gaussian_filter(img / k / k, 1.15)


def main() -> None:
    k = int(sys.argv[1])
    rng = np.random.default_rng(int(sys.argv[2]) if len(sys.argv) > 2 else 1)
    n = int(0.8 * H * W / (np.pi * A * A))
    xc, yc, alb = rng.uniform(0, W, n), rng.uniform(0, H, n), rng.uniform(0.4, 1, n)
    a0 = render(0.0, k, xc, yc, alb)
    gx = np.gradient(a0, axis=1)
    inner = np.s_[5:-5, 5:-5]
    for d in (0.03, 0.08, 0.17, 0.25, 0.5):
        diff = render(d, k, xc, yc, alb) - a0
        est = -np.sum((diff * gx)[inner]) / np.sum((gx * gx)[inner])
        print(f"K={k} d {d:.2f} read/true {est / d:.3f}", flush=True)
    diff = render(0.17, k, xc, yc, alb) - a0
    ests = [
        -np.sum((diff * gx)[r0 : r0 + 3, c0 : c0 + 68])
        / np.sum((gx * gx)[r0 : r0 + 3, c0 : c0 + 68])
        / 0.17
        for r0 in range(5, H - 8, 3)
        for c0 in range(5, W - 73, 68)
    ]
    print(f"K={k} patches at 0.17 px: mean {np.mean(ests):.3f} sd {np.std(ests):.3f} n {len(ests)}")


if __name__ == "__main__":
    main()

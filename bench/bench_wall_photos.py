"""Auto-calibration on real photographs cut by a cell wall: radius and axis against the truth.

Question (issue 9, item 5): on sharp, irregular real texture cut by the wall, does the wall
search find the radius (px) and the axis without bias, and does it refuse where it cannot?
Footage: ``tests/photo_footage.py`` with a wall (bright, dark, grain-grey), 5 frames, 500 and
1000 px with R = 0.44 of the frame, zoom 0.6 and 1 (grains about 5-14 px), 1 % read noise;
``--blur`` runs the 1-2 px lens-blur cases instead. Baseline: the exact truth of the renderer.
Per case: the wall radius found minus the true (px), the axis error (px), the sectors' scatter,
the texture separation (standard deviations) and the old contrast ratio, or the refusal. Rows
of 2026-12-18 are in ``measured/2026-12-18/wall_photos_*.json``.

Run: ``.venv/bin/python bench/bench_wall_photos.py [--quick] [--blur] [--photos a,b]`` (or
``bench/run.py wall_photos``); rows in ``bench/results/wall_photos.json``.
"""

from __future__ import annotations

import itertools
import json
import math
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import photo_footage as P

from shearzone.errors import CalibrationError
from shearzone.piv import FrameSequence, calibrate
from shearzone.piv.wall_texture import _central, texture_map, texture_separation

#: The photographs developed on (``tests/data``); ``colloids`` is held out (``--photos colloids``,
#: ``measured/2026-12-24/heldout_photo_criteria.md``).
PHOTOS = ("gravel", "grass", "brick")


def contrast_ratio(stack: np.ndarray) -> float:
    """The old gate's statistic: the texture map's central median over its 5th percentile."""
    tex = texture_map(stack)
    return float(np.median(tex[_central(tex.shape)]) / np.percentile(tex, 5))


def measure(photo: str, n: int, zoom: float, wall: str, psf: float = 0.0, noise: float = 0.01):
    """One case: render, calibrate, compare with the truth (a dict)."""
    mmpp = 100.0 / (0.44 * n)
    case = P.PhotoCase(
        photo=photo,
        size_px=n,
        zoom=zoom,
        mm_per_px=mmpp,
        n_frames=5,
        supersample=3,
        wall=wall,
        write_calibration=False,
        R_s_mm=60.0,
        delta_mm=8.0,
        seed=1,
        psf_sigma_px=psf,
        read_noise=noise,
        center_offset_px=(3.3 * n / 480, -2.6 * n / 480),
    )
    with tempfile.TemporaryDirectory() as d:
        truth = P.render_photo_case(case, d)
        fr = FrameSequence(d)
        stack = np.stack([np.asarray(fr[i], dtype=np.float32) for i in range(len(fr))])
    row: dict = dict(photo=photo, n=n, zoom=zoom, wall=wall, psf=psf, R_true=100.0 / mmpp)
    row["contrast"] = contrast_ratio(stack)
    row["separation"] = texture_separation(texture_map(stack))[0]
    try:
        cal = calibrate(stack, cell_radius_mm=100.0)
        cx, cy = truth.center_px
        row.update(
            R_err=cal.wall_radius_px - row["R_true"],
            axis_err=math.hypot(cal.center_px[0] - cx, cal.center_px[1] - cy),
            ex=cal.center_px[0] - cx,
            ey=cal.center_px[1] - cy,
            rms=cal.wall_fit_rms_px,
            npts=cal.n_edge_points,
            bias_px=cal.wall_edge_bias_px,
            axis_err_stated=cal.wall_center_err_px,
            refused="",
        )
    except CalibrationError as exc:
        row.update(R_err=float("nan"), axis_err=float("nan"), refused=str(exc))
    return row


def cases(*, quick: bool, blur: bool, photos: Sequence[str] = PHOTOS) -> list[tuple]:
    """The cases: photo, frame px, zoom, wall, lens blur (px), read noise."""
    if blur:
        return [
            (p, 500, 1.0, w, psf, noise)
            for p, w in itertools.product(
                [p for p in photos if p != "brick"], ["similar", "bright"]
            )
            for psf, noise in [(1.0, 0.02), (1.5, 0.02), (2.0, 0.03)]
        ]
    geoms = (
        [(500, 0.6), (500, 1.0)] if quick else [(500, 0.6), (500, 1.0), (1000, 0.6), (1000, 1.0)]
    )
    return [
        (p, n, z, w, 0.0, 0.01)
        for p, w, (n, z) in itertools.product(photos, ["bright", "dark", "similar"], geoms)
    ]


def main(quick: bool = False, blur: bool = False, photos: Sequence[str] = PHOTOS) -> str:
    """Run the cases; write ``bench/results/wall_photos.json``; return a Markdown table."""
    rows = []
    for c in cases(quick=quick, blur=blur, photos=photos):
        t0 = time.time()
        row = measure(*c)
        row["seconds"] = round(time.time() - t0, 1)
        rows.append({k: round(v, 4) if isinstance(v, float) else v for k, v in row.items()})
    out = Path(__file__).parent / "results"
    out.mkdir(exist_ok=True)
    (out / "wall_photos.json").write_text(json.dumps(rows, indent=1))
    lines = [
        "| photo | px | zoom | wall | blur px | separation | R found - true (px) | axis (px) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        res = (
            f"{r['R_err']:+.3f} | {r['axis_err']:.3f}"
            if not r["refused"]
            else "refused | " + r["refused"].split(";")[0][:60]
        )
        lines.append(
            f"| {r['photo']} | {r['n']} | {r['zoom']} | {r['wall']} | {r['psf']} | "
            f"{r['separation']:.1f} | {res} |"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    chosen = PHOTOS
    if "--photos" in sys.argv:
        chosen = tuple(sys.argv[sys.argv.index("--photos") + 1].split(","))
    print(main(quick="--quick" in sys.argv, blur="--blur" in sys.argv, photos=chosen))

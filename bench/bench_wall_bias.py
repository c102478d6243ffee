"""The wall's edge against the truth on rendered footage: bias per grain size (px) and frame size.

Question (wallbias): how far does :func:`shearzone.piv.wall_edge.step_edge` read the wall's
radius from the truth, against the grains' diameter in px, and is the stated axis error
(sector scatter / sqrt(n/2)) the error it makes? Footage: ``shearzone.data_synthetic`` (beads
with a shaded dome, 0.8 px blur, a textured bright rim) and ``tests/independent_footage.py``
(supersampled spheres, a lens PSF, bright / grain-grey walls), 5 frames each as ``run_piv``
takes them for its wall search. Per case: the radius found minus the true (px), the axis error
(x, y; px), the stated axis error, the fitted blur and sector scatter, from
:func:`~shearzone.piv.calibration.find_wall` (the whole chain) seeded by nothing but the frames.

Run: ``.venv/bin/python bench/bench_wall_bias.py [--seeds 11,12,13,14] [--which
synth,indep,linear]`` (or ``bench/run.py [--quick] wall_bias``); rows in
``bench/results/wall_bias.json`` (one JSON object a line), a Markdown summary on stdout. Seeds
1-4 were used to develop the changes and set the centre's shading term, 11-14 held out.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import independent_footage as IF
from scipy import ndimage

from shearzone.data_synthetic import Camera, ErfProfile, Look, Scene, render_frames
from shearzone.errors import CalibrationError
from shearzone.piv import FrameSequence
from shearzone.piv.calibration import find_wall, wall_center_error
from shearzone.piv.spectrum import texture_spectrum_or_none

ROUGH = ErfProfile(R_s_mm=60.0, delta_mm=8.0)

#: data_synthetic: (frame px, grain diameter px)
SYNTH = [
    (400, 3.0),
    (400, 3.6),
    (400, 5.0),
    (400, 7.0),
    (400, 10.0),
    (600, 3.6),
    (600, 5.4),
    (1000, 9.0),
    (600, 12.0),
]
#: data_synthetic's scene through a linear camera: (frame px, grain diameter px)
LINEAR = [(400, 3.6), (400, 5.0)]
#: independent renderer: (frame px, grain diameter px, wall, psf sigma px)
INDEP = [
    (480, 3.6, "bright", 0.5),
    (480, 3.6, "similar", 0.5),
    (480, 5.0, "bright", 0.8),
    (600, 7.0, "bright", 0.5),
    (600, 10.0, "similar", 0.5),
    (480, 3.6, "bright", 1.0),
]


def _row(kind: str, stack: np.ndarray, cx: float, cy: float, r_true: float, **meta) -> dict:
    row = dict(kind=kind, **meta, R_true=r_true)
    spec = texture_spectrum_or_none(stack[0], (cx, cy), r_true)
    row["grain_px_meas"] = float("nan") if spec is None else spec.grain_px
    try:
        w = find_wall(stack)
    except CalibrationError as exc:
        row.update(refused=str(exc)[:200])
        return row
    row.update(
        R_err=w.radius_px - r_true,
        dx=w.center_px[0] - cx,
        dy=w.center_px[1] - cy,
        axis_stated=w.fit_rms_px / math.sqrt(w.n_points / 2),
        R_stated=w.fit_rms_px / math.sqrt(w.n_points),
        axis_harm=w.center_err_px,
        axis_err_stated=wall_center_error(w, stack),
        R_harm=w.radius_err_px,
        rms=w.fit_rms_px,
        n=w.n_points,
        blur=w.blur_px,
        bias_px=w.bias_px,
        refused="",
    )
    for k in ("edge_corr", "edge_shape"):
        if hasattr(w, k):
            row[k] = getattr(w, k)
    return row


def synth_case(size: int, grain_px: float, seed: int) -> dict:
    cam = Camera(size_px=(size, size))
    mmpp = cam.scale(Scene())
    scene = Scene(grain_diameter_mm=grain_px * mmpp)
    frames = render_frames(
        ROUGH, frame_indices=[0, 7, 14, 22, 29], scene=scene, camera=cam, seed=seed
    )
    stack = np.stack([np.asarray(f, dtype=np.float32) for f in frames])
    cx, cy = cam.center()
    return _row(
        "synth", stack, cx, cy, scene.cell_radius_mm / mmpp, size=size, grain_px=grain_px, seed=seed
    )


def linear_case(size: int, grain_px: float, seed: int, k: int = 4) -> dict:
    """data_synthetic's scene through a linear camera: rendered sharp at `k` times the
    resolution, blurred as one image (Gaussian, data_synthetic's default 0.8 px) and binned
    k x k. data_synthetic itself blurs each bead's edge and the background separately and
    composites them (a bead's blurred edge then hides the wall's blurred edge too)."""
    cam = Camera(size_px=(size, size))
    mmpp = cam.scale(Scene())
    scene = Scene(grain_diameter_mm=grain_px * mmpp)
    hi = Camera(size_px=(size * k, size * k), mm_per_px=mmpp / k)
    out = []
    for f in render_frames(
        ROUGH,
        frame_indices=[0, 7, 14, 22, 29],
        scene=scene,
        camera=hi,
        seed=seed,
        look=Look(sharp=True),
    ):
        g = ndimage.gaussian_filter(f.astype(np.float64), Look().blur_px * k)
        out.append(g.reshape(size, k, size, k).mean(axis=(1, 3)).astype(np.float32))
    cx, cy = cam.center()
    return _row(
        "linear",
        np.stack(out),
        cx,
        cy,
        scene.cell_radius_mm / mmpp,
        size=size,
        grain_px=grain_px,
        seed=seed,
    )


def indep_case(size: int, grain_px: float, wall: str, psf: float, seed: int) -> dict:
    mmpp = 100.0 / (0.44 * size)
    c = IF.Case(
        size_px=(size, size),
        mm_per_px=mmpp,
        center_offset_px=(2.3, -1.7),
        n_frames=5,
        grain_diameter_mm=grain_px * mmpp,
        wall=wall,
        psf_sigma_px=psf,
        seed=seed,
    )
    with tempfile.TemporaryDirectory() as d:
        truth = IF.render_case(c, d)
        fr = FrameSequence(d)
        stack = np.stack([np.asarray(fr[i], dtype=np.float32) for i in range(len(fr))])
    cx, cy = truth.center_px
    return _row(
        "indep",
        stack,
        cx,
        cy,
        100.0 / mmpp,
        size=size,
        grain_px=grain_px,
        wall=wall,
        psf=psf,
        seed=seed,
    )


def run(seeds: list[int], which: str, out: Path) -> list[dict]:
    """Every configuration of `which` (``synth``, ``linear``, ``indep``) on every seed; the rows
    are written to `out` one JSON object a line as they come, and returned."""
    out.parent.mkdir(exist_ok=True, parents=True)
    rows = []
    with out.open("w") as fh:
        for seed in seeds:
            jobs = []
            if "synth" in which:
                jobs += [lambda s=s, g=g, seed=seed: synth_case(s, g, seed) for s, g in SYNTH]
            if "linear" in which:
                jobs += [lambda s=s, g=g, seed=seed: linear_case(s, g, seed) for s, g in LINEAR]
            if "indep" in which:
                jobs += [lambda p=p, seed=seed: indep_case(*p, seed) for p in INDEP]
            for job in jobs:
                t0 = time.time()
                row = job()
                row["seconds"] = round(time.time() - t0, 1)
                row = {k: round(v, 4) if isinstance(v, float) else v for k, v in row.items()}
                print(json.dumps(row), file=sys.stderr, flush=True)
                fh.write(json.dumps(row) + "\n")
                fh.flush()
                rows.append(row)
    return rows


def summary(rows: list[dict]) -> str:
    """A Markdown table: per configuration, R found - true over the seeds, and the RMS of the
    centre's error over its stated error (per component)."""
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        key = (r["kind"], r["size"], r["grain_px"], r.get("wall", ""), r.get("psf", ""))
        groups.setdefault(key, []).append(r)
    lines = [
        "| renderer | px | grain px | wall | psf | R found - true (px) | axis z RMS | refused |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for (kind, size, g, wall, psf), rs in groups.items():
        ok = [r for r in rs if "R_err" in r]
        z = [r[c] / r["axis_err_stated"] for r in ok for c in ("dx", "dy")]
        zr = f"{math.sqrt(sum(v * v for v in z) / len(z)):.2f}" if z else "-"
        errs = " ".join(f"{r['R_err']:+.2f}" for r in ok)
        lines.append(
            f"| {kind} | {size} | {g:g} | {wall} | {psf} | {errs} | {zr} | {len(rs) - len(ok)} |"
        )
    return "\n".join(lines)


def main(quick: bool = False) -> str:
    """``bench/run.py``'s entry: seed 11 of data_synthetic and the independent renderer (quick),
    or seeds 11-14 of all three; rows in ``bench/results/wall_bias.json``."""
    seeds = [11] if quick else [11, 12, 13, 14]
    which = "synth,indep" if quick else "synth,indep,linear"
    rows = run(seeds, which, Path(__file__).parent / "results" / "wall_bias.json")
    return summary(rows)


def _cli() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", default="11,12,13,14")
    ap.add_argument("--which", default="synth,indep,linear")
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "wall_bias.json"))
    a = ap.parse_args()
    rows = run([int(s) for s in a.seeds.split(",")], a.which, Path(a.out))
    print(summary(rows))


if __name__ == "__main__":
    _cli()

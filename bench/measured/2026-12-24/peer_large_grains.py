"""Ours against OpenPIV and trackpy at equal time, on footage with large grains.

    python peer_large_grains.py GRAIN_MM SEED OUT.jsonl
    python peer_large_grains.py --map GRAIN_PX SEED OUT.jsonl

`bench_piv_peer.py`'s rough case (1000 x 1000 px at 0.2 mm/px, 60 frames, the default look),
with grains of GRAIN_MM (2.8 mm: 14 px, 4 mm: 20 px) instead of 2 mm, through the same
`run_case` (ours at its speed knobs, OpenPIV's six settings at two lags, trackpy on 5, 10 and
20 frames), and its `verdict` (for each peer row: is a row of ours at most as slow and at most
as wrong). Issue 9 asks that ours be below both peers' curves on every footage kind; the
stability map (`bench_stability.py`) compares at equal frames, where trackpy is ahead at
20 px. ``--map``: the stability map's own grain-size footage instead (500 x 500 px at
0.44 mm/px, 30 frames, `bench_stability.render`; 20 px grains are 8.8 mm there, wider than the
zone's delta of 8 mm). Run 2026-12-24 18:50 UTC on main (0b47962), the `peers` extra installed.
"""

from __future__ import annotations

import json
import sys
import tempfile
import warnings
from dataclasses import replace
from pathlib import Path

HERE = Path(__file__).resolve()
sys.path.insert(0, str(HERE.parents[2]))  # bench/
sys.path.insert(0, str(HERE.parents[3] / "tests"))  # peer_methods

from bench_piv_peer import ROUGH, TARGET_PX_AT_RS, TRACK_FRAMES, run_case, verdict  # noqa: E402

from shearzone.data_synthetic import Camera, Scene, synthesize  # noqa: E402


def main(grain: float, seed: int, out: Path, *, on_map: bool = False) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "f"
        if on_map:
            import bench_stability as B

            n = B.Point().frames
            B.render(replace(B.Point(), grain_px=grain), folder, n, seed=seed)
            case = f"map {grain:g} px grains"
        else:
            n = 60
            synthesize(
                folder,
                ROUGH,
                n_frames=n,
                scene=Scene(grain_diameter_mm=grain),
                camera=Camera(size_px=(1000, 1000)),
                seed=seed,
                progress=False,
            )
            case = f"rough {grain:g} mm grains"
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            rows = run_case(
                case,
                folder,
                n,
                n_pairs=4,
                repeats=3,
                targets_px=TARGET_PX_AT_RS,
                track_frames=TRACK_FRAMES,
            )
    with out.open("a") as fh:
        for r in rows:
            fh.write(json.dumps({"kind": "row", "seed": seed, **r}, default=float) + "\n")
        for v in verdict(rows):
            fh.write(json.dumps({"kind": "verdict", "seed": seed, **v}, default=float) + "\n")


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "--map"]
    main(float(args[0]), int(args[1]), Path(args[2]), on_map="--map" in sys.argv)

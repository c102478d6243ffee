"""The motion of each consecutive pair, PNG against OpenCV's mp4v video (diagnostic).

    PYTHONPATH=<worktree of branch frame-timing>/src python mp4_keyframe_rhythm.py AMPLITUDE

Needs branch `frame-timing` (its `piv.timing` keeps every consecutive pair's cross-spectrum for
a few rings). A 72-frame data_synthetic film (400 px, erf profile of the given amplitude, seed
5) is read as PNG frames and as an mp4v video written from them; for each ring at 15-50 mm,
each pair's correlation is evaluated at 0-3 frames of the measured motion in steps of 0.01,
and its best, over the mean, is averaged by pair index modulo 12 (mp4v's key-frame interval).
Run 2026-12-24 14:45 UTC with AMPLITUDE 1.0: PNG pairs read 0.94-1.08 everywhere; mp4 at
0.145 px a frame reads 1.52 into the key frame and 0.59 out of it, at 0.36 px 0.97-1.03.
"""

from __future__ import annotations

import shutil
import sys
import tempfile
import warnings
from pathlib import Path

import cv2
import numpy as np

import shearzone.piv.profile as P
from shearzone.data_synthetic import Camera, ErfProfile, synthesize
from shearzone.piv import run_piv

got: list[dict] = []
_check = P.check_timing


def _spy(acc, om, valid, weights, **kw):
    got.append(dict(acc=acc, om=om, weights=weights, **kw))
    return _check(acc, om, valid, weights, **kw)


def main() -> None:
    P.check_timing = _spy
    d = Path(tempfile.mkdtemp())
    profile = ErfProfile(R_s_mm=60.0, delta_mm=8.0, amplitude=float(sys.argv[1]))
    synthesize(d / "f", profile, camera=Camera(size_px=(400, 400)), n_frames=72, seed=5)
    frames = sorted((d / "f").glob("frame_*.png"))
    shutil.copy(d / "f" / "experiment.toml", d)
    first = cv2.imread(str(frames[0]), cv2.IMREAD_GRAYSCALE)
    fourcc = cv2.VideoWriter_fourcc(*"mp4v")
    out = cv2.VideoWriter(str(d / "film.mp4"), fourcc, 30.0, first.shape[::-1])
    for f in frames:
        out.write(cv2.cvtColor(cv2.imread(str(f), cv2.IMREAD_GRAYSCALE), cv2.COLOR_GRAY2BGR))
    out.release()
    for src in (d / "f", d / "film.mp4"):
        got.clear()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ds = run_piv(src, progress=False)
        g = got[0]
        acc, om, dt = g["acc"], g["om"], g["dt_s"]
        off = 0
        for ring in acc.probe_rings:
            nk = int(acc.grid.n_k[ring])
            cross = acc.pair_cross[:, off : off + nk]
            off += nk
            s = om[ring] * dt
            r = float(acc.grid.centers_mm[ring])
            if not np.isfinite(s) or not 15 <= r <= 50:
                continue
            k = np.arange(nk)
            fr = np.linspace(0, 3, 301)
            score = (
                cross.astype(complex) @ (np.exp(1j * np.outer(fr * s, k)) * g["weights"][ring]).T
            ).real
            best = fr[score.argmax(axis=1)]
            phase = np.arange(len(best)) % 12
            px = abs(s) * r / ds.attrs["mm_per_px"]
            by = [round(float(best[phase == p].mean()), 2) for p in range(12)]
            print(f"{src.name}: r = {r:.1f} mm, {px:.3f} px a frame; by pair index mod 12: {by}")


if __name__ == "__main__":
    main()

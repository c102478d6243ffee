"""Where a 1000 px PNG folder's time goes: decode alone, decode + spectra, the whole pass.

    python piv_pass_structure.py FOLDER

FOLDER: `bench_piv.py --speed --footage DIR`'s clean 1000 px footage (200 frames, seed 7).
Five alternated repeats of each: one thread decoding (`read`, the baseline), the reading
threads decoding only (`decode2`), decoding and making each frame's ring spectra
(`spectra2`), and the accumulation pass on top (`pass`); wall and CPU medians. Then the main
thread's share of the pass: time blocked waiting for frames, and its own CPU. Run 2026-12-24
16:20 UTC on main (916b98a's PIV), nothing else running.
"""

import statistics
import sys
import time
from pathlib import Path

import cv2
import xarray as xr

from shearzone.piv import FrameSequence, PivParams
from shearzone.piv.accumulate import FrameSpectra, accumulate_rings, single_threaded
from shearzone.piv.polar import polar_grid, ring_edges
from shearzone.piv.profile import MIN_ROWS_PER_RING
from shearzone.piv.spectrum import texture_spectrum_or_none

out = Path(sys.argv[1])
truth = xr.open_dataset(out / "truth.nc")
c = (float(truth.center_px_x), float(truth.center_px_y))
mm = float(truth.mm_per_px)
p = PivParams()
fs0 = FrameSequence(out)
im0 = fs0[0]
edges = ring_edges(100 - p.wall_margin_mm, p.ring_width_mm)
spec = texture_spectrum_or_none(im0, c, 100 / mm)
sigma = p.prefilter_for(2 / mm, spec)
grid = polar_grid(
    c,
    mm,
    edges,
    im0.shape,
    sample_spacing_px=p.sample_spacing_px,
    row_spacing_px=p.row_spacing_px,
    interpolation=p.interpolation,
    prefilter_sigma_px=sigma,
    min_wavelength_px=p.min_wavelength_px,
    min_rows=MIN_ROWS_PER_RING,
)
files = sorted(out.glob("*.png"))


def read():
    cv2.setNumThreads(1)
    for f in files:
        cv2.imread(str(f), cv2.IMREAD_GRAYSCALE)


def decode_only():
    fs = FrameSequence(out)
    with single_threaded():
        for _x in fs.iter_frames(counts=True):
            pass


def spectra_only():
    fs = FrameSequence(out)
    with single_threaded():
        for _x in fs.iter_frames(transform=FrameSpectra(grid), counts=True):
            pass


def full_pass():
    fs = FrameSequence(out)
    with single_threaded():
        accumulate_rings(
            fs.iter_frames(transform=FrameSpectra(grid), counts=True),
            grid,
            len(fs),
            params=p,
            spectra=True,
            times=fs.times,
        )


T = {k: [] for k in ("read", "decode2", "spectra2", "pass")}
for _rep in range(5):
    for k, f in (
        ("read", read),
        ("decode2", decode_only),
        ("spectra2", spectra_only),
        ("pass", full_pass),
    ):
        c0 = time.process_time()
        t = time.perf_counter()
        f()
        T[k].append((time.perf_counter() - t, time.process_time() - c0))
r = statistics.median(w for w, _ in T["read"])
for k, v in T.items():
    w = statistics.median(x for x, _ in v)
    cp = statistics.median(y for _, y in v)
    print(
        f"{k:9s} wall {w:.3f} ({w / r:.3f} of read)  cpu {cp:.3f}  "
        f"cpu/frame {cp / 200 * 1e3:.2f} ms"
    )
print("--- main-thread busy in pass")


class Timed:
    def __init__(self, it):
        self.it = iter(it)
        self.blocked = 0.0

    def __iter__(self):
        return self

    def __next__(self):
        t = time.perf_counter()
        try:
            return next(self.it)
        finally:
            self.blocked += time.perf_counter() - t


for _rep in range(3):
    fs = FrameSequence(out)
    with single_threaded():
        it = Timed(fs.iter_frames(transform=FrameSpectra(grid), counts=True))
        t = time.perf_counter()
        tt = time.thread_time()
        accumulate_rings(it, grid, len(fs), params=p, spectra=True, times=fs.times)
        w = time.perf_counter() - t
        tt = time.thread_time() - tt
    print(
        f"wall {w:.3f} blocked {it.blocked:.3f} busy {w - it.blocked:.3f} main thread cpu {tt:.3f}"
    )

"""Stability maps of the PIV: where it is right, where it says it fails, where it is silently wrong.

One knob at a time is pushed from easy to beyond breaking, everything else at a small base case
(500 x 500 px synthetic footage from :mod:`shearzone.data_synthetic`, 0.44 mm/px, 2 mm grains of
4.5 px, the rough-bottom profile R_s = 60 mm, delta = 8 mm, 30 frames at 30 fps, Omega such that a
grain at r = 50 mm moves 0.5 px a frame, the default look: 0.8 % read noise, 1 % flicker; the axis
and scale given and correct). The knobs (``AXES``):

- ``disp_px``: displacement per frame of a grain at r = 50 mm (Omega scaled), 0.001 px to far
  beyond the search range;
- ``noise``: sensor read noise, 0-5 % of full scale;
- ``contrast``: texture contrast (``Look.contrast``);
- ``grain_px``: grain diameter in px, 3-20 (the grains are made larger, the scale kept);
- ``axis_err_px``: the given axis off by this much (px);
- ``scale_err_pct``: the given scale off by this much (%);
- ``rearrangement``: grain rearrangement rate (``Scene.rearrangement``);
- ``frames``: number of frames;
- ``blur_px``: the lens blur (px, ``Look.blur_px``); 0 renders hard-edged grains sampled at
  pixel centres (``Look(sharp=True)``): point-sampled frames, whose sub-pixel motion is seen
  only through edges that cross a pixel centre (``shearzone.piv.quantised``).

``--knob NAME`` (repeatable) runs only those knobs.

For each point: the RMS of omega/Omega minus the ring-averaged truth over the valid rings with
centres in 5..95 mm (``rms_error``), the fraction of those rings that are valid
(``valid_fraction``), the fraction of valid rings more than 3 stated sigma off
(``beyond_3sigma``), the same for omega0, and whether ``run_piv`` refused (an error) or warned.
Each point is classed

- ``right``: at least half the rings valid, at most 5 % of them beyond 3 sigma (omega0 within
  3 sigma), and an RMS error of at most 1 % of Omega (``RIGHT_RMS``);
- ``flagged``: refused, or fewer than half the rings valid, or omega0 not measured (NaN), or an
  RMS error above 1 % that the stated errors cover (at most 5 % of the valid rings beyond 3
  sigma): the method says it cannot measure there, or how poorly;
- ``silently wrong``: more than 5 % of the valid rings (or omega0) beyond 3 sigma, exit fine.

The failure boundary is drawn where the class changes. The peers of ``bench_piv_peer`` (OpenPIV
window deformation 64-32 px on two pairs at about 3 px of motion at R_s, trackpy on 8 frames,
``tests/peer_methods.py``; skipped when not installed) are run on the same footage with the same,
possibly wrong, axis and scale: their RMS error and fraction of rings with a value is drawn beside
ours (trackpy's beyond-3-sigma fraction too: it states an error). The map per knob goes to
``bench/results/stability_<knob>.png``, all rows to ``bench/results/stability.json``.
"""

from __future__ import annotations

import shutil
import sys
import tempfile
import time
import warnings
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

sys.path.insert(0, str(Path(__file__).parent))
sys.path.insert(0, str(Path(__file__).parents[1] / "tests"))  # the peer adapters

import itertools

from _timing import RESULTS, markdown, save
from bench_piv import _ring_truth
from bench_piv_peer import track_stride

from shearzone.compare.figures import save_figure
from shearzone.data_synthetic import Camera, ErfProfile, Look, Scene, synthesize
from shearzone.errors import ShearzoneError
from shearzone.piv import FrameSequence, run_piv

PROFILE = ErfProfile(R_s_mm=60.0, delta_mm=8.0)
SIZE = (500, 500)
MM_PER_PX = 0.44
FPS = 30.0
GRAIN_MM = 2.0


def omega_for(disp_px: float) -> float:
    """Omega (rad/s) that moves a grain at r = 50 mm by `disp_px` a frame (profile ~1 there)."""
    return disp_px * MM_PER_PX * FPS / (50.0 * PROFILE.omega_norm(np.array([50.0]))[0])


@dataclass(frozen=True)
class Point:
    """One footage and one analysis of it (the knobs' values)."""

    disp_px: float = 0.5
    noise: float = 0.008
    contrast: float = 1.0
    grain_px: float = GRAIN_MM / MM_PER_PX
    rearrangement: float = 0.0
    frames: int = 30
    axis_err_px: float = 0.0
    scale_err_pct: float = 0.0
    blur_px: float = 0.8

    def footage_key(self) -> tuple:
        return (
            self.disp_px,
            self.noise,
            self.contrast,
            self.grain_px,
            self.rearrangement,
            self.blur_px,
        )


AXES: dict[str, tuple[float, ...]] = {
    "disp_px": (0.001, 0.01, 0.1, 1.0, 16.0, 256.0, 1024.0),
    "noise": (0.0, 0.01, 0.02, 0.03, 0.05),
    "contrast": (1.0, 0.3, 0.1, 0.03, 0.01),
    "grain_px": (3.0, 4.5, 7.0, 10.0, 14.0, 20.0),
    "axis_err_px": (0.0, 1.0, 2.0, 4.0, 6.0, 10.0),
    "scale_err_pct": (0.0, 0.1, 0.3, 1.0, 3.0),
    "rearrangement": (0.0, 0.3, 1.0, 3.0, 10.0),
    "frames": (3, 5, 10, 30, 100),
    "blur_px": (0.0, 0.3, 0.5, 0.8, 1.5),
}
QUICK_AXES = {k: v[::2] if len(v) > 4 else v for k, v in AXES.items()}
LOG_AXES = {"disp_px", "contrast", "grain_px", "rearrangement", "frames"}


def render(p: Point, folder: Path, n_frames: int, seed: int) -> None:
    """Synthesize the footage of `p` (the longest frame count any point of it needs)."""
    scene = Scene(
        omega_drive=omega_for(p.disp_px),
        grain_diameter_mm=p.grain_px * MM_PER_PX,
        rearrangement=p.rearrangement,
    )
    look = Look(
        read_noise=p.noise,
        contrast=p.contrast,
        blur_px=p.blur_px if p.blur_px > 0 else Look.blur_px,
        sharp=p.blur_px == 0,
    )
    cam = Camera(size_px=SIZE, mm_per_px=MM_PER_PX, fps=FPS)
    synthesize(
        folder,
        PROFILE,
        n_frames=n_frames,
        scene=scene,
        camera=cam,
        look=look,
        seed=seed,
        progress=False,
    )


RIGHT_RMS = 0.01  # a useful profile: RMS error of omega/Omega at most 1 % of Omega


def classify(
    valid_fraction: float,
    beyond: float,
    omega0_z: float,
    rms: float,
    refused: bool,
    omega0_measured: bool = True,
) -> str:
    """``right``, ``flagged`` or ``silently wrong`` (module docstring)."""
    if refused:
        return "flagged"
    wrong = beyond > 0.05 or (np.isfinite(omega0_z) and abs(omega0_z) > 3)
    if wrong:
        return "silently wrong"
    good = valid_fraction >= 0.5 and rms <= RIGHT_RMS and omega0_measured
    return "right" if good else "flagged"


def ours(p: Point, folder: Path, truth: xr.Dataset) -> dict[str, Any]:
    cx, cy = float(truth.center_px_x), float(truth.center_px_y)
    kw = dict(
        center_px=(cx + p.axis_err_px, cy),
        mm_per_px=float(truth.mm_per_px) * (1 + p.scale_err_pct / 100),
        frame_stop=p.frames,
    )
    t0 = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            ds = run_piv(folder, progress=False, **kw)
        except ShearzoneError as exc:
            return {
                "rms_error": np.nan,
                "valid_fraction": 0.0,
                "beyond_3sigma": 0.0,
                "omega0_err": np.nan,
                "omega0_z": np.nan,
                "class": "flagged",
                "note": f"refused: {exc}"[:160],
                "seconds": time.perf_counter() - t0,
            }
    sec = time.perf_counter() - t0
    om = abs(float(ds.attrs["omega_drive"]))
    r = ds.r.values
    sel = (r >= 5) & (r <= 95)
    ok = (ds.valid.values == 1) & sel
    err = ds.omega_norm.values - _ring_truth(ds, truth)
    z = err / (ds.omega_err.values / om)
    t_0 = float(truth.omega0_norm)
    d0 = float(ds.omega0_norm) - t_0
    z0 = d0 / (float(ds.omega0_err) / om) if np.isfinite(float(ds.omega0_err)) else np.nan
    valid_fraction = float(ok.sum() / sel.sum())
    beyond = float(np.mean(np.abs(z[ok]) > 3)) if ok.any() else 0.0
    note = "; ".join(str(w.message) for w in caught)[:160]
    rms = float(np.sqrt(np.mean(err[ok] ** 2))) if ok.any() else np.nan
    return {
        "rms_error": rms,
        "valid_fraction": valid_fraction,
        "beyond_3sigma": beyond,
        "omega0_err": d0,
        "omega0_z": z0,
        "class": classify(valid_fraction, beyond, z0, rms, False, np.isfinite(float(ds.omega0))),
        "note": note,
        "seconds": sec,
    }


def peers(p: Point, folder: Path, truth: xr.Dataset, r_bounds: np.ndarray) -> dict[str, Any]:
    """OpenPIV and trackpy on the same frames, with the same (possibly wrong) calibration."""
    out: dict[str, Any] = {}
    center = (float(truth.center_px_x) + p.axis_err_px, float(truth.center_px_y))
    mmpp = float(truth.mm_per_px) * (1 + p.scale_err_pct / 100)
    om = float(truth.attrs["omega_drive"])
    ring_true = _ring_truth(xr.Dataset({"r_bounds": (("r", "nv"), r_bounds)}), truth)
    rc = r_bounds.mean(axis=1)
    sel = (rc >= 5) & (rc <= 95)
    frames = FrameSequence(folder, stop=p.frames)
    n = len(frames)
    try:
        import peer_methods as pm
    except ImportError:  # pragma: no cover - the file is in the repository
        return out
    if _have("openpiv"):
        # lag: about 3 px at R_s, as bench_piv_peer; never more than the footage allows
        px_rs = p.disp_px * PROFILE.R_s_mm / 50.0 * PROFILE.omega_norm(np.array([60.0]))[0]
        lag = int(min(max(1, round(3.0 / max(px_rs, 1e-9))), n - 1))
        starts = sorted({0, max(0, n - 1 - lag)})
        rs, ws = [], []
        for s in starts:
            x, y, u, v = pm.openpiv_field(frames[s], frames[s + lag], pm.SETTINGS[3])
            r, w = pm.omega_from_vectors(
                x, y, u, v, center_px=center, mm_per_px=mmpp, dt_s=lag / FPS, omega_drive=om
            )
            rs.append(r)
            ws.append(w)
        omega, _ = pm.ring_average(np.concatenate(rs), np.concatenate(ws), r_bounds)
        e = omega - ring_true
        okp = np.isfinite(e) & sel
        out["openpiv_rms_error"] = float(np.sqrt(np.mean(e[okp] ** 2))) if okp.any() else np.nan
        out["openpiv_valid_fraction"] = float(okp.sum() / sel.sum())
    if _have("trackpy"):
        k = min(8, n)
        stride = track_stride(truth, n, k)  # spread, but linkable (bench_piv_peer)
        res = pm.trackpy_profile(
            [frames[i] for i in range(0, n, stride)][:k],
            center_px=center,
            mm_per_px=mmpp,
            dt_s=stride / FPS,
            omega_drive=om,
            grain_diameter_mm=p.grain_px * MM_PER_PX,
            r_bounds=r_bounds,
        )
        e = res["omega_norm"] - ring_true
        okt = np.isfinite(e) & sel
        z = e / res["omega_err_norm"]
        out["trackpy_rms_error"] = float(np.sqrt(np.mean(e[okt] ** 2))) if okt.any() else np.nan
        out["trackpy_valid_fraction"] = float(okt.sum() / sel.sum())
        out["trackpy_beyond_3sigma"] = float(np.mean(np.abs(z[okt]) > 3)) if okt.any() else 0.0
    return out


def _have(module: str) -> bool:
    try:
        __import__(module)
    except ImportError:
        return False
    return True


def _r_bounds() -> np.ndarray:
    from shearzone.piv import PivParams, ring_edges

    p = PivParams()
    edges = ring_edges(100.0 - p.wall_margin_mm, p.ring_width_mm)
    return np.column_stack([edges[:-1], edges[1:]])


def run(
    quick: bool, tmp: Path, with_peers: bool = True, knobs: list[str] | None = None
) -> list[dict[str, Any]]:
    axes = QUICK_AXES if quick else AXES
    if knobs:
        unknown = sorted(set(knobs) - set(axes))
        if unknown:
            raise SystemExit(f"unknown knob(s) {', '.join(unknown)}; known: {', '.join(axes)}")
        axes = {k: v for k, v in axes.items() if k in knobs}
    base = Point()
    rows: list[dict[str, Any]] = []
    made: dict[tuple, Path] = {}
    r_bounds = _r_bounds()
    longest = max(axes.get("frames") or (0,))
    for knob, values in axes.items():
        for v in values:
            p = replace(base, **{knob: v})
            key = p.footage_key()
            if key not in made:
                folder = tmp / f"f{len(made)}"
                n = longest if knob == "frames" or key == base.footage_key() else base.frames
                render(p, folder, max(n, base.frames), seed=11 + len(made))
                made[key] = folder
            folder = made[key]
            truth = xr.open_dataset(folder / "truth.nc")
            row = {"knob": knob, "value": float(v), **ours(p, folder, truth)}
            if with_peers:
                row.update(peers(p, folder, truth, r_bounds))
            rows.append(row)
            print({k: row[k] for k in list(row)[:8]}, file=sys.stderr, flush=True)
    for folder in made.values():
        shutil.rmtree(folder, ignore_errors=True)
    return rows


COLOURS = {"right": "#cfe8cf", "flagged": "#ffe2b0", "silently wrong": "#f6b8b8"}


def plot_knob(rows: list[dict[str, Any]], knob: str):
    """Error, valid fraction and beyond-3-sigma fraction over one knob; classes as shading."""
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    rs = [r for r in rows if r["knob"] == knob]
    x = np.array([r["value"] for r in rs])
    xp = np.where(x > 0, x, np.nan)
    log = knob in LOG_AXES
    if log:
        x_plot = xp
    else:
        x_plot = x
    fig = Figure(figsize=(6, 7))
    axs = fig.subplots(3, 1, sharex=True)
    series = [
        ("rms_error", "RMS error of omega/Omega", True),
        ("valid_fraction", "fraction of rings valid", False),
        ("beyond_3sigma", "fraction of valid rings > 3 sigma", False),
    ]
    # shade each point's class over half the gap to its neighbours; boundaries as dashed lines
    xs = np.log10(x_plot) if log else x_plot
    mids = (xs[1:] + xs[:-1]) / 2
    lo = np.r_[xs[0] - (mids[0] - xs[0]) if len(xs) > 1 else xs[0] - 0.5, mids]
    hi = np.r_[mids, xs[-1] + (xs[-1] - mids[-1]) if len(xs) > 1 else xs[-1] + 0.5]
    tr = (lambda v: 10**v) if log else (lambda v: v)
    for ax, (key, label, ylog) in zip(axs, series, strict=True):
        for r, a, b in zip(rs, lo, hi, strict=True):
            ax.axvspan(tr(a), tr(b), color=COLOURS[r["class"]], lw=0)
        for i in range(1, len(rs)):
            if rs[i]["class"] != rs[i - 1]["class"]:
                ax.axvline(tr(mids[i - 1]), color="k", ls="--", lw=1)
        ax.plot(x_plot, [r[key] for r in rs], "o-", c="C0", label="ours")
        for peer, c in (("openpiv", "C1"), ("trackpy", "C2")):
            k = f"{peer}_{key}"
            if any(k in r for r in rs):
                ax.plot(x_plot, [r.get(k, np.nan) for r in rs], "s--", c=c, label=peer, ms=4)
        if key == "beyond_3sigma":
            ax.axhline(0.05, color="r", lw=0.8)
        if ylog:
            ax.set_yscale("log")
        ax.set_ylabel(label, fontsize=8)
    if log:
        axs[-1].set_xscale("log")
    axs[-1].set_xlabel(knob)
    handles, _labels = axs[0].get_legend_handles_labels()
    handles += [Patch(color=c, label=k) for k, c in COLOURS.items()]
    axs[0].legend(handles=handles, fontsize=7, loc="best")
    fig.suptitle(f"PIV stability: {knob} (dashed: failure boundary)", fontsize=9)
    return fig


def boundaries(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per knob: the last value that is right and the first beyond it, with its class."""
    out = []
    for knob in dict.fromkeys(r["knob"] for r in rows):
        rs = [r for r in rows if r["knob"] == knob]
        for a, b in itertools.pairwise(rs):
            if a["class"] != b["class"]:
                out.append(
                    {
                        "knob": knob,
                        "from": a["value"],
                        "class_from": a["class"],
                        "to": b["value"],
                        "class_to": b["class"],
                    }
                )
        if not any(o["knob"] == knob for o in out):
            out.append(
                {
                    "knob": knob,
                    "from": rs[0]["value"],
                    "class_from": rs[0]["class"],
                    "to": rs[-1]["value"],
                    "class_to": rs[-1]["class"],
                }
            )
    return out


def main(quick: bool = False, knobs: list[str] | None = None) -> str:
    """Run the maps; save rows, boundaries and one chart per knob; return the tables."""
    RESULTS.mkdir(exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="bench_stability_") as tmp:
        rows = run(quick, Path(tmp), knobs=knobs)
    for knob in dict.fromkeys(r["knob"] for r in rows):
        save_figure(plot_knob(rows, knob), RESULTS / f"stability_{knob}.png")
    bnd = boundaries(rows)
    save("stability", rows)
    save("stability_boundaries", bnd)
    keys = ["knob", "value", "rms_error", "valid_fraction", "beyond_3sigma", "omega0_z", "class"]
    keys += [k for k in ("openpiv_rms_error", "trackpy_rms_error") if k in rows[0]]
    table = [{k: r.get(k, np.nan) for k in keys} for r in rows]
    return markdown(table) + "\n\n" + markdown(bnd)


if __name__ == "__main__":
    chosen = [sys.argv[i + 1] for i, a in enumerate(sys.argv[:-1]) if a == "--knob"]
    print(main(quick="--quick" in sys.argv, knobs=chosen or None))

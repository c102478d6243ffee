"""Blocks of pairs in an inter-frame coded video: the halves test, and who it touches.

An inter-frame codec (mp4v, H.264) carries each key frame's coding error through its group of
pictures, so neighbouring blocks of pairs share errors and their scatter understates the error
of their mean (still mp4v films of small grains: ring RMS z up to 1.47, against at most 1.11 as
PNG or MJPG; ``bench/measured/2026-12-24/gop_blocks_criteria.md``). The test is applied only
where the container says the frames are coded from one another.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import cv2
import numpy as np
import pytest
import xarray as xr

from shearzone.data_synthetic import Camera, ErfProfile, synthesize
from shearzone.piv import FrameSequence, PivParams, measure_profile
from shearzone.piv.frames import video_clock
from shearzone.piv.profile import skip_shares
from shearzone.piv.rings import block_halves


def test_independent_blocks_give_q_near_one() -> None:
    """Q is 1 for independent blocks, within the standard error it states (checked over many
    draws: the stated error is the scatter it shows)."""
    rng = np.random.default_rng(5)
    qs, errs = [], []
    for _ in range(200):
        h = block_halves(rng.normal(size=(60, 8)))
        assert h.n_rings == 60
        qs.append(h.q)
        errs.append(h.q_err)
    qs = np.array(qs)
    # the mean of 200 draws is within 4 of its standard errors of 1 (a 1e-4 chance to fail)
    assert abs(qs.mean() - 1.0) < 4 * qs.std() / np.sqrt(qs.size)
    # the stated error is the draws' scatter, within 15 % (200 draws: a few % of sampling
    # error; Q is a ratio, so the delta method is only first order)
    assert np.median(errs) == pytest.approx(qs.std(), rel=0.15)
    # and 3 sigma is seldom passed by chance: at most 2 of 200 draws
    assert np.sum([block_halves(rng.normal(size=(60, 8))).significant() for _ in range(200)]) <= 2


def test_blocks_sharing_errors_give_q_above_one() -> None:
    """Neighbouring blocks correlated as MA(1) with rho = 0.5 need their variance widened by
    2.14 (the variance of the mean of 8 such blocks over the naive scatter's estimate). Q, the
    mean of each ring's bounded beta, reads 1.87 there (its expectation, from 200 000 simulated
    rings, 2026-12-24): significant, and short of the need, so the widening errs small."""
    rng = np.random.default_rng(6)
    e = rng.normal(size=(400, 9))
    theta = 1.0  # MA(1): x_t = e_t + theta e_{t-1}, rho = theta / (1 + theta^2) = 0.5
    x = e[:, 1:] + theta * e[:, :-1]
    h = block_halves(x)
    assert h.significant()
    # 400 rings: Q's scatter is about 0.1 here (0.07 under independence)
    assert h.q == pytest.approx(1.87, abs=0.3)
    assert h.q < 2.14 + 0.3


def test_block_halves_needs_whole_rows() -> None:
    b = np.random.default_rng(7).normal(size=(30, 8))
    b[:5, 3] = np.nan  # a block not used: the ring is left out
    assert block_halves(b).n_rings == 25
    assert block_halves(np.full((3, 8), np.nan)).n_rings == 0
    assert np.isnan(block_halves(np.zeros((10, 5))).q)  # an odd number of blocks: no halves
    assert not block_halves(np.ones((30, 8))).significant()  # no scatter at all: no ring


def _film(tmp: Path) -> Path:
    folder = tmp / "film"
    synthesize(
        folder,
        ErfProfile(R_s_mm=60.0, delta_mm=8.0),
        n_frames=40,
        camera=Camera(size_px=(300, 300)),
        seed=3,
        progress=False,
    )
    return folder


def _video(folder: Path, fourcc: str, name: str) -> Path:
    files = sorted(folder.glob("*.png"))
    first = cv2.imread(str(files[0]), cv2.IMREAD_GRAYSCALE)
    path = folder.parent / name
    out = cv2.VideoWriter(
        str(path), cv2.VideoWriter_fourcc(*fourcc), 30.0, (first.shape[1], first.shape[0])
    )
    assert out.isOpened()
    for f in files:
        out.write(cv2.cvtColor(cv2.imread(str(f), cv2.IMREAD_GRAYSCALE), cv2.COLOR_GRAY2BGR))
    out.release()
    return path


@pytest.fixture(scope="module")
def footage(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    tmp = tmp_path_factory.mktemp("gop")
    folder = _film(tmp)
    return {
        "folder": folder,
        "mp4v": _video(folder, "mp4v", "film.mp4"),
        "mjpg": _video(folder, "MJPG", "film.avi"),
    }


def test_the_container_says_which_video_is_inter_frame_coded(footage: dict[str, Path]) -> None:
    clock = video_clock(footage["mp4v"])
    assert clock is not None and clock.key_frames is not None
    # OpenCV's mp4v writer keys a frame every 12: 40 frames hold 4 key frames
    assert clock.inter_frame and 1 <= int(clock.key_frames.sum()) < len(clock.key_frames)
    assert FrameSequence(footage["mp4v"]).inter_frame
    assert not FrameSequence(footage["mjpg"]).inter_frame  # MJPG codes every frame alone
    assert not FrameSequence(footage["folder"]).inter_frame


def _measure(src: Path, **params: object) -> xr.Dataset:
    truth = xr.open_dataset(footage_truth(src))
    return measure_profile(
        FrameSequence(src),
        fps=30.0,
        omega_drive=float(truth.attrs["omega_drive"]),
        center_px=(float(truth.center_px_x), float(truth.center_px_y)),
        mm_per_px=float(truth.mm_per_px),
        params=PivParams(**params),
        progress=False,
    )


def footage_truth(src: Path) -> Path:
    return (src if src.is_dir() else src.parent / "film") / "truth.nc"


@pytest.mark.parametrize("kind", ["folder", "mjpg"])
def test_frames_coded_alone_are_never_touched(footage: dict[str, Path], kind: str) -> None:
    """A folder and a video of key frames only read the same with the check on and off."""
    on = _measure(footage[kind])
    off = _measure(footage[kind], block_check=False, codec_hidden_check=False)
    # the options are recorded: those differ, and nothing else
    for name in ("piv_block_check", "piv_codec_hidden_check"):
        assert (on.attrs.pop(name), off.attrs.pop(name)) == (1, 0)
    xr.testing.assert_identical(on, off)
    assert np.isnan(on.attrs["block_correlation_q"]) and on.attrs["block_error_factor"] == 1.0
    assert on.attrs["codec_hidden_rings"] == 0


def test_an_inter_frame_video_is_tested(footage: dict[str, Path]) -> None:
    """In the mp4v video the blocks are tested; the values are the same, and the errors are
    the same or wider by the factor recorded."""
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        on = _measure(footage["mp4v"])
    off = _measure(footage["mp4v"], block_check=False)
    assert np.isfinite(on.attrs["block_correlation_q"])
    assert np.isnan(off.attrs["block_correlation_q"]) and off.attrs["block_error_factor"] == 1.0
    factor = on.attrs["block_error_factor"]
    assert factor == 1.0 or factor == pytest.approx(np.sqrt(on.attrs["block_correlation_q"]))
    # one warning where the errors were widened, none where not
    told = [w for w in said if "blocks of pairs share errors" in str(w.message)]
    assert len(told) == (factor > 1.0)
    ok = (on.valid.values == 1) & (off.valid.values == 1)
    assert ok.sum() > 20
    np.testing.assert_array_equal(np.abs(on.omega.values[ok]), np.abs(off.omega.values[ok]))
    assert np.all(on.omega_err.values[ok] >= off.omega_err.values[ok] * (1 - 1e-12))


def test_skip_shares_find_the_blocks_an_encoder_repeated() -> None:
    """Frames whose outer part repeats bit for bit (an encoder's skipped blocks) and whose
    inner part carries fresh noise: the outer rings read a share of 1, the inner ones 0."""
    rng = np.random.default_rng(8)
    base = rng.integers(0, 255, size=(320, 320)).astype(np.float32)
    frames = []
    yy, xx = np.mgrid[0:320, 0:320]
    outer = np.hypot(xx - 160, yy - 160) > 100  # px
    for _ in range(6):
        f = base.copy()
        fresh = rng.integers(0, 255, size=f.shape).astype(np.float32)
        f[~outer] = fresh[~outer]
        frames.append(f)
    edges = np.arange(0.0, 30.1, 2.0)  # mm, at 0.1 mm/px: rings of 20 px
    rings, disk = skip_shares(
        frames, center_px=(160.0, 160.0), mm_per_px=0.1, edges_mm=edges, disk_mm=5.0
    )
    r_c = 0.5 * (edges[:-1] + edges[1:])
    # a block counts as repeated only when all of its pixels are: blocks that straddle the
    # 100 px circle are not, so the rings near it (9-12 mm) read in between
    assert np.all(rings[r_c < 8] == 0) and disk == 0
    far = rings[(r_c > 13) & np.isfinite(rings)]  # rings past the frame's corners hold no pixel
    assert far.size >= 4 and np.all(far > 0.95)
    # noise that changes one pixel of a block makes the block not repeated
    frames[3][300, 300] += 1
    rings2, _ = skip_shares(
        frames, center_px=(160.0, 160.0), mm_per_px=0.1, edges_mm=edges, disk_mm=5.0
    )
    ring = int(np.hypot(140, 140) * 0.1 // 2)  # the ring of pixel (300, 300): 18-20 mm
    assert rings2[ring] < rings[ring]

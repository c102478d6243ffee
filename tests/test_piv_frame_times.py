"""Frames missing or repeated: a numbered folder's gaps are frames missing in time.

A camera (or its software) that loses a frame leaves a gap in a folder's numbering. Read as
consecutive, every frame after the gap is a frame late: one frame missing out of 91 put 10-46 %
of rings beyond 3 sigma on the independent renderer's smooth bottom, with no warning (probe of
2026-12-24, ``bench/measured/2026-12-24/dropped_frames.py``). The frame numbers are times.
"""

from __future__ import annotations

import shutil
import warnings
from pathlib import Path

import cv2
import numpy as np
import pytest
import xarray as xr
from test_piv_helpers import ring_truth

from shearzone.data_synthetic import Camera, ErfProfile, synthesize
from shearzone.piv import FrameSequence, run_piv
from shearzone.piv.frames import consecutive_run, frame_numbers


def _write(folder: Path, names: list[str]) -> None:
    folder.mkdir(exist_ok=True)
    for k, name in enumerate(names):
        assert cv2.imwrite(str(folder / name), np.full((4, 4), k, np.uint8))


@pytest.mark.parametrize(
    ("names", "numbers"),
    [
        (["frame_000001.png", "frame_000002.png", "frame_000004.png"], [1, 2, 4]),
        (["cam2_7.tif", "cam2_8.tif", "cam2_10.tif"], [7, 8, 10]),  # the last digit run
        (["a1.png", "a2.png", "b3.png"], None),  # not one pattern: no times in the names
        (["x1.png", "x01.png"], None),  # one number twice
        (["first.png", "second.png"], None),
    ],
)
def test_frame_numbers(names: list[str], numbers: list[int] | None) -> None:
    got = frame_numbers(names)
    assert (got is None) == (numbers is None)
    if numbers is not None:
        assert got.tolist() == numbers


def test_consecutive_run() -> None:
    times = np.array([0, 1, 2, 4, 5, 6, 7, 8, 10])
    assert consecutive_run(times, 4) == (3, 4)  # the first run of 4
    assert consecutive_run(times, 9) == (3, 5)  # none so long: the longest
    assert consecutive_run(np.arange(30), 24) == (0, 24)


def test_a_gap_in_the_numbering_is_a_missing_frame(tmp_path: Path) -> None:
    _write(tmp_path, [f"f{i}.png" for i in (0, 1, 2, 3, 4, 6, 7, 8, 9)])
    frames = FrameSequence(tmp_path)
    assert frames.times.tolist() == [0, 1, 2, 3, 4, 6, 7, 8, 9]
    assert frames.n_missing == 1
    # the step is taken in time: every second frame from f1 is f1, f3, (f5 missing), f7, f9
    frames = FrameSequence(tmp_path, start=1, step=2)
    assert frames.names == ["f1.png", "f3.png", "f7.png", "f9.png"]
    assert frames.times.tolist() == [0, 1, 3, 4]
    # numbered in tens: the numbers' common step is one frame
    _write(tmp_path / "tens", [f"g{i:04d}.png" for i in (0, 10, 20, 40)])
    assert FrameSequence(tmp_path / "tens").times.tolist() == [0, 1, 2, 4]


def test_numbers_that_skip_more_than_the_frames_are_not_times(tmp_path: Path) -> None:
    """Timestamps in the names (milliseconds at 30 fps, say) are not frame numbers."""
    _write(tmp_path, [f"img_{ms}.png" for ms in (1000, 1033, 1067, 1100, 1133)])
    frames = FrameSequence(tmp_path)
    assert frames.times.tolist() == [0, 1, 2, 3, 4]
    assert frames.n_missing == 0
    assert "not taken as frame numbers" in frames.numbering_note


def test_gapless_names_are_consecutive(tmp_path: Path) -> None:
    _write(tmp_path, [f"frame{i}.png" for i in range(1, 11)])
    frames = FrameSequence(tmp_path, start=1, stop=9, step=3)
    assert frames.times.tolist() == [0, 1, 2]
    assert frames.n_missing == 0 and frames.numbering_note == ""


# --- end to end -----------------------------------------------------------------------------


@pytest.fixture(scope="module")
def film(tmp_path_factory) -> Path:
    """A rough bottom on the 400 px camera: the core moves 1.4 px a frame."""
    out = tmp_path_factory.mktemp("times") / "film"
    synthesize(
        out,
        ErfProfile(R_s_mm=60.0, delta_mm=8.0),
        camera=Camera(size_px=(400, 400)),
        n_frames=48,
        seed=5,
    )
    return out


def _beyond_3_sigma(ds: xr.Dataset, folder: Path) -> float:
    truth = xr.open_dataset(folder / "truth.nc")
    om = abs(ds.attrs["omega_drive"])
    z = (ds.omega_norm.values - ring_truth(ds, truth)) / (ds.omega_err.values / om)
    ok = ds.valid.values == 1
    return float(np.mean(np.abs(z[ok]) > 3))


def test_frames_missing_from_the_numbering_are_measured_in_time(film: Path, tmp_path: Path) -> None:
    """Three frames deleted: read as consecutive, the frames after each gap are late; measured
    at their numbers' times, every ring is as honest as in the whole film (at most 5 % beyond
    3 sigma, the rule of issue 9), and one warning names the first gap."""
    cut = tmp_path / "cut"
    shutil.copytree(film, cut)
    names = sorted(cut.glob("frame_*.png"))
    for k in (12, 24, 25):
        names[k].unlink()
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        ds = run_piv(cut, progress=False)
    missing = [str(w.message) for w in said if "missing from the numbering" in str(w.message)]
    assert len(missing) == 1 and "first after frame_000011.png" in missing[0]
    assert ds.attrs["frames_missing"] == 3
    assert ds.attrs["n_frames"] == 45
    assert int(ds.valid.sum()) >= 0.8 * ds.sizes["r"]
    assert _beyond_3_sigma(ds, cut) <= 0.05


def test_a_whole_film_is_on_time(film: Path) -> None:
    """No frame of a whole film is read off its time (the rings that move are asked)."""
    ds = run_piv(film, progress=False)
    assert ds.attrs["timing_check_rings"] >= 2
    assert ds.attrs["frames_retimed"] == 0 and ds.attrs["frames_off_time"] == 0


def _renamed(src: Path, dst: Path) -> list[Path]:
    """The frames of `src` copied to `dst` as x00000.png, ...: names that hide any gap."""
    dst.mkdir()
    shutil.copy(src / "experiment.toml", dst)
    shutil.copy(src / "truth.nc", dst)
    frames = sorted(src.glob("frame_*.png"))
    for j, f in enumerate(frames):
        shutil.copy(f, dst / f"x{j:05d}.png")
    return sorted(dst.glob("x*.png"))


def _timing_warnings(said) -> list[str]:
    return [str(w.message) for w in said if "not evenly spaced in time" in str(w.message)]


def test_a_lost_frame_the_names_hide_is_read_from_the_motion(film: Path, tmp_path: Path) -> None:
    """Frames 12, 24 and 25 deleted and the rest renamed without a gap (as in a video): the
    motion between the frames beside each gap reads two or three frames' worth, and the film
    is measured again with every frame at that time: as honest as the whole film. Read as
    consecutive, 43 % of rings were beyond 3 sigma (be720ce)."""
    cut = tmp_path / "cut"
    shutil.copytree(film, cut)
    names = sorted(cut.glob("frame_*.png"))
    for k in (12, 24, 25):
        names[k].unlink()
    hidden = tmp_path / "hidden"
    _renamed(cut, hidden)
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        ds = run_piv(hidden, progress=False)
    timing = _timing_warnings(said)
    assert len(timing) == 1 and "from x00011.png to x00012.png" in timing[0]
    assert "measured again" in timing[0]
    assert ds.attrs["frames_missing"] == 3  # the gaps, as read from the motion
    assert ds.attrs["frames_retimed"] == 45 - 12
    assert ds.attrs["frames_off_time"] == 0
    assert _beyond_3_sigma(ds, hidden) <= 0.05


def test_a_stalled_camera_is_read_from_the_motion(film: Path, tmp_path: Path) -> None:
    """A copy of frame 20 inserted after it, every later frame renumbered (a camera that
    stalled: the frames after it are a frame late). The copy did not move, and the next frame
    moved one frame's worth: the copy is left out, and the film reads as the whole one."""
    stall = tmp_path / "stall"
    stall.mkdir()
    shutil.copy(film / "experiment.toml", stall)
    shutil.copy(film / "truth.nc", stall)
    frames = sorted(film.glob("frame_*.png"))
    order = [*frames[:21], frames[20], *frames[21:]]
    for j, f in enumerate(order):
        shutil.copy(f, stall / f"frame_{j:06d}.png")
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        ds = run_piv(stall, progress=False)
    timing = _timing_warnings(said)
    assert len(timing) == 1 and "moved 0 frames' worth" in timing[0]
    assert ds.attrs["frames_repeated"] == 1
    assert ds.attrs["n_frames"] == 48 and ds.attrs["frames_missing"] == 0
    assert _beyond_3_sigma(ds, stall) <= 0.05


def test_a_lost_frame_in_a_video(film: Path, tmp_path: Path) -> None:
    """The same in an mp4 video (a frame left out when it was written)."""
    frames = sorted(film.glob("frame_*.png"))
    del frames[30]
    vid = tmp_path / "vid"
    vid.mkdir()
    shutil.copy(film / "experiment.toml", vid)
    first = cv2.imread(str(frames[0]), cv2.IMREAD_GRAYSCALE)
    out = cv2.VideoWriter(
        str(vid / "film.mp4"), cv2.VideoWriter_fourcc(*"mp4v"), 30.0, first.shape[::-1]
    )
    if not out.isOpened():
        pytest.skip("no mp4 writer in this OpenCV")
    for f in frames:
        out.write(cv2.cvtColor(cv2.imread(str(f), cv2.IMREAD_GRAYSCALE), cv2.COLOR_GRAY2BGR))
    out.release()
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        ds = run_piv(vid / "film.mp4", progress=False)
    timing = _timing_warnings(said)
    assert len(timing) == 1 and "film.mp4#29 to film.mp4#30" in timing[0]
    assert ds.attrs["frames_missing"] == 1
    assert _beyond_3_sigma(ds, film) <= 0.05


def test_a_repeated_frame_is_reported(film: Path, tmp_path: Path) -> None:
    """A frame overwritten by the one before it (a camera's repeat in place of a lost frame):
    the copy did not move, and the next frame moved two frames' worth; the copy is left out
    (a frame missing in time)."""
    rep = tmp_path / "repeat"
    shutil.copytree(film, rep)
    names = sorted(rep.glob("frame_*.png"))
    shutil.copy(names[20], names[21])
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        ds = run_piv(rep, progress=False)
    timing = _timing_warnings(said)
    assert len(timing) == 1 and "from frame_000020.png to frame_000021.png" in timing[0]
    assert ds.attrs["frames_repeated"] == 1
    assert ds.attrs["frames_missing"] == 1 and ds.attrs["n_frames"] == 47
    assert _beyond_3_sigma(ds, rep) <= 0.05


def test_a_repeat_the_motion_cannot_read_is_reported(tmp_path: Path) -> None:
    """Where nothing moves enough to read the timing (a still surface), an exact repeat is
    reported, in one warning."""
    still = tmp_path / "still"
    synthesize(
        still,
        ErfProfile(R_s_mm=60.0, delta_mm=8.0, amplitude=0.0),
        camera=Camera(size_px=(400, 400)),
        n_frames=30,
        seed=6,
    )
    names = sorted(still.glob("frame_*.png"))
    shutil.copy(names[10], names[11])
    with pytest.warns(UserWarning, match=r"1 frame\(s\) repeat .*frame_000011\.png"):
        ds = run_piv(still, progress=False)
    assert ds.attrs["frames_repeated"] == 1
    assert ds.attrs["timing_check_rings"] < 2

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
from test_piv_helpers import beyond_3_sigma
from video_gaps import lose_frames, set_durations

from shearzone.data_synthetic import Camera, ErfProfile, synthesize
from shearzone.errors import FrameError
from shearzone.piv import FrameSequence, measure_profile, run_piv
from shearzone.piv.frames import consecutive_run, frame_numbers, video_clock


def _write(folder: Path, names: list[str]) -> None:
    folder.mkdir(exist_ok=True)
    for k, name in enumerate(names):
        assert cv2.imwrite(str(folder / name), np.full((4, 4), k, np.uint8))


@pytest.mark.parametrize(
    ("names", "numbers"),
    [
        (["frame_000001.png", "frame_000002.png", "frame_000004.png"], [1, 2, 4]),
        (["cam2_7.tif", "cam2_8.tif", "cam2_10.tif"], [7, 8, 10]),  # the last digit run
        # camera software that writes a time before the counter (and a suffix's case)
        (["B__20261224_101500123_0001.tiff", "B__20261224_101500156_0002.TIFF"], [1, 2]),
        (["f1_ch1.png", "f2_ch1.png"], None),  # the last run does not count: no times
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
    assert beyond_3_sigma(ds, cut) <= 0.05


def test_most_frames_lost_is_refused_with_the_reason(film: Path, tmp_path: Path) -> None:
    """Numbers that skip more than half their span are not taken as times (they could be
    timestamps): the frames are read as consecutive, the order check refuses them, and the
    refusal says the names' numbers were not taken as times."""
    cut = tmp_path / "most_lost"
    shutil.copytree(film, cut)
    keep = {0, 1, 2, 5, 6, 9, 12, 13, 14, 18, 19, 23, 26, 27, 30, 34, 35, 40, 44, 47}
    for k, name in enumerate(sorted(cut.glob("frame_*.png"))):
        if k not in keep:
            name.unlink()
    with pytest.raises(FrameError, match=r"not in time order.*note: the numbers in the frame"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            run_piv(cut, progress=False)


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
    assert beyond_3_sigma(ds, hidden) <= 0.05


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
    assert beyond_3_sigma(ds, stall) <= 0.05


def test_a_repeated_frame_is_reported(film: Path, tmp_path: Path) -> None:
    """A frame overwritten by the one before it (a camera's repeat in place of a lost frame):
    the copy did not move, and the next frame moved two frames' worth; the copy is left out
    (a frame missing in time). Before the timing check (e569dfb) this film warned of the repeat
    and kept it (frames_missing 0)."""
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
    assert beyond_3_sigma(ds, rep) <= 0.05
    # in an inter-frame coded video an encoder repeats frames too (H.264 of a still surface,
    # 2026-12-24: 9 of 20 films), and the timing is not read there (a key frame reads as a
    # lost frame): the repeat is reported, and the warning says what an encoder does. OpenCV's
    # mp4v writer does not repeat a frame bit for bit, so the same frames stand in, told to be
    # such a video's
    seq = FrameSequence(rep)
    seq.inter_frame = True
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        ds = measure_profile(
            seq,
            fps=ds.attrs["fps"],
            omega_drive=ds.attrs["omega_drive"],
            center_px=(ds.attrs["center_px_x"], ds.attrs["center_px_y"]),
            mm_per_px=ds.attrs["mm_per_px"],
            progress=False,
        )
    told = [str(w.message) for w in said if "repeat the one before" in str(w.message)]
    assert ds.attrs["frames_repeated"] == 1 and len(told) == 1
    assert "the encoder may also have repeated a frame" in told[0]
    assert ds.attrs["timing_check_rings"] == 0


# --- videos: the container's frame times -----------------------------------------------------


def _video(folder: Path, frames: list[Path], fps: float = 30.0) -> Path:
    """The frames as one OpenCV mp4v video (every frame one period long)."""
    first = cv2.imread(str(frames[0]), cv2.IMREAD_GRAYSCALE)
    path = folder / "footage.mp4"
    out = cv2.VideoWriter(
        str(path), cv2.VideoWriter_fourcc(*"mp4v"), fps, (first.shape[1], first.shape[0])
    )
    assert out.isOpened()
    for f in frames:
        out.write(cv2.cvtColor(cv2.imread(str(f), cv2.IMREAD_GRAYSCALE), cv2.COLOR_GRAY2BGR))
    out.release()
    return path


def _levels(folder: Path, levels: list[int], fps: float = 30.0) -> Path:
    """A video of uniform 64 x 64 px frames, one grey level each (which tells them apart)."""
    folder.mkdir(exist_ok=True)
    path = folder / "levels.mp4"
    out = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), fps, (64, 64))
    assert out.isOpened()
    for v in levels:
        out.write(np.full((64, 64, 3), v, np.uint8))
    out.release()
    return path


def _camera_frame(frame: np.ndarray) -> int:
    """Which camera frame `frame` is: its grey level is 10 k + 10 (the codec moves it by a few
    counts, well under the 5 that would confuse two)."""
    return round((float(frame.mean()) - 10) / 10)


def test_a_video_clock_with_frames_lost(tmp_path: Path) -> None:
    """The container's frame times: a gap is frames missing; a constant rate is consecutive;
    intervals that are not whole periods are no clock, and the frames are taken as evenly
    spaced, with a note."""
    n, lost = 25, [5, 11, 12, 18]
    kept = [k for k in range(n) if k not in lost]
    video = _levels(tmp_path, [10 * k + 10 for k in kept])
    clock = video_clock(video)
    assert clock.ticks.tolist() == list(range(len(kept))) and clock.note == ""
    assert clock.period_ms == pytest.approx(1000 / 30)
    seq = FrameSequence(video)
    assert seq.n_missing == 0 and seq.video_fps == 30.0  # the container's own rate
    lose_frames(video, n, lost)
    clock = video_clock(video)
    assert clock.ticks.tolist() == kept
    seq = FrameSequence(video)
    assert seq.times.tolist() == kept and seq.n_missing == 4
    # the container's mean rate (21 frames in 25 periods) is not the camera's; the clock's is
    assert cv2.VideoCapture(str(video)).get(cv2.CAP_PROP_FPS) == pytest.approx(25.2)
    assert seq.video_fps == pytest.approx(30.0)
    # OpenCV seeks a video by time (the index over the mean rate), which is not the index
    # here: it reads other frames than asked for, and cannot reach the last ones. A frame
    # asked for by index is the one the pass decodes in order
    assert [_camera_frame(f) for f in seq.iter_frames(prefetch=0)] == kept
    asked = list(range(1, len(kept)))
    assert [_camera_frame(f) for f in seq.read_frames(asked)] == kept[1:]
    assert [_camera_frame(seq[i]) for i in asked] == kept[1:]
    # the step is taken in time: every second camera frame from index 4 (camera frame 4) to
    # index 15: camera frames 4, 6, 8, 10, (12 lost), 14, 16
    seq = FrameSequence(video, start=4, stop=16, step=2)
    assert [_camera_frame(f) for f in seq.iter_frames(prefetch=0)] == [4, 6, 8, 10, 14, 16]
    assert seq.times.tolist() == [0, 1, 2, 3, 5, 6]
    assert [_camera_frame(f) for f in seq.read_frames([5, 2])] == [16, 8]
    # a rate that changed: intervals of 1 and 1.5 periods are no regular clock
    video = _levels(tmp_path / "vfr", [10 * k + 10 for k in range(12)])
    set_durations(video, [1.0] * 6 + [1.5] * 6)
    clock = video_clock(video)
    assert clock.ticks is None and "not a regular clock" in clock.note
    seq = FrameSequence(video)
    assert seq.times.tolist() == list(range(12)) and "not a regular clock" in seq.clock_note
    assert [_camera_frame(seq[i]) for i in (3, 9, 11)] == [3, 9, 11]


def test_a_video_clock_reads_the_rate_given(tmp_path: Path) -> None:
    """A 25 fps camera's frames on a 30 fps time base (intervals of 1, 1, 1, 1, 2 periods of
    1/30 s, as a recording program's rate conversion writes them): on their median interval
    every fifth frame reads as lost; at the 25 fps given they are no regular clock, and are
    taken as consecutive, which they are. A rate given wrong is still told from the
    container's."""
    video = _levels(tmp_path, [10 * k + 10 for k in range(20)])
    set_durations(video, [1.0, 1.0, 1.0, 1.0, 2.0] * 4)
    assert FrameSequence(video).n_missing == 3  # what the times say, read without the rate
    seq = FrameSequence(video, fps=25.0)
    assert seq.times.tolist() == list(range(20)) and seq.n_missing == 0
    assert "not a regular clock" in seq.clock_note and "(the fps given)" in seq.clock_note
    assert [_camera_frame(seq[i]) for i in (4, 5, 19)] == [4, 5, 19]
    # a 30 fps video read at 60 fps: every interval two periods, a common step (as a folder
    # numbered in twos), so the frames are consecutive; the rate the video reports stays its
    # own, so run_piv warns of the disagreement
    video = _levels(tmp_path / "cfr", [10 * k + 10 for k in range(10)])
    seq = FrameSequence(video, fps=60.0)
    assert seq.times.tolist() == list(range(10)) and seq.n_missing == 0
    assert seq.video_fps == pytest.approx(30.0)


def test_a_videos_lost_frames_are_measured_in_time(film: Path, tmp_path: Path) -> None:
    """Three frames the camera lost, and the video's container says when the others were
    taken (as a variable-rate camera's file does): measured in time, every ring is as honest as
    in the whole film. Read as consecutive (the same frames at a constant rate, which shows no
    loss), the frames after each gap are late and the rings are wrong, unless the halves test
    of the blocks of pairs sees the blocks disagree and widens their errors (it does here)."""
    frames = sorted(film.glob("frame_*.png"))
    kept = [f for k, f in enumerate(frames) if k not in (12, 24, 25)]
    for name in ("timed", "constant"):
        (tmp_path / name).mkdir()
        shutil.copy(film / "experiment.toml", tmp_path / name / "experiment.toml")
    timed = lose_frames(_video(tmp_path / "timed", kept), len(frames), [12, 24, 25])
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        ds = run_piv(timed, progress=False)
    messages = [str(w.message) for w in said]
    missing = [m for m in messages if "missing from the video's frame times" in m]
    assert len(missing) == 1 and "3 frame(s)" in missing[0] and "footage.mp4#11" in missing[0]
    assert not [m for m in messages if "the video container says" in m]  # its fps agrees
    assert ds.attrs["frames_missing"] == 3 and ds.attrs["n_frames"] == 45
    assert int(ds.valid.sum()) >= 0.8 * ds.sizes["r"]
    assert beyond_3_sigma(ds, film) <= 0.05
    constant = _video(tmp_path / "constant", kept)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = run_piv(constant, progress=False, block_check=False)
    assert ds.attrs["frames_missing"] == 0  # the loss a constant-rate video cannot show
    assert beyond_3_sigma(ds, film) > 0.05
    # but the blocks of pairs after the gaps read faster than those before: the halves test of
    # an inter-frame coded video sees that, and widens the errors over it, with a warning
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        ds = run_piv(constant, progress=False)
    assert ds.attrs["block_error_factor"] > 1.0
    assert any("blocks of pairs share errors" in str(w.message) for w in said)
    assert beyond_3_sigma(ds, film) <= 0.05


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


def test_the_boundary_fit_is_the_least_squares_one() -> None:
    """The banded normal equations of the timing check give the dense least-squares steps: two
    opposite steps side by side (a repeat in place of a lost frame) and a lone one, read from
    pairs at lags 1-8 with 0.05 frame of noise, come back within 0.2 frame (4 sigma of one
    boundary fitted from the lag-1 pair alone; the other lags only tighten it)."""
    from shearzone.piv.timing import _boundary_steps

    rng = np.random.default_rng(1)
    n = 40
    steps = np.zeros(n - 1)
    steps[[20, 21, 30]] = [-1.0, 1.0, 1.0]
    series = []
    for lag, sig in ((1, 0.05), (2, 0.08), (4, 0.05), (8, 0.1)):
        e = np.array([steps[t : t + lag].sum() for t in range(n - lag)])
        series.append((lag, e + rng.normal(0.0, sig, e.size), sig))
    fitted, info = _boundary_steps(series, n)
    dense = np.zeros((n - 1, n - 1))
    rhs = np.zeros(n - 1)
    for lag, e, sig in series:
        for t, et in enumerate(e):
            dense[t : t + lag, t : t + lag] += 1 / sig**2
            rhs[t : t + lag] += et / sig**2
    np.testing.assert_allclose(fitted, np.linalg.solve(dense, rhs), atol=1e-6)
    np.testing.assert_allclose(info, np.diag(dense))
    np.testing.assert_allclose(fitted, steps, atol=0.2)


def test_a_lost_frame_in_an_mjpg_video_is_read_from_the_motion(film: Path, tmp_path: Path) -> None:
    """Frames 12, 24 and 25 left out of an MJPG video written at a constant rate (its times show
    no loss; each frame coded alone, so the timing is read): the motion reads the losses, and
    the video is measured again with each frame at its time, as honest as the whole film."""
    frames = sorted(film.glob("frame_*.png"))
    kept = [f for k, f in enumerate(frames) if k not in (12, 24, 25)]
    out = tmp_path / "mjpg"
    out.mkdir()
    shutil.copy(film / "experiment.toml", out)
    h, w = cv2.imread(str(frames[0]), cv2.IMREAD_GRAYSCALE).shape
    writer = cv2.VideoWriter(
        str(out / "footage.avi"), cv2.VideoWriter_fourcc(*"MJPG"), 30.0, (w, h)
    )
    if not writer.isOpened():
        pytest.skip("no MJPG encoder in this OpenCV build")
    for f in kept:
        writer.write(cv2.cvtColor(cv2.imread(str(f), cv2.IMREAD_GRAYSCALE), cv2.COLOR_GRAY2BGR))
    writer.release()
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        ds = run_piv(out / "footage.avi", progress=False)
    timing = _timing_warnings(said)
    assert len(timing) == 1 and "from footage.avi#11 to footage.avi#12" in timing[0]
    assert ds.attrs["frames_missing"] == 3 and ds.attrs["n_frames"] == 45
    assert beyond_3_sigma(ds, film) <= 0.05

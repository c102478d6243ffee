"""Frame reading: natural order, bit depth, colour, bad files, laziness."""

from __future__ import annotations

import threading
import time
from pathlib import Path

import cv2
import numpy as np
import pytest

from shearzone.errors import FrameError, InputError
from shearzone.piv import FrameSequence, list_frames, to_gray


def _write(folder: Path, names: list[str], img: np.ndarray) -> None:
    folder.mkdir(exist_ok=True)
    for name in names:
        assert cv2.imwrite(str(folder / name), img)


def test_natural_sort(tmp_path: Path) -> None:
    img = np.zeros((8, 8), np.uint8)
    _write(tmp_path, ["f10.png", "f2.png", "f1.png"], img)
    (tmp_path / "readme.txt").write_text("x")
    assert [p.name for p in list_frames(tmp_path)] == ["f1.png", "f2.png", "f10.png"]


def test_sixteen_bit_tiff_kept(tmp_path: Path) -> None:
    img = (np.arange(64, dtype=np.uint16).reshape(8, 8) * 1000).astype(np.uint16)
    _write(tmp_path, ["a.tif"], img)
    frames = FrameSequence(tmp_path)
    got = frames[0]
    assert got.dtype == np.float32
    np.testing.assert_array_equal(got, img.astype(np.float32))  # not squeezed to 8 bits


def test_colour_made_grey(tmp_path: Path, rng: np.random.Generator) -> None:
    img = rng.integers(0, 255, (8, 8, 3), dtype=np.uint8)
    _write(tmp_path, ["a.png"], img)
    got = FrameSequence(tmp_path)[0]
    assert got.shape == (8, 8)
    np.testing.assert_allclose(got, cv2.cvtColor(img, cv2.COLOR_BGR2GRAY), atol=0.5)
    assert to_gray(img[:, :, :1]).shape == (8, 8)


def test_range_and_stride(tmp_path: Path) -> None:
    for i in range(10):
        _write(tmp_path, [f"frame{i}.png"], np.full((4, 4), i * 10, np.uint8))
    frames = FrameSequence(tmp_path, start=1, stop=9, step=3)
    assert len(frames) == 3
    assert [float(f[0, 0]) for f in frames.iter_frames()] == [10.0, 40.0, 70.0]


def test_empty_folder(tmp_path: Path) -> None:
    with pytest.raises(FrameError, match="no frames"):
        FrameSequence(tmp_path)


def test_corrupt_frame_named(tmp_path: Path) -> None:
    _write(tmp_path, ["f1.png", "f2.png"], np.zeros((8, 8), np.uint8))
    (tmp_path / "f3.png").write_bytes(b"not a png at all")
    frames = FrameSequence(tmp_path)
    with pytest.raises(FrameError, match=r"f3\.png"):
        list(frames.iter_frames())


def test_mixed_sizes_named(tmp_path: Path) -> None:
    _write(tmp_path, ["f1.png"], np.zeros((8, 8), np.uint8))
    _write(tmp_path, ["f2.png"], np.zeros((8, 9), np.uint8))
    with pytest.raises(FrameError, match=r"f2\.png.*mixed sizes"):
        list(FrameSequence(tmp_path).iter_frames(prefetch=0))


def _counting(frames: FrameSequence, delays: dict[int, float] | None = None) -> list[int]:
    """Record (in `frames`) the index of every frame decoded; optionally slow some down."""
    decoded: list[int] = []
    raw = frames._read_raw

    def read(i: int) -> np.ndarray:
        decoded.append(i)
        if delays and i in delays:
            time.sleep(delays[i])
        return raw(i)

    frames._read_raw = read  # type: ignore[method-assign]
    return decoded


def _reader_threads() -> list[threading.Thread]:
    return [t for t in threading.enumerate() if t.name.startswith("shearzone-frame-reader")]


@pytest.mark.parametrize("workers", [1, 2, 3])
def test_reader_is_lazy_and_bounded(tmp_path: Path, workers: int) -> None:
    """Only a few frames are decoded ahead; stopping early stops the reader threads."""
    for i in range(40):
        _write(tmp_path, [f"f{i}.png"], np.full((16, 16), i, np.uint8))
    frames = FrameSequence(tmp_path)
    decoded = _counting(frames)
    prefetch = 2
    window = max(prefetch, workers)  # the documented read-ahead
    it = frames.iter_frames(prefetch=prefetch, workers=workers)
    got = []
    for _ in range(5):
        got.append(float(next(it)[0, 0]))
        time.sleep(0.05)  # let the readers run as far ahead as they are allowed to
        assert max(decoded) <= len(got) - 1 + window, decoded
    assert got == [0.0, 1.0, 2.0, 3.0, 4.0]
    it.close()
    n_after_close = len(decoded)
    time.sleep(0.1)
    assert len(decoded) == n_after_close  # nothing is decoded once the iterator is closed
    assert n_after_close <= 5 + window
    assert not _reader_threads()  # close() waited for the readers: none outlives the iterator


def test_reader_close_does_not_hang(tmp_path: Path) -> None:
    """Closing while a slow frame is being decoded returns once that decode ends."""
    for i in range(12):
        _write(tmp_path, [f"f{i}.png"], np.full((8, 8), i, np.uint8))
    frames = FrameSequence(tmp_path)
    _counting(frames, delays={i: 0.2 for i in range(1, 12)})
    it = frames.iter_frames(prefetch=4, workers=2)
    assert float(next(it)[0, 0]) == 0.0
    closer = threading.Thread(target=it.close)
    t0 = time.perf_counter()
    closer.start()
    closer.join(timeout=5.0)
    assert not closer.is_alive(), "closing the frame iterator hangs"
    # queued frames are cancelled: at most the two being decoded are waited for (0.2 s each)
    assert time.perf_counter() - t0 < 2.0
    assert not _reader_threads()


@pytest.mark.parametrize("workers", [2, 4])
def test_parallel_decoding_keeps_order(tmp_path: Path, workers: int) -> None:
    """Frames whose decoding ends out of order still come in the folder's natural order."""
    for i in range(20):
        _write(tmp_path, [f"f{i}.png"], np.full((8, 8), 10 * i, np.uint8))
    frames = FrameSequence(tmp_path)
    # early frames are the slowest, so later ones finish first
    _counting(frames, delays={0: 0.15, 1: 0.1, 2: 0.05, 7: 0.1})
    got = [float(f[0, 0]) for f in frames.iter_frames(prefetch=4, workers=workers)]
    assert got == [10.0 * i for i in range(20)]


@pytest.mark.parametrize("workers", [1, 2, 4])
def test_error_after_the_good_frames(tmp_path: Path, workers: int) -> None:
    """A bad frame in the middle: every frame before it is yielded, then its error, as serially."""
    for i in range(10):
        _write(tmp_path, [f"f{i}.png"], np.full((8, 8), i, np.uint8))
    (tmp_path / "f6.png").write_bytes(b"not a png at all")
    frames = FrameSequence(tmp_path)
    _counting(frames, delays={5: 0.1})  # the bad frame fails before the good one before it ends
    got = []
    with pytest.raises(FrameError, match=r"f6\.png"):
        for f in frames.iter_frames(prefetch=4, workers=workers):
            got.append(float(f[0, 0]))
    assert got == [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]
    assert not _reader_threads()


def test_workers_checked(tmp_path: Path) -> None:
    _write(tmp_path, ["f1.png", "f2.png"], np.zeros((8, 8), np.uint8))
    with pytest.raises(InputError, match="workers"):
        next(FrameSequence(tmp_path).iter_frames(workers=0))


def test_video_file(tmp_path: Path) -> None:
    path = tmp_path / "clip.avi"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 30.0, (32, 24))
    if not writer.isOpened():
        pytest.skip("no video encoder in this OpenCV build")
    for i in range(6):
        writer.write(np.full((24, 32, 3), 40 * i, np.uint8))
    writer.release()
    frames = FrameSequence(path, step=2)
    assert len(frames) == 3
    vals = [float(f.mean()) for f in frames.iter_frames()]
    np.testing.assert_allclose(vals, [0, 80, 160], atol=6)


def test_an_inter_frame_videos_frames_are_read_in_runs(tmp_path: Path) -> None:
    """In an inter-frame coded video a seek decodes from the key frame before it, so frames
    asked for together are decoded in runs from one seek each (H.264 of 200 frames at 1000 px
    with one key frame: run_piv's order check 17 s -> 3 s, 2026-12-24). They are the frames
    one seek each gives, in the order asked."""
    path = tmp_path / "clip.mp4"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), 30.0, (64, 48))
    if not writer.isOpened():
        pytest.skip("no mp4v encoder in this OpenCV build")
    rng = np.random.default_rng(3)
    texture = cv2.GaussianBlur(rng.uniform(0, 255, (48, 120)).astype(np.float32), (0, 0), 2.0)
    for t in range(40):  # a texture that moves a pixel a frame: predicted frames between keys
        frame = np.clip(texture[:, t : t + 64], 0, 255).astype(np.uint8)
        writer.write(cv2.cvtColor(frame, cv2.COLOR_GRAY2BGR))
    writer.release()
    frames = FrameSequence(path)
    if not frames.inter_frame:
        pytest.skip("this OpenCV build wrote key frames only")
    assert frames._gop == 12  # OpenCV's mp4v writer keys every 12th frame
    asked = [33, 2, 3, 4, 17, 39, 3, 18, 0]
    one_by_one = [FrameSequence(path)[i] for i in asked]
    for got, want in zip(frames.read_frames(asked, workers=2), one_by_one, strict=True):
        np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("prefetch", [0, 4])
def test_counts_are_the_decoded_integers(
    tmp_path: Path, rng: np.random.Generator, prefetch: int
) -> None:
    # counts=True hands the frames over in the type they were decoded in (to save the float32
    # copy), with the same values; frame 0 stays the float32 copy every start-up step shares
    imgs = [rng.integers(0, 65535, (8, 8), dtype=np.uint16) for _ in range(3)]
    for i, img in enumerate(imgs):
        assert cv2.imwrite(str(tmp_path / f"f{i}.tif"), img)
    frames = FrameSequence(tmp_path)
    got = list(frames.iter_frames(counts=True, prefetch=prefetch))
    assert got[0].dtype == np.float32 and all(g.dtype == np.uint16 for g in got[1:])
    for g, img in zip(got, imgs, strict=True):
        np.testing.assert_array_equal(g.astype(np.float32), img.astype(np.float32))


def _six_counted(
    folder: Path, rng: np.random.Generator
) -> tuple[FrameSequence, list[np.ndarray], list[int]]:
    """Six random 6 x 6 frames written to `folder`, their sequence, and the list its decodes go
    to (:func:`_counting`)."""
    imgs = [rng.integers(0, 255, (6, 6), dtype=np.uint8) for _ in range(6)]
    for i, img in enumerate(imgs):
        assert cv2.imwrite(str(folder / f"f{i}.png"), img)
    frames = FrameSequence(folder)
    return frames, imgs, _counting(frames)


def test_kept_frames_are_decoded_once(tmp_path: Path, rng: np.random.Generator) -> None:
    # run_piv's checks read some frames before the measurement reads them all: with
    # keep_decoded each is decoded once, the pass takes the kept copy and lets it go
    frames, imgs, decoded = _six_counted(tmp_path, rng)
    frames.keep_decoded(2 * imgs[0].nbytes)  # room for two frames
    got = frames.read_frames([3, 1, 3, 4, 0], workers=1)  # in order: 3 and 1 are kept
    for g, i in zip(got, [3, 1, 3, 4, 0], strict=True):
        np.testing.assert_array_equal(g, imgs[i].astype(np.float32))
    assert sorted(decoded) == [1, 3, 4]  # each once; frame 0 was read by the constructor
    np.testing.assert_array_equal(frames[1], imgs[1])  # kept: not decoded again
    assert sorted(decoded) == [1, 3, 4]
    out = list(frames.iter_frames(prefetch=2, workers=2))
    for g, img in zip(out, imgs, strict=True):
        np.testing.assert_array_equal(g, img.astype(np.float32))
    assert sorted(decoded) == [1, 2, 3, 4, 4, 5]  # two were kept, the third (4) was not
    frames[1]
    assert decoded.count(1) == 2  # the pass let the kept copy go


def test_retained_frames_outlive_the_pass(tmp_path: Path, rng: np.random.Generator) -> None:
    # the point-sampling check looks at a few frames after the measurement's pass: retained,
    # the pass keeps them (outside the keep budget, which stays for the checks' frames) and the
    # look decodes nothing; release lets them go
    frames, imgs, decoded = _six_counted(tmp_path, rng)
    frames.keep_decoded(imgs[0].nbytes)  # room for one frame
    frames[3]  # kept by a check, within the budget
    frames.retain([2, 4, 5])
    for g, img in zip(frames.iter_frames(prefetch=2, workers=2), imgs, strict=True):
        np.testing.assert_array_equal(g, img.astype(np.float32))
    assert sorted(decoded) == [1, 2, 3, 4, 5]  # 3 was taken from the kept copy
    got = frames.read_frames([2, 4, 5], workers=1)  # kept by the pass: no decoding
    for g, i in zip(got, [2, 4, 5], strict=True):
        np.testing.assert_array_equal(g, imgs[i].astype(np.float32))
    assert sorted(decoded) == [1, 2, 3, 4, 5]
    frames.release()
    frames[2]
    assert decoded.count(2) == 2  # let go: decoded again...
    frames[2]
    assert decoded.count(2) == 2  # ... and kept, in the budget the pass gave back

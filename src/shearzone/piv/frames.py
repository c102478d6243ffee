"""Camera frames: a folder of images or a video file, read lazily, one grey frame at a time.

Frames are never all held in memory: :class:`FrameSequence` knows the file names (or the video)
and decodes a frame when it is asked for; :meth:`FrameSequence.iter_frames` decodes ahead in
background threads, several frames at once (OpenCV releases the GIL while it decodes), so that
reading overlaps the correlation work and uses every core.
"""

from __future__ import annotations

import os
import queue
import re
import threading
from collections import deque
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from shearzone._stderr import quiet_stderr
from shearzone.errors import FrameError, InputError

IMAGE_SUFFIXES = (".png", ".tif", ".tiff", ".jpg", ".jpeg", ".bmp")
VIDEO_SUFFIXES = (".mp4", ".avi", ".mov")

__all__ = [
    "CLOCK_TOLERANCE",
    "IMAGE_SUFFIXES",
    "VIDEO_SUFFIXES",
    "FrameSequence",
    "VideoClock",
    "consecutive_run",
    "frame_numbers",
    "list_frames",
    "to_gray",
    "video_clock",
    "video_fps",
]


#: A name's runs of digits and the text between them (natural order, frame numbers).
_DIGITS = re.compile(r"(\d+)")


def _natural_key(name: str) -> list[object]:
    return [int(tok) if tok.isdigit() else tok.lower() for tok in _DIGITS.split(name)]


def frame_numbers(names: Sequence[str]) -> np.ndarray | None:
    """The frame number in each name, when every name is the same text around its numbers.

    Parameters
    ----------
    names : sequence of str
        File names, in time order (:func:`list_frames`'s natural order).

    Returns
    -------
    ndarray of int64, or None
        The number of each name, its last run of digits (``frame000123.png`` is 123;
        ``cam__20261224_101500123_0042.tiff``, as camera software writes a time before the
        counter, is 42), when all names have the same text between their runs of digits (the
        case of the suffix aside), the same count of runs, and increasing last runs; otherwise
        None (the names say nothing of time, and the frames are taken as consecutive).
    """
    parts = [_DIGITS.split(n) for n in names]
    if not parts or len(parts[0]) < 3:
        return None
    text = [[*p[0:-1:2], p[-1].lower()] for p in parts]  # the suffix's case aside
    if any(len(p) != len(parts[0]) for p in parts) or any(t != text[0] for t in text):
        return None
    nums = np.array([int(p[-2]) for p in parts], dtype=np.int64)
    if np.any(np.diff(nums) <= 0):
        return None
    return nums


def consecutive_run(times: np.ndarray, n: int) -> tuple[int, int]:
    """The first run of `n` frames consecutive in time, or the longest run when none is so long.

    Parameters
    ----------
    times : ndarray of int, shape (n_frames,)
        Each frame's time (frames of the sequence, increasing; :attr:`FrameSequence.times`).
    n : int
        Frames wanted.

    Returns
    -------
    (int, int)
        Index of the run's first frame and the run's length (at most `n`).
    """
    times = np.asarray(times, dtype=np.int64)
    breaks = np.flatnonzero(np.diff(times) != 1) + 1
    starts = np.concatenate(([0], breaks))
    ends = np.concatenate((breaks, [len(times)]))
    lengths = ends - starts
    long_enough = np.flatnonzero(lengths >= n)
    k = int(long_enough[0]) if long_enough.size else int(np.argmax(lengths))
    return int(starts[k]), int(min(n, lengths[k]))


def list_frames(folder: str | os.PathLike[str]) -> list[Path]:
    """The image files of a frame folder in natural order (``f2`` before ``f10``).

    Parameters
    ----------
    folder : path-like
        A folder holding ``.png .tif .tiff .jpg .jpeg .bmp`` frames (other files are ignored).

    Returns
    -------
    list of pathlib.Path

    Raises
    ------
    FrameError
        The folder does not exist or holds no frame.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise FrameError(f"{folder}: not a folder of frames")
    files = [
        p
        for p in folder.iterdir()
        if p.suffix.lower() in IMAGE_SUFFIXES and p.is_file() and not p.name.startswith(".")
    ]
    if not files:
        raise FrameError(
            f"{folder}: no frames (expected files ending in {' '.join(IMAGE_SUFFIXES)})"
        )
    return sorted(files, key=lambda p: _natural_key(p.name))


#: A video's frame intervals are taken as whole numbers of frame periods (a regular clock,
#: on which a longer interval is frames missing) when each is within this fraction of a period
#: of one; the time stamps of a camera's frames jitter by much less.
CLOCK_TOLERANCE = 0.25


@dataclass(frozen=True)
class VideoClock:
    """The frame times a video's container records (:func:`video_clock`).

    Attributes
    ----------
    times_ms : ndarray of float, shape (n,)
        Each frame's presentation time (ms), in display order.
    period_ms : float
        The frame period the ticks count (ms): the camera's, where its rate was given, else the
        median interval.
    ticks : ndarray of int64, shape (n,), or None
        Each frame's time in periods from the first, where every interval is a whole number of
        periods (within :data:`CLOCK_TOLERANCE`): a regular clock, on which an interval of k
        periods means k - 1 frames missing. None where the intervals are not (a camera whose
        frame rate changed, say).
    note : str
        Empty; or, where `ticks` is None, what the intervals were.
    key_frames : ndarray of bool, shape (n,), or None
        Each packet's key-frame flag, in the order stored: a video with packets that are not
        key frames is inter-frame coded (mp4v, H.264: a group of pictures carries its key
        frame's coding error on); one with key frames only codes each frame alone (MJPG, PNG).
        None where not read.
    """

    times_ms: np.ndarray
    period_ms: float
    ticks: np.ndarray | None
    note: str
    key_frames: np.ndarray | None = None

    @property
    def inter_frame(self) -> bool:
        """Some packets are not key frames: the frames are coded from one another."""
        return self.key_frames is not None and not bool(np.all(self.key_frames))


def _group_of_pictures(clock: VideoClock) -> int:
    """Frames from one key frame to the next (the median spacing of the key-frame packets; the
    whole video where it has one key frame)."""
    keys = np.flatnonzero(clock.key_frames)
    if keys.size < 2:
        return max(1, int(clock.key_frames.size))
    return max(1, int(np.median(np.diff(keys))))


def video_clock(path: str | os.PathLike[str], *, fps: float | None = None) -> VideoClock | None:
    """The frame times recorded in a video's container, read without decoding, or None.

    A camera or its recording software that loses frames, or stalls, leaves a gap in the times
    of a variable-frame-rate video (as most phones, webcams and recording programs write them);
    a video written at a constant rate (OpenCV's writer, say) has none to show. The packets
    are read as they are stored (OpenCV's FFmpeg back end, ``CAP_PROP_FORMAT = -1``) and their
    presentation times sorted into display order.

    The frame period is the camera's, ``1000 / fps`` ms, when `fps` is given, else the median
    interval. The median can mislead: a 25 fps camera's frames written on a 30 fps time base
    have intervals of one and two 30 fps periods (every fifth doubled), which read as frames
    lost on a 30 fps clock; at the given 25 fps they are no regular clock (and are taken as
    consecutive, which they are).

    Parameters
    ----------
    path : path-like
        A video file.
    fps : float, optional
        The camera's frame rate (1/s), where known.

    Returns
    -------
    VideoClock or None
        None when the container gives no usable times (not a video, another back end, fewer
        than two frames, times missing or repeated).
    """
    path = Path(path)
    if not (path.is_file() and path.suffix.lower() in VIDEO_SUFFIXES):
        return None
    stamps: list[float] = []
    keys: list[bool] = []
    key_prop = getattr(cv2, "CAP_PROP_LRF_HAS_KEY_FRAME", None)  # OpenCV >= 4.7
    try:
        with quiet_stderr() as quiet:
            cap = cv2.VideoCapture(str(path), cv2.CAP_FFMPEG)
            try:
                if cap.isOpened() and cap.set(cv2.CAP_PROP_FORMAT, -1):
                    while cap.grab():
                        stamps.append(float(cap.get(cv2.CAP_PROP_POS_MSEC)))
                        if key_prop is not None:
                            keys.append(bool(cap.get(key_prop)))
            finally:
                cap.release()
            if len(stamps) < 2:
                quiet.drop()
    except cv2.error:
        return None
    t = np.sort(np.asarray(stamps, dtype=np.float64))
    if len(t) < 2 or not np.all(np.isfinite(t)):
        return None
    d = np.diff(t)
    if not np.all(d > 0):
        return None
    period = 1000.0 / fps if fps else float(np.median(d))
    key_frames = np.asarray(keys, dtype=bool) if len(keys) == len(stamps) else None
    k = np.rint(d / period)
    if np.all(k >= 1) and np.all(np.abs(d / period - k) <= CLOCK_TOLERANCE):
        ticks = np.concatenate(([0], np.cumsum(k))).astype(np.int64)
        return VideoClock(t, period, ticks, "", key_frames)
    note = (
        f"the video's frame times are not a regular clock (intervals of {d.min():.4g}-"
        f"{d.max():.4g} ms, against a frame period of {period:.4g} ms"
        f"{' (the fps given)' if fps else ' (their median)'}): the frames are taken as evenly "
        "spaced at the frame rate, and omega is off where the rate changed; measure a steady "
        "part (--start/--stop)"
    )
    return VideoClock(t, period, None, note, key_frames)


def _frozen(img: np.ndarray) -> np.ndarray:
    """`img` as a kept frame: its own buffer (not a view into a larger decoded one), read-only."""
    if img.base is not None or not img.flags.owndata:
        img = img.copy()
    img.flags.writeable = False
    return img


def _consecutive(ticks: np.ndarray) -> bool:
    """Ticks one common step apart throughout (0, 2, 4, ... as well as 0, 1, 2, ...)."""
    steps = np.diff(ticks)
    return bool(steps.size == 0 or np.all(steps == steps[0]))


def _clock_fps(clock: VideoClock | None, container_fps: float | None) -> float | None:
    """A video's frame rate: the container's, unless its clock shows frames missing, where the
    container's rate (frames over duration) is low and the frames' median interval is the
    camera's period (the container's, not the one given: a frame rate given wrong is then
    still told from the container's)."""
    if clock is None or clock.ticks is None or _consecutive(clock.ticks):
        return container_fps
    return 1000.0 / float(np.median(np.diff(clock.times_ms)))


def video_fps(path: str | os.PathLike[str]) -> float | None:
    """The frame rate (1/s) recorded in a video container, or None (not a video, or none recorded).

    Where the container's frame times show frames missing (:func:`video_clock`), the rate is
    the clock's (one over the frame period), not the container's mean over its duration.

    Parameters
    ----------
    path : path-like
        A video file (``.mp4 .avi .mov``); anything else gives None.
    """
    path = Path(path)
    if not (path.is_file() and path.suffix.lower() in VIDEO_SUFFIXES):
        return None
    try:
        with quiet_stderr() as quiet:
            cap = cv2.VideoCapture(str(path))
            fps = float(cap.get(cv2.CAP_PROP_FPS)) if cap.isOpened() else 0.0
            cap.release()
            if fps <= 0:
                quiet.drop()
    except cv2.error:
        return None
    found = fps if np.isfinite(fps) and 0 < fps < 1e6 else None
    return _clock_fps(video_clock(path), found)


def grey_counts(image: np.ndarray) -> np.ndarray:
    """`image` (8- or 16-bit, grey, BGR or BGRA) as one grey channel in its own type and counts.

    Colour is combined with the ITU-R 601 luma weights (OpenCV's ``COLOR_BGR2GRAY``, rounded to
    the image's integers). A grey image is returned as it is, not copied.
    """
    if image.ndim == 3:
        if image.shape[2] == 1:
            image = image[:, :, 0]
        elif image.shape[2] == 4:
            image = cv2.cvtColor(image, cv2.COLOR_BGRA2GRAY)
        elif image.shape[2] == 3:
            image = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
        else:
            raise FrameError(f"unsupported number of channels: {image.shape[2]}")
    elif image.ndim != 2:
        raise FrameError(f"unsupported image of shape {image.shape}")
    return image


def to_gray(image: np.ndarray) -> np.ndarray:
    """A grey float32 copy of `image` (8- or 16-bit, grey, BGR or BGRA), in the image's counts.

    Colour is combined with the ITU-R 601 luma weights (OpenCV's ``COLOR_BGR2GRAY``).
    """
    return grey_counts(image).astype(np.float32, copy=False)


class FrameSequence:
    """A lazily read, optionally sub-sampled sequence of grey frames.

    Parameters
    ----------
    source : path-like
        A frame folder or a video file (``.mp4 .avi .mov``).
    start, stop, step : int
        The frame range (Python slice semantics on the natural-sorted frames; `stop` None = end).
        In a folder whose frames are numbered (:func:`frame_numbers`) the step is taken in
        time: of the frames from `start` to `stop`, those whose numbers are a multiple of
        `step` after the first one's (and so in a video on a regular clock).
    fps : float, optional
        The camera's frame rate (1/s), where known: a video's frame times are read on its
        period (:func:`video_clock`); default: on their median interval.

    Attributes
    ----------
    times : ndarray of int64, shape (n,)
        Each selected frame's time in frames of the sequence (``step`` frames of the camera),
        from 0. In a numbered folder, the number's offset from the first selected frame over
        `step` (and over the numbers' common step, for a folder numbered 0, 10, 20, ...): a
        gap in the numbering is a frame missing in time. In a video whose container records
        its frames' times on a regular clock (:func:`video_clock`), the same in frame periods:
        a longer interval is frames missing. Consecutive (0, 1, 2, ...) for a folder whose
        names hold no frame number and for a video whose container gives no such times.
    numbering_note : str
        Empty; or why the frame numbers (or the video's frame times) were not taken as times
        (they skip more than the frames there are: timestamps, say), and the frames were taken
        as consecutive.
    clock_note : str
        Empty; or, for a video whose frame times are not a regular clock (a frame rate that
        changed), what they were: its frames are then taken as evenly spaced.
    video_fps : float or None
        A video's frame rate (1/s): the container's, or, where its frame times show frames
        missing, one over their period. None for a folder.
    inter_frame : bool
        The frames come from a video coded from one frame to the next (its container holds
        packets that are not key frames: mp4v, H.264, ...), whose coding errors are shared
        within each group of pictures. False for a folder and for a video of key frames only.
    shape : (int, int)
        (rows, columns) of every frame, from the first frame.
    names : list of str
        A name per selected frame (file name, or ``video.mp4#index``).
    """

    def __init__(
        self,
        source: str | os.PathLike[str],
        *,
        start: int = 0,
        stop: int | None = None,
        step: int = 1,
        fps: float | None = None,
    ) -> None:
        self.source = Path(source)
        if not (isinstance(step, int) and step >= 1):
            raise InputError(f"frame step must be an integer >= 1, got {step!r}")
        if not (isinstance(start, int) and start >= 0):
            raise InputError(f"frame start must be an integer >= 0, got {start!r}")
        if stop is not None and not (isinstance(stop, int) and stop >= 0):
            raise InputError(f"frame stop must be an integer >= 0, got {stop!r}")
        self._video = self.source.is_file() and self.source.suffix.lower() in VIDEO_SUFFIXES
        if self._video:
            with quiet_stderr() as quiet:
                cap = cv2.VideoCapture(str(self.source))
                opened = cap.isOpened()
                if not opened:
                    quiet.drop()
            if not opened:
                raise FrameError(f"{self.source}: cannot open video (damaged or not a video)")
            n = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
            container_fps = float(cap.get(cv2.CAP_PROP_FPS)) or None
            cap.release()
            if n <= 0:
                raise FrameError(f"{self.source}: video holds no frames")
            clock = video_clock(self.source, fps=fps)
            self.clock_note = "" if clock is None else clock.note
            self.inter_frame = clock is not None and clock.inter_frame
            self._gop = _group_of_pictures(clock) if self.inter_frame else 1
            # OpenCV seeks a video by time (the index over the container's mean rate): right
            # where every frame is one period after the one before; elsewhere (frames lost, a
            # rate that changed) a seek lands on other frames than asked for, and frames are
            # found by decoding from the start instead
            self._seek_by_index = clock is None or (
                clock.ticks is not None and _consecutive(clock.ticks)
            )
            self.video_fps = _clock_fps(clock, container_fps)
            if clock is not None and clock.ticks is not None and len(clock.ticks) == n:
                # the container's times are a regular clock: a gap there is a frame missing
                idx, times, self.numbering_note = _select_numbers(
                    clock.ticks, start, stop, step, what="the video's frame times"
                )
                self._indices = [int(i) for i in idx]
            else:
                self._indices = list(range(n))[start:stop:step]
                times = np.arange(len(self._indices), dtype=np.int64)
                self.numbering_note = ""
            self.files: list[Path] = []
            self.names = [f"{self.source.name}#{i}" for i in self._indices]
        else:
            if self.source.is_file():
                raise FrameError(
                    f"{self.source}: not a frame folder or a video ({' '.join(VIDEO_SUFFIXES)})"
                )
            self.video_fps = None
            self.clock_note = ""
            self.inter_frame = False
            self._gop = 1
            self._seek_by_index = True
            self.files, times, self.numbering_note = _select_in_time(
                list_frames(self.source), start, stop, step
            )
            self._indices = list(range(len(self.files)))
            self.names = [p.name for p in self.files]
        if not self._indices:
            raise FrameError(f"{self.source}: the frame range selects no frame")
        self.times: np.ndarray = times
        self.times.flags.writeable = False
        self.step = step
        self._fresh_state()
        first = self._read_raw(0)
        self.shape: tuple[int, int] = (int(first.shape[0]), int(first.shape[1]))
        self.dtype = first.dtype
        # the first frame is read by the start-up of a run (texture spectrum, order and axis
        # checks) and again by the reading threads: kept, decoded once (read-only, as shared)
        self._first = to_gray(first)
        if self._first is first:
            self._first = first.copy()
        self._first.flags.writeable = False

    def __len__(self) -> int:
        return len(self._indices)

    @property
    def n_missing(self) -> int:
        """Frames missing in time within the selection (``times[-1] + 1 - n``)."""
        return int(self.times[-1]) + 1 - len(self.times)

    def subset(self, keep: Sequence[int], times: Sequence[int]) -> FrameSequence:
        """The frames `keep` of this selection, at `times`: a new sequence on the same source.

        Parameters
        ----------
        keep : sequence of int
            Frames of this selection, increasing, the first one 0.
        times : sequence of int
            Their times (frames of the sequence: 0, then increasing).

        Returns
        -------
        FrameSequence
            Nothing is decoded again for frame 0; no other kept frame is carried over.
        """
        keep = [int(i) for i in keep]
        t = np.array(times, dtype=np.int64)
        if not keep or keep[0] != 0 or np.any(np.diff(keep) <= 0) or keep[-1] >= len(self):
            raise InputError(f"internal: a subset must start at frame 0 and increase, got {keep}")
        if t.shape != (len(keep),) or t[0] != 0 or np.any(np.diff(t) <= 0):
            raise InputError(f"internal: subset times must increase from 0, got {t[:5]}...")
        new = object.__new__(FrameSequence)
        new.__dict__.update(self.__dict__)
        new._indices = [self._indices[i] for i in keep]
        new.files = [self.files[i] for i in keep] if self.files else []
        new.names = [self.names[i] for i in keep]
        new.times = t
        new.times.flags.writeable = False
        new._fresh_state()
        return new

    def _fresh_state(self) -> None:
        """The decoded frames' caches, empty (a new sequence's, and a subset's own)."""
        # a video's frames decoded ahead of their reading (read_frames), taken by _read_raw
        self._decoded: dict[int, np.ndarray] = {}
        # frames kept once decoded (keep_decoded): their grey counts, read-only
        self._kept: dict[int, np.ndarray] = {}
        self._keep_bytes = 0
        self._keep_lock = threading.Lock()
        # frames the measurement's pass keeps for a later look (retain), outside that budget;
        # _charged: the kept frames that count against it
        self._retain: frozenset[int] = frozenset()
        self._charged: set[int] = set()

    def _read_raw(self, i: int) -> np.ndarray:
        if self._video:
            got = self._decoded.pop(i, None)
            if got is not None:
                return got
        if self._video and not self._seek_by_index:
            return self._decode_in_order([i])[i]
        if self._video:
            with quiet_stderr() as quiet:
                cap = cv2.VideoCapture(str(self.source))
                cap.set(cv2.CAP_PROP_POS_FRAMES, self._indices[i])
                ok, img = cap.read()
                cap.release()
                if not ok or img is None:
                    quiet.drop()
            if not ok or img is None:
                raise FrameError(f"{self.names[i]}: cannot decode this video frame")
            return img
        path = self.files[i]
        with quiet_stderr() as quiet:
            img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
            if img is None:
                quiet.drop()
        if img is None:
            raise FrameError(f"{path}: cannot read or decode this frame (corrupt or unsupported)")
        return img

    def _decode_in_order(self, indices: Iterable[int]) -> dict[int, np.ndarray]:
        """Frames `indices` of the selection, decoded from the video's start, in one pass (for
        a video that cannot be sought by index)."""
        want = {self._indices[i]: i for i in indices}
        return self._decode_span(0, max(want), want, seek=False) if want else {}

    def _decode_runs(self, indices: Iterable[int], workers: int) -> dict[int, np.ndarray]:
        """Frames `indices` of the selection from a video sought by index, in runs: frames at
        most a group of pictures apart are decoded one after the other from one seek (a seek
        decodes from the key frame before it anyway), the runs in parallel threads."""
        want = sorted((self._indices[i], i) for i in indices)
        runs: list[list[tuple[int, int]]] = []
        for pos, i in want:
            if runs and pos - runs[-1][-1][0] <= self._gop:
                runs[-1].append((pos, i))
            else:
                runs.append([(pos, i)])

        def decode(run: list[tuple[int, int]]) -> dict[int, np.ndarray]:
            return self._decode_span(run[0][0], run[-1][0], dict(run), seek=True)

        got: dict[int, np.ndarray] = {}
        if len(runs) > 1 and workers > 1:
            with ThreadPoolExecutor(workers, thread_name_prefix="shearzone-frame-reader") as ex:
                for part in ex.map(decode, runs):
                    got.update(part)
        else:
            for run in runs:
                got.update(decode(run))
        return got

    def _decode_span(
        self, first: int, last: int, want: dict[int, int], *, seek: bool
    ) -> dict[int, np.ndarray]:
        """The video's frames `first` .. `last` (positions in the file) decoded in order, from a
        seek to `first` (else from the start: `first` is then 0); those in `want` (position to
        frame of the selection) kept."""
        out: dict[int, np.ndarray] = {}
        with quiet_stderr() as quiet:
            cap = cv2.VideoCapture(str(self.source))
            try:
                if seek:
                    cap.set(cv2.CAP_PROP_POS_FRAMES, first)
                for pos in range(first, last + 1):
                    ok = cap.grab()
                    if ok and pos in want:
                        ok, img = cap.retrieve()
                        ok = ok and img is not None
                        if ok:
                            out[want[pos]] = img
                    if not ok:
                        quiet.drop()
                        i = want.get(pos, min(want.values()))
                        raise FrameError(f"{self.names[i]}: cannot decode this video frame")
            finally:
                cap.release()
        return out

    def _checked(self, i: int, img: np.ndarray, counts: bool = False) -> np.ndarray:
        if img.shape[:2] != getattr(self, "shape", img.shape[:2]):
            raise FrameError(
                f"{self.names[i]}: frame is {img.shape[1]} x {img.shape[0]} px but the first is "
                f"{self.shape[1]} x {self.shape[0]} px (frames of mixed sizes)"
            )
        return grey_counts(img) if counts else to_gray(img)

    def keep_decoded(self, max_bytes: int) -> None:
        """Keep the frames read from now on by indexing or :meth:`read_frames`, decoded.

        A start-up that looks at some frames before the measurement reads them all (the checks
        of :func:`~shearzone.piv.run_piv` read about 50) then decodes each of them once: the
        measurement's :meth:`iter_frames` takes a kept frame instead of decoding it again, and
        lets it go. Frames are kept as their grey counts (8-bit: 1 MB a 1000 x 1000 px frame).

        Parameters
        ----------
        max_bytes : int
            Most bytes of frames kept at once; 0 keeps no more (those kept stay until the
            measurement takes them).
        """
        with self._keep_lock:
            charged = sum(self._kept[i].nbytes for i in self._charged)
            self._keep_bytes = max(0, int(max_bytes)) - charged

    def retain(self, indices: Iterable[int]) -> None:
        """Keep frames `indices` decoded when the measurement's pass (:meth:`iter_frames`)
        reads them, instead of letting them go, for a look after it (by indexing or
        :meth:`read_frames`) that then decodes nothing. They do not count against the budget
        of :meth:`keep_decoded` (the caller names them: a few). :meth:`release` lets them go."""
        self._retain = frozenset(int(i) for i in indices)

    def release(self) -> None:
        """Let the frames of :meth:`retain` go."""
        with self._keep_lock:
            for i in self._retain:
                self._take(i)
            self._retain = frozenset()

    def _take(self, i: int) -> np.ndarray | None:
        """Frame `i`'s kept copy, given up (refunding the budget it held); call with the lock."""
        kept = self._kept.pop(i, None)
        if kept is not None and i in self._charged:
            self._charged.discard(i)
            self._keep_bytes += kept.nbytes
        return kept

    def _counts(self, i: int, keep: bool) -> np.ndarray:
        """Frame `i`'s grey counts: the kept copy (given up when not `keep`), or decoded."""
        with self._keep_lock:
            kept = self._kept.get(i) if keep else self._take(i)
        if kept is not None:
            return kept
        img = self._checked(i, self._read_raw(i), counts=True)
        if keep:
            with self._keep_lock:
                retained = i in self._retain
                if i not in self._kept and (retained or img.nbytes <= self._keep_bytes):
                    img = self._kept[i] = _frozen(img)
                    if not retained:
                        self._charged.add(i)
                        self._keep_bytes -= img.nbytes
        return img

    def __getitem__(self, i: int) -> np.ndarray:
        """The grey float32 frame `i` of the selection."""
        if not -len(self) <= i < len(self):
            raise IndexError(i)
        i %= len(self)
        if i == 0:
            return self._first
        return np.array(self._counts(i, keep=True), dtype=np.float32)

    def read_frames(
        self, indices: Iterable[int], *, workers: int | None = None
    ) -> list[np.ndarray]:
        """The grey float32 frames `indices` of the selection, decoded in parallel threads.

        Parameters
        ----------
        indices : iterable of int
            Frames of the selection (repeats allowed).
        workers : int, optional
            Decoding threads (default: the usable cores, at most 4).

        Returns
        -------
        list of ndarray
            One grey float32 frame per index, in the order given.
        """
        idx = [range(len(self))[int(i)] for i in indices]  # IndexError as for a list

        def counts(i: int) -> np.ndarray:
            return self._counts(i, keep=True)

        todo = [i for i in dict.fromkeys(idx) if i != 0]
        n_workers = default_workers() if workers is None else int(workers)
        # a video that cannot be sought by index: its frames found by decoding from the start,
        # all of them in one pass; an inter-frame coded one: a seek decodes from the key frame
        # before it (H.264: up to 250 frames), so frames near each other are read in one run
        # from one seek
        in_order = self._video and not self._seek_by_index
        if in_order or (self._video and self._gop > 1 and len(todo) > 1):
            with self._keep_lock:
                fresh = [i for i in todo if i not in self._kept]
            self._decoded = (
                self._decode_in_order(fresh) if in_order else self._decode_runs(fresh, n_workers)
            )
            try:
                got = {i: counts(i) for i in todo}
            finally:
                self._decoded = {}
        elif len(todo) > 1 and n_workers > 1:
            with ThreadPoolExecutor(n_workers, thread_name_prefix="shearzone-frame-reader") as ex:
                got = dict(zip(todo, ex.map(counts, todo), strict=True))
        else:
            got = {i: counts(i) for i in todo}
        return [self._first if i == 0 else np.array(got[i], dtype=np.float32) for i in idx]

    def _iter_video(self, counts: bool = False) -> Iterator[np.ndarray]:
        cap = cv2.VideoCapture(str(self.source))
        try:
            pos = 0
            if self._seek_by_index:
                cap.set(cv2.CAP_PROP_POS_FRAMES, self._indices[0])
                pos = self._indices[0]
            for i, want in enumerate(self._indices):
                with quiet_stderr() as quiet:
                    while pos < want:
                        cap.grab()
                        pos += 1
                    ok, img = cap.read()
                    if not ok or img is None:
                        quiet.drop()
                pos += 1
                if not ok or img is None:
                    raise FrameError(f"{self.names[i]}: cannot decode this video frame")
                with self._keep_lock:  # decoded here in order: a kept copy is let go
                    self._take(i)
                if i not in self._retain:
                    yield self._checked(i, img, counts)
                    continue
                # a frame asked for after the pass (retain): kept, so that it is not sought
                # again (a seek decodes from the key frame before it)
                kept = _frozen(self._checked(i, img, True))
                with self._keep_lock:
                    self._kept[i] = kept
                yield kept if counts else np.array(kept, dtype=np.float32)
        finally:
            cap.release()

    def _iter_plain(self, counts: bool = False) -> Iterator[np.ndarray]:
        """The frames in order, decoded one after the other in the caller's thread."""
        if self._video:
            yield from self._iter_video(counts)
        else:
            for i in range(len(self)):
                yield self._get(i, counts)

    def _get(self, i: int, counts: bool) -> np.ndarray:
        """Frame `i` for the measurement's pass: a kept frame is taken (and let go)."""
        if i == 0:  # frame 0 is kept as float32 (its counts, exactly)
            return self._first
        img = self._counts(i, keep=i in self._retain)
        return img if counts else np.array(img, dtype=np.float32)

    def _load(
        self, i: int, transform: Callable[[np.ndarray], Any] | None, counts: bool = False
    ) -> Any:
        frame = self._get(i, counts)
        return frame if transform is None else transform(frame)

    def iter_frames(
        self,
        *,
        prefetch: int = 4,
        workers: int | None = None,
        transform: Callable[[np.ndarray], Any] | None = None,
        counts: bool = False,
    ) -> Iterator[Any]:
        """Yield the grey float32 frames in order, decoding ahead in background threads.

        Frames of a folder are decoded by `workers` threads at once (OpenCV releases the GIL
        while it decodes, so they run on separate cores), at most ``max(prefetch, workers)``
        frames ahead of the caller; a video is decoded by one thread, in order. At most
        ``max(prefetch, workers) + 2`` frames are in memory at any time. The frames come in the
        selection's order whatever the order their decoding ends in; an error while reading
        frame ``k`` is raised in the caller's thread, naming the frame, after frames
        ``0 .. k-1`` were yielded, exactly as without threads. Closing the iterator early
        cancels what is queued and waits for the frames being decoded (no thread outlives it).

        Parameters
        ----------
        prefetch : int
            Frames decoded ahead of the caller (0: no thread; decode in the caller's thread).
        workers : int, optional
            Decoding threads for a frame folder (default: the usable cores, at most 4).
        transform : callable, optional
            Applied to each grey frame in the thread that decoded it, and its result yielded
            instead of the frame (work that releases the GIL then runs on every core too; it
            must be thread-safe). Its errors surface like a decoding error of that frame.
        counts : bool
            Grey frames in the type they were decoded in (8- or 16-bit counts; frame 0 as
            float32) instead of float32: for a consumer that converts them anyway, such as the
            prefilter of :func:`~shearzone.piv.polar.ring_spectra`, the copy is saved.
        """
        if prefetch <= 0:
            for frame in self._iter_plain(counts):
                yield frame if transform is None else transform(frame)
            return
        if self._video:
            yield from self._iter_video_threaded(prefetch, transform, counts)
            return
        n_workers = default_workers() if workers is None else int(workers)
        if n_workers < 1:
            raise InputError(f"frame-reading workers must be >= 1, got {workers!r}")
        window = max(prefetch, n_workers)
        n = len(self)
        pool = ThreadPoolExecutor(n_workers, thread_name_prefix="shearzone-frame-reader")
        pending: deque[Future[np.ndarray]] = deque()
        try:
            ahead = 0
            for _ in range(min(n, window)):
                pending.append(pool.submit(self._load, ahead, transform, counts))
                ahead += 1
            while pending:
                frame = pending.popleft().result()  # frame k's error surfaces here, in order
                if ahead < n:
                    pending.append(pool.submit(self._load, ahead, transform, counts))
                    ahead += 1
                yield frame
        finally:
            for fut in pending:
                fut.cancel()
            pool.shutdown(wait=True, cancel_futures=True)

    def _iter_video_threaded(
        self,
        prefetch: int,
        transform: Callable[[np.ndarray], Any] | None = None,
        counts: bool = False,
    ) -> Iterator[Any]:
        q: queue.Queue[object] = queue.Queue(maxsize=prefetch)
        stop = threading.Event()
        done = object()

        def work() -> None:
            try:
                for frame in self._iter_video(counts):
                    if transform is not None:
                        frame = transform(frame)
                    while not stop.is_set():
                        try:
                            q.put(frame, timeout=0.1)
                            break
                        except queue.Full:
                            continue
                    if stop.is_set():
                        return
                q.put(done)
            except BaseException as exc:  # handed over to the consumer
                q.put(exc)

        thread = threading.Thread(target=work, daemon=True, name="shearzone-frame-reader")
        thread.start()
        try:
            while True:
                item = q.get()
                if item is done:
                    break
                if isinstance(item, BaseException):
                    raise item
                yield item  # type: ignore[misc]
        finally:
            stop.set()
            thread.join(timeout=5)


def _select_in_time(
    files: list[Path], start: int, stop: int | None, step: int
) -> tuple[list[Path], np.ndarray, str]:
    """The frames of ``files[start:stop]`` taken every `step` in time, their times, and a note.

    Without frame numbers in the names this is ``files[start:stop:step]``, consecutive. With
    them (:func:`frame_numbers`) a frame's time is its number's offset from the first selected
    one, over the numbers' common step (:func:`_select_numbers`).
    """
    nums = frame_numbers([p.name for p in files])
    if nums is None:
        kept = files[start:stop][::step]
        return kept, np.arange(len(kept), dtype=np.int64), ""
    idx, times, note = _select_numbers(
        nums, start, stop, step, what="the numbers in the frame names"
    )
    return [files[i] for i in idx], times, note


def _select_numbers(
    nums: np.ndarray, start: int, stop: int | None, step: int, *, what: str
) -> tuple[np.ndarray, np.ndarray, str]:
    """Frames ``start:stop`` of a sequence whose frames carry increasing numbers of time, taken
    every `step` in time: their indices, their times and a note.

    A frame's time is its number's offset from the first selected one, over the numbers' common
    step; a frame whose offset is not a multiple of `step` is left out. Numbers that skip more
    frames than there are are not frame numbers (timestamps, say): the frames are then taken as
    consecutive (``[start:stop:step]``), and the note says so, naming the numbers as `what`.
    """
    sel = np.arange(len(nums))[start:stop]
    if len(sel) > 1:
        unit = int(np.gcd.reduce(np.diff(nums)))
        off = (nums[sel] - nums[sel][0]) // unit
        span = int(off[-1]) + 1
        if span <= 2 * len(off):
            keep = np.flatnonzero(off % step == 0)
            return sel[keep], (off[keep] // step).astype(np.int64), ""
        note = (
            f"{what} skip more frames than there are ({len(off)} frames numbered over "
            f"{span} steps of {unit}): not taken as frame numbers, the frames are taken as "
            "consecutive, in order"
        )
    else:
        note = ""
    kept = sel[::step]
    return kept, np.arange(len(kept), dtype=np.int64), note


def frames_at(frames: Any, indices: Iterable[int]) -> list[np.ndarray]:
    """Grey float32 frames `indices` of a :class:`FrameSequence` (decoded in parallel threads,
    :meth:`FrameSequence.read_frames`) or of any indexable sequence of frames."""
    if isinstance(frames, FrameSequence):
        return frames.read_frames(indices)
    return [np.asarray(frames[int(i)], dtype=np.float32) for i in indices]


def default_workers() -> int:
    """Threads that decode a frame folder: the cores this process may use, at most 4."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not on every platform
        cores = os.cpu_count() or 1
    return max(1, min(4, cores))

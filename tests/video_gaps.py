"""Give an MP4 video's frames the times of a camera that lost some: the container's frame times.

A camera (or its recording program) that loses a frame writes the next one at its own time, so
the video's container records a longer interval there: in MP4, the sample durations of the
time-to-sample table (``stts``). OpenCV's writer gives every frame the same duration. This
rewrites that table so that the frames listed in `lost` are missing in time (the frame before
each run of them lasts as long as it and the run), as such a camera's file has it, without
re-encoding: the images are exactly the ones written. :func:`set_durations` sets any frame's
duration (a camera whose frame rate changed).

Only what OpenCV's MP4 writer (FFmpeg's muxer) produces is handled: one video track, the
``moov`` box after the media data (so no chunk offset moves when it grows), 32-bit box sizes.
"""

from __future__ import annotations

import itertools
import struct
from collections.abc import Iterable, Sequence
from pathlib import Path

_CONTAINERS = {b"moov", b"trak", b"edts", b"mdia", b"minf", b"stbl"}
#: Boxes holding a duration (version 0): the field's offset from the box's start.
_DURATIONS = {b"mvhd": 24, b"tkhd": 28, b"mdhd": 24}


def _boxes(data: bytes, start: int, end: int) -> list[tuple[bytes, int, int]]:
    """(type, offset, size) of each box in data[start:end]."""
    out = []
    pos = start
    while pos + 8 <= end:
        size, kind = struct.unpack(">I4s", data[pos : pos + 8])
        if size < 8 or pos + size > end:
            raise ValueError(f"unsupported MP4 box {kind!r} at {pos} (size {size})")
        out.append((kind, pos, size))
        pos += size
    return out


def _rebuild(data: bytes, start: int, end: int, new_stts: bytes) -> bytes:
    """data[start:end] with the ``stts`` box inside it replaced (sizes of its parents fixed)."""
    out = b""
    for kind, pos, size in _boxes(data, start, end):
        if kind == b"stts":
            out += new_stts
        elif kind in _CONTAINERS:
            inner = _rebuild(data, pos + 8, pos + size, new_stts)
            out += struct.pack(">I4s", len(inner) + 8, kind) + inner
        else:
            out += data[pos : pos + size]
    return out


def _all(data: bytes, start: int, end: int, kind: bytes) -> list[tuple[int, int]]:
    """(offset, size) of every box of type `kind` in data[start:end], containers searched."""
    out = []
    for k, pos, size in _boxes(data, start, end):
        if k == kind:
            out.append((pos, size))
        elif k in _CONTAINERS:
            out += _all(data, pos + 8, pos + size, kind)
    return out


def _find(data: bytes, kind: bytes) -> tuple[int, int] | None:
    """(offset, size) of the first box of type `kind` in `data`, or None."""
    found = _all(data, 0, len(data), kind)
    return found[0] if found else None


def set_durations(path: str | Path, periods: Sequence[float]) -> Path:
    """Rewrite the MP4 at `path` (in place) so that frame k lasts ``periods[k]`` frame periods.

    Parameters
    ----------
    path : path-like
        An MP4 written by OpenCV's ``cv2.VideoWriter`` (fourcc ``mp4v``), every frame one
        period long.
    periods : sequence of float
        Each frame's duration in frame periods (rounded to the file's time scale): 2 after a
        frame the camera lost, 1.5 where its rate changed.

    Returns
    -------
    pathlib.Path
    """
    path = Path(path)
    data = path.read_bytes()
    moov = _find(data, b"moov")
    stts = _find(data, b"stts")
    if moov is None or stts is None:
        raise ValueError(f"{path}: no moov/stts box")
    if moov[0] + moov[1] != len(data):
        raise ValueError(f"{path}: the moov box is not last (its growth would move the media)")
    version_flags, n_entries = struct.unpack(">II", data[stts[0] + 8 : stts[0] + 16])
    count, delta = struct.unpack(">II", data[stts[0] + 16 : stts[0] + 24])
    if n_entries != 1 or count != len(periods):
        raise ValueError(f"{path}: expected one stts entry for {len(periods)} frames")
    durations = [round(f * delta) for f in periods]
    if min(durations) < 1:
        raise ValueError("every frame must last a positive time")
    # the durations of the movie, the track and its edit grow with the frames' (else FFmpeg
    # stops showing frames at the old duration)
    grow = sum(durations) / (count * delta)
    data = bytearray(data)
    for kind, field in _DURATIONS.items():
        for pos, _ in _all(data, moov[0] + 8, moov[0] + moov[1], kind):
            if data[pos + 8] != 0:
                raise ValueError(f"{path}: {kind!r} of version 1 not handled")
            (old,) = struct.unpack(">I", data[pos + field : pos + field + 4])
            struct.pack_into(">I", data, pos + field, round(old * grow))
    for pos, _ in _all(data, moov[0] + 8, moov[0] + moov[1], b"elst"):
        if data[pos + 8] != 0:
            raise ValueError(f"{path}: elst of version 1 not handled")
        (n_edits,) = struct.unpack(">I", data[pos + 12 : pos + 16])
        for e in range(n_edits):
            at = pos + 16 + 12 * e
            (old,) = struct.unpack(">I", data[at : at + 4])
            struct.pack_into(">I", data, at, round(old * grow))
    entries: list[list[int]] = []
    for d in durations:
        if entries and entries[-1][1] == d:
            entries[-1][0] += 1
        else:
            entries.append([1, d])
    body = struct.pack(">II", version_flags, len(entries)) + b"".join(
        struct.pack(">II", c, d) for c, d in entries
    )
    new_stts = struct.pack(">I4s", len(body) + 8, b"stts") + body
    new_moov = _rebuild(bytes(data), moov[0], moov[0] + moov[1], new_stts)
    path.write_bytes(bytes(data[: moov[0]]) + new_moov)
    return path


def lose_frames(path: str | Path, n_frames: int, lost: Iterable[int]) -> Path:
    """Rewrite the MP4 at `path` (in place) as if camera frames `lost` were never recorded.

    Parameters
    ----------
    path : path-like
        An MP4 written by OpenCV's ``cv2.VideoWriter`` (fourcc ``mp4v``) from the frames that
        were kept, in order.
    n_frames : int
        Frames the camera took: the kept ones plus `lost`.
    lost : iterable of int
        Camera frames (0-based; neither the first nor the last) that are not in the video.

    Returns
    -------
    pathlib.Path
    """
    lost = sorted(set(int(i) for i in lost))
    if lost and (lost[0] <= 0 or lost[-1] >= n_frames - 1):
        raise ValueError("the first and the last frame cannot be lost")
    kept = [i for i in range(n_frames) if i not in lost]
    # each kept frame lasts until the next kept one (the last one frame period)
    return set_durations(path, [b - a for a, b in itertools.pairwise(kept)] + [1])

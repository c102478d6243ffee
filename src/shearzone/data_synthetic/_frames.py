"""Frames of a synthetic video: the grains of each frame splatted, lit, noised and quantised."""

from __future__ import annotations

import itertools
import os
from collections.abc import Iterator, Sequence

import numpy as np

from shearzone.errors import InputError

from ._motion import CAMERA_STREAM, GrainPositions, frame_rng, trajectories
from ._params import Camera, Look, Scene
from ._profiles import ErfProfile, TabulatedProfile, as_profile
from ._render import Engine, finish, splat
from ._state import SceneState, scene_state
from ._static import GAP_LEVEL

CONTRAST_PIVOT = 0.25  # grey level kept fixed by Look.contrast


def render_frame(state: SceneState, grains: GrainPositions, rng: np.random.Generator) -> np.ndarray:
    """One frame (H, W), uint8 or uint16, of the grains at `grains`.

    `rng` draws the frame's flicker gain, then its sensor noise.
    """
    look = state.look
    geo = state.geometry
    cx, cy = geo.center_px
    rpx = grains.r_mm / geo.mm_per_px
    x = cx + rpx * np.cos(grains.phi)
    y = cy - geo.sense * rpx * np.sin(grains.phi)
    cover, body, spec = splat(
        x,
        y,
        state.radius_px,
        grains.albedo,
        shape=geo.shape,
        sigma=look.blur_px,
        sharp=look.sharp,
        engine=state.engine,
    )
    gain = 1.0 + look.flicker * rng.standard_normal() if look.flicker > 0 else 1.0
    noisy = look.read_noise > 0 or look.shot_noise > 0
    noise = rng.standard_normal(geo.shape, dtype=np.float32) if noisy else None
    return finish(
        cover,
        body,
        spec,
        background=state.static.background,
        under=(state.static.gap_share, GAP_LEVEL),
        lamp=state.static.lamp,
        glare=state.static.glare,
        gain=gain,
        contrast=look.contrast,
        pivot=CONTRAST_PIVOT,
        read_noise=look.read_noise,
        shot_noise=look.shot_noise,
        noise=noise,
        bit_depth=state.camera.bit_depth,
        engine=state.engine,
    )


def render_frames(
    profile: ErfProfile | TabulatedProfile | str | os.PathLike[str] | None = None,
    *,
    n_frames: int | None = None,
    frame_indices: Sequence[int] | None = None,
    scene: Scene | None = None,
    camera: Camera | None = None,
    look: Look | None = None,
    seed: int = 0,
    engine: Engine = "auto",
) -> Iterator[np.ndarray]:
    """Render the frames of a synthetic experiment one by one.

    Parameters
    ----------
    profile : ErfProfile, TabulatedProfile or path-like, optional
        omega(r)/Omega; a path is read with :meth:`TabulatedProfile.from_file` (a ``model.nc``
        or a text table); default :class:`ErfProfile` ().
    n_frames : int, optional
        Render frames 0 .. n_frames - 1; frame n is at time ``n / camera.fps`` (s).
    frame_indices : sequence of int, optional
        Instead of `n_frames`: render only these frame numbers (increasing, >= 0), e.g. a pair
        hundreds of frames apart. Frame n is the same whichever others are rendered.
    scene, camera, look : optional
        Parameter sets (defaults: the paper's cell at 1000 x 1000 px).
    seed : int
        The only source of randomness (packing, texture, flicker, noise, rearrangements); each
        frame's flicker, noise and rearrangements depend on (seed, frame number) only.
    engine : {"auto", "numba", "numpy"}
        Rendering engine; both give the same images.

    Yields
    ------
    numpy.ndarray
        Grey frames of shape (H, W), uint8 or uint16 as ``camera.bit_depth``; row 0 is the top.
    """
    indices = _frame_indices(n_frames, frame_indices)
    state = scene_state(
        as_profile(profile),
        scene or Scene(),
        camera or Camera(),
        look or Look(),
        seed,
        engine,
    )
    return _frames(state, indices)


def _frame_indices(n_frames: object, frame_indices: Sequence[int] | None) -> list[int]:
    if (n_frames is None) == (frame_indices is None):
        raise InputError("give exactly one of n_frames (--frames) and frame_indices")
    if frame_indices is None:
        if isinstance(n_frames, bool) or not isinstance(n_frames, int | np.integer) or n_frames < 1:
            raise InputError(f"n_frames (--frames) must be a positive integer, got {n_frames!r}")
        return list(range(int(n_frames)))
    idx = list(frame_indices)
    if not idx or not all(
        isinstance(i, int | np.integer) and not isinstance(i, bool) and i >= 0 for i in idx
    ):
        raise InputError(f"frame_indices must be non-negative integers, got {idx!r}")
    if any(b <= a for a, b in itertools.pairwise(idx)):
        raise InputError(f"frame_indices must be strictly increasing, got {idx!r}")
    return [int(i) for i in idx]


def _frames(state: SceneState, indices: list[int]) -> Iterator[np.ndarray]:
    wanted = set(indices)
    for n, grains in enumerate(trajectories(state, max(indices) + 1)):
        if n in wanted:
            yield render_frame(state, grains, frame_rng(state.seed, CAMERA_STREAM, n))

"""Frozen parameter sets of a synthetic experiment: the cell (Scene), the camera, the look."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from shearzone.errors import InputError


def _flag(name: str) -> str:
    return f"{name} (--{name.replace('_', '-')})"


def _number(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError(f"{_flag(name)} must be a finite number, got {value!r}")
    return float(value)


def _positive(obj: object, *names: str) -> None:
    for name in names:
        v = _number(name, getattr(obj, name))
        if v <= 0:
            raise InputError(f"{_flag(name)} must be > 0, got {v}")


def _nonnegative(obj: object, *names: str) -> None:
    for name in names:
        v = _number(name, getattr(obj, name))
        if v < 0:
            raise InputError(f"{_flag(name)} must be >= 0, got {v}")


def _fraction(obj: object, *names: str, closed: bool = True) -> None:
    for name in names:
        v = _number(name, getattr(obj, name))
        if not (0 <= v <= 1 if closed else 0 <= v < 1):
            raise InputError(f"{_flag(name)} must be in [0, 1{']' if closed else ')'}, got {v}")


@dataclass(frozen=True)
class Scene:
    """The physical scene: cell, grains, drive (defaults are the paper's).

    Attributes
    ----------
    cell_radius_mm : float
        R, the inner edge of the stationary wall (mm): where the grains end.
    split_radius_mm : float
        R_c, edge of the rotating bottom disk (mm); recorded, it does not change the picture.
    fill_height_mm : float
        H, filling height (mm); recorded only. Must be smaller than R.
    pressure_ratio : float
        P/P0 (1); recorded only (see ``Look.glare`` for the top plate's look).
    grain_diameter_mm : float
        Mean grain diameter d (mm).
    polydispersity : float
        Diameters are uniform in ``d * (1 +- polydispersity)`` (1), in [0, 0.5).
    packing_fraction : float
        Summed disc area over the cell area (1), in (0, 0.95]; above about 0.8 small overlaps
        remain (seen from above, beads of a rough surface do overlap a little).
    omega_drive : float
        Omega, rate of the bottom disk (rad/s), > 0; the sense on screen is
        ``Camera.rotation_sense``.
    wall_width_mm : float
        Width of the bright stationary rim seen beyond R (mm).
    rearrangement : float
        Probability of a grain being re-placed per unit local shear strain |r d omega/dr| dt (1);
        0 turns rearrangements off.
    """

    cell_radius_mm: float = 100.0
    split_radius_mm: float = 75.0
    fill_height_mm: float = 20.25
    pressure_ratio: float = 0.0
    grain_diameter_mm: float = 2.0
    polydispersity: float = 0.15
    packing_fraction: float = 0.80
    omega_drive: float = 0.13
    wall_width_mm: float = 6.0
    rearrangement: float = 0.0

    def __post_init__(self) -> None:
        _positive(
            self,
            "cell_radius_mm",
            "split_radius_mm",
            "fill_height_mm",
            "grain_diameter_mm",
            "packing_fraction",
            "omega_drive",
            "wall_width_mm",
        )
        _nonnegative(self, "pressure_ratio", "rearrangement")
        if self.split_radius_mm >= self.cell_radius_mm:
            raise InputError(
                f"{_flag('split_radius_mm')} ({self.split_radius_mm}) must be smaller than "
                f"{_flag('cell_radius_mm')} ({self.cell_radius_mm})"
            )
        if self.fill_height_mm >= self.cell_radius_mm:
            raise InputError(
                f"{_flag('fill_height_mm')} ({self.fill_height_mm}) must be smaller than "
                f"{_flag('cell_radius_mm')} ({self.cell_radius_mm})"
            )
        if not 0 <= self.polydispersity < 0.5:
            raise InputError(
                f"{_flag('polydispersity')} must be in [0, 0.5), got {self.polydispersity}"
            )
        if self.packing_fraction > 0.95:
            raise InputError(
                f"{_flag('packing_fraction')} must be <= 0.95, got {self.packing_fraction}"
            )
        if self.grain_diameter_mm * 4 > self.cell_radius_mm:
            raise InputError(
                f"{_flag('grain_diameter_mm')} ({self.grain_diameter_mm}) is too large for "
                f"{_flag('cell_radius_mm')} ({self.cell_radius_mm})"
            )


@dataclass(frozen=True)
class Camera:
    """Geometry, timing and sensor of the camera above the cell.

    Attributes
    ----------
    size_px : (int, int)
        Frame width and height (px).
    mm_per_px : float or None
        Scale (mm/px); None: the cell and a wall ring of 10 % of R just fit the smaller side.
    center_px : (float, float) or None
        Axis position (x = column, y = row) in pixel-centre coordinates, (0, 0) being the centre of
        the first pixel (px); None: the frame centre ``((W-1)/2, (H-1)/2)``.
    fps : float
        Frames per second (1/s).
    bit_depth : {8, 16}
        Bits per sample of the written frames.
    rotation_sense : {"ccw", "cw"}
        Sense in which the surface turns on screen, frames displayed with the first row on top.
    """

    size_px: tuple[int, int] = (1000, 1000)
    mm_per_px: float | None = None
    center_px: tuple[float, float] | None = None
    fps: float = 30.0
    bit_depth: Literal[8, 16] = 8
    rotation_sense: Literal["ccw", "cw"] = "ccw"

    def __post_init__(self) -> None:
        size = tuple(self.size_px)
        if len(size) != 2 or not all(
            isinstance(v, int | np.integer) and not isinstance(v, bool) and v > 0 for v in size
        ):
            raise InputError(f"size_px (--size) must be two positive integers W H, got {size!r}")
        if min(size) < 16 or max(size) > 20000:
            raise InputError(f"size_px (--size) must be between 16 and 20000 px, got {size!r}")
        object.__setattr__(self, "size_px", (int(size[0]), int(size[1])))
        if self.mm_per_px is not None:
            _positive(self, "mm_per_px")
        if self.center_px is not None:
            c = tuple(self.center_px)
            if len(c) != 2:
                raise InputError(f"center_px (--center-px) must be two numbers X Y, got {c!r}")
            for v in c:
                _number("center_px", v)
            object.__setattr__(self, "center_px", (float(c[0]), float(c[1])))
        _positive(self, "fps")
        if self.bit_depth not in (8, 16):
            raise InputError(f"bit_depth (--bit-depth) must be 8 or 16, got {self.bit_depth!r}")
        if self.rotation_sense not in ("ccw", "cw"):
            raise InputError(
                f"rotation_sense (--rotation-sense) must be 'ccw' or 'cw', got "
                f"{self.rotation_sense!r}"
            )

    def scale(self, scene: Scene) -> float:
        """The scale in mm/px (explicit, or the automatic fit of R plus a 10 % wall ring)."""
        if self.mm_per_px is not None:
            return float(self.mm_per_px)
        return round(1.1 * scene.cell_radius_mm / (min(self.size_px) / 2.0), 12)

    def center(self) -> tuple[float, float]:
        """The axis (x, y) in pixel-centre coordinates (px)."""
        if self.center_px is not None:
            return self.center_px
        w, h = self.size_px
        return ((w - 1) / 2.0, (h - 1) / 2.0)


@dataclass(frozen=True)
class Look:
    """How the grains look and which camera nuisances are added.

    Intensities are fractions of the sensor's full scale before quantisation.

    Attributes
    ----------
    blur_px : float
        Standard deviation of the Gaussian optical blur (px), >= 0.3 unless `sharp`.
        Below about 0.6 px sampled grain edges start to alias: the worst centroid error of a
        4.5 px bead shifted by tenths of a pixel is 1e-5 px at 0.8 px blur, 1e-4 px at 0.6,
        9e-4 px at 0.5, 5e-3 px at 0.4 and 2e-2 px at 0.3 (0.08 px for `sharp`).
    sharp : bool
        Render hard-edged grains point-sampled at pixel centres (no blur, aliased): the
        peak-locking test case.
    contrast : float
        Factor on the deviations from the mean grey (1); < 1 gives low-contrast footage.
    illumination_gradient : float
        Relative change of the lamp's brightness from the frame centre to its edge (1).
    vignetting : float
        Relative darkening at the frame corners (1), in [0, 1).
    flicker : float
        Standard deviation of the frame-to-frame relative brightness change (1).
    read_noise : float
        Standard deviation of the additive Gaussian sensor noise (fraction of full scale).
    shot_noise : float
        Signal-dependent noise: variance ``shot_noise * I`` added to ``read_noise**2`` (1).
    glare : float
        Peak brightness of a stationary top-plate reflection (fraction of full scale); 0: none.
    """

    blur_px: float = 0.8
    sharp: bool = False
    contrast: float = 1.0
    illumination_gradient: float = 0.15
    vignetting: float = 0.2
    flicker: float = 0.01
    read_noise: float = 0.008
    shot_noise: float = 0.0002
    glare: float = 0.0

    def __post_init__(self) -> None:
        _nonnegative(self, "blur_px", "illumination_gradient", "flicker", "read_noise")
        _nonnegative(self, "shot_noise", "glare")
        _positive(self, "contrast")
        _fraction(self, "vignetting", closed=False)
        if not self.sharp and self.blur_px < 0.3:
            raise InputError(
                f"{_flag('blur_px')} must be >= 0.3 px (or use --sharp), got {self.blur_px}"
            )
        if self.illumination_gradient >= 1:
            raise InputError(
                f"{_flag('illumination_gradient')} must be < 1, got {self.illumination_gradient}"
            )
        if self.flicker >= 0.5:
            raise InputError(f"{_flag('flicker')} must be < 0.5, got {self.flicker}")

    @classmethod
    def clean(cls, **changes: object) -> Look:
        """A look without any nuisance (no gradient, vignetting, flicker, noise, glare)."""
        base = cls(
            illumination_gradient=0.0,
            vignetting=0.0,
            flicker=0.0,
            read_noise=0.0,
            shot_noise=0.0,
            glare=0.0,
        )
        return dataclasses.replace(base, **changes)  # type: ignore[arg-type]

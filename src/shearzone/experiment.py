"""The ``experiment.toml`` beside a camera frame folder (docs/file-contract.md).

A flat TOML table. Unknown keys are an error, so a typo cannot pass silently. Command-line options
of the same name override the file (:func:`merge_overrides`). Both the synthetic generator (which
writes it) and the PIV stage (which reads it) use this module; neither knows of the other.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import os
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from shearzone._files import write_text_atomic
from shearzone.errors import InputError

FILENAME = "experiment.toml"


@dataclass(frozen=True)
class Experiment:
    """What is known about one filmed experiment.

    Attributes
    ----------
    fps : float or None
        Frames per second (1/s). Required by PIV.
    omega_drive : float or None
        Omega, the driving rate of the bottom disk (rad/s). Required by PIV.
    cell_radius_mm : float
        R, the inner edge of the cell wall seen from above (mm).
    split_radius_mm : float
        R_c, the edge of the rotating bottom disk (mm).
    fill_height_mm : float or None
        H, the filling height (mm).
    pressure_ratio : float
        P/P0, applied top pressure over rho*g*H (1); 0 is a free surface.
    grain_diameter_mm : float
        Mean grain diameter (mm).
    center_px : tuple of float or None
        Axis position (x = column, y = row) in pixel-centre coordinates (px); detected when None.
    mm_per_px : float or None
        Image scale (mm/px); detected from the wall when None.
    """

    fps: float | None = None
    omega_drive: float | None = None
    cell_radius_mm: float = 100.0
    split_radius_mm: float = 75.0
    fill_height_mm: float | None = None
    pressure_ratio: float = 0.0
    grain_diameter_mm: float = 2.0
    center_px: tuple[float, float] | None = None
    mm_per_px: float | None = None

    def __post_init__(self) -> None:
        # a 0-d array (a NumPy array, or an xarray variable read from truth.nc) is its number,
        # and an array of two numbers is an axis: unwrapped before they are checked
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name == "center_px":
                object.__setattr__(self, f.name, _as_pair(value))
            else:
                object.__setattr__(self, f.name, _as_scalar(value))

        def positive(name: str, value: float | None, *, optional: bool) -> None:
            if value is None:
                if not optional:
                    raise InputError(f"{name} is required")
                return
            if not (_is_number(value) and math.isfinite(value) and value > 0):
                raise InputError(f"{name} must be a positive number, got {value!r}")

        positive("fps", self.fps, optional=True)
        positive("cell_radius_mm", self.cell_radius_mm, optional=False)
        positive("split_radius_mm", self.split_radius_mm, optional=False)
        positive("fill_height_mm", self.fill_height_mm, optional=True)
        positive("grain_diameter_mm", self.grain_diameter_mm, optional=False)
        positive("mm_per_px", self.mm_per_px, optional=True)
        if self.omega_drive is not None and not (
            _is_number(self.omega_drive)
            and math.isfinite(self.omega_drive)
            and self.omega_drive != 0
        ):
            raise InputError(f"omega_drive must be a non-zero number, got {self.omega_drive!r}")
        if not (
            _is_number(self.pressure_ratio)
            and math.isfinite(self.pressure_ratio)
            and self.pressure_ratio >= 0
        ):
            raise InputError(f"pressure_ratio must be >= 0, got {self.pressure_ratio!r}")
        if self.split_radius_mm >= self.cell_radius_mm:
            raise InputError(
                f"split_radius_mm ({self.split_radius_mm}) must be smaller than "
                f"cell_radius_mm ({self.cell_radius_mm})"
            )
        if self.fill_height_mm is not None and self.fill_height_mm >= self.cell_radius_mm:
            raise InputError(
                f"fill_height_mm ({self.fill_height_mm}) must be smaller than cell_radius_mm "
                f"({self.cell_radius_mm}): the model and its comparison hold for H < R"
            )
        if self.center_px is not None:
            c = tuple(self.center_px) if isinstance(self.center_px, list | tuple) else ()
            if len(c) != 2 or not all(_is_number(v) and math.isfinite(v) for v in c):
                raise InputError(f"center_px must be two numbers [x, y], got {self.center_px!r}")
            object.__setattr__(self, "center_px", (float(c[0]), float(c[1])))
        # stored as Python floats, whatever number type was given (a NumPy float32, say)
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name != "center_px" and value is not None:
                object.__setattr__(self, f.name, float(value))


def _is_number(value: object) -> bool:
    """A real number (int, float or a NumPy scalar such as float32), not a bool (TOML ``true``
    is no frame rate)."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)


def _numeric_array(value: object) -> np.ndarray | None:
    """`value` as a NumPy array when it is an array of real numbers (not bools), else None."""
    if not hasattr(value, "__array__") or isinstance(value, str | bytes):
        return None
    arr = np.asarray(value)
    return arr if arr.dtype.kind in "iuf" else None


def _as_scalar(value: object) -> object:
    """A 0-d numeric array as its Python number; anything else unchanged (checked later)."""
    if _is_number(value):
        return value
    arr = _numeric_array(value)
    return arr.item() if arr is not None and arr.ndim == 0 else value


def _as_pair(value: object) -> object:
    """An array of two real numbers as a tuple of floats, a list or tuple with its 0-d arrays
    unwrapped; anything else unchanged."""
    if isinstance(value, list | tuple):
        return tuple(_as_scalar(v) for v in value)
    arr = _numeric_array(value)
    if arr is not None and arr.shape == (2,):
        return (float(arr[0]), float(arr[1]))
    return value


_FIELDS = {f.name for f in dataclasses.fields(Experiment)}


def read_experiment(path: str | os.PathLike[str]) -> Experiment:
    """Read an ``experiment.toml`` file.

    Parameters
    ----------
    path : path-like
        The TOML file, or a frame folder that holds one. A folder without one gives the defaults.

    Returns
    -------
    Experiment

    Raises
    ------
    InputError
        The file is not valid TOML, has an unknown key, or a value of the wrong kind.
    """
    path = Path(path)
    if path.is_dir():
        path = path / FILENAME
        if not path.exists():
            return Experiment()
    try:
        with open(path, "rb") as fh:
            table = tomllib.load(fh)
    except OSError as exc:
        raise InputError(f"{path}: cannot read ({exc.strerror})") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError(
            f"{path}: not valid TOML ({(str(exc).splitlines() or [type(exc).__name__])[0]})"
        ) from None
    unknown = sorted(set(table) - _FIELDS)
    if unknown:
        raise InputError(
            f"{path}: unknown key(s) {', '.join(unknown)}; allowed: {', '.join(sorted(_FIELDS))}"
        )
    try:
        return Experiment(**table)
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from None
    except TypeError as exc:
        raise InputError(f"{path}: {exc}") from None


def merge_overrides(exp: Experiment, **overrides: Any) -> Experiment:
    """Return `exp` with every override that is not None applied (command line beats file)."""
    given = {k: v for k, v in overrides.items() if v is not None}
    unknown = sorted(set(given) - _FIELDS)
    if unknown:
        raise InputError(f"unknown experiment field(s): {', '.join(unknown)}")
    return dataclasses.replace(exp, **given)


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return repr(float(value))
    if isinstance(value, tuple | list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {value!r} to TOML")


def write_experiment(exp: Experiment, path: str | os.PathLike[str]) -> Path:
    """Write `exp` as a flat TOML table (atomically); fields that are None are left out."""
    path = Path(path)
    if path.is_dir():
        path = path / FILENAME
    lines = ["# shearzone experiment description (see docs/file-contract.md)"]
    for f in dataclasses.fields(exp):
        value = getattr(exp, f.name)
        if value is not None:
            lines.append(f"{f.name} = {_toml_value(value)}")
    return write_text_atomic("\n".join(lines) + "\n", path)

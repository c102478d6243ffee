"""Checking datasets against the contract; opening files through it (:mod:`shearzone.contract`)."""

from __future__ import annotations

import math
import os
import warnings
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import xarray as xr

from shearzone.errors import InputError

from ._tables import (
    CONTRACTS,
    GEOMETRY_TOL_MM,
    OMEGA0_RADIUS_MM,
    Attribute,
    Variable,
)


class ContractError(InputError):
    """A netCDF file does not follow the file contract (names the file and the part)."""


# Other spellings of a unit that mean the same thing.
_UNIT_ALIASES = {
    "rad s-1": {"rad s-1", "rad/s", "rad s^-1", "rad.s-1"},
    "s-1": {"s-1", "1/s", "Hz", "s^-1"},
    "1": {"1", "dimensionless"},
    "mm": {"mm", "millimetre", "millimeter"},
    "mm-1": {"mm-1", "1/mm", "mm^-1"},
    "mm px-1": {"mm px-1", "mm/px"},
}


def _units_ok(found: object, expected: str) -> bool:
    return str(found).strip() in _UNIT_ALIASES.get(expected, {expected})


def _number(value: object) -> float | None:
    if isinstance(value, bool | str | bytes):
        return None
    arr = np.asarray(value)
    if arr.size != 1 or arr.dtype.kind not in "iuf":
        return None
    return float(arr.reshape(()))


def _check_attribute(ds: xr.Dataset, a: Attribute, where: str) -> None:
    if a.name not in ds.attrs:
        if a.required:
            raise ContractError(f"{where}: has no global attribute {a.name} ({a.meaning})")
        return
    value = ds.attrs[a.name]
    if a.rule == "text":
        if not isinstance(value, str):
            raise ContractError(f"{where}: attribute {a.name} must be text, got {value!r}")
        return
    v = _number(value)
    if v is None:
        raise ContractError(f"{where}: attribute {a.name} must be a number, got {value!r}")
    if a.rule in ("positive_or_nan", "nonneg_or_nan") and math.isnan(v):
        return
    if not math.isfinite(v):
        raise ContractError(f"{where}: attribute {a.name} must be finite, got {v}")
    bad = {
        "positive": v <= 0,
        "positive_or_nan": v <= 0,
        "nonneg": v < 0,
        "nonneg_or_nan": v < 0,
        "nonzero": v == 0,
    }.get(a.rule, False)
    if bad:
        need = {
            "positive": "> 0",
            "positive_or_nan": "> 0",
            "nonneg": ">= 0",
            "nonneg_or_nan": ">= 0",
            "nonzero": "non-zero",
        }
        raise ContractError(f"{where}: attribute {a.name} must be {need[a.rule]}, got {v:g}")


def _check_variable(ds: xr.Dataset, v: Variable, where: str) -> None:
    if v.name not in ds.variables:
        if v.required:
            raise ContractError(f"{where}: has no variable {v.name} ({v.long_name})")
        return
    var = ds.variables[v.name]
    dims = tuple(var.dims)
    if v.dims and v.dims[0] == "...":
        tail = v.dims[1:]
        ok = dims[len(dims) - len(tail) :] == tail if tail else True
    else:
        ok = dims == v.dims
    if not ok:
        shown = "(" + ", ".join(v.dims) + ")"
        raise ContractError(f"{where}: variable {v.name} has dimensions {dims}, expected {shown}")
    if var.dtype.kind not in "iuf":
        raise ContractError(f"{where}: variable {v.name} is not numeric (dtype {var.dtype})")
    if "units" not in var.attrs:
        raise ContractError(f"{where}: variable {v.name} has no units (expected {v.units!r})")
    if not _units_ok(var.attrs["units"], v.units):
        raise ContractError(
            f"{where}: variable {v.name} is in {var.attrs['units']!r}, expected {v.units!r}"
        )
    if "long_name" not in var.attrs:
        raise ContractError(f"{where}: variable {v.name} has no long_name")
    if not v.check:
        return
    x = np.asarray(var.values, dtype=float)
    if v.check == "increasing":
        if x.size == 0:
            raise ContractError(f"{where}: coordinate {v.name} is empty")
        if not (np.all(np.isfinite(x)) and np.all(x >= 0) and np.all(np.diff(x) > 0)):
            raise ContractError(
                f"{where}: coordinate {v.name} must be finite, >= 0 and strictly increasing"
            )
    elif v.check == "flag":
        if not np.all(np.isin(x, (0.0, 1.0))):
            raise ContractError(f"{where}: variable {v.name} must hold only 0 and 1")
    elif v.check == "nonneg":
        if np.any(x < 0):
            raise ContractError(f"{where}: variable {v.name} has negative values (an error >= 0)")


def check_dataset(ds: xr.Dataset, kind: str, *, source: str = "dataset") -> None:
    """Raise :class:`ContractError` unless `ds` is a valid file of `kind`.

    Parameters
    ----------
    ds : xarray.Dataset
    kind : {"piv", "model", "sweep", "truth"}
    source : str
        The file name used in the message.
    """
    c = CONTRACTS[kind]
    for v in c.variables:
        _check_variable(ds, v, source)
    for a in c.attributes:
        _check_attribute(ds, a, source)
    if "cell_radius_mm" in ds.attrs and "split_radius_mm" in ds.attrs:
        if float(ds.attrs["split_radius_mm"]) >= float(ds.attrs["cell_radius_mm"]):
            raise ContractError(f"{source}: split_radius_mm must be smaller than cell_radius_mm")
    if "fill_height_mm" in ds.attrs and "cell_radius_mm" in ds.attrs:
        h = _number(ds.attrs["fill_height_mm"])
        if h is not None and h >= float(ds.attrs["cell_radius_mm"]):
            raise ContractError(f"{source}: fill_height_mm ({h:g}) must be below cell_radius_mm")


def file_kind(ds: xr.Dataset) -> str | None:
    """Which contract file `ds` is: its ``shearzone_file`` attribute, else guessed from content.

    Files written before the attribute existed are recognised by what only one kind holds.
    """
    kind = ds.attrs.get("shearzone_file")
    if isinstance(kind, str) and kind in CONTRACTS:
        return kind
    if "sweep_axes" in ds.attrs:
        return "sweep"
    if "R_s_mm" in ds.variables and "shear_rate_norm" in ds.variables:
        return "truth"
    if "variant" in ds.attrs or "mu_rel" in ds.attrs or "omega_norm_field" in ds.variables:
        return "model"
    if "omega" in ds.variables or "omega_drive" in ds.attrs:
        return "piv"
    return None


def prepare_for_writing(ds: xr.Dataset, kind: str) -> xr.Dataset:
    """Stamp `ds` (a copy) as a file of `kind` and check it; a writer's bug raises ContractError.

    ``omega0_radius_mm`` is taken from the dataset when its stage recorded it (piv records its
    parameter ``piv_omega0_radius_mm``), else it is :data:`OMEGA0_RADIUS_MM`, the value the
    model, the sweep and the synthetic truth all use.
    """
    from shearzone import __version__

    ds = ds.copy()
    ds.attrs["shearzone_file"] = kind
    ds.attrs.setdefault("shearzone_version", __version__)
    if "omega0_radius_mm" not in ds.attrs:
        ds.attrs["omega0_radius_mm"] = float(ds.attrs.get("piv_omega0_radius_mm", OMEGA0_RADIUS_MM))
    try:
        check_dataset(ds, kind, source=f"{CONTRACTS[kind].filename} about to be written")
    except ContractError as exc:
        raise ContractError(f"internal: {exc}") from None
    return ds


def open_checked(
    path: str | os.PathLike[str], kinds: Sequence[str] = ("piv", "model")
) -> xr.Dataset:
    """Load a netCDF file, check it against the contract, and return it (in memory).

    Parameters
    ----------
    path : path-like
    kinds : sequence of str
        The kinds of file accepted here.

    Returns
    -------
    xarray.Dataset
        With the attribute ``source`` set to `path` when absent and ``shearzone_file`` to its kind.

    Raises
    ------
    ContractError, InputError
        Unreadable, of another kind, or not following the contract: one line naming the file.
    """
    from shearzone._stderr import quiet_stderr

    path = Path(path)
    if not path.exists():
        raise InputError(f"{path}: no such file")
    if path.is_dir():
        raise InputError(f"{path}: is a folder, not a netCDF file")
    try:
        # library text (HDF5 on fd 2, xarray's warnings) is dropped when the file is unreadable
        with quiet_stderr(), warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            ds = xr.load_dataset(path)
    except Exception as exc:  # netCDF4 / HDF5 / xarray raise many kinds; all mean "cannot read"
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        if "match in any of xarray" in first:
            first = "not netCDF"
        raise InputError(f"{path}: not a readable netCDF file ({first[:120]})") from None
    for w in caught:  # a readable file: its warnings are the user's to see
        warnings.warn(f"{path}: {w.message}", type(w.message), stacklevel=2)
    kind = file_kind(ds)
    names = " or ".join(CONTRACTS[k].filename for k in kinds)
    if kind is None:
        raise ContractError(f"{path}: not a shearzone {names} (no omega_norm(r) or stamp)")
    if kind not in kinds:
        raise ContractError(f"{path}: is a {CONTRACTS[kind].filename}, expected a {names} here")
    if "omega0_radius_mm" not in ds.attrs:  # files written before the attribute existed
        ds.attrs["omega0_radius_mm"] = float(ds.attrs.get("piv_omega0_radius_mm", OMEGA0_RADIUS_MM))
    ds.attrs.setdefault("shearzone_file", kind)
    ds.attrs.setdefault("shearzone_version", "unknown")
    check_dataset(ds, kind, source=str(path))
    ds.attrs.setdefault("source", str(path))
    return ds


def check_compatible(datasets: Sequence[xr.Dataset], names: Sequence[str]) -> None:
    """Refuse mixing files whose omega0 radius or cell geometry (R, R_c) differ.

    Raises
    ------
    ContractError
        Naming the first file that differs from the first one, and how.
    """
    if not datasets:
        return
    ref, ref_name = datasets[0], names[0]
    for ds, name in zip(datasets[1:], names[1:], strict=True):
        for key, tol in (
            ("omega0_radius_mm", 1e-9),
            ("cell_radius_mm", GEOMETRY_TOL_MM),
            ("split_radius_mm", GEOMETRY_TOL_MM),
        ):
            a, b = ref.attrs.get(key), ds.attrs.get(key)
            if a is None or b is None:
                continue
            if abs(float(a) - float(b)) > tol:
                raise ContractError(
                    f"{name}: {key} = {float(b):g} but {ref_name} has {float(a):g}; "
                    "profiles of different cells or omega0 definitions cannot be compared"
                )

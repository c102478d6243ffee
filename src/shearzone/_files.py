"""Atomic file and folder writing, and the netCDF conventions every output follows."""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import xarray as xr

from shearzone import __version__
from shearzone.errors import InputError, OutputExistsError


def check_labelled(ds: xr.Dataset) -> None:
    """Raise unless every variable and coordinate of `ds` has ``units`` and ``long_name``.

    Parameters
    ----------
    ds : xarray.Dataset
        The dataset about to be written.

    Raises
    ------
    InputError
        Naming the first variable that lacks one of the two attributes.
    """
    for name, var in ds.variables.items():
        for key in ("units", "long_name"):
            if key not in var.attrs:
                raise InputError(f"internal: variable {name!r} has no {key!r} attribute")


def write_netcdf_atomic(ds: xr.Dataset, path: str | os.PathLike[str]) -> Path:
    """Write `ds` to `path` as netCDF4 through a temporary file and a rename.

    A crash part-way leaves no file at `path` (or the old one untouched). The software version is
    added as the global attribute ``shearzone_version``.

    Parameters
    ----------
    ds : xarray.Dataset
        Every variable must carry ``units`` and ``long_name`` (checked).
    path : path-like
        Destination; its folder must exist.

    Returns
    -------
    pathlib.Path
        The written path.
    """
    path = Path(path)
    check_labelled(ds)
    if not path.parent.is_dir():
        raise InputError(f"{path}: folder {path.parent} does not exist")
    ds = ds.copy()
    ds.attrs["shearzone_version"] = __version__
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        ds.to_netcdf(tmp, engine="netcdf4")
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


@contextmanager
def atomic_folder(outdir: str | os.PathLike[str], *, force: bool = False) -> Iterator[Path]:
    """Build a folder under a temporary name and move it into place only on success.

    Parameters
    ----------
    outdir : path-like
        Final folder. It may be absent or empty; a non-empty one is replaced only with `force`.
    force : bool
        Replace a non-empty `outdir`.

    Yields
    ------
    pathlib.Path
        The temporary folder to fill. On an exception it is removed and `outdir` is untouched.
    """
    outdir = Path(outdir)
    if outdir.exists():
        if not outdir.is_dir():
            raise OutputExistsError(f"{outdir}: exists and is not a folder")
        if any(outdir.iterdir()) and not force:
            raise OutputExistsError(f"{outdir}: folder is not empty; use --force to replace it")
    parent = outdir.absolute().parent
    if not parent.is_dir():
        raise InputError(f"{outdir}: parent folder {parent} does not exist")
    tmp = Path(tempfile.mkdtemp(prefix=f".{outdir.name}.", suffix=".tmp", dir=parent))
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if outdir.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{outdir.name}.", suffix=".old", dir=parent))
        os.replace(outdir, old / "x")
        os.replace(tmp, outdir)
        shutil.rmtree(old, ignore_errors=True)
    else:
        os.replace(tmp, outdir)

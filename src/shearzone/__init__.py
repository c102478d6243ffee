"""shearzone: shear zones in split-bottom Couette cells.

The data flow is one way::

    frames      --piv-->    Dataset (piv.nc)
    parameters  --model-->  Dataset (model.nc)
    both        --compare-> tables and figures

``data_synthetic`` makes camera frames with exact ground truth from a profile. ``piv`` and ``model``
know nothing of each other nor of ``compare``. Shared plumbing (errors, atomic files, progress,
the ``experiment.toml`` format) lives in the private modules of this package.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("shearzone")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0+unknown"

__all__ = ["__version__"]

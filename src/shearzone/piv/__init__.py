"""Top-view PIV: camera frames to the surface angular velocity omega(r) and omega0.

The stages are plain functions on arrays, chained by :func:`run_piv`:

- :class:`FrameSequence`, :func:`list_frames` -- lazy, natural-sorted frame reading;
- :func:`calibrate`, :func:`find_wall` -- axis and scale from the image of the cell wall;
- :func:`polar_grid`, :func:`unwrap_polar`, :func:`ring_spectra` -- polar unwrapping;
- :func:`correlation_peak` -- the bias-free sub-pixel peak of an ensemble correlation;
- :func:`measure_profile` -- frames with a known axis and scale to a ``piv.nc`` dataset;
- :func:`run_piv` -- a frame folder or video to ``piv.nc`` (the ``shearzone piv`` command).
"""

from ._params import PivParams
from .calibration import Calibration, calibrate, find_wall
from .centre import CenterCheck, check_center
from .correlation import correlation_peak
from .frames import FrameSequence, list_frames, to_gray
from .polar import RingGrid, polar_grid, ring_spectra, unwrap_polar
from .profile import measure_profile, ring_edges
from .run import run_piv

__all__ = [
    "Calibration",
    "CenterCheck",
    "FrameSequence",
    "PivParams",
    "RingGrid",
    "calibrate",
    "check_center",
    "correlation_peak",
    "find_wall",
    "list_frames",
    "measure_profile",
    "polar_grid",
    "ring_edges",
    "ring_spectra",
    "run_piv",
    "to_gray",
    "unwrap_polar",
]

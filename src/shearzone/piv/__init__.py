"""Top-view PIV: camera frames to the surface angular velocity omega(r) and omega0.

The stages, in the order the data flows (each a module; :func:`run_piv` chains them):

- ``frames`` -- :class:`FrameSequence`, :func:`list_frames`: lazy, natural-sorted reading;
- ``calibration`` (``wall_texture``, ``wall_edge``, ``wall_rays``) -- :func:`calibrate`,
  :func:`find_wall`: axis and scale from the image of the cell wall; ``centre`` --
  :func:`check_center`: the axis checked against the flow;
- ``polar`` -- :func:`polar_grid`, :func:`unwrap_polar`, :func:`ring_spectra`: polar unwrapping;
- ``accumulate`` -- the ensemble ring cross-spectra per lag and block of pairs;
- ``order`` -- the frames checked to follow each other in a steady flow;
- ``texture``, ``rings`` (with ``correlation``, :func:`correlation_peak`) -- which rings hold
  texture; lag and peak per ring, the lags made to agree;
- ``uncertainty`` -- the error terms the block scatter cannot see;
- ``omega0`` -- the central disk as one rigid body;
- ``dataset`` -- the piv.nc content; ``profile`` -- :func:`measure_profile` runs the chain
  for a known axis and scale; ``run`` -- :func:`run_piv`, the ``shearzone piv`` command.
"""

from ._params import PivParams
from .calibration import Calibration, Wall, calibrate, find_wall
from .centre import CenterCheck, check_center
from .correlation import correlation_peak
from .frames import FrameSequence, list_frames, to_gray
from .polar import RingGrid, polar_grid, ring_edges, ring_spectra, unwrap_polar
from .profile import measure_profile
from .run import run_piv

__all__ = [
    "Calibration",
    "CenterCheck",
    "FrameSequence",
    "PivParams",
    "RingGrid",
    "Wall",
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

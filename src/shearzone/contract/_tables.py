"""The tables of the file contract: what each file holds (see :mod:`shearzone.contract`)."""

from __future__ import annotations

from dataclasses import dataclass

#: Radius (mm) of the central disk whose area-weighted mean angular velocity is omega0 (the paper's
#: red circle). Every stage uses this value; a file records the one it used as ``omega0_radius_mm``.
OMEGA0_RADIUS_MM = 5.0

#: Two files describe the same cell when their radii agree to within this (mm): the cell is
#: machined to better than 0.1 mm and a measured R is quoted to 0.01 mm.
GEOMETRY_TOL_MM = 0.01

DOCUMENT = "docs/file-contract.md"


@dataclass(frozen=True)
class Variable:
    """One variable (or coordinate) of a contract file.

    Attributes
    ----------
    name : str
    dims : tuple of str
        Its dimensions; a leading ``"..."`` allows any dimensions before the named ones.
    units : str
        The ``units`` attribute (UDUNITS spelling; ``1`` for dimensionless).
    long_name : str
        What it is (writers may say more in their own ``long_name``; it must be present).
    required : bool
        False: the variable may be absent.
    check : str
        A value rule: ``""``, ``"increasing"`` (finite, >= 0, strictly increasing), ``"flag"``
        (0 or 1), ``"nonneg"`` (>= 0 or NaN).
    """

    name: str
    dims: tuple[str, ...]
    units: str
    long_name: str
    required: bool = True
    check: str = ""


@dataclass(frozen=True)
class Attribute:
    """One global attribute of a contract file.

    Attributes
    ----------
    name : str
    units : str
        Its unit (``1`` dimensionless, ``text`` for a string).
    meaning : str
    rule : str
        ``"text"``, ``"number"`` (finite), ``"positive"``, ``"nonneg"``, ``"nonzero"``,
        ``"positive_or_nan"`` or ``"nonneg_or_nan"`` (NaN: not known).
    required : bool
        False: the attribute may be absent.
    """

    name: str
    units: str
    meaning: str
    rule: str = "number"
    required: bool = True


@dataclass(frozen=True)
class FileContract:
    """The variables and global attributes of one kind of file."""

    kind: str
    filename: str
    summary: str
    variables: tuple[Variable, ...]
    attributes: tuple[Attribute, ...]

    def variable(self, name: str) -> Variable:
        """The contract entry of variable `name`."""
        return next(v for v in self.variables if v.name == name)


_COMMON_ATTRS = (
    Attribute(
        "shearzone_file", "text", "which file of this contract: piv, model, sweep, truth", "text"
    ),
    Attribute("shearzone_version", "text", "software version that wrote the file", "text"),
    Attribute(
        "omega0_radius_mm", "mm", "radius of the central disk that defines omega0", "positive"
    ),
)
_GEOMETRY = (
    Attribute("cell_radius_mm", "mm", "R, inner edge of the cell wall", "positive"),
    Attribute("split_radius_mm", "mm", "R_c, edge of the rotating bottom disk", "positive"),
)

PIV = FileContract(
    kind="piv",
    filename="piv.nc",
    summary="written by `shearzone piv`: the measured surface angular velocity",
    variables=(
        Variable("r", ("r",), "mm", "ring centre radius", check="increasing"),
        Variable("r_bounds", ("r", "nv"), "mm", "inner and outer radius of each ring"),
        Variable(
            "omega",
            ("r",),
            "rad s-1",
            "surface angular velocity (driving sense); NaN where not valid",
        ),
        Variable("omega_err", ("r",), "rad s-1", "standard error of omega", check="nonneg"),
        Variable("omega_norm", ("r",), "1", "omega / Omega"),
        Variable("valid", ("r",), "1", "1 where the ring was measured, 0 where not", check="flag"),
        Variable("omega0", (), "rad s-1", "area-weighted mean omega within omega0_radius_mm"),
        Variable("omega0_err", (), "rad s-1", "standard error of omega0", check="nonneg"),
        Variable("omega0_norm", (), "1", "omega0 / Omega"),
        Variable(
            "omega_err_blocks",
            ("r",),
            "rad s-1",
            "error from the scatter of blocks of pairs",
            False,
        ),
        Variable(
            "omega_err_grains", ("r",), "rad s-1", "error from the finite number of grains", False
        ),
        Variable(
            "omega_err_calibration",
            ("r",),
            "rad s-1",
            "error from the uncertainty of the axis and scale",
            False,
        ),
        Variable("lag_frames", ("r",), "1", "lag used for each ring (camera frames)", False),
        Variable(
            "peak_strength", ("r",), "1", "normalized correlation peak at the lag used", False
        ),
        Variable("peak_ratio", ("r",), "1", "second over first correlation peak", False),
        Variable("omega0_lag_frames", (), "1", "lag used for omega0 (camera frames)", False),
    ),
    attributes=(
        *_COMMON_ATTRS,
        *_GEOMETRY,
        Attribute("fps", "s-1", "camera frames per second", "positive"),
        Attribute("omega_drive", "rad s-1", "Omega, driving rate of the bottom disk", "nonzero"),
        Attribute("center_px_x", "px", "axis column, pixel-centre coordinates"),
        Attribute("center_px_y", "px", "axis row, pixel-centre coordinates"),
        Attribute("mm_per_px", "mm px-1", "image scale", "positive"),
        Attribute(
            "fill_height_mm", "mm", "H, filling height (NaN: not given to piv)", "positive_or_nan"
        ),
        Attribute("pressure_ratio", "1", "P/P0, applied top pressure over rho g H", "nonneg"),
        Attribute("grain_diameter_mm", "mm", "mean grain diameter d", "positive"),
        Attribute(
            "rotation_sense_on_screen", "text", "ccw or cw, as the frames are displayed", "text"
        ),
        Attribute(
            "texture_scale_px",
            "px",
            "texture scale: twice the autocorrelation half-width at half maximum",
            "positive",
            False,
        ),
        Attribute(
            "texture_high_frequency_fraction",
            "1",
            "fraction of the texture's power at wavelengths under 4 px",
            "nonneg",
            False,
        ),
        Attribute(
            "prefilter_sigma_used_px",
            "px",
            "Gaussian prefilter applied before the polar sampling (0: none)",
            "nonneg",
            False,
        ),
        Attribute(
            "grain_average_mm",
            "mm",
            "width of the grain average of omega (0: none; rings closer than it have "
            "correlated errors)",
            "nonneg",
            False,
        ),
        Attribute(
            "texture_point_sampled",
            "1",
            "1 where the frames change in jumps (point-sampled grain edges): omega_err then "
            "holds their quantisation and peak-locking terms",
            "nonneg",
            False,
        ),
        Attribute(
            "texture_jump_agreement",
            "1",
            "share of the jump check's jumps in the sense of the motion (NaN: no jumps)",
            "nonneg_or_nan",
            False,
        ),
        Attribute(
            "omega0_peak_locked",
            "1",
            "1 where omega0 is NaN because point-sampled frames lock the central disk's peak",
            "nonneg",
            False,
        ),
        Attribute(
            "calibration_scale_rel_err",
            "1",
            "standard error of mm_per_px, relative, carried into omega_err (0: given and "
            "agreeing with the wall seen in the frames)",
            "nonneg",
            False,
        ),
        Attribute(
            "calibration_axis_err_px",
            "px",
            "standard error of each axis component, carried into omega_err (0: given and not "
            "moved by the flow; the wall centre's error; for an axis the flow moved, its scatter "
            "and 0.1 grain for the lamp-facing highlights)",
            "nonneg",
            False,
        ),
        Attribute(
            "sampling_scatter_rings",
            "1",
            "rings whose omega_err holds the sampling scatter of frozen texture (their even and "
            "odd polar rows disagree beyond their noise)",
            "nonneg",
            False,
        ),
        Attribute(
            "omega0_frozen",
            "1",
            "1 where the central disk's texture moved under 0.1 px over the film while omega0 is "
            "clear of 0: omega0 may then be off by more than omega0_err (a warning says so)",
            "nonneg",
            False,
        ),
        Attribute(
            "frames_missing",
            "1",
            "frames missing in time within the film: gaps in a numbered folder's frame numbers, "
            "or in a video's frame times (a lost frame); pairs are formed in time, across none "
            "of them (a warning says so)",
            "nonneg",
            False,
        ),
        Attribute(
            "frames_repeated",
            "1",
            "frames whose image of the cell repeats the frame before it bit for bit (a camera's "
            "repeated frame; a warning says so)",
            "nonneg",
            False,
        ),
        Attribute(
            "block_correlation_q",
            "1",
            "in frames of an inter-frame coded video: the blocks of pairs' between-halves over "
            "within-halves mean square, pooled over the rings (1: independent blocks; NaN: not "
            "tested, as for a folder or a video of key frames only)",
            "nonneg_or_nan",
            False,
        ),
        Attribute(
            "codec_hidden_rings",
            "1",
            "rings of an inter-frame coded video whose blocks the encoder skipped (repeated bit "
            "for bit) in over 20 % of consecutive frames: omega_err holds the motion it may have "
            "hidden there (a warning says so)",
            "nonneg",
            False,
        ),
        Attribute(
            "codec_hidden_px",
            "px",
            "motion over the film an encoder may hide where it skipped blocks, carried into "
            "omega_err of those rings and of omega0 (0: none)",
            "nonneg",
            False,
        ),
        Attribute(
            "block_error_factor",
            "1",
            "factor on every block error: sqrt(block_correlation_q) where that exceeds 1 by more "
            "than 3 of its errors over at least 20 rings (a warning says so), else 1",
            "positive",
            False,
        ),
        Attribute(
            "timing_check_rings",
            "1",
            "rings whose motion could read the time between the frames (under 2: the timing was "
            "not checked)",
            "nonneg",
            False,
        ),
        Attribute(
            "frames_retimed",
            "1",
            "frames the motion read off their time (a lost frame, a stall), measured again at "
            "the time it reads (a warning says so)",
            "nonneg",
            False,
        ),
        Attribute(
            "frames_off_time",
            "1",
            "frames the motion still reads off their time in this measurement (0 unless it "
            "could not be measured again; a warning says so)",
            "nonneg",
            False,
        ),
    ),
)

MODEL = FileContract(
    kind="model",
    filename="model.nc",
    summary="written by `shearzone model`: the variational model's surface and bulk fields",
    variables=(
        Variable("r", ("r",), "mm", "radius (lattice column)", check="increasing"),
        Variable("h", ("h",), "mm", "height above the bottom"),
        Variable("omega_norm", ("r",), "1", "surface angular velocity / Omega"),
        Variable("omega_norm_err", ("r",), "1", "statistical error of omega_norm", check="nonneg"),
        Variable("omega0_norm", (), "1", "area-weighted mean omega_norm within omega0_radius_mm"),
        Variable("omega0_norm_err", (), "1", "statistical error of omega0_norm", check="nonneg"),
        Variable("omega_norm_field", ("h", "r"), "1", "bulk angular velocity / Omega"),
        Variable("band_density", ("h", "r"), "1", "fraction of bands through each site"),
        Variable("surface_radius_mm", (), "mm", "where the narrow band meets the surface", False),
        Variable("closed", (), "1", "1 when the narrow band leaves no surface turning", False),
        Variable("path_r", ("s",), "mm", "narrow band path radius", False),
        Variable("path_h", ("s",), "mm", "narrow band path height", False),
        Variable("closed_fraction", (), "1", "fraction of bands ending on the axis", False),
        Variable(
            "bands_per_autocorrelation_time",
            (),
            "1",
            "shortest chain / longest autocorrelation time (errors trusted above 50)",
            False,
        ),
    ),
    attributes=(
        *_COMMON_ATTRS,
        *_GEOMETRY,
        Attribute("fill_height_mm", "mm", "H, filling height", "positive"),
        Attribute("pressure_ratio", "1", "P/P0", "nonneg"),
        Attribute("grain_diameter_mm", "mm", "grain size d (the strength cells)", "positive"),
        Attribute("refine", "1", "path-lattice nodes per grain m", "positive", False),
        Attribute(
            "sites_across_split", "1", "path-lattice sites across R_c, R_c m / d", "positive", False
        ),
        Attribute(
            "coarse_lattice",
            "1",
            "1 when under 37.5 sites across R_c (not verified)",
            "nonneg",
            False,
        ),
        Attribute("strength_field", "text", "smooth, grain or site", "text", False),
        Attribute("distribution", "text", "P(mu) of the strengths", "text", False),
        Attribute("mu_shape", "1", "gamma shape of P(mu) (gamma only)", "positive", False),
        Attribute("renewal_radius", "1", "grains renewed around the band", "nonneg", False),
        Attribute("chain_too_short", "1", "1 when a chain holds < 50 tau", "nonneg", False),
        Attribute("mu_rel", "1", "bottom friction factor mu_bottom / mu_bulk", "nonneg"),
        Attribute("wall_mu_rel", "1", "side-wall friction factor", "nonneg"),
        Attribute("stencil", "1", "stencil range K", "positive"),
        Attribute("variant", "text", "narrow or fluctuating", "text"),
        Attribute("bands", "1", "number of recorded bands", "positive"),
        Attribute("seed", "1", "random seed (-1: narrow band, no randomness)"),
    ),
)

SWEEP = FileContract(
    kind="sweep",
    filename="sweep.nc",
    summary="written by `shearzone sweep`: model surface profiles stacked along the grid axes",
    variables=(
        Variable("r", ("r",), "mm", "radius (lattice column)", check="increasing"),
        Variable("omega_norm", ("...", "r"), "1", "surface angular velocity / Omega"),
        Variable(
            "omega_norm_err", ("...", "r"), "1", "statistical error of omega_norm", check="nonneg"
        ),
        Variable(
            "omega0_norm", ("...",), "1", "area-weighted mean omega_norm within omega0_radius_mm"
        ),
    ),
    attributes=(
        *_COMMON_ATTRS,
        Attribute(
            "sweep_axes", "text", "the grid dimensions, comma-separated, in file order", "text"
        ),
    ),
)

TRUTH = FileContract(
    kind="truth",
    filename="truth.nc",
    summary="written by `shearzone synth` beside the frames: the exact profile rendered",
    variables=(
        Variable("r", ("r",), "mm", "radius from the cell axis", check="increasing"),
        Variable("omega_norm", ("r",), "1", "surface angular velocity / Omega"),
        Variable("omega", ("r",), "rad s-1", "surface angular velocity"),
        Variable("shear_rate_norm", ("r",), "mm-1", "-d(omega/Omega)/dr"),
        Variable("omega0", (), "rad s-1", "area-weighted mean omega within omega0_radius_mm"),
        Variable("omega0_norm", (), "1", "omega0 / Omega"),
        Variable("R_s_mm", (), "mm", "centre of the surface shear zone R_s"),
        Variable("delta_mm", (), "mm", "width of the surface shear zone delta"),
        Variable("center_px_x", (), "px", "axis column, pixel-centre coordinates"),
        Variable("center_px_y", (), "px", "axis row, pixel-centre coordinates"),
        Variable("mm_per_px", (), "mm px-1", "image scale"),
    ),
    attributes=(
        *_COMMON_ATTRS,
        *_GEOMETRY,
        Attribute("fps", "s-1", "frames per second", "positive"),
        Attribute("omega_drive", "rad s-1", "Omega", "nonzero"),
        Attribute("fill_height_mm", "mm", "H", "positive"),
        Attribute("pressure_ratio", "1", "P/P0", "nonneg"),
        Attribute("grain_diameter_mm", "mm", "mean grain diameter d", "positive"),
        Attribute("seed", "1", "random seed of the rendering"),
    ),
)

#: Every file of the contract, by kind.
CONTRACTS: dict[str, FileContract] = {c.kind: c for c in (PIV, MODEL, SWEEP, TRUTH)}

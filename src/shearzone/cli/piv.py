"""``shearzone piv FRAMES -o piv.nc``: camera frames to omega(r) and omega0.

The experiment and method options are built from :class:`~shearzone.experiment.Experiment` and
:class:`~shearzone.piv.PivParams` (defaults and help from the dataclasses); only options the user
gave are passed on (None means "not given": experiment.toml, then the dataclass default).
"""

from __future__ import annotations

import argparse
import sys

from ._options import Opt, add_options, given


def option_sets() -> dict[str, tuple[Opt, ...]]:
    """The option groups (built on use: the PIV package is slow to import)."""
    from shearzone.experiment import Experiment as _E
    from shearzone.piv import PivParams as _P

    experiment = (
        Opt(_E, "fps"),
        Opt(_E, "omega_drive"),
        Opt(_E, "cell_radius_mm"),
        Opt(_E, "split_radius_mm"),
        Opt(_E, "fill_height_mm"),
        Opt(_E, "pressure_ratio"),
        Opt(_E, "grain_diameter_mm"),
        Opt(
            _E,
            "center_px",
            nargs=2,
            metavar=("X", "Y"),
            help="axis (column, row) in pixel-centre coordinates (px); found from the wall "
            "if absent",
        ),
        Opt(_E, "mm_per_px", help="image scale (mm/px); found from the wall if absent"),
    )
    method = (
        Opt(_P, "ring_width_mm"),
        Opt(_P, "r_max_mm"),
        Opt(_P, "max_lag_frames"),
        Opt(_P, "n_blocks"),
        Opt(_P, "min_peak_strength"),
        Opt(_P, "min_wavelength_px"),
        Opt(_P, "max_wavelength_mm"),
        Opt(_P, "interpolation", choices=("linear", "lanczos4", "cubic")),
        Opt(_P, "prefilter_sigma_px"),
        Opt(_P, "min_contrast"),
        Opt(
            _P,
            "refine_center",
            flag="--no-center-refine",
            negate=True,
            help="do not check and refine the axis against the flow",
        ),
    )
    #: Every option drawn from a parameter dataclass.
    options = experiment + method
    from shearzone.piv import run_piv

    frames = (
        Opt(run_piv, "frame_start", flag="--start", help="first frame (index)."),
        Opt(run_piv, "frame_stop", flag="--stop", help="stop before this frame index."),
        Opt(
            run_piv,
            "frame_step",
            flag="--step",
            help=(
                "use every STEP-th frame (in time: frames missing from a numbered folder, or "
                "from a video's recorded frame times, count)."
            ),
            metavar="STEP",
        ),
    )
    return {"experiment": experiment, "method": method, "frames": frames, "all": options}


#: One line for the command list (the parser of a command is built only when it runs).
SUMMARY = "measure omega(r) and omega0 from a frame folder or video"


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register the ``piv`` subcommand."""
    p = sub.add_parser(
        "piv",
        help=SUMMARY,
        description="Measure the surface angular velocity omega(r) and omega0 from top-view "
        "frames by ensemble polar ring cross-correlation. experiment.toml beside the frames "
        "gives fps, omega_drive and the cell geometry (a video's own frame rate is used when "
        "fps is not given); options of the same name override it. The axis and scale are "
        "found from the cell wall unless given.",
    )
    p.add_argument("frames", help="frame folder (natural-sorted images) or video file")
    p.add_argument("-o", "--output", required=True, help="piv.nc to write")
    p.add_argument("--force", action="store_true", help="replace an existing output file")
    p.add_argument("--experiment", help="experiment.toml (default: the one beside the frames)")
    sets = option_sets()
    add_options(p.add_argument_group("frames"), sets["frames"])
    add_options(p.add_argument_group("experiment (override experiment.toml)"), sets["experiment"])
    add_options(p.add_argument_group("method"), sets["method"])
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(handler=_handler)


def _handler(args: argparse.Namespace) -> int:
    from shearzone.piv import run_piv
    from shearzone.quicklook import piv_summary_line

    ds = run_piv(
        args.frames,
        output=args.output,
        overwrite=args.force,
        experiment=args.experiment,
        progress=False if args.quiet else None,
        **given(args, option_sets()["all"] + option_sets()["frames"]),
    )
    sys.stdout.write(f"{args.output}: {piv_summary_line(ds)}\n")
    return 0

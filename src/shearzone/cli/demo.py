"""``shearzone demo``: not built yet."""

from __future__ import annotations

import argparse

from ._common import not_built


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register the ``demo`` subcommand."""
    p = sub.add_parser("demo", help="(not built yet)", description="Not built yet.")
    p.add_argument("outdir", nargs="?", default="demo_out")
    p.set_defaults(handler=not_built("demo", "see the open issues"))

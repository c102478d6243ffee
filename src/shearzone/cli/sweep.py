"""``shearzone sweep``: not built yet."""

from __future__ import annotations

import argparse

from ._common import not_built


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register the ``sweep`` subcommand."""
    p = sub.add_parser("sweep", help="(not built yet)", description="Not built yet.")
    p.set_defaults(handler=not_built("sweep", "see the open issues"))

"""``shearzone model``: not built yet."""

from __future__ import annotations

import argparse

from ._common import not_built


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register the ``model`` subcommand."""
    p = sub.add_parser("model", help="(not built yet)", description="Not built yet.")
    p.set_defaults(handler=not_built("model", "see the open issues"))

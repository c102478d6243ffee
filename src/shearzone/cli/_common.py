"""Helpers shared by the subcommand modules."""

from __future__ import annotations

import argparse

from shearzone.errors import ShearzoneError


class NotBuiltError(ShearzoneError):
    """The subcommand exists in the interface contract but is not implemented yet."""


def not_built(name: str, issue: str):
    """Return a handler that reports the subcommand `name` as not built yet (exit status 2)."""

    def handler(args: argparse.Namespace) -> int:
        raise NotBuiltError(f"'shearzone {name}' is not built yet ({issue})")

    return handler

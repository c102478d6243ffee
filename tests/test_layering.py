"""The data flow is one way: each stage imports only what it may know of.

frames -> piv -> piv.nc; parameters -> model -> model.nc; both -> compare. data_synthetic makes
frames from a profile and knows nothing of piv. Checked on the source, so a stray import fails
here rather than in a user's environment.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import shearzone

PKG = Path(shearzone.__file__).parent

FORBIDDEN = {
    "piv": {"model", "compare", "data_synthetic", "demo", "sweep", "cli"},
    "model": {"piv", "compare", "data_synthetic", "demo", "sweep", "cli"},
    "data_synthetic": {"piv", "model", "compare", "demo", "sweep", "cli"},
    "compare": {"piv", "model", "data_synthetic", "demo", "sweep", "cli"},
}


def _imported_stages(path: Path) -> set[str]:
    """Sub-packages of shearzone that a module imports (absolute or relative)."""
    tree = ast.parse(path.read_text())
    depth = len(path.relative_to(PKG).parts) - 1  # 1 for shearzone/<stage>/x.py
    found = set()
    for node in ast.walk(tree):
        names = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0:
                names = [node.module or ""]
            elif node.level > depth:  # relative import that climbs out of the stage
                names = ["shearzone." + (node.module or "")]
        for name in names:
            parts = name.split(".")
            if parts[0] == "shearzone" and len(parts) > 1:
                found.add(parts[1])
    return found


@pytest.mark.parametrize("stage", sorted(FORBIDDEN))
def test_stage_imports_only_what_it_may_know(stage):
    bad = {}
    for path in sorted((PKG / stage).rglob("*.py")):
        hits = _imported_stages(path) & FORBIDDEN[stage]
        if hits:
            bad[str(path.relative_to(PKG))] = sorted(hits)
    assert not bad, f"{stage} imports stages it must not know: {bad}"


def test_the_check_sees_imports():
    """The checker itself: the demo does import every stage."""
    assert {"piv", "model", "compare", "data_synthetic"} <= _imported_stages(PKG / "demo.py")

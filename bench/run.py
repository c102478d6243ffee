"""Run every benchmark in this folder (``bench_*.py``) and print their tables.

Each benchmark module has ``main(quick: bool) -> str`` returning a Markdown table and writes its raw
numbers to ``bench/results/<name>.json``. Speeds are reported as ratios against a baseline measured
in the same run, as medians over repeats, because this machine's timing noise is large.

Usage: ``python bench/run.py [--quick] [NAME ...]``
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
from pathlib import Path

HERE = Path(__file__).parent


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", help="benchmarks to run (default: all)")
    parser.add_argument("--quick", action="store_true", help="fewer repeats and smaller cases")
    args = parser.parse_args()
    (HERE / "results").mkdir(exist_ok=True)
    files = sorted(HERE.glob("bench_*.py"))
    if args.names:
        files = [f for f in files if f.stem.removeprefix("bench_") in args.names]
    for f in files:
        spec = importlib.util.spec_from_file_location(f.stem, f)
        assert spec is not None and spec.loader is not None
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        print(f"## {f.stem}\n", flush=True)
        print(mod.main(quick=args.quick), flush=True)
        print(flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""`irltp bench NAME [ARGS…]`: run `benchmarks/bench_NAME.py` (JSON on stdout)."""

from __future__ import annotations

import argparse
import runpy
import sys
from pathlib import Path

from irltp_lite.errors import InvalidInputError

BENCH_DIR = Path(__file__).resolve().parents[2] / "benchmarks"


def available() -> list[str]:
    """Names of the benchmark scripts next to the package (a source checkout)."""
    return sorted(p.stem.removeprefix("bench_") for p in BENCH_DIR.glob("bench_*.py"))


def _run(args: argparse.Namespace) -> int:
    script = BENCH_DIR / f"bench_{args.name}.py"
    if not script.exists():
        raise InvalidInputError(
            f"unknown benchmark {args.name!r}; available: {', '.join(available())}"
        )
    sys.argv = [str(script), *args.rest]
    sys.path.insert(0, str(BENCH_DIR))  # as when the script runs directly: shared helpers import
    try:
        runpy.run_path(str(script), run_name="__main__")
    finally:
        sys.path.remove(str(BENCH_DIR))
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("bench", help="run a benchmark script from benchmarks/ (JSON out)")
    p.add_argument("name", help="benchmark name, e.g. hexgrid, experts, irl, sac, baselines")
    p.add_argument("rest", nargs=argparse.REMAINDER, help="arguments passed to the benchmark")
    p.set_defaults(func=_run)

"""`irltp bench NAME [ARGS…]`: run `benchmarks/bench_NAME.py` (JSON on stdout).

The scripts live in the source tree, not in the installed package: they are found beside the
package (an editable install or a checkout on ``PYTHONPATH``) or in ``./benchmarks`` (run from a
clone); otherwise the command says so in one line.
"""

from __future__ import annotations

import argparse
import runpy
import sys
from pathlib import Path

from irltp_lite.errors import InvalidInputError

BENCH_DIR = Path(__file__).resolve().parents[3] / "benchmarks"  # beside irltp_lite/


def bench_dir() -> Path:
    """The benchmarks folder of the source tree (beside the package, else ``./benchmarks``).

    Raises:
        InvalidInputError: neither exists (a non-editable install, run outside a clone).
    """
    for folder in (BENCH_DIR, Path.cwd() / "benchmarks"):
        if any(folder.glob("bench_*.py")):
            return folder
    raise InvalidInputError(
        "the benchmarks need the source tree: run `irltp bench` from a clone of the repository "
        "(or install it with `pip install -e .`)"
    )


def available() -> list[str]:
    """Names of the benchmark scripts in `bench_dir`."""
    return sorted(p.stem.removeprefix("bench_") for p in bench_dir().glob("bench_*.py"))


def _run(args: argparse.Namespace) -> int:
    folder = bench_dir()
    script = folder / f"bench_{args.name}.py"
    if not script.exists():
        raise InvalidInputError(
            f"unknown benchmark {args.name!r}; available: {', '.join(available())}"
        )
    sys.argv = [str(script), *args.rest]
    sys.path.insert(0, str(folder))  # as when the script runs directly: shared helpers import
    try:
        runpy.run_path(str(script), run_name="__main__")
    finally:
        sys.path.remove(str(folder))
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("bench", help="run a benchmark script from benchmarks/ (JSON out)")
    p.add_argument("name", help="benchmark name, e.g. hexgrid, experts, irl, sac, baselines")
    p.add_argument("rest", nargs=argparse.REMAINDER, help="arguments passed to the benchmark")
    p.set_defaults(func=_run)

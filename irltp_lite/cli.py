"""The `irltp` command line (also `python -m irltp_lite`); sub-commands live in `irltp_lite.commands`."""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys
from collections.abc import Sequence

from irltp_lite import __version__, commands
from irltp_lite.errors import IrltpError


def build_parser() -> argparse.ArgumentParser:
    """Build the parser with every sub-command module found in `irltp_lite.commands`."""
    parser = argparse.ArgumentParser(
        prog="irltp",
        description="Learn UAV trajectory planning from expert demonstrations (IRL-TP).",
        epilog="Quick start: irltp reproduce --quick --out runs/quick",
    )
    parser.add_argument("--version", action="version", version=f"irltp_lite {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        importlib.import_module(f"{commands.__name__}.{info.name}").register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command; bad input exits 2 with a one-line reason on stderr."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except IrltpError as err:
        print(f"irltp: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("irltp: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    raise SystemExit(main())

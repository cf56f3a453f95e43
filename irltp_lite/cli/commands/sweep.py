"""`irltp sweep SPEC --out DIR`: run a resumable grid of cells locally or on Ray, then merge."""

from __future__ import annotations

import argparse
import sys


def _run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from irltp_lite.experiments.sweep import load_spec, run_sweep
    from irltp_lite.experiments.sweep.backends import make_backend

    spec = load_spec(args.spec, allow_import=args.allow_import)  # bad spec: exit 2 (cli.py)
    backend = make_backend(args.backend, args.workers, args.address)  # before any file
    bar: list[tqdm] = []

    def on_start(todo: int, skipped: int) -> None:
        print(
            f"sweep {spec.cell}: {todo + skipped} cells, {skipped} already done, "
            f"{todo} to run on {args.backend}",
            file=sys.stderr,
        )
        bar.append(tqdm(total=todo, unit="cell", disable=args.no_progress or None, file=sys.stderr))

    def on_result(cell, record) -> None:
        bar[0].update(1)
        if record["status"] != "ok":
            err = record["error"]
            bar[0].write(f"cell {cell.id} failed: {err['type']}: {err['message']}", file=sys.stderr)

    try:
        summary = run_sweep(
            spec,
            args.out,
            backend=backend,
            on_start=on_start,
            on_result=on_result,
        )
    finally:
        if bar:
            bar[0].close()
    print(
        f"sweep {spec.cell}: {summary.total} cells, {summary.skipped} skipped, "
        f"{summary.ran} ran, {summary.failed} failed in {summary.seconds:.1f} s; "
        f"results in {args.out}/summary.md"
    )
    if summary.failed:
        print(
            f"failed cells (see {args.out}/cells/<id>.json): {', '.join(summary.failed_ids)}",
            file=sys.stderr,
        )
        return 1
    return 0


RESUME_HINT = "finished cells are kept in --out: rerun the same command to run the rest"


def add_backend_flags(parser: argparse.ArgumentParser, what: str) -> None:
    """--backend, --address and --workers (sweep, reproduce, ablate)."""
    from irltp_lite.cli import args as cliargs

    parser.add_argument(
        "--backend",
        choices=("local", "ray"),
        default="local",
        help=f"run the {what} on a local process pool, or on a running Ray cluster "
        "(needs --address: no private Ray instance is started, it would listen on every "
        "network interface)",
    )
    parser.add_argument(
        "--address",
        default=None,
        help="Ray cluster to join, HOST:PORT of its head, or 'auto' (the cluster this node "
        "belongs to); unreachable: exit 2 within 5 s",
    )
    parser.add_argument(
        "--workers",
        type=cliargs.positive,
        default=None,
        help=f"parallel {what} (default: all cores)",
    )


def register(subparsers: argparse._SubParsersAction) -> None:
    from irltp_lite.cli import writes

    p = subparsers.add_parser(
        "sweep",
        help="run a grid of cells (seeds x methods x densities ...) locally or on Ray",
        description="Run every missing cell of a YAML/JSON sweep spec, write OUT/cells/<id>.json "
        "per cell, merge into OUT/summary.{md,csv,json,png}. Exit 1 if a cell failed, 2 on a "
        "bad spec, 130 when interrupted (finished cells are kept).",
    )
    p.add_argument("spec", help="sweep spec (.yaml, .yml or .json)")
    p.add_argument("--out", required=True, help="output folder (reused to resume)")
    add_backend_flags(p, "cells")
    p.add_argument(
        "--allow-import",
        action="store_true",
        help="let the spec name its cell as 'package.module:name', importing (running) that "
        "module; without it a spec may only name registered cells",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_run, resume_hint=RESUME_HINT, **writes("out"))

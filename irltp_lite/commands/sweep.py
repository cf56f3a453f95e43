"""`irltp sweep SPEC --out DIR`: run a resumable grid of cells locally or on Ray, then merge."""

from __future__ import annotations

import argparse
import sys


def _run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from irltp_lite.sweep import load_spec, run_sweep

    spec = load_spec(args.spec)  # bad spec -> InvalidInputError -> exit 2 (cli.py)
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
            backend=args.backend,
            workers=args.workers,
            address=args.address,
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


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "sweep",
        help="run a grid of cells (seeds x methods x densities ...) locally or on Ray",
        description="Run every missing cell of a YAML/JSON sweep spec, write OUT/cells/<id>.json "
        "per cell, merge into OUT/summary.{md,csv,json,png}. Exit 1 if a cell failed, 2 on a "
        "bad spec.",
    )
    p.add_argument("spec", help="sweep spec (.yaml, .yml or .json)")
    p.add_argument("--out", required=True, help="output folder (reused to resume)")
    p.add_argument("--backend", choices=("local", "ray"), default="local")
    p.add_argument(
        "--address",
        default=None,
        help="Ray cluster to join ('auto' = the cluster of this node); none starts "
        "a local Ray instance",
    )
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        help="worker processes / local Ray CPUs (default: all cores)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_run)

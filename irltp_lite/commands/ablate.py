"""`irltp ablate entropy|features|init [--quick] [--seed N] --out DIR`: IRL-TP ablation tables."""

from __future__ import annotations

import argparse
import dataclasses
import json


def _ablate(args: argparse.Namespace) -> int:
    import torch

    from irltp_lite.ablations import quick_setup, run_ablation, write_tables

    torch.set_num_threads(1)  # the budget is one core (DESIGN.md §8)
    setup, eval_cfg, base = quick_setup(args.seed, quick=args.quick)
    rows = run_ablation(
        args.kind, setup, eval_cfg, base=base, only=args.variant or None, progress=not args.json
    )
    meta = {
        "quick": args.quick,
        "seed": args.seed,
        "setup": dataclasses.asdict(setup),
        "eval": {k: v for k, v in dataclasses.asdict(eval_cfg).items() if k != "params"},
        "base_config": dataclasses.asdict(base),
        "density": eval_cfg.density,
    }
    paths = write_tables(rows, args.out, args.kind, meta)
    if args.json:
        print(
            json.dumps(
                {"kind": args.kind, "files": [str(p) for p in paths], "rows": rows}, default=str
            )
        )
    else:
        print(paths[0].read_text(encoding="utf-8"))
        print("written: " + ", ".join(str(p) for p in paths))
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("ablate", help="IRL-TP ablations (entropy, features, init)")
    p.add_argument("kind", choices=("entropy", "features", "init"), help="what to ablate")
    p.add_argument("--quick", action="store_true", help="small worlds and budgets (minutes)")
    p.add_argument("--seed", type=int, default=0, help="scenario, network and evaluation seed")
    p.add_argument("--out", required=True, help="folder for ablation_KIND.{md,csv,json}")
    p.add_argument("--variant", action="append", help="run only this variant (repeatable)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_ablate)

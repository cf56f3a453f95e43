"""What the course notebooks share: the run mode, and the "what you should see" reference cells.

A notebook picks its budgets with `by_mode` (quick for the tests, standard by default, full for
the paper's setup) and ends with `what_you_should_see`, which prints its own numbers beside the
committed reference run's (``notebooks/reference/<unit>.json``) and shows the reference figure.
``benchmarks/bench_notebooks.py --reference`` executes the notebooks with
``IRLTP_REFERENCE_OUT`` set, and the same call then writes the numbers and figure as the new
reference instead.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any, TypeVar

from irltp_lite.errors import InvalidInputError
from irltp_lite.infra.fileio import atomic_write, atomic_write_json

T = TypeVar("T")
MODES = ("quick", "standard", "full")
REFERENCE_OUT_ENV = "IRLTP_REFERENCE_OUT"


def run_mode() -> str:
    """``"quick"`` under ``IRLTP_QUICK=1``, ``"full"`` under ``IRLTP_FULL=1``, else ``"standard"``."""
    if os.environ.get("IRLTP_QUICK") == "1":
        return "quick"
    return "full" if os.environ.get("IRLTP_FULL") == "1" else "standard"


def by_mode(quick: T, standard: T, full: T | None = None) -> T:
    """The value for the current run mode (``full`` defaults to ``standard``)."""
    mode = run_mode()
    if mode == "quick":
        return quick
    return standard if mode == "standard" or full is None else full


def reference_path(unit: str, directory: str | os.PathLike = "reference") -> Path:
    """Where unit ``unit``'s reference numbers live (``<directory>/<unit>.json``)."""
    return Path(directory) / f"{unit}.json"


def load_reference(unit: str, directory: str | os.PathLike = "reference") -> dict[str, Any]:
    """The committed reference run of ``unit``.

    Raises:
        InvalidInputError: no reference file for ``unit`` in ``directory``.
    """
    path = reference_path(unit, directory)
    if not path.is_file():
        raise InvalidInputError(
            f"no reference for unit {unit!r} at {path}: run "
            f"`python benchmarks/bench_notebooks.py --reference --only {unit[:2]}`"
        )
    return json.loads(path.read_text())


def _format(value: float | None) -> str:
    if value is None:
        return "—"
    return f"{value:,.0f}" if abs(value) >= 100 else f"{value:.3g}"


def what_you_should_see(
    unit: str,
    numbers: Mapping[str, float],
    *,
    setup: Mapping[str, Any] | None = None,
    figure: Any = None,
    directory: str | os.PathLike = "reference",
) -> None:
    """Print this run's ``numbers`` beside the reference run's and show the reference figure.

    Under ``IRLTP_REFERENCE_OUT=DIR`` this run *becomes* the reference instead: its numbers,
    ``setup`` (the budgets that produced them), mode and date go to ``DIR/<unit>.json`` and
    ``figure`` (a matplotlib figure) to ``DIR/<unit>.png``.
    """
    out = os.environ.get(REFERENCE_OUT_ENV)
    mine = {k: round(float(v), 4) for k, v in numbers.items()}
    if out:
        record = {
            "unit": unit,
            "mode": run_mode(),
            "date": time.strftime("%Y-%m-%d", time.gmtime()),
            "command": (
                f"python benchmarks/bench_notebooks.py --mode {run_mode()} --reference --only {unit[:2]}"
            ),
            "setup": dict(setup or {}),
            "numbers": mine,
        }
        Path(out).mkdir(parents=True, exist_ok=True)
        if figure is not None:  # the figure first: a reference JSON always has its PNG
            atomic_write(
                Path(out) / f"{unit}.png",
                lambda f: figure.savefig(f, format="png", dpi=60, bbox_inches="tight"),
            )
        atomic_write_json(reference_path(unit, out), record)
        print(f"reference of {unit} written to {out}")
        return
    record = load_reference(unit, directory)
    ref = record["numbers"]
    width = max(len(k) for k in {**ref, **mine})
    label = f"reference ({record['mode']}, {record['date']})"
    print(f"{'':<{width}}  {label:>30}  {'yours (' + run_mode() + ')':>18}")
    for key in dict.fromkeys([*ref, *mine]):
        print(f"{key:<{width}}  {_format(ref.get(key)):>30}  {_format(mine.get(key)):>18}")
    png = Path(directory) / f"{unit}.png"
    if png.is_file():
        from IPython.display import Image, display

        display(Image(filename=str(png)))

"""What the course notebooks share: the run mode, and the "what you should see" reference cells.

A notebook picks its budgets with `by_mode` (quick for the tests, standard by default, full for
the paper's setup) and ends with `what_you_should_see`, which prints its own numbers beside the
committed reference runs' and shows their figures: the standard run's
(``notebooks/reference/<unit>.json`` and ``.png``, always there) and, for the units whose full
mode fits a session, the full run's (``<unit>.full.json`` and ``.full.png``).
``benchmarks/bench_notebooks.py --mode MODE --reference`` executes the notebooks with
``IRLTP_REFERENCE_OUT`` set, and the same call then writes the numbers and figure as the new
reference of that mode instead (and adds the run's measured time, `record_run_time`).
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


def reference_path(
    unit: str,
    directory: str | os.PathLike = "reference",
    mode: str = "standard",
    suffix: str = ".json",
) -> Path:
    """Where unit ``unit``'s reference run of ``mode`` lives: ``<directory>/<unit>.json`` (the
    standard or quick run) or ``<unit>.full.json`` (the full run); ``suffix=".png"`` its figure."""
    return Path(directory) / f"{unit}{'.full' if mode == 'full' else ''}{suffix}"


def load_reference(
    unit: str, directory: str | os.PathLike = "reference", mode: str = "standard"
) -> dict[str, Any]:
    """The committed reference run of ``unit`` in ``mode``.

    Raises:
        InvalidInputError: no reference file for ``unit`` and ``mode`` in ``directory``.
    """
    path = reference_path(unit, directory, mode)
    if not path.is_file():
        raise InvalidInputError(
            f"no {mode} reference for unit {unit!r} at {path}: run "
            f"`python benchmarks/bench_notebooks.py --mode {mode} --reference --only {unit[:2]}`"
        )
    return json.loads(path.read_text())


def record_run_time(path: str | os.PathLike, seconds: float, cpu_seconds: float) -> None:
    """Add the measured time of the notebook run that wrote the reference ``path`` to it
    (``run_seconds``: wall, ``run_cpu_seconds``: the kernel and its children)."""
    record = json.loads(Path(path).read_text())
    record |= {"run_seconds": round(seconds), "run_cpu_seconds": round(cpu_seconds)}
    atomic_write_json(Path(path), record)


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
    """Print this run's ``numbers`` beside the reference runs' and show the reference figures.

    The standard reference is required; the full run's column and figure appear where the unit
    has one (``<unit>.full.json``). Under ``IRLTP_REFERENCE_OUT=DIR`` this run *becomes* the
    reference of its mode instead: its numbers, ``setup`` (the budgets that produced them), mode
    and date go to ``DIR/<unit>[.full].json`` and ``figure`` (a matplotlib figure) to
    ``DIR/<unit>[.full].png``.
    """
    out = os.environ.get(REFERENCE_OUT_ENV)
    mode = run_mode()
    mine = {k: round(float(v), 4) for k, v in numbers.items()}
    if out:
        record = {
            "unit": unit,
            "mode": mode,
            "date": time.strftime("%Y-%m-%d", time.gmtime()),
            "command": (
                f"python benchmarks/bench_notebooks.py --mode {mode} --reference --only {unit[:2]}"
            ),
            "setup": dict(setup or {}),
            "numbers": mine,
        }
        Path(out).mkdir(parents=True, exist_ok=True)
        if figure is not None:  # the figure first: a reference JSON always has its PNG
            atomic_write(
                reference_path(unit, out, mode, ".png"),
                lambda f: figure.savefig(f, format="png", dpi=60, bbox_inches="tight"),
            )
        atomic_write_json(reference_path(unit, out, mode), record)
        print(f"{mode} reference of {unit} written to {out}")
        return
    records = [load_reference(unit, directory)]
    if reference_path(unit, directory, "full").is_file():
        records.append(load_reference(unit, directory, "full"))
    columns = [record["numbers"] for record in records] + [mine]
    labels = [_label(record) for record in records] + [f"yours ({mode})"]
    width = max(len(k) for column in columns for k in column)
    col = max(len(label) for label in labels)
    print(f"{'':<{width}}" + "".join(f"  {label:>{col}}" for label in labels))
    for key in dict.fromkeys(k for column in columns for k in column):
        print(f"{key:<{width}}" + "".join(f"  {_format(c.get(key)):>{col}}" for c in columns))
    for record in records:
        png = reference_path(unit, directory, record["mode"], ".png")
        if png.is_file():
            from IPython.display import Image, display

            print(f"figure of the {_label(record)}:")
            display(Image(filename=str(png)))


def _label(record: Mapping[str, Any]) -> str:
    """``reference (standard, 2026-12-17)``; a full run adds its measured CPU time."""
    cpu = record.get("run_cpu_seconds")
    took = f", {cpu / 60:.0f} min CPU" if record["mode"] == "full" and cpu else ""
    return f"reference ({record['mode']}, {record['date']}{took})"

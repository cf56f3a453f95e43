"""Resumable sweeps over a grid of runs (methods × densities × seeds × ablations of IRL-TP §4).

`run_sweep` expands a spec into cells, skips those whose result file is already valid, runs the
rest on a backend (local process pool or Ray), writes each ``OUT/cells/<id>.json`` atomically as
its record comes back, and merges every result into ``OUT/summary.{md,csv,json,png}``::

    from irltp_lite.experiments.sweep import load_spec, run_sweep
    summary = run_sweep(load_spec("sweep.yaml"), "runs/sweep1", backend="local", workers=2)

A result file holds ``{"schema", "id", "cell", "params", "status", "result", "seconds", "error",
"host", "pid", "finished"}``; ``status`` is ``"ok"`` or ``"error"`` (with the error's type,
message and traceback). Only ``ok`` files whose cell name and params match are skipped, so a
rerun retries failures and recomputes cells whose spec changed.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from irltp_lite.experiments.sweep.backends import make_backend
from irltp_lite.experiments.sweep.cells import cell_module
from irltp_lite.experiments.sweep.merge import write_summary
from irltp_lite.experiments.sweep.results import (
    SCHEMA,
    is_done,
    read_result,
    result_path,
    write_result,
)
from irltp_lite.experiments.sweep.spec import (
    Cell,
    SweepSpec,
    cell_id,
    expand,
    load_spec,
    parse_spec,
)
from irltp_lite.infra.outlock import output_lock

__all__ = [
    "Cell",
    "SweepSpec",
    "SweepSummary",
    "cell_id",
    "expand",
    "load_spec",
    "parse_spec",
    "is_done",
    "pending_cells",
    "read_result",
    "result_path",
    "run_sweep",
    "write_result",
]


@dataclass(frozen=True)
class SweepSummary:
    """What a `run_sweep` call did."""

    total: int
    """Cells in the grid."""
    skipped: int
    """Cells already done (valid ``ok`` result file with matching params)."""
    ran: int
    """Cells run by this call."""
    failed: int
    """Cells run by this call that raised (their files hold the error)."""
    seconds: float
    """Wall-clock time of this call."""
    failed_ids: tuple[str, ...] = ()
    """Ids of the failed cells, sorted."""

    @property
    def ok(self) -> bool:
        return self.failed == 0


def pending_cells(spec: SweepSpec, out_dir: str | Path) -> tuple[list[Cell], list[Cell]]:
    """Split the grid into ``(done, todo)`` by the result files under ``out_dir``."""
    done, todo = [], []
    for cell in expand(spec):
        ok = is_done(read_result(result_path(out_dir, cell.id)), spec.cell, cell)
        (done if ok else todo).append(cell)
    return done, todo


def run_sweep(
    spec: SweepSpec,
    out_dir: str | Path,
    *,
    backend: str | Any = "local",
    workers: int | None = None,
    address: str | None = None,
    on_start: Callable[[int, int], None] | None = None,
    on_result: Callable[[Cell, dict[str, Any]], None] | None = None,
    merge: bool = True,
) -> SweepSummary:
    """Run every missing cell of ``spec``, write its record, then merge all results.

    Args:
        spec: a validated spec (`load_spec` / `parse_spec`).
        out_dir: output folder; ``cells/`` and ``summary.*`` are written inside. One driver per
            folder at a time: a second gets `outlock.OutputLockedError` naming the first's PID.
        backend: ``"local"``, ``"ray"`` or an object with the `backends.Backend` ``run`` method.
        workers: worker processes (local) or CPUs of a local Ray instance; default: all cores.
        address: Ray cluster address (``"auto"`` joins the cluster this node belongs to).
        on_start: called once with ``(n_todo, n_skipped)`` before running (progress bars).
        on_result: called with ``(cell, record)`` after each record is written.
        merge: write the merged tables and plot at the end.

    Returns:
        A `SweepSummary`; failed cells do not raise, they are counted there.
    """

    start = time.perf_counter()
    runner = make_backend(backend, workers, address) if isinstance(backend, str) else backend
    out_dir = Path(out_dir)
    with output_lock(out_dir):
        return _run_locked(spec, out_dir, runner, on_start, on_result, merge, start)


def _run_locked(
    spec: SweepSpec,
    out_dir: Path,
    runner: Any,
    on_start: Callable[[int, int], None] | None,
    on_result: Callable[[Cell, dict[str, Any]], None] | None,
    merge: bool,
    start: float,
) -> SweepSummary:
    """`run_sweep` once its folder's lock is held."""

    (out_dir / "cells").mkdir(parents=True, exist_ok=True)
    for stale in (out_dir / "cells").glob(".*.tmp"):  # left by a killed driver mid-write
        stale.unlink(missing_ok=True)
    write_result(out_dir / "spec.json", spec.to_dict())
    done, todo = pending_cells(spec, out_dir)
    if on_start is not None:
        on_start(len(todo), len(done))
    failed = []
    for cell, outcome in runner.run(todo, spec.cell, cell_module(spec.cell), spec.resources):
        record = {
            "schema": SCHEMA,
            "id": cell.id,
            "cell": spec.cell,
            "params": cell.params,
            **outcome,
            "finished": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        }
        write_result(result_path(out_dir, cell.id), record)
        if record["status"] != "ok":
            failed.append(cell.id)
        if on_result is not None:
            on_result(cell, record)
    if merge:
        write_summary(out_dir, spec)
    return SweepSummary(
        len(done) + len(todo),
        len(done),
        len(todo),
        len(failed),
        time.perf_counter() - start,
        tuple(sorted(failed)),
    )

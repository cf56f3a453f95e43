"""A sweep cell's result file ``OUT/cells/<id>.json``: where it lives, atomic writes, reads, and
whether it already holds a valid result (so a rerun skips it)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from irltp_lite.experiments.sweep.spec import Cell
from irltp_lite.infra.fileio import atomic_write_text

SCHEMA = 1
"""Version of the result-file layout (its ``"schema"`` key)."""


def result_path(out_dir: str | Path, cid: str) -> Path:
    """Where the record of cell ``cid`` lives: ``OUT/cells/<id>.json``."""
    return Path(out_dir) / "cells" / f"{cid}.json"


def write_result(path: Path, record: dict[str, Any]) -> None:
    """Write JSON atomically (`irltp_lite.infra.fileio.atomic_write`: no temp file survives a failed
    write, e.g. a full disk)."""

    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, json.dumps(record, indent=1, sort_keys=True))


def read_result(path: Path) -> dict[str, Any] | None:
    """The record in ``path``, or None when missing, unreadable or not a JSON object."""
    try:
        record = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return record if isinstance(record, dict) else None


def is_done(record: dict[str, Any] | None, cell_name: str, cell: Cell) -> bool:
    """True when ``record`` is an ``ok`` result of ``cell_name`` with exactly ``cell``'s params."""
    return (
        record is not None
        and record.get("status") == "ok"
        and record.get("cell") == cell_name
        and record.get("params") == cell.params
        and isinstance(record.get("result"), dict)
    )

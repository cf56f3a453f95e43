"""Time every course notebook headless in one run mode (issue 16): the syllabus's unit times.

Each ``notebooks/NN_*.ipynb`` (and, with ``--exercises``, each ``exercises/exNN_*.ipynb``)
is executed by nbclient in its own folder, one at a time, with ``IRLTP_QUICK=1`` (``quick``),
neither variable (``standard``, the default) or ``IRLTP_FULL=1`` (``full``). Prints JSON:
wall seconds per notebook, its status, the mode, and the machine's load average at the start
(the times are wall-clock: on a shared machine they are upper bounds).

Usage: ``python benchmarks/bench_notebooks.py [--mode quick|standard|full] [--only 03 06]
[--exercises] [--timeout S]``.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MODES = {"quick": {"IRLTP_QUICK": "1"}, "standard": {}, "full": {"IRLTP_FULL": "1"}}


def kernel_env(mode: str) -> dict[str, str]:
    """The kernel's environment for ``mode``: the run-mode variables, inline figures, 1 thread."""
    env = {k: v for k, v in os.environ.items() if k not in ("IRLTP_QUICK", "IRLTP_FULL")}
    env.pop("MPLBACKEND", None)
    env.update(MODES[mode])
    env.setdefault("OMP_NUM_THREADS", "1")
    env.setdefault("MKL_NUM_THREADS", "1")
    return env


def time_notebook(path: Path, mode: str, timeout: int) -> dict[str, object]:
    """Execute one notebook; its wall seconds and ``ok`` or the error's first line."""
    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(
        nb,
        kernel_name="python3",
        timeout=timeout,
        resources={"metadata": {"path": str(path.parent)}},
    )
    t0 = time.perf_counter()
    try:
        client.execute(env=kernel_env(mode))
        status = "ok"
    except Exception as exc:  # noqa: BLE001 - report every failure, keep timing the others
        status = f"{type(exc).__name__}: {str(exc).strip().splitlines()[-1][:200]}"
    return {"seconds": round(time.perf_counter() - t0, 1), "status": status}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mode", choices=tuple(MODES), default="standard")
    ap.add_argument("--only", nargs="*", default=None, help="notebook numbers, e.g. 03 06")
    ap.add_argument("--exercises", action="store_true", help="time the exercise notebooks too")
    ap.add_argument("--timeout", type=int, default=1800, help="seconds per cell")
    args = ap.parse_args()
    paths = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
    if args.exercises:
        paths += sorted((ROOT / "exercises").glob("ex[0-9][0-9]_*.ipynb"))
    if args.only is not None:
        paths = [p for p in paths if p.name.lstrip("ex")[:2] in args.only]
    load = os.getloadavg()[0]
    times = {p.stem: time_notebook(p, args.mode, args.timeout) for p in paths}
    print(
        json.dumps(
            {
                "mode": args.mode,
                "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
                "cpu_count": os.cpu_count(),
                "load_average_at_start": round(load, 1),
                "notebooks": times,
            },
            indent=1,
        )
    )


if __name__ == "__main__":
    main()

"""Where sweep cells run: a local process pool, or Ray tasks on a local or multi-node cluster.

Both backends run `run_cell` in worker processes and hand its record back to the driver, which
alone writes result files (so a cluster needs no shared filesystem). One worker runs one cell at
a time with one torch/OpenMP thread per reserved CPU, so cells of a 2-core machine do not fight
over cores. Ray (https://docs.ray.io) is an optional dependency imported only by `RayBackend`.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import socket
import sys
import time
import traceback
from collections.abc import Iterator, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Any, Protocol

from irltp_lite.errors import InvalidInputError, IrltpError
from irltp_lite.sweep.spec import Cell, Resources

__all__ = ["Backend", "LocalBackend", "RayBackend", "make_backend", "run_cell", "thread_env"]

THREAD_VARS = ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS")


class Backend(Protocol):
    """Runs cells and yields ``(cell, record)`` in completion order."""

    def run(
        self, cells: Sequence[Cell], cell_name: str, module: str, resources: Resources
    ) -> Iterator[tuple[Cell, dict[str, Any]]]: ...


def thread_env(threads: int) -> dict[str, str]:
    """Environment variables capping OpenMP/MKL/OpenBLAS (hence torch and numpy) at ``threads``."""
    return {name: str(threads) for name in THREAD_VARS}


def _limit_threads(threads: int) -> None:
    os.environ.update(thread_env(threads))
    if "torch" in sys.modules:  # torch imported later reads OMP_NUM_THREADS itself
        sys.modules["torch"].set_num_threads(threads)


def _error(err: BaseException) -> dict[str, str]:
    return {
        "type": type(err).__name__,
        "message": str(err),
        "traceback": "".join(traceback.format_exception(err)),
    }


def _clean(result: Any) -> dict[str, Any]:
    """A cell's return value as JSON data (numpy scalars -> Python numbers)."""
    if not isinstance(result, Mapping):
        raise TypeError(
            f"a cell must return a mapping of metric -> value, got {type(result).__name__}"
        )
    out = {}
    for key, value in result.items():
        if hasattr(value, "item") and getattr(value, "ndim", 1) == 0:
            value = value.item()  # numpy / torch scalar
        if not isinstance(value, str | int | float | bool) and value is not None:
            raise TypeError(
                f"metric {key!r} must be a number, string, bool or None, got {type(value).__name__}"
            )
        out[str(key)] = value
    return out


def run_cell(
    cell_name: str, module: str, params: dict[str, Any], threads: int = 1
) -> dict[str, Any]:
    """Run one cell in this process and return its record; never raises for a cell's failure.

    Returns:
        ``{"status": "ok"|"error", "result": dict|None, "error": None|{type, message,
        traceback}, "started": float (Unix time), "seconds": float (wall), "cpu_seconds": float (this process's CPU time; below
        ``seconds`` when the cell waited for a core), "host": str, "pid": int}``.
    """
    _limit_threads(threads)
    started, start, cpu_start = time.time(), time.perf_counter(), time.process_time()
    try:
        from irltp_lite.sweep.cells import get_cell

        func = get_cell(cell_name, module)
        _limit_threads(threads)  # the cell's module may have imported torch
        result, status, error = _clean(func(**params)), "ok", None
    except Exception as err:  # a failing cell is recorded, never fatal to the sweep
        result, status, error = None, "error", _error(err)
    return {
        "status": status,
        "result": result,
        "error": error,
        "started": started,
        "seconds": time.perf_counter() - start,
        "cpu_seconds": time.process_time() - cpu_start,
        "host": socket.gethostname(),
        "pid": os.getpid(),
    }


def _lost(err: BaseException) -> dict[str, Any]:
    """Record for a cell whose worker died (crash, kill, lost node) before returning."""
    return {
        "status": "error",
        "result": None,
        "error": _error(err),
        "started": time.time(),
        "seconds": 0.0,
        "cpu_seconds": 0.0,
        "host": socket.gethostname(),
        "pid": os.getpid(),
    }


@contextlib.contextmanager
def _environ(values: dict[str, str]) -> Iterator[None]:
    old = {k: os.environ.get(k) for k in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for key, value in old.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


class LocalBackend:
    """A `concurrent.futures.ProcessPoolExecutor` of ``workers`` spawned processes.

    Spawned (not forked) workers start clean on every platform, inherit the thread caps before
    numpy/torch are imported, and never copy the driver's threads (tqdm's monitor).
    """

    def __init__(self, workers: int | None = None) -> None:
        self.workers = workers or os.cpu_count() or 1
        if self.workers < 1:
            raise InvalidInputError(f"--workers must be >= 1, got {workers}")

    def run(
        self, cells: Sequence[Cell], cell_name: str, module: str, resources: Resources
    ) -> Iterator[tuple[Cell, dict[str, Any]]]:
        if not cells:
            return
        threads = max(1, int(resources.num_cpus))
        workers = min(self.workers, len(cells))
        with (
            _environ(thread_env(threads)),
            ProcessPoolExecutor(
                workers,
                mp_context=multiprocessing.get_context("spawn"),
                initializer=_limit_threads,
                initargs=(threads,),
            ) as pool,
        ):
            futures = {
                pool.submit(run_cell, cell_name, module, c.params, threads): c for c in cells
            }
            try:
                pending = set(futures)
                while pending:
                    done, pending = wait(pending, return_when=FIRST_COMPLETED)
                    for fut in sorted(done, key=lambda f: futures[f].id):
                        err = fut.exception()
                        yield futures[fut], (_lost(err) if err else fut.result())
            finally:
                pool.shutdown(wait=True, cancel_futures=True)


class RayBackend:
    """Each cell a Ray task reserving ``resources`` (CPUs, optional GPUs).

    ``address=None`` starts a local Ray instance with ``workers`` CPUs (default: all cores);
    ``address="auto"`` (or ``"HOST:6379"``) joins a running cluster, where ``workers``, if given,
    caps the number of cells in flight. An already initialised Ray (e.g. in a notebook) is used
    as it is and left running.
    """

    def __init__(self, workers: int | None = None, address: str | None = None) -> None:
        if workers is not None and workers < 1:
            raise InvalidInputError(f"--workers must be >= 1, got {workers}")
        self.workers, self.address = workers, address

    def _init(self, ray: Any, threads: int) -> bool:
        """Start or join Ray unless already initialised; True when this call started it."""
        if ray.is_initialized():
            return False
        runtime_env = {"env_vars": thread_env(threads)}
        if self.address:
            try:
                ray.init(address=self.address, runtime_env=runtime_env)
            except ConnectionError as err:  # no cluster there: say so in one line
                raise IrltpError(f"cannot join the Ray cluster at {self.address!r}: {err}") from err
        else:
            ray.init(
                address="local",
                num_cpus=self.workers or os.cpu_count(),
                include_dashboard=False,
                runtime_env=runtime_env,
            )
        return True

    def run(
        self, cells: Sequence[Cell], cell_name: str, module: str, resources: Resources
    ) -> Iterator[tuple[Cell, dict[str, Any]]]:
        try:
            import ray
        except ImportError as err:
            raise IrltpError("the ray backend needs Ray: pip install 'irltp_lite[ray]'") from err
        if not cells:
            return
        threads = max(1, int(resources.num_cpus))
        started = self._init(ray, threads)
        # max_retries: rerun once if the worker or its node dies; a cell's own exception is
        # caught by run_cell and recorded, never retried.
        task = ray.remote(num_cpus=resources.num_cpus, num_gpus=resources.num_gpus, max_retries=1)(
            run_cell
        )
        window = self.workers if (self.address and self.workers) else len(cells)
        queue, in_flight = list(cells), {}
        try:
            while queue or in_flight:
                while queue and len(in_flight) < window:
                    cell = queue.pop(0)
                    ref = task.options(name=f"sweep:{cell.id}").remote(
                        cell_name, module, cell.params, threads
                    )
                    in_flight[ref] = cell
                done, _ = ray.wait(list(in_flight), num_returns=1)
                for ref in done:
                    cell = in_flight.pop(ref)
                    try:
                        record = ray.get(ref)
                    except Exception as err:  # the worker or its node died
                        record = _lost(err)
                    yield cell, record
        finally:
            for ref in in_flight:
                ray.cancel(ref, force=True)
            if started:
                ray.shutdown()


def make_backend(name: str, workers: int | None = None, address: str | None = None) -> Backend:
    """``"local"`` -> `LocalBackend`, ``"ray"`` -> `RayBackend`; ``address`` only for Ray."""
    if name == "local":
        if address:
            raise InvalidInputError("--address is only for --backend ray")
        return LocalBackend(workers)
    if name == "ray":
        return RayBackend(workers, address)
    raise InvalidInputError(f"unknown backend {name!r}; use 'local' or 'ray'")

"""Timing helper shared by the benchmark scripts (imported as ``timing``: the scripts' folder is
on ``sys.path`` whether they run directly or through ``irltp bench``)."""

from __future__ import annotations

import time
from collections.abc import Callable


def best_of(fn: Callable[[], object], repeat: int) -> tuple[float, float]:
    """Fastest wall and CPU time of ``repeat`` calls (the least disturbed by other processes)."""
    wall, cpu = [], []
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return min(wall), min(cpu)

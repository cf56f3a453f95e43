"""Memory budgets stated before a run starts (IRL-TP Alg. 1: the SAC replay buffer D).

The replay buffer is the one allocation of a training run that grows with a hyper-parameter
(``buffer_size``): ``capacity · (2·obs_dim + act_dim + 2) · 4`` bytes (`rl.buffer.ReplayBuffer`).
`check_memory` compares what a run needs with what the machine can give (``MemAvailable`` of
``/proc/meminfo``, else physical memory from ``os.sysconf``) and refuses, in one line naming both
numbers, a run that cannot fit, before anything is allocated or written.
"""

from __future__ import annotations

import os
from pathlib import Path

from irltp_lite.errors import InvalidInputError

FLOAT32_BYTES = 4
DEFAULT_FRACTION = 0.8
"""Share of the available memory one run may claim (the rest: interpreter, torch, the OS)."""


class ResourceError(InvalidInputError):
    """A run asks for more memory (or another resource) than the machine can give."""


def available_memory_bytes(meminfo: str | os.PathLike = "/proc/meminfo") -> int:
    """Bytes the machine can give a new allocation now.

    ``MemAvailable`` from ``/proc/meminfo`` (Linux), else total physical memory from
    ``os.sysconf('SC_PHYS_PAGES') · os.sysconf('SC_PAGE_SIZE')``.
    """
    try:
        for line in Path(meminfo).read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024  # the file counts kiB
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_PHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):  # not POSIX: no limit we can state
        return 2**63 - 1


def replay_buffer_nbytes(obs_dim: int, act_dim: int, capacity: int) -> int:
    """Bytes of a `ReplayBuffer` of ``capacity`` rows ``[obs | action | next_obs | r | done]``."""
    return int(capacity) * (2 * int(obs_dim) + int(act_dim) + 2) * FLOAT32_BYTES


def format_bytes(n: float) -> str:
    """``1536`` → ``"1.5 KiB"``."""
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if abs(n) < 1024 or unit == "PiB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1024
    raise AssertionError("unreachable")


def check_memory(
    needed: int,
    what: str,
    *,
    available: int | None = None,
    fraction: float = DEFAULT_FRACTION,
) -> int:
    """Raise `ResourceError` when ``needed`` bytes exceed ``fraction`` of the available memory.

    Args:
        needed: bytes the run will allocate.
        what: the allocation, named in the message (e.g. ``"SAC replay buffer (10^6 x 39)"``).
        available: bytes available (default: `available_memory_bytes`).
        fraction: share of ``available`` one run may use.

    Returns:
        ``needed`` (so it can be reported).
    """
    avail = available_memory_bytes() if available is None else int(available)
    if needed > fraction * avail:
        raise ResourceError(
            f"{what} needs {needed} bytes ({format_bytes(needed)}) but only {avail} bytes "
            f"({format_bytes(avail)}) are available ({fraction:.0%} usable); lower buffer_size"
        )
    return int(needed)


def check_sac_memory(config, obs_dim: int, act_dim: int, *, available: int | None = None) -> int:
    """`check_memory` for the replay buffer of a SAC agent with ``config`` (an `SACConfig`).

    Returns:
        The buffer's bytes.
    """
    rows, width = config.buffer_size, 2 * obs_dim + act_dim + 2
    needed = replay_buffer_nbytes(obs_dim, act_dim, rows)
    return check_memory(
        needed, f"SAC replay buffer ({rows} transitions x {width} float32)", available=available
    )

"""Memory and size budgets stated before a run starts (IRL-TP Alg. 1: the SAC replay buffer D,
the networks, the grids).

A SAC agent's allocations grow with its hyper-parameters: the replay buffer
(``capacity · (2·obs_dim + act_dim + 2) · 4`` bytes, `rl.buffer.ReplayBuffer`), the networks
(`sac_network_nbytes`: weights, gradients, Adam moments and target critics) and the mini-batch
(`sac_batch_nbytes`). `check_memory` compares what a run needs with what the machine can give
(``MemAvailable`` of ``/proc/meminfo``, else physical memory from ``os.sysconf``) and refuses, in
one line naming both numbers, a run that cannot fit, before anything is allocated or written.

Sizes with no memory story of their own have documented caps (`check_count`, `check_grid`):
`MAX_GRID_CELLS` cells per hex grid, `MAX_DEMONSTRATIONS` expert flights per call.
"""

from __future__ import annotations

import os
from pathlib import Path

from irltp_lite.errors import InvalidInputError

FLOAT32_BYTES = 4
DEFAULT_FRACTION = 0.8
"""Share of the available memory one run may claim (the rest: interpreter, torch, the OS)."""


MAX_GRID_CELLS = 1_000_000
"""Most cells of one hex grid (the paper's worlds have 500; a dataset case has ~100)."""
MAX_DEMONSTRATIONS = 1_000_000
"""Most expert demonstrations one ``experts generate`` makes (the paper uses 500)."""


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
    hint: str = "lower buffer_size",
) -> int:
    """Raise `ResourceError` when ``needed`` bytes exceed ``fraction`` of the available memory.

    Args:
        needed: bytes the run will allocate.
        what: the allocation, named in the message (e.g. ``"SAC replay buffer (10^6 x 39)"``).
        available: bytes available (default: `available_memory_bytes`).
        fraction: share of ``available`` one run may use.
        hint: what to lower, appended to the message.

    Returns:
        ``needed`` (so it can be reported).
    """
    avail = available_memory_bytes() if available is None else int(available)
    if needed > fraction * avail:
        raise ResourceError(
            f"{what} needs {needed} bytes ({format_bytes(needed)}) but only {avail} bytes "
            f"({format_bytes(avail)}) are available ({fraction:.0%} usable); {hint}"
        )
    return int(needed)


def mlp_params(sizes: list[int]) -> int:
    """Weights and biases of a fully connected net with layer sizes ``sizes`` (in, …, out)."""
    return sum((a + 1) * b for a, b in zip(sizes[:-1], sizes[1:], strict=False))


def sac_network_nbytes(obs_dim: int, act_dim: int, hidden: tuple[int, ...]) -> int:
    """Bytes of a SAC agent's networks: the actor (obs → hidden → 2·act) and two critics
    (obs + act → hidden → 1), each as weights + gradients + two Adam moments, plus the two
    target critics (weights only); float32."""
    actor = mlp_params([obs_dim, *hidden, 2 * act_dim])
    critic = 2 * mlp_params([obs_dim + act_dim, *hidden, 1])
    return (4 * actor + 5 * critic) * FLOAT32_BYTES


def sac_batch_nbytes(obs_dim: int, act_dim: int, hidden: tuple[int, ...], batch: int) -> int:
    """Bytes of one gradient step's mini-batch: the sampled rows, and the activations and their
    gradients of the actor and both critics (three forward passes each kept for backward)."""
    rows = (2 * obs_dim + act_dim + 2) * 2  # the sample array and its torch copy
    activations = 2 * 3 * 3 * sum(hidden)  # values + gradients, 3 nets, 3 passes
    return int(batch) * (rows + activations) * FLOAT32_BYTES


def check_sac_memory(config, obs_dim: int, act_dim: int, *, available: int | None = None) -> int:
    """`check_memory` for a SAC agent with ``config`` (an `SACConfig`): the replay buffer, then
    the networks (``hidden_sizes``), then buffer + networks + mini-batch together.

    Returns:
        The buffer's bytes.
    """
    avail = available_memory_bytes() if available is None else int(available)
    rows, width = config.buffer_size, 2 * obs_dim + act_dim + 2
    needed = replay_buffer_nbytes(obs_dim, act_dim, rows)
    check_memory(
        needed, f"SAC replay buffer ({rows} transitions x {width} float32)", available=avail
    )
    hidden = tuple(config.hidden_sizes)
    nets = sac_network_nbytes(obs_dim, act_dim, hidden)
    check_memory(
        nets, f"SAC networks (hidden {list(hidden)})", available=avail, hint="lower hidden_sizes"
    )
    batch = sac_batch_nbytes(obs_dim, act_dim, hidden, config.batch_size)
    check_memory(
        needed + nets + batch,
        f"SAC buffer, networks and mini-batch of {config.batch_size}",
        available=avail,
        hint="lower batch_size, hidden_sizes or buffer_size",
    )
    return needed


def check_count(value: int, limit: int, what: str) -> int:
    """Raise `ResourceError` when ``value`` exceeds the documented ``limit`` of ``what``."""
    if value > limit:
        raise ResourceError(f"{what} {value} exceeds the limit of {limit}")
    return value


def check_grid(shape, what: str = "grid shape") -> int:
    """The number of cells of ``shape``, or `ResourceError` beyond `MAX_GRID_CELLS`."""
    cells = 1
    for n in shape:
        cells *= max(int(n), 0)
    if cells > MAX_GRID_CELLS:
        raise ResourceError(
            f"{what} {tuple(int(n) for n in shape)} has {cells} cells, more than the limit of "
            f"{MAX_GRID_CELLS}"
        )
    return cells

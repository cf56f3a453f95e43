"""Checked argparse value types: a bad flag value fails while parsing, in one line naming it.

Each factory returns a ``type=`` callable for `argparse`; its `argparse.ArgumentTypeError`
becomes ``irltp: error: CMD: argument --flag: why`` (exit 2, `irltp_lite.cli`). Integers accept
only integer text (``1e23`` and ``-1`` are not seeds), floats must be finite (``nan``, ``inf``)
and inside the stated range.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable

SEED_MAX = 2**32 - 1
"""Largest seed (numpy's ``SeedSequence`` entropy of one 32-bit word, gymnasium's reset seed)."""


def integer(low: int | None = 0, high: int | None = None) -> Callable[[str], int]:
    """An integer in ``[low, high]`` (either bound may be None: unbounded)."""

    def parse(text: str) -> int:
        try:
            value = int(text, 10)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be an integer, got {text!r}") from None
        if (low is not None and value < low) or (high is not None and value > high):
            lo = "-inf" if low is None else low
            hi = "inf" if high is None else high
            raise argparse.ArgumentTypeError(f"must lie in [{lo}, {hi}], got {value}")
        return value

    parse.__name__ = "integer"
    return parse


def number(
    low: float | None = None,
    high: float | None = None,
    *,
    low_open: bool = False,
) -> Callable[[str], float]:
    """A finite float in ``[low, high]`` (``(low, high]`` with ``low_open``)."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
        below = low is not None and (value <= low if low_open else value < low)
        if below or (high is not None and value > high):
            left = "(" if low_open else "["
            lo = "-inf" if low is None else f"{low:g}"
            hi = "inf" if high is None else f"{high:g}"
            raise argparse.ArgumentTypeError(f"must lie in {left}{lo}, {hi}], got {text}")
        return value

    parse.__name__ = "number"
    return parse


seed = integer(0, SEED_MAX)
"""A seed in [0, 2^32 − 1]."""
positive = integer(1)
"""An integer >= 1."""
non_negative = integer(0)
"""An integer >= 0."""
positive_number = number(0.0, low_open=True)
"""A finite float > 0."""


def density(text: str) -> str | float:
    """A preset name (``simple``, ``medium``, ``dense``) or a finite number rho in [0, 1]."""
    try:
        value = float(text)
    except ValueError:
        return text  # a name: `world.resolve_density` says which names exist
    if not math.isfinite(value) or not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"rho must lie in [0, 1], got {text}")
    return value

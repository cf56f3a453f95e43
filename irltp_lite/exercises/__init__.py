"""Checkers behind `exercises/`: each compares a student's function with the package on random
inputs and raises `ExerciseFailed` with a specific hint (Spinning Up style).

Use from a notebook or a shell::

    from irltp_lite.exercises import check
    check("hex_round", my_cube_round)          # prints "hex_round: passed (200 random cases)"

    python -m irltp_lite.exercises exercises/ex01_hex.py   # checks every exercise in the file
"""

from __future__ import annotations

from irltp_lite.exercises.core import CHECKERS, ExerciseFailed, check, check_file, check_namespace

__all__ = ["CHECKERS", "ExerciseFailed", "check", "check_file", "check_namespace"]

"""Every solution passes its checker; every stub fails it with the intended hint."""

from pathlib import Path

import numpy as np
import pytest

from irltp_lite.exercises import ExerciseFailed, check, check_file
from irltp_lite.exercises.core import load_module

EXERCISES = Path(__file__).resolve().parents[1] / "exercises"
STUBS = sorted(EXERCISES.glob("ex[0-9][0-9]_*.py"))


def test_there_are_exercises():
    assert STUBS, f"no exercises found in {EXERCISES}"


@pytest.mark.parametrize("stub", STUBS, ids=lambda p: p.stem)
def test_solution_passes(stub):
    solution = EXERCISES / "solutions" / stub.name
    assert solution.exists(), f"{stub.name} has no solution"
    assert all("passed" in m for m in check_file(solution))


@pytest.mark.parametrize("stub", STUBS, ids=lambda p: p.stem)
def test_stub_fails_with_the_intended_hint(stub):
    module = load_module(stub)
    hint = getattr(module, "STUB_HINT", "YOUR CODE HERE")
    with pytest.raises(ExerciseFailed, match=hint):
        check_file(stub)


def test_hex_round_hints_name_the_mistake():
    with pytest.raises(ExerciseFailed, match="breaks q \\+ r \\+ s = 0"):
        check("hex_round", lambda f: np.floor(np.asarray(f) + 0.5).astype(int))
    with pytest.raises(ExerciseFailed, match="LARGEST|largest"):

        def fix_first(f):  # always recomputes q, whatever rounded worst
            r = np.floor(np.asarray(f) + 0.5)
            r[0] = -(r[1] + r[2])
            return r.astype(int)

        check("hex_round", fix_first)


def test_hex_distance_hint_for_the_missing_half():
    with pytest.raises(ExerciseFailed, match="divide by 2"):
        check("hex_distance", lambda a, b: int(np.abs(a - b).sum()))

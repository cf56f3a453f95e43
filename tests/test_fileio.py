"""Atomic writes leave the old file or the new one, never a half-written one or debris."""

import json

import pytest

from irltp_lite.errors import InvalidInputError
from irltp_lite.infra.fileio import atomic_write, atomic_write_json, atomic_write_text


def test_write_and_replace(tmp_path):
    target = tmp_path / "out.txt"
    atomic_write_text(target, "one")
    atomic_write_text(target, "two")
    assert target.read_text() == "two"
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]


def test_failure_midway_keeps_the_old_file_and_no_temp(tmp_path):
    target = tmp_path / "out.txt"
    atomic_write_text(target, "old")

    def boom(f):
        f.write(b"half")
        raise RuntimeError("crash")

    with pytest.raises(RuntimeError):
        atomic_write(target, boom)
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]


def test_json_is_standard_and_missing_folder_is_named(tmp_path):
    atomic_write_json(tmp_path / "a.json", {"x": float("nan"), "y": [1.5, float("inf")]})
    assert json.loads((tmp_path / "a.json").read_text()) == {"x": None, "y": [1.5, None]}
    with pytest.raises(InvalidInputError, match="does not exist"):
        atomic_write_text(tmp_path / "nope" / "a.txt", "x")

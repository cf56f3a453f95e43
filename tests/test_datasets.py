"""The published dataset: the counts of docs/dataset.md reproduced, layout choice, bad files, CLI, download."""

from __future__ import annotations

import json
import math
import zipfile
from collections import deque
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from irltp_lite.cli import main
from irltp_lite.datasets import load_cases, shortest_flags, validate
from irltp_lite.datasets.validate import smooth_cells
from irltp_lite.errors import DatasetError, InvalidInputError

DESIGN_KEYS = {
    "cases",
    "path_steps",
    "vertical_steps",
    "non_adjacent_steps",
    "expert_paths_shortest",
    "smooth_paths_entering_obstacles",
    "smooth_points_in_obstacles",
    "invalid_cases",
}
EXTRA_KEYS = {
    "layout",
    "layout_note",
    "smooth_points_outside_grid",
    "smooth_points_on_obstacle_boundary",
}
# docs/dataset.md's figures for the 800 training cases (smooth-path counts do not depend on the layout).
COMMON = {
    "cases": 800,
    "path_steps": 4244,
    "vertical_steps": 1175,
    "smooth_paths_entering_obstacles": 80,
    "smooth_points_in_obstacles": 977,
    "invalid_cases": [],
}


@pytest.fixture(scope="module")
def train(dataset_path):
    return load_cases(f"{dataset_path}:0-799")  # the full file's first 800 = the training zip


@pytest.fixture(scope="module")
def report_axial(train):
    return validate(train)


# --- docs/dataset.md reproduced---------------------------------------------------------------


def test_auto_layout_is_axial_and_says_why(train):
    assert train.layout == "axial" and train.geometry == "odd-q"
    assert train.non_adjacent == {"axial": 0, "odd-q": 255}
    assert (
        "axial" in train.layout_note
        and "255" in train.layout_note
        and "\n" not in train.layout_note
    )
    assert all(c.layout.offset == "axial" and c.layout.size == 5.0 for c in train)
    assert [c.case_id for c in train] == list(range(800))


def test_validator_reproduces_dataset_md_under_axial(report_axial):
    assert set(report_axial) == DESIGN_KEYS | EXTRA_KEYS
    for key, value in COMMON.items():
        assert report_axial[key] == value, key
    assert report_axial["non_adjacent_steps"] == 0
    assert report_axial["expert_paths_shortest"] == 800
    assert report_axial["layout"] == "axial"
    assert 140 <= report_axial["smooth_points_outside_grid"] <= 160  # "a further ~150"
    # docs/dataset.md's 977 is exact only up to the tie-break of points lying on an obstacle's face.
    assert 0 < report_axial["smooth_points_on_obstacle_boundary"] < 50


def test_validator_reproduces_dataset_md_under_odd_q(train, report_axial, dataset_path):
    report = validate(train, layout="odd-q")
    for key, value in COMMON.items():
        assert report[key] == value, key
    assert report["non_adjacent_steps"] == 255
    assert report["layout"] == "odd-q" and "requested" in report["layout_note"]
    # Paths with a corner jump are not paths of the odd-q graph, so far fewer are shortest.
    assert report["expert_paths_shortest"] < 800 - 150
    assert report["smooth_points_outside_grid"] == report_axial["smooth_points_outside_grid"]


_AXIAL = [(1, 0), (1, -1), (0, -1), (-1, 0), (-1, 1), (0, 1)]
_ODDQ = {
    0: [(1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (0, 1)],  # even columns (Red Blob table)
    1: [(1, 1), (1, 0), (0, -1), (-1, 0), (-1, 1), (0, 1)],
}  # odd columns


def _moves(cell, offset):
    c, r, lev = cell
    planar = _AXIAL if offset == "axial" else _ODDQ[c & 1]
    return [(c + dc, r + dr, lev) for dc, dr in planar] + [(c, r, lev + 1), (c, r, lev - 1)]


def _brute_shortest(case, offset):
    """Plain-Python BFS with literal neighbour tables (independent of hexgrid/world)."""
    blocked = {tuple(o) for o in case.obstacles.tolist()}
    path = [tuple(p) for p in case.path.tolist()]
    if any(b not in _moves(a, offset) for a, b in zip(path, path[1:], strict=False)):
        return False
    dist, todo = {path[0]: 0}, deque([path[0]])
    while todo:
        cell = todo.popleft()
        for nxt in _moves(cell, offset):
            inside = all(0 <= x < n for x, n in zip(nxt, case.shape, strict=True))
            if inside and nxt not in blocked and nxt not in dist:
                dist[nxt] = dist[cell] + 1
                todo.append(nxt)
    return dist.get(path[-1]) == len(path) - 1


@pytest.mark.parametrize("offset", ["axial", "odd-q"])
def test_shortest_flags_match_a_brute_force_bfs(train, offset):
    cases = train.with_layout(offset).cases[:150]
    expected = np.array([_brute_shortest(c, offset) for c in cases])
    np.testing.assert_array_equal(shortest_flags(cases), expected)
    if offset == "odd-q":
        assert 0 < expected.sum() < len(cases)  # both outcomes occur: the comparison has teeth


def test_smooth_cells_equal_the_nearest_centre_by_brute_force(train):
    # Odd-q centres written out from docs/dataset.md; every point not on a face must agree.
    cases = train.cases[:100]
    pts = np.concatenate([c.smooth_path for c in cases])
    cols, rows, levels = np.meshgrid(
        np.arange(-2, 9), np.arange(-2, 9), np.arange(-1, 5), indexing="ij"
    )
    cells = np.stack([cols.ravel(), rows.ravel(), levels.ravel()], axis=1)
    centres = np.stack(
        [
            7.5 * cells[:, 0],
            math.sqrt(3) * 5 * (cells[:, 1] + 0.5 * (cells[:, 0] & 1)),
            10.0 * cells[:, 2],
        ],
        axis=1,
    )
    planar = np.linalg.norm(pts[:, None, :2] - centres[None, :, :2], axis=2)
    vertical = np.abs(pts[:, None, 2] - centres[None, :, 2])
    score = planar + 1e3 * (vertical > 5)  # in the right level slab, then nearest planar centre
    order = np.argsort(score, axis=1)
    rows_ = np.arange(len(pts))
    gap = score[rows_, order[:, 1]] - score[rows_, order[:, 0]]
    clear = (gap > 1e-6) & (np.abs(np.abs(pts[:, 2] % 10) - 5) > 1e-6)
    got = smooth_cells(pts, np.full(len(pts), 10.0), np.full(len(pts), 5.0), "odd-q")
    np.testing.assert_array_equal(got[clear], cells[order[clear, 0]])
    assert clear.mean() > 0.95


def test_range_slicing(dataset_path, train, tmp_path):
    part = load_cases(f"{dataset_path}:10-19")
    assert [c.case_id for c in part] == list(range(10, 20))
    assert part.source.endswith(":10-19")
    assert [c.n_steps for c in part] == [c.n_steps for c in train.cases[10:20]]
    assert validate(part)["path_steps"] == sum(c.n_steps for c in train.cases[10:20])
    with pytest.raises(DatasetError, match="5-2"):
        load_cases(f"{dataset_path}:5-2")
    files = {f"case_{i:04d}.json": json.dumps(_good(i)).encode() for i in range(4)}
    files["case_0005.json"] = b"{broken"  # an unreadable file is kept by its file-name number
    source = _write(tmp_path, "folder", files)
    sliced = load_cases(f"{source}:1-2")
    assert [c.case_id for c in sliced] == [1, 2] and not sliced.invalid
    assert load_cases(f"{source}:4-9").invalid[0]["file"] == "cases/case_0005.json"
    with pytest.raises(DatasetError, match="no case"):
        load_cases(f"{source}:50-60")


def test_case_fields_and_world(train):
    case = train.cases[1]
    assert case.shape == (6, 6, 4) and case.h_step == 10.0
    assert (
        case.start.dtype == np.int64
        and case.path.shape[1] == 3
        and case.smooth_path.shape == (120, 3)
    )
    assert case.obstacles.shape == (28, 3)
    assert case.world is case.world  # cached
    assert case.world.occupancy.sum() == len({tuple(o) for o in case.obstacles.tolist()})
    assert case.world.is_free(case.path).all()
    with pytest.raises(ValueError):
        case.path[0, 0] = 9  # read-only arrays


# --- bad files ---------------------------------------------------------------------------


def _good(case_id: int, path=((0, 0, 0), (1, 0, 0), (2, 0, 0))) -> dict:
    return {
        "case_id": case_id,
        "grid": {"cols": 3, "rows": 3, "levels": 2, "h_step": 10},
        "start": list(path[0]),
        "goal": list(path[-1]),
        "obstacles": [[1, 1, 0], [2, 2, 1]],
        "path": [list(p) for p in path],
        "smooth_path": [[7.5 * p[0], 0.0, 10.0 * p[2]] for p in path],
    }


def _with(**changes):
    def make():
        case = _good(2)
        for key, value in changes.items():
            if value is KeyError:
                del case[key]
            else:
                case[key] = value
        return json.dumps(case).encode()

    return make


def _grid(**changes):
    return _with(grid={"cols": 3, "rows": 3, "levels": 2, "h_step": 10, **changes})


BAD = {
    "malformed json": (lambda: b'{"case_id": 2, "grid": ', "malformed JSON"),
    "not utf-8": (lambda: b"\xff\xfe\xfa{", "malformed JSON"),
    "not an object": (lambda: b"[1, 2, 3]", "not a JSON object"),
    "missing key": (_with(path=KeyError), "missing key(s): path"),
    "case_id string": (_with(case_id="2"), "case_id"),
    "start wrong type": (_with(start="abc"), "start must be"),
    "start bool": (_with(start=[True, 0, 0]), "start must be"),
    "path wrong shape": (_with(path=[[0, 0], [1, 0]]), "path[0] must be"),
    "path empty": (_with(path=[]), "path must hold at least 1"),
    "obstacle float": (_with(obstacles=[[1.0, 1, 0]]), "obstacles[0] must be"),
    "obstacles not a list": (_with(obstacles={"a": 1}), "obstacles must be a list"),
    "grid not an object": (_with(grid=[3, 3, 2]), "grid must be an object"),
    "grid zero": (_grid(cols=0), "grid.cols must be a positive integer"),
    "grid fraction": (_grid(rows=2.5), "grid.rows must be a positive integer"),
    "grid string": (_grid(levels="2"), "grid.levels must be a positive integer"),
    "grid huge": (_grid(cols=10**6, rows=10**6), "more than"),
    "h_step negative": (_grid(h_step=-1), "grid.h_step"),
    "obstacle out of range": (
        _with(obstacles=[[3, 0, 0]]),
        "obstacles[0] [3, 0, 0] is outside grid 3x3x2",
    ),
    "goal out of range": (_with(goal=[2, 0, 7]), "goal [2, 0, 7] is outside grid"),
    "path cell negative": (
        _with(path=[[0, 0, 0], [0, -1, 0], [2, 0, 0]]),
        "path[1] [0, -1, 0] is outside",
    ),
    "start in obstacle": (_with(obstacles=[[0, 0, 0]]), "start [0, 0, 0] is inside an obstacle"),
    "goal in obstacle": (_with(obstacles=[[2, 0, 0]]), "goal [2, 0, 0] is inside an obstacle"),
    "path not at start": (
        _with(start=[0, 1, 0]),
        "path starts at [0, 0, 0], not at start [0, 1, 0]",
    ),
    "path not at goal": (_with(goal=[2, 1, 0]), "path ends at [2, 0, 0], not at goal [2, 1, 0]"),
    "path through obstacle": (
        _with(obstacles=[[1, 0, 0]]),
        "path passes through obstacle [1, 0, 0] at step 1",
    ),
    "smooth NaN": (
        _with(smooth_path=[[0.0, 0.0, 0.0], [float("nan"), 0.0, 0.0]]),
        "smooth_path[1] is not finite",
    ),
    "smooth inf": (_with(smooth_path=[[float("inf"), 0.0, 0.0]]), "smooth_path[0] is not finite"),
    "smooth string": (_with(smooth_path=[["1", 0.0, 0.0]]), "smooth_path[0] must be"),
    "smooth empty": (_with(smooth_path=[]), "smooth_path must be a non-empty list"),
    "duplicate case_id": (lambda: json.dumps(_good(1)).encode(), "duplicate case_id 1"),
}


def _write(tmp_path: Path, kind: str, files: dict[str, bytes]) -> Path:
    if kind == "zip":
        target = tmp_path / "cases.zip"
        with zipfile.ZipFile(target, "w") as zf:
            for name, data in files.items():
                zf.writestr(f"cases/{name}", data)
        return target
    folder = tmp_path / "cases"
    folder.mkdir()
    for name, data in files.items():
        (folder / name).write_bytes(data)
    return tmp_path


def _with_good(bad: bytes) -> dict[str, bytes]:
    return {
        "case_0000.json": json.dumps(_good(0)).encode(),
        "case_0001.json": json.dumps(_good(1)).encode(),
        "case_0002.json": bad,
    }


@pytest.mark.parametrize("kind", ["zip", "folder"])
@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_file_becomes_an_invalid_entry_or_a_strict_error(tmp_path, kind, name):
    make, reason = BAD[name]
    source = _write(tmp_path, kind, _with_good(make()))
    cs = load_cases(source)
    assert [c.case_id for c in cs] == [0, 1]
    assert len(cs.invalid) == 1, cs.invalid
    entry = cs.invalid[0]
    assert entry["file"] == "cases/case_0002.json"
    assert reason in entry["reason"], entry["reason"]
    assert entry["case"] in (1, 2)
    assert validate(source)["invalid_cases"] == [entry]
    with pytest.raises(DatasetError) as err:
        load_cases(source, strict=True)
    message = str(err.value)
    assert "case_0002.json" in message and reason in message and "\n" not in message


def test_good_cases_load_in_zip_and_folder_alike(tmp_path):
    files = {f"case_{i:04d}.json": json.dumps(_good(i)).encode() for i in (2, 0, 1)}
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    a = load_cases(_write(tmp_path / "a", "zip", files))
    b = load_cases(_write(tmp_path / "b", "folder", files))
    assert [c.case_id for c in a] == [c.case_id for c in b] == [0, 1, 2]
    assert not a.invalid and not b.invalid
    np.testing.assert_array_equal(a.cases[2].path, b.cases[2].path)
    assert a.layout == "odd-q" and "default" in a.layout_note  # a tie: both layouts fit
    assert validate(a)["expert_paths_shortest"] == 3


def test_non_adjacent_steps_are_reported_not_rejected(tmp_path):
    # (2, 0) -> (1, 1) is an axial move (-1, +1) but not an odd-q neighbour of an even column.
    jump = _good(0, path=((2, 0, 0), (1, 1, 1), (1, 1, 0)))
    jump["obstacles"] = [[0, 0, 0]]
    source = _write(tmp_path, "folder", {"case_0000.json": json.dumps(jump).encode()})
    cs = load_cases(source)
    assert len(cs) == 1 and not cs.invalid and cs.layout == "odd-q"  # tie 1 vs 1: default
    jump["path"] = [[2, 0, 0], [1, 1, 0]]
    jump["goal"] = [1, 1, 0]
    (source / "cases" / "case_0000.json").write_text(json.dumps(jump))
    cs = load_cases(source)
    assert cs.layout == "axial" and cs.non_adjacent == {"axial": 0, "odd-q": 1}
    assert validate(cs, layout="odd-q")["non_adjacent_steps"] == 1
    assert validate(cs, layout="odd-q")["expert_paths_shortest"] == 0
    assert validate(cs)["expert_paths_shortest"] == 1


def test_unusable_sources_always_raise(tmp_path):
    with pytest.raises(DatasetError, match="does not exist"):
        load_cases(tmp_path / "missing.zip")
    (tmp_path / "notes.txt").write_text("hello")
    with pytest.raises(DatasetError, match="neither a zip"):
        load_cases(tmp_path / "notes.txt")
    (tmp_path / "empty").mkdir()
    with pytest.raises(DatasetError, match="no case files"):
        load_cases(tmp_path / "empty")
    with zipfile.ZipFile(tmp_path / "nojson.zip", "w") as zf:
        zf.writestr("readme.md", "x")
    with pytest.raises(DatasetError, match="no case files"):
        load_cases(tmp_path / "nojson.zip")
    with pytest.raises(InvalidInputError, match="layout"):
        load_cases(tmp_path / "nojson.zip", layout="hex")


# --- fuzz ------------------------------------------------------------------------------------

_leaf = (
    st.none()
    | st.booleans()
    | st.integers(-(10**20), 10**20)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=6)
)
_json = st.recursive(
    _leaf,
    lambda kids: (
        st.lists(kids, max_size=4)
        | st.dictionaries(
            st.sampled_from(["case_id", "grid", "start", "goal", "path", "cols", "x"])
            | st.text(max_size=5),
            kids,
            max_size=5,
        )
    ),
    max_leaves=15,
)


@st.composite
def _mutated_case(draw):
    """A valid case with one field (or one cell of a cell list) replaced by random JSON."""
    case = _good(0)
    key = draw(st.sampled_from(sorted(case)))
    if key in ("path", "obstacles", "smooth_path") and draw(st.booleans()):
        case[key][draw(st.integers(0, len(case[key]) - 1))] = draw(_json)
    elif key == "grid" and draw(st.booleans()):
        case["grid"][draw(st.sampled_from(sorted(case["grid"])))] = draw(_json)
    else:
        case[key] = draw(_json)
    return json.dumps(case).encode()


@pytest.fixture(scope="module")
def fuzz_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz")


def _load_one(folder: Path, data: bytes):
    (folder / "case_0000.json").write_bytes(data)
    cs = load_cases(folder)
    assert len(cs.cases) + len(cs.invalid) == 1
    if cs.invalid:
        assert cs.invalid[0]["file"] == "case_0000.json" and cs.invalid[0]["reason"]
    else:
        validate(cs)  # a case that loads must also validate without error
    try:
        load_cases(folder, strict=True)
    except DatasetError as err:
        assert "case_0000.json" in str(err) and "\n" not in str(err)
    return cs


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(value=_json)
def test_fuzz_random_json_is_always_reported_invalid(fuzz_dir, value):
    cs = _load_one(fuzz_dir, json.dumps(value).encode())
    assert cs.invalid and not cs.cases


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=_mutated_case() | st.binary(max_size=64))
def test_fuzz_mutated_cases_never_raise_anything_but_dataset_error(fuzz_dir, data):
    _load_one(fuzz_dir, data)


# --- command line ----------------------------------------------------------------------------


def test_cli_validate_json_and_summary(dataset_path, train, capsys):
    assert main(["dataset", "validate", f"{dataset_path}:0-99", "--layout", "odd-q", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert set(report) == DESIGN_KEYS | EXTRA_KEYS
    head = train.with_layout("odd-q").cases[:100]
    assert report["cases"] == 100 and report["invalid_cases"] == []
    assert report["path_steps"] == sum(c.n_steps for c in head)
    assert report["expert_paths_shortest"] == int(shortest_flags(head).sum())
    assert report["layout"] == "odd-q" and report["non_adjacent_steps"] > 0
    assert main(["dataset", "info", f"{dataset_path}:0-9"]) == 0
    out = capsys.readouterr().out
    assert "10 cases" in out and "6x6x4" in out and "axial" in out


def test_cli_bad_input_exits_2_with_one_line(tmp_path, capsys):
    assert main(["dataset", "validate", str(tmp_path / "missing.zip")]) == 2
    err = capsys.readouterr().err
    assert "missing.zip" in err and err.count("\n") == 1
    source = _write(tmp_path, "folder", _with_good(b"{oops"))
    assert main(["dataset", "validate", str(source)]) == 0
    out = capsys.readouterr().out
    assert "2 valid, 1 invalid" in out and "cases/case_0002.json" in out
    assert main(["dataset", "validate", str(source), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["cases"] == 2 and report["invalid_cases"][0]["file"] == "cases/case_0002.json"
    assert main(["dataset", "validate", str(source), "--strict"]) == 2
    err = capsys.readouterr().err
    assert "case_0002.json" in err and "malformed JSON" in err and err.count("\n") == 1

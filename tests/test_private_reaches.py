"""No module reads another module's underscore attributes (package, tests, notebooks, exercises).

An access ``x._name`` is allowed on ``self``, ``cls`` and ``super()``, and where ``_name`` is
defined in the same file (a class building its own instances); everything else is a reach into
another module's private state and fails here, as does ``from irltp_lite.m import _name``.
"""

from __future__ import annotations

import ast
from pathlib import Path

import irltp_lite

ROOT = Path(irltp_lite.__file__).resolve().parent.parent
FOLDERS = ("irltp_lite", "tests", "notebooks", "exercises", "benchmarks")
# Public despite the underscore: namedtuple's documented methods. And argparse offers no public
# way to list a parser's subcommands and actions.
STDLIB_PRIVATE = {
    "_replace",
    "_asdict",
    "_fields",
    "_make",
    "_SubParsersAction",
    "_HelpAction",
    "_VersionAction",
    "_actions",
    "_subparsers",
    "_group_actions",
    "_get_help_string",
}


def private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def defined_here(tree: ast.AST) -> set[str]:
    """Underscore names a file defines: functions, classes, assignments, attributes it sets."""
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            names.add(node.name)
        elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
            names.add(node.id)
        elif isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store):
            names.add(node.attr)
    return {n for n in names if private(n)}


def own(node: ast.expr) -> bool:
    if isinstance(node, ast.Name):
        return node.id in ("self", "cls")
    return (
        isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "super"
    )


def reaches(path: Path, root: Path = ROOT) -> list[str]:
    """``file:line: expression`` of every private reach in one file."""
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    mine = defined_here(tree)
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and private(node.attr):
            if not own(node.value) and node.attr not in mine and node.attr not in STDLIB_PRIVATE:
                found.append(f"{path.relative_to(root)}:{node.lineno}: {ast.unparse(node)}")
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("irltp_lite"):
            found += [
                f"{path.relative_to(root)}:{node.lineno}: from {node.module} import {a.name}"
                for a in node.names
                if private(a.name)
            ]
    return found


def python_files() -> list[Path]:
    return [p for folder in FOLDERS for p in sorted((ROOT / folder).rglob("*.py"))]


def test_the_scan_finds_a_reach(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("from irltp_lite.m import _hidden\n\ndef f(agent):\n    return agent._rng\n")
    (tmp_path / "ok.py").write_text(
        "class A:\n    def _x(self):\n        return A()._x, super()._y\n"
    )
    assert reaches(bad, tmp_path) == [
        "bad.py:1: from irltp_lite.m import _hidden",
        "bad.py:4: agent._rng",
    ]
    assert reaches(tmp_path / "ok.py", tmp_path) == []


def test_no_module_reads_another_modules_private_attributes():
    assert len(python_files()) > 100
    found = [hit for path in python_files() for hit in reaches(path)]
    assert not found, "private reaches across modules:\n" + "\n".join(found)

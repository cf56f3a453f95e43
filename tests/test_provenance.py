"""Run provenance: package versions and the git commit recorded in every result JSON."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from irltp_lite import __version__
from irltp_lite.infra.provenance import git_commit, package_versions, run_provenance

REPO = Path(__file__).resolve().parents[1]


def test_versions_name_the_installed_stack():
    versions = package_versions()
    assert versions["numpy"] == np.__version__ and versions["irltp_lite"] == __version__
    assert package_versions(("surely-not-a-package",))["surely-not-a-package"] == "not installed"


def test_git_commit_is_the_checkout_head():
    if shutil.which("git") is None or not (REPO / ".git").exists():
        pytest.skip("not a git checkout")
    head = subprocess.run(
        ["git", "-C", str(REPO), "rev-parse", "HEAD"], capture_output=True, text=True, check=True
    ).stdout.strip()
    info = git_commit()
    assert info["commit"] == head and isinstance(info["dirty"], bool)
    assert run_provenance() == {"versions": package_versions(), "git": info}

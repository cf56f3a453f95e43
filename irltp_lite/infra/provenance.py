"""What produced a result: package versions and the git commit of the source tree, if any.

Every result JSON (``irl fit``, ``train``, ``sweep``, ``reproduce``, the benchmarks) carries
``run_provenance()`` so a number can be traced to the code and the stack that made it.
"""

from __future__ import annotations

import functools
import importlib.metadata as md
import platform
import subprocess
from pathlib import Path

PACKAGES = (
    "irltp_lite",
    "numpy",
    "scipy",
    "torch",
    "gymnasium",
    "stable-baselines3",
    "pymunk",
    "matplotlib",
)


def package_versions(names: tuple[str, ...] = PACKAGES) -> dict[str, str]:
    """``{"python": ..., name: version or "not installed"}``."""
    out = {"python": platform.python_version()}
    for name in names:
        try:
            out[name] = md.version(name)
        except md.PackageNotFoundError:
            out[name] = "not installed"
    return out


@functools.lru_cache(maxsize=1)
def git_commit() -> dict[str, object] | None:
    """``{"commit": sha, "dirty": bool}`` of the git checkout holding the package, else None.

    None for an installed wheel, without git, or outside a repository.
    """
    root = Path(__file__).resolve().parents[2]  # the folder holding irltp_lite/
    if not (root / ".git").exists():
        return None
    try:
        sha = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        ).stdout.strip()
        status = subprocess.run(
            ["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        ).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    return {"commit": sha, "dirty": bool(status.strip())}


def run_provenance() -> dict[str, object]:
    """``{"versions": package_versions(), "git": git_commit()}``, for a result's JSON."""
    return {"versions": package_versions(), "git": git_commit()}

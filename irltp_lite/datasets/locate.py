"""Where the published expert dataset is found, in one documented order.

1. ``$IRLTP_DATASET``: a zip or folder of case files named by the user (it must exist);
2. the user cache, ``cache_dir()/Expert_data_UAV.zip``, checked against its pinned SHA-256;
3. a ``shared/data/uav_expert_cases_train.zip`` beside the source tree, if present (how CI
   provides the course's 800 training cases: the repository sits next to a ``shared`` folder);
4. else ``irltp dataset download`` (or ``find_dataset(download_missing=True)``).
The full file holds 1,000 cases; its cases 0-799 are the training zip's 800, so ``PATH:0-799``
selects the same cases whichever source was found.
"""

from __future__ import annotations

import os
from pathlib import Path

from irltp_lite.datasets.download import FILENAME, cache_dir, download, verify
from irltp_lite.errors import DatasetError

TRAIN_ZIP = "uav_expert_cases_train.zip"
ENV_VAR = "IRLTP_DATASET"


def sibling_dataset() -> Path:
    """The training zip in a ``shared/data`` folder beside the source tree (may not exist)."""
    source_root = Path(__file__).resolve().parents[2]  # the folder holding irltp_lite/
    return source_root.parent / "shared" / "data" / TRAIN_ZIP


def locate_dataset(*, download_missing: bool = False, progress: bool = True) -> tuple[Path, str]:
    """Find the dataset in the documented order.

    Args:
        download_missing: download into the cache when no source has it.
        progress: show the download's progress bar.

    Returns:
        ``(path, source)`` with source one of ``"IRLTP_DATASET"``, ``"cache"``, ``"sibling"``,
        ``"download"``.

    Raises:
        DatasetError: ``$IRLTP_DATASET`` names a missing path; the cached file fails its SHA-256
            (it is deleted); nothing found and ``download_missing`` is false (the message says
            where it looked and what to do); or the download fails.
    """
    named = os.environ.get(ENV_VAR)
    if named:
        path = Path(named).expanduser()
        if not path.exists():
            raise DatasetError(f"{ENV_VAR}={named}: no such file or folder")
        return path, ENV_VAR
    cached = cache_dir() / FILENAME
    if cached.is_file():
        return verify(cached), "cache"
    sibling = sibling_dataset()
    if sibling.is_file():
        return sibling, "sibling"
    if download_missing:
        return download(progress=progress), "download"
    raise DatasetError(
        f"published dataset not found (looked at ${ENV_VAR}, {cached}, {sibling}): "
        "run `irltp dataset download` or set IRLTP_DATASET to a zip of case files"
    )


def find_dataset(*, download_missing: bool = False, progress: bool = True) -> Path:
    """The dataset's path (see `locate_dataset` for the order and the errors)."""
    return locate_dataset(download_missing=download_missing, progress=progress)[0]

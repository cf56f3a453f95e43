"""Cached download of the full public IRL-TP expert dataset (``Expert_data_UAV.zip``).

The file is published with the IRL-TP article in the GitHub repository
``buinghia3101/UAV_Dataset`` (no licence file is given there, so the project never ships a copy).
It is fetched once into ``~/.cache/irltp_lite/`` (``IRLTP_CACHE`` overrides), written to a
temporary file and renamed into place, so an interrupted download never leaves a half file.
"""

from __future__ import annotations

import os
import tempfile
import urllib.error
import urllib.request
import zipfile
from pathlib import Path

from irltp_lite.errors import DatasetError

FILENAME = "Expert_data_UAV.zip"
_REPO = "buinghia3101/UAV_Dataset"
# Raw GitHub URLs tried in order (the default branch's name is not fixed); the media URL serves
# the file if the repository ever moves it to Git LFS.
DATASET_URLS = (
    f"https://raw.githubusercontent.com/{_REPO}/main/{FILENAME}",
    f"https://raw.githubusercontent.com/{_REPO}/master/{FILENAME}",
    f"https://media.githubusercontent.com/media/{_REPO}/main/{FILENAME}",
)
_CHUNK = 1 << 16


def cache_dir() -> Path:
    """The cache folder: ``$IRLTP_CACHE`` if set, else ``~/.cache/irltp_lite``."""
    env = os.environ.get("IRLTP_CACHE")
    return Path(env).expanduser() if env else Path.home() / ".cache" / "irltp_lite"


def _target(dest: str | Path | None) -> Path:
    if dest is None:
        return cache_dir() / FILENAME
    dest = Path(dest).expanduser()
    return dest / FILENAME if dest.is_dir() or str(dest).endswith(("/", os.sep)) else dest


def _fetch(url: str, target: Path, timeout: float) -> None:
    """Stream ``url`` into a temporary file next to ``target``, check it is a zip, rename."""
    fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".part", dir=target.parent)
    tmp = Path(tmp_name)
    try:
        with os.fdopen(fd, "wb") as out, urllib.request.urlopen(url, timeout=timeout) as response:
            while chunk := response.read(_CHUNK):
                out.write(chunk)
        if not zipfile.is_zipfile(tmp):
            head = tmp.read_bytes()[:40]
            kind = (
                "a Git LFS pointer" if head.startswith(b"version https://git-lfs") else "not a zip"
            )
            raise DatasetError(f"downloaded {url} is {kind}")
        os.replace(tmp, target)  # atomic on the same file system
    finally:
        tmp.unlink(missing_ok=True)


def download(
    dest: str | Path | None = None,
    *,
    force: bool = False,
    urls: tuple[str, ...] = DATASET_URLS,
    timeout: float = 60.0,
) -> Path:
    """Return the path of the full dataset zip, downloading it first if needed.

    Args:
        dest: target file, or a folder to put ``Expert_data_UAV.zip`` in; default the cache.
        force: download again even if a valid zip is already there.
        urls: where to fetch from, tried in order.
        timeout: seconds per network operation.

    Returns:
        The path of the zip (a cache hit makes no network access).

    Raises:
        DatasetError: offline or every URL failed (the message names the URLs and the reason),
            or the target folder cannot be written.
    """
    target = _target(dest)
    if not force and target.is_file() and zipfile.is_zipfile(target):
        return target
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise DatasetError(f"cannot create folder {target.parent}: {err.strerror or err}") from None
    reasons = []
    for url in urls:
        try:
            _fetch(url, target, timeout)
            return target
        except urllib.error.HTTPError as err:
            reasons.append(f"{url}: HTTP {err.code}")
        except (urllib.error.URLError, OSError, ValueError) as err:
            reason = getattr(err, "reason", None) or err
            reasons.append(f"{url}: {reason}")
        except DatasetError as err:
            reasons.append(str(err))
    raise DatasetError(
        f"could not download {FILENAME} (offline? put the file at {target} by hand): "
        + "; ".join(reasons)
    )

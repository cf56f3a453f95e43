"""Pinned, verified download of the full public IRL-TP expert dataset (``Expert_data_UAV.zip``).

The file is published with the IRL-TP article in the GitHub repository
``buinghia3101/UAV_Dataset`` (no licence file is given there, so the project never ships a copy).
It is fetched once, over https only, from a fixed commit of that repository into the user cache
(``~/.cache/irltp_lite/``; ``IRLTP_CACHE`` overrides), streamed into a temporary file with a
progress bar, checked against its SHA-256 and only then renamed into place: an interrupted or
altered download never leaves a file behind. A cached copy is checked again whenever it is read.
"""

from __future__ import annotations

import hashlib
import os
import sys
import tempfile
import urllib.error
import urllib.parse
import urllib.request
from pathlib import Path

from tqdm.auto import tqdm

from irltp_lite.errors import DatasetError

FILENAME = "Expert_data_UAV.zip"
DATASET_REPOSITORY = "buinghia3101/UAV_Dataset"
# The repository's main branch at the time of pinning; the zip is unchanged since commit 3c7e3ab.
DATASET_COMMIT = "96b5648f351a9ca0b32321710804c8b9b6755de7"
DATASET_SHA256 = "5ec4a8f0f458ca0985ad2af83d12d8a5068cffa545798186921f220bbc705a1a"
DATASET_BYTES = 3_825_253  # 1,000 case files
DATASET_URLS = (
    f"https://raw.githubusercontent.com/{DATASET_REPOSITORY}/{DATASET_COMMIT}/{FILENAME}",
)
_CHUNK = 1 << 16


def cache_dir() -> Path:
    """The cache folder: ``$IRLTP_CACHE`` if set, else ``~/.cache/irltp_lite``."""
    env = os.environ.get("IRLTP_CACHE")
    return Path(env).expanduser() if env else Path.home() / ".cache" / "irltp_lite"


def sha256_of(path: str | Path) -> str:
    """Hex SHA-256 of a file, read in chunks."""
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        while chunk := f.read(1 << 20):
            digest.update(chunk)
    return digest.hexdigest()


def verify(path: Path, sha256: str | None = None) -> Path:
    """Return ``path`` if its SHA-256 is ``sha256`` (default the pinned one); else delete it.

    Raises:
        DatasetError: the digest differs (the message names the file and both digests and says
            it was deleted).
    """
    sha256 = sha256 or DATASET_SHA256
    actual = sha256_of(path)
    if actual != sha256:
        path.unlink(missing_ok=True)
        raise DatasetError(
            f"{path} failed its SHA-256 check (got {actual[:16]}…, expected {sha256[:16]}…); "
            "deleted it: run `irltp dataset download` again"
        )
    return path


def _target(dest: str | Path | None) -> Path:
    if dest is None:
        return cache_dir() / FILENAME
    dest = Path(dest).expanduser()
    return dest / FILENAME if dest.is_dir() or str(dest).endswith(("/", os.sep)) else dest


def _fetch(url: str, target: Path, timeout: float, progress: bool) -> None:
    """Stream ``url`` into a temporary file next to ``target`` with a progress bar."""

    fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".part", dir=target.parent)
    tmp = Path(tmp_name)
    try:
        with os.fdopen(fd, "wb") as out, urllib.request.urlopen(url, timeout=timeout) as response:
            total = int(response.headers.get("Content-Length") or 0) or None
            with tqdm(
                total=total, unit="B", unit_scale=True, desc=FILENAME, disable=not progress
            ) as bar:
                while chunk := response.read(_CHUNK):
                    out.write(chunk)
                    bar.update(len(chunk))
        os.replace(tmp, target)  # atomic on the same file system
    finally:
        tmp.unlink(missing_ok=True)


def download(
    dest: str | Path | None = None,
    *,
    force: bool = False,
    urls: tuple[str, ...] = DATASET_URLS,
    sha256: str | None = None,
    timeout: float = 60.0,
    progress: bool = True,
) -> Path:
    """Return the path of the verified full dataset zip, downloading it first if needed.

    Args:
        dest: target file, or a folder to put ``Expert_data_UAV.zip`` in; default the cache.
        force: download again even if a verified copy is already there.
        urls: where to fetch from, tried in order; each must be an ``https://`` URL.
        sha256: the digest the file must have (default the pinned `DATASET_SHA256`).
        timeout: seconds per network operation.
        progress: show a tqdm progress bar (on stderr).

    Returns:
        The path of the zip (a verified cache hit makes no network access).

    Raises:
        DatasetError: a URL that is not https; offline, or every URL failed or gave a file
            whose SHA-256 differs (deleted; one line naming each URL and its reason); or a
            target folder that cannot be written.
    """
    for url in urls:
        if urllib.parse.urlparse(url).scheme != "https":
            raise DatasetError(f"refusing to download over a non-https URL: {url}")
    target = _target(dest)
    if target.is_file() and not force:
        try:
            return verify(target, sha256)
        except DatasetError as err:
            print(f"warning: {err}; downloading a fresh copy", file=sys.stderr)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise DatasetError(f"cannot create folder {target.parent}: {err.strerror or err}") from None
    reasons = []
    for url in urls:
        try:
            _fetch(url, target, timeout, progress)
        except urllib.error.HTTPError as err:
            reasons.append(f"{url}: HTTP {err.code}")
            continue
        except (urllib.error.URLError, OSError, ValueError) as err:
            reasons.append(f"{url}: {getattr(err, 'reason', None) or err}")
            continue
        try:
            return verify(target, sha256)
        except DatasetError as err:
            reasons.append(f"{url}: {err}")
    raise DatasetError(
        f"could not download {FILENAME} (offline? put the file at {target} by hand, or set "
        "IRLTP_DATASET): " + "; ".join(reasons)
    )

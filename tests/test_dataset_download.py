"""Dataset resolution order and the pinned, verified download (never the network)."""

from __future__ import annotations

import hashlib
import importlib
import io
import json
import urllib.error
import urllib.request
import zipfile
from pathlib import Path

import pytest
from conftest import require_dataset

from irltp_lite.cli import main
from irltp_lite.errors import DatasetError

# The package re-exports the function `download`, so reach the modules by name.
download_module = importlib.import_module("irltp_lite.datasets.download")
locate_module = importlib.import_module("irltp_lite.datasets.locate")


def _zip_bytes() -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        case = {"case_id": 0, "grid": {"cols": 3, "rows": 3, "levels": 2, "h_step": 10}}
        zf.writestr("case_0000.json", json.dumps(case))
    return buf.getvalue()


BODY = _zip_bytes()
BODY_SHA = hashlib.sha256(BODY).hexdigest()


class _Response(io.BytesIO):
    headers = {"Content-Length": str(len(BODY))}

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


@pytest.fixture
def isolated(tmp_path, monkeypatch) -> Path:
    """An empty cache, no IRLTP_DATASET, no sibling folder; the pinned digest is BODY's."""
    monkeypatch.setenv("IRLTP_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv("IRLTP_DATASET", raising=False)
    monkeypatch.setattr(locate_module, "sibling_dataset", lambda: tmp_path / "none" / "x.zip")
    monkeypatch.setattr(download_module, "DATASET_SHA256", BODY_SHA)
    return tmp_path


def test_pinned_source_is_an_https_url_at_a_commit():
    (url,) = download_module.DATASET_URLS
    assert url.startswith("https://") and download_module.DATASET_COMMIT in url
    assert len(download_module.DATASET_COMMIT) == 40 and len(download_module.DATASET_SHA256) == 64


def test_download_verifies_shows_progress_and_leaves_no_temp_file(isolated, monkeypatch, capsys):
    monkeypatch.setattr(urllib.request, "urlopen", lambda url, timeout: _Response(BODY))
    target = download_module.download(urls=("https://example.org/x.zip",))
    assert target == isolated / "cache" / "Expert_data_UAV.zip"
    assert target.read_bytes() == BODY and [p.name for p in target.parent.iterdir()] == [
        target.name
    ]
    assert "Expert_data_UAV.zip" in capsys.readouterr().err  # the tqdm bar, on stderr

    def no_network(*args, **kwargs):
        raise AssertionError("the network was used")

    monkeypatch.setattr(urllib.request, "urlopen", no_network)
    assert download_module.download() == target  # a verified cache hit


def test_a_wrong_digest_deletes_the_file_and_says_so(isolated, monkeypatch):
    monkeypatch.setattr(urllib.request, "urlopen", lambda url, timeout: _Response(b"<html>"))
    with pytest.raises(DatasetError, match="SHA-256.*deleted") as err:
        download_module.download(urls=("https://a/x.zip", "https://b/x.zip"))
    assert "\n" not in str(err.value) and "https://b/x.zip" in str(err.value)
    assert list((isolated / "cache").iterdir()) == []
    # A cached copy is checked again when read: altered, it is deleted with a message.
    cached = isolated / "cache" / "Expert_data_UAV.zip"
    cached.write_bytes(BODY + b"tampered")
    with pytest.raises(DatasetError, match="failed its SHA-256 check; deleted|SHA-256.*deleted"):
        locate_module.find_dataset()
    assert not cached.exists()


def test_only_https_and_offline_fails_in_one_line(isolated, monkeypatch, capsys):
    with pytest.raises(DatasetError, match="non-https"):
        download_module.download(urls=("http://example.org/x.zip",))
    with pytest.raises(DatasetError, match="non-https"):
        download_module.download(urls=(f"file://{isolated}/x.zip",))

    def offline(*args, **kwargs):
        raise urllib.error.URLError("Name or service not known")

    monkeypatch.setattr(urllib.request, "urlopen", offline)
    assert main(["dataset", "download"]) == 2
    err = capsys.readouterr().err
    assert "offline" in err and err.count("\n") == 1
    assert list((isolated / "cache").iterdir()) == []


def test_resolution_order(isolated, monkeypatch, capsys):
    with pytest.raises(DatasetError, match="irltp dataset download"):
        locate_module.find_dataset()
    sibling = isolated / "shared" / "data" / "uav_expert_cases_train.zip"
    sibling.parent.mkdir(parents=True)
    sibling.write_bytes(BODY)
    monkeypatch.setattr(locate_module, "sibling_dataset", lambda: sibling)
    assert locate_module.locate_dataset() == (sibling, "sibling")
    cached = isolated / "cache" / "Expert_data_UAV.zip"
    cached.parent.mkdir(parents=True)
    cached.write_bytes(BODY)
    assert locate_module.locate_dataset() == (cached, "cache")
    mine = isolated / "mine.zip"
    monkeypatch.setenv("IRLTP_DATASET", str(mine))
    with pytest.raises(DatasetError, match="IRLTP_DATASET=.*mine.zip"):
        locate_module.find_dataset()
    mine.write_bytes(BODY)
    assert locate_module.locate_dataset() == (mine, "IRLTP_DATASET")
    assert main(["dataset", "locate"]) == 0
    assert capsys.readouterr().out.strip() == f"{mine} (IRLTP_DATASET)"


def test_download_missing_fetches_into_the_cache(isolated, monkeypatch):
    monkeypatch.setattr(download_module, "DATASET_URLS", ("https://example.org/x.zip",))
    monkeypatch.setattr(urllib.request, "urlopen", lambda url, timeout: _Response(BODY))
    monkeypatch.setattr(
        locate_module,
        "download",
        lambda progress: download_module.download(
            urls=download_module.DATASET_URLS, progress=progress
        ),
    )
    path, source = locate_module.locate_dataset(download_missing=True, progress=False)
    assert source == "download" and path.read_bytes() == BODY


def test_missing_dataset_fails_under_ci_and_skips_elsewhere(isolated, monkeypatch):
    monkeypatch.setenv("CI", "true")
    with pytest.raises(pytest.fail.Exception, match="IRLTP_DATASET"):
        require_dataset()
    monkeypatch.setenv("CI", "")
    with pytest.raises(pytest.skip.Exception):
        require_dataset()

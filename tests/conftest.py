"""Shared fixtures: seeded RNGs and the published dataset (a failure, not a skip, under CI=true)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
DATASET_ZIP = REPO.parent / "shared" / "data" / "uav_expert_cases_train.zip"


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


@pytest.fixture
def torch_seed() -> int:
    torch = pytest.importorskip("torch")
    torch.manual_seed(0)
    return 0


def require_dataset() -> Path:
    """The published dataset's zip; skip when absent on a user's machine, fail under CI=true."""
    path = Path(os.environ.get("IRLTP_DATASET", DATASET_ZIP))
    if not path.exists():
        message = f"published dataset not found at {path} (set IRLTP_DATASET)"
        if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
            pytest.fail(message)
        pytest.skip(message)
    return path


@pytest.fixture(scope="session")
def dataset_path() -> Path:
    return require_dataset()

"""The IRL-TP paper's published UAV expert dataset: loader, validator, cached download.

``docs/dataset.md`` describes the format, the resolution order and what the cases contain.
"""

from irltp_lite.datasets.cases import Case, CaseSet, load_cases, parse_spec
from irltp_lite.datasets.download import DATASET_SHA256, DATASET_URLS, cache_dir, download
from irltp_lite.datasets.locate import find_dataset, locate_dataset
from irltp_lite.datasets.validate import describe, format_summary, shortest_flags, validate

__all__ = [
    "DATASET_SHA256",
    "DATASET_URLS",
    "Case",
    "CaseSet",
    "cache_dir",
    "describe",
    "download",
    "find_dataset",
    "format_summary",
    "load_cases",
    "locate_dataset",
    "parse_spec",
    "shortest_flags",
    "validate",
]

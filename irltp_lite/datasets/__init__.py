"""The IRL-TP paper's published UAV expert dataset: loader, validator, cached download.

See ``shared/DATASET.md`` for the format and what the cases contain.
"""

from irltp_lite.datasets.cases import Case, CaseSet, load_cases, parse_spec
from irltp_lite.datasets.download import DATASET_URLS, cache_dir, download
from irltp_lite.datasets.validate import describe, format_summary, shortest_flags, validate

__all__ = [
    "DATASET_URLS",
    "Case",
    "CaseSet",
    "cache_dir",
    "describe",
    "download",
    "format_summary",
    "load_cases",
    "parse_spec",
    "shortest_flags",
    "validate",
]

"""What the benchmark scripts say about the machine they ran on."""
from __future__ import annotations

import os


def memory_gb() -> float:
    """Physical memory in GB (1e9 bytes), NaN where the system does not say."""
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 1e9
    except (ValueError, OSError, AttributeError):
        return float("nan")

"""Shared helpers for benchmarks: each benchmark prints one JSON object on its last line.

These machines are shared and noisy, so figures are medians over repeats, and speed targets are
stated as ratios against a baseline measured in the same run where one exists.
"""

from __future__ import annotations

import json
import platform
import statistics
import sys
import time
from collections.abc import Callable
from typing import Any


def median_seconds(fn: Callable[[], object], repeats: int, warmup: int = 1) -> float:
    """Median wall time of ``fn()`` over ``repeats`` runs after ``warmup`` unmeasured runs."""
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def percentile(values: list[float], q: float) -> float:
    """The q-th percentile (0..100) by linear interpolation; ``values`` must not be empty."""
    ordered = sorted(values)
    if len(ordered) == 1:
        return ordered[0]
    pos = (len(ordered) - 1) * q / 100.0
    low = int(pos)
    high = min(low + 1, len(ordered) - 1)
    return ordered[low] + (ordered[high] - ordered[low]) * (pos - low)


def emit(result: dict[str, Any]) -> None:
    """Print the benchmark's result as the last line, with the machine it ran on."""
    result = {**result, "machine": {"python": sys.version.split()[0], "platform": platform.platform()}}
    print(json.dumps(result, sort_keys=True))

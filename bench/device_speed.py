"""Simulated device speed: one device step (touch samples + advance_to), cold and cached renders.

Targets (issue 3): device step <= 5 ms; render() cheap when nothing changed (cached frame).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _common import emit, percentile
from robotest.sim.apps import load_app
from robotest.sim.device import SimDevice
from robotest.sim.profiles import load_profile

SAMPLE_NS = 10_000_000


def main() -> None:
    device = SimDevice(load_profile("phone-notch"), load_app("shopping"), seed=1)
    rng = np.random.default_rng(0)
    now = 0
    step_s: list[float] = []
    cold_s: list[float] = []
    cached_s: list[float] = []
    screens: set[str] = set()
    previous = None
    for _ in range(200):
        x, y = rng.uniform((20, 60), (700, 1540))
        start = time.perf_counter()
        for k in range(8):  # an 80 ms tap at 100 Hz, then the reaction comes due
            device.touch(now + k * SAMPLE_NS, float(x), float(y), k < 7)
        now += 8 * SAMPLE_NS + 1_500_000_000
        device.advance_to(now)
        step_s.append(time.perf_counter() - start)
        start = time.perf_counter()
        frame = device.render()
        elapsed = time.perf_counter() - start
        if frame is not previous:  # the step changed what the panel shows: a real composition
            cold_s.append(elapsed)
        previous = frame
        start = time.perf_counter()
        device.render()
        cached_s.append(time.perf_counter() - start)
        screens.add(device.truth().screen_id)
    step_ms = [s * 1e3 for s in step_s]
    emit(
        {
            "benchmark": "device_speed",
            "app": "shopping",
            "profile": "phone-notch",
            "steps": len(step_ms),
            "step_ms_median": round(percentile(step_ms, 50), 3),
            "step_ms_p95": round(percentile(step_ms, 95), 3),
            "step_target_ms": 5.0,
            "renders_composed": len(cold_s),
            "render_composed_ms_median": round(percentile([s * 1e3 for s in cold_s], 50), 3),
            "render_cached_ms_median": round(percentile([s * 1e3 for s in cached_s], 50), 4),
            "cached_speedup": round(percentile(cold_s, 50) / max(1e-9, percentile(cached_s, 50)), 1),
            "screens_seen": sorted(screens),
            "crashes_hit": len(device.crash_log()),
        }
    )


if __name__ == "__main__":
    main()

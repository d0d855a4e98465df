"""How fast the simulated rig runs: photo rendering, device steps, and a 200-tap session with photos.

Targets (issue 3): photo ≤ 30 ms median at 1280x720; device step ≤ 5 ms; 200 random taps on a
bundled app with a photo after each ≤ 15 s wall. Prints one JSON object on its last line.
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _common import emit, median_seconds, percentile
from robotest.geometry import DeskPoint
from robotest.sim.rig import SimRig, SimRigConfig, build_sim_rig

REPEATS = 60
TAPS = 200


def photo_ms(resolution: tuple[int, int]) -> dict[str, float]:
    with build_sim_rig(SimRigConfig(app="shopping", dut="phone-notch", seed=1, resolution=resolution)) as rig:
        camera = rig.cameras["dut"]
        start = time.perf_counter()
        camera.capture()  # the first photo builds the lens map and the static desk view
        first = time.perf_counter() - start
        median = median_seconds(camera.capture, REPEATS, warmup=2)
    return {"median_ms": median * 1e3, "first_photo_ms": first * 1e3}


def device_step_ms() -> dict[str, float]:
    """The device engine per 100 Hz stylus sample (touch + advance), and its render after each tap:
    split into renders that had to compose a new frame and renders served from its cache."""
    with build_sim_rig(SimRigConfig(app="shopping", dut="phone-notch", seed=2)) as rig:
        device = rig._devices["dut"]  # the bench measures the device engine itself
        rng = np.random.default_rng(0)
        w, h = device.geometry.resolution_px
        t = rig.clock.now_ns()
        steps: list[float] = []
        fresh: list[float] = []
        cached: list[float] = []
        last = device.render()
        for _ in range(150):
            x, y = float(rng.uniform(0, w)), float(rng.uniform(0, h))
            for k in range(8):
                t += 10_000_000
                start = time.perf_counter()
                device.touch(t, x, y, k < 7)
                device.advance_to(t)
                steps.append(time.perf_counter() - start)
            t += 1_500_000_000
            device.advance_to(t)
            start = time.perf_counter()
            image = device.render()
            (cached if image is last else fresh).append(time.perf_counter() - start)
            last = image
    return {
        "touch_sample_median_ms": statistics.median(steps) * 1e3,
        "touch_sample_p95_ms": percentile(steps, 95) * 1e3,
        "fresh_render_median_ms": statistics.median(fresh) * 1e3 if fresh else float("nan"),
        "fresh_renders": len(fresh),
        "cached_render_median_ms": statistics.median(cached) * 1e3 if cached else float("nan"),
    }


def tap_session() -> dict[str, float]:
    """200 random taps through the arm on the dut's active area, one photo after each."""
    with build_sim_rig(SimRigConfig(app="shopping", dut="phone-notch", ref="phone-regular", seed=3)) as rig:
        rng = np.random.default_rng(7)
        frame = rig.truth.station("dut").panel_frame
        w, h = frame.geometry.resolution_px
        sim_start = rig.clock.now_ns()
        start = time.perf_counter()
        for _ in range(TAPS):
            _tap(rig, frame.panel_to_desk(float(rng.uniform(0, w)), float(rng.uniform(0, h))))
            rig.cameras["dut"].capture()
        wall = time.perf_counter() - start
        sim = (rig.clock.now_ns() - sim_start) / 1e9
        coverage = rig.truth.coverage("dut").line_ratio
    return {"taps": TAPS, "wall_s": wall, "sim_s": sim, "sim_per_wall": sim / wall, "line_coverage": coverage}


def _tap(rig: SimRig, p: DeskPoint) -> None:
    rig.arm.move_to(p.with_z(p.z + 8.0), 150.0)
    rig.arm.move_to(p.with_z(p.z - 0.5), 40.0)
    rig.arm.dwell(50_000_000)
    rig.arm.move_to(p.with_z(p.z + 8.0), 40.0)
    rig.arm.dwell(400_000_000)


def main() -> None:
    photo_720 = photo_ms((1280, 720))
    photo_1080 = photo_ms((1920, 1080))
    step = device_step_ms()
    session = tap_session()
    emit(
        {
            "benchmark": "sim_speed",
            "photo_1280x720": photo_720,
            "photo_1920x1080": photo_1080,
            "device_step": step,
            "tap_session": session,
            "targets": {
                "photo_1280x720_median_ms": 30.0,
                "device_step_median_ms": 5.0,
                "tap_session_wall_s": 15.0,
            },
            "meets_targets": {
                "photo": photo_720["median_ms"] <= 30.0,
                "device_step": max(step["touch_sample_median_ms"], step["fresh_render_median_ms"]) <= 5.0,
                "tap_session": session["wall_s"] <= 15.0,
            },
        }
    )


if __name__ == "__main__":
    main()

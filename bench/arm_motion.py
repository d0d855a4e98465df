"""4-DOF arm vs XY-plane gantry on the same 200 clicks, and driver round trips against the emulators.

Prints one JSON object on its last line. Travel and time of the arms are modelled (simulated
clock), so they are deterministic for the seed; round-trip latencies are wall-clock medians.
"""

from __future__ import annotations

import random
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).parent))

from _common import emit, percentile
from robotest.arm.base import Arm
from robotest.arm.drivers.dexarm import DexArmConfig, DexArmDriver
from robotest.arm.drivers.dobot import DobotConfig, DobotDriver
from robotest.arm.drivers.sim import GantryArm, SimArm
from robotest.arm.drivers.uarm import UArmConfig, UArmDriver
from robotest.arm.emulators.registry import open_emulator
from robotest.arm.gantry import GantryGeometry
from robotest.arm.motion import MotionParams, click
from robotest.arm.safety import DeviceSurface, SafetyEnvelope, check
from robotest.arm.screen_map import ScreenToDesk
from robotest.clock import NS_PER_S, SimClock
from robotest.geometry import ScreenPoint

SEED = 7
TARGETS = 200
PHONE = ScreenToDesk.from_placement((220.0, 0.0), (64.0, 139.0), 0.0, 8.0)
PARAMS = MotionParams()
ROUND_TRIPS = 100


def _run_clicks(
    arm: Arm, clock: SimClock, targets: list[ScreenPoint], envelope: SafetyEnvelope | None
) -> dict[str, float]:
    """Click every target in turn; the 4-DOF run also passes each motion through the safety check."""
    start_ns = clock.now_ns()
    for target in targets:
        motion = click(PHONE, PARAMS, target)
        if envelope is not None:
            check(envelope, motion, arm.position())
        for waypoint in motion.waypoints:
            arm.move_to(waypoint.point, waypoint.speed_mm_s)
            if waypoint.dwell_ns:
                arm.dwell(waypoint.dwell_ns)
    return {"travel_mm": round(arm.travel_mm, 1), "time_s": round((clock.now_ns() - start_ns) / NS_PER_S, 3)}


def _motion_comparison() -> dict[str, Any]:
    rng = random.Random(SEED)
    targets = [ScreenPoint(rng.random(), rng.random()) for _ in range(TARGETS)]
    envelope = SafetyEnvelope(devices=(DeviceSurface("phone", PHONE),))
    clock = SimClock()
    arm4 = _run_clicks(SimArm(clock), clock, targets, envelope)
    results: dict[str, Any] = {"arm_4dof": arm4}
    for mode in ("axis_by_axis", "simultaneous"):
        clock = SimClock()
        gantry = GantryArm(clock, GantryGeometry(mode=mode))
        results[f"gantry_{mode}"] = _run_clicks(gantry, clock, targets, None)
    baseline = results["gantry_axis_by_axis"]
    results["ratio_4dof_vs_gantry_axis_by_axis"] = {
        "travel": round(arm4["travel_mm"] / baseline["travel_mm"], 3),
        "time": round(arm4["time_s"] / baseline["time_s"], 3),
    }
    results["targets"] = TARGETS
    results["screen_mm"] = [64.0, 139.0]
    return results


def _round_trips() -> dict[str, Any]:
    out: dict[str, Any] = {}
    factories: dict[str, Callable[[str], Arm]] = {
        "uarm": lambda port: UArmDriver(UArmConfig(port=port, poll_interval_s=0.002)),
        "dexarm": lambda port: DexArmDriver(DexArmConfig(port=port)),
        "dobot": lambda port: DobotDriver(DobotConfig(port=port, poll_interval_s=0.002)),
    }
    for name, factory in factories.items():
        with open_emulator(name, time_scale=0.01) as emulator:
            arm = factory(emulator.port)
            try:
                for _ in range(3):
                    arm.position()  # warm-up
                queries: list[float] = []
                for _ in range(ROUND_TRIPS):
                    t0 = time.perf_counter()
                    arm.position()
                    queries.append(time.perf_counter() - t0)
                home = arm.position()
                far = home.with_z(home.z - 20.0)
                moves: list[float] = []
                for i in range(10):
                    t0 = time.perf_counter()
                    arm.move_to(far if i % 2 == 0 else home, 150.0)
                    moves.append(time.perf_counter() - t0)
                out[name] = {
                    "position_query_median_ms": round(statistics.median(queries) * 1e3, 3),
                    "position_query_p90_ms": round(percentile(queries, 90) * 1e3, 3),
                    "move_20mm_at_time_scale_0.01_ms": round(statistics.median(moves) * 1e3, 3),
                }
            finally:
                arm.close()
    return out


def main() -> None:
    emit(
        {
            "benchmark": "arm_motion",
            "seed": SEED,
            "motion": _motion_comparison(),
            "driver_round_trip": _round_trips(),
            "round_trip_repeats": ROUND_TRIPS,
        }
    )


if __name__ == "__main__":
    main()

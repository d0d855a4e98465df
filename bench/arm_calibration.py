"""``calibrate arm`` on many simulated layouts: where the taps land, what is refused, how long it takes.

Each layout is built from a seed, calibrated the way ``--rig sim`` does at session start (camera by
chessboard photos, then ``calibrate arm`` with its automatic retries) and judged against the
simulator's truth, which the calibration itself never sees: for a 7 x 7 grid of targets over the
screen, the horizontal distance between the desk point a click presses and the point of the glass
that shows the target, and whether the press reaches the glass. Prints one JSON object on its last
line: median / p95 / max landing error per station kind, calibrations refused and retried, and the
calibration wall time (the machine is shared: wall times are indicative).

    python bench/arm_calibration.py [--single-seeds 20] [--pair-seeds 10] [--hmi-seeds 5]
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).parent))

import numpy as np

from _common import emit, percentile
from robotest.arm import motion as motions
from robotest.arm.safety import SafetyEnvelope
from robotest.arm.screen_map import ScreenToDesk
from robotest.errors import CalibrationError
from robotest.geometry import ScreenPoint
from robotest.recorder import sim_rig
from robotest.recorder.rig import Station
from robotest.sim.profiles import load_profile
from robotest.sim.rig import SimRig, SimRigConfig, build_sim_rig
from robotest.sim.scene import PanelFrame

GRID = np.linspace(0.03, 0.97, 7)
LIMIT_MM = 0.5
_COUNTED = "calibrate_arm"  # the function the sim rig retries with: each call is one attempt


@dataclass
class StationResult:
    kind: str  # e.g. "single/phone-notch", "pair-ref/phone-regular"
    seed: int
    attempts: int  # calibrate_arm runs, the automatic retries included
    refused: bool  # every attempt was refused: the session would not start
    wall_s: float  # camera + arm calibration
    arm_s: float  # the simulated clock over the arm calibration: how long the arm would be busy
    photos: int  # photos taken by the arm calibration
    errors_mm: list[float]  # landing error per target (empty when refused)
    shallow: int  # presses that would not reach the glass
    reason: str = ""


def landing_errors(screen_map: ScreenToDesk, frame: PanelFrame) -> tuple[list[float], int]:
    """Per grid target: the click's contact point vs the glass point showing it (truth), and how
    many presses stop above the glass."""
    width_px, height_px = frame.geometry.resolution_px
    params = motions.MotionParams()
    errors, shallow = [], 0
    for u in GRID:
        for v in GRID:
            click = motions.click(screen_map, params, ScreenPoint(float(u), float(v)))
            contact = next(w.point for w in click.waypoints if w.contact)
            truth = frame.panel_to_desk(float(u) * width_px, float(v) * height_px)
            errors.append(math.hypot(contact.x - truth.x, contact.y - truth.y))
            shallow += int(contact.z >= frame.glass_z_at(contact.x, contact.y))
    return errors, shallow


def calibrate_layout(sim: SimRig, kind_prefix: str, seed: int) -> list[StationResult]:
    """Calibrate every station of ``sim`` in turn, as ``open_sim_rig`` does (later devices keep clear
    of the ones already calibrated)."""
    results: list[StationResult] = []
    placed: list[Station] = []
    original = getattr(sim_rig, _COUNTED)
    for role, camera in sim.cameras.items():
        attempts = 0

        def counted(*args: Any, **kwargs: Any) -> Any:
            nonlocal attempts
            attempts += 1
            return original(*args, **kwargs)

        profile = sim.config.profiles[role]
        capture = camera.capture
        photos = 0

        def counted_capture(capture: Any = capture) -> Any:
            nonlocal photos
            photos += 1
            return capture()

        start, arm_start_ns = time.perf_counter(), sim.clock.now_ns()
        setattr(sim_rig, _COUNTED, counted)
        try:
            camera_calibration = sim_rig.calibrate_sim_camera(sim, role)
            limits = SafetyEnvelope(devices=tuple(st.surface for st in placed))
            arm_start_ns = sim.clock.now_ns()  # the arm's part, after the chessboard photos
            camera.capture = counted_capture  # type: ignore[method-assign]
            calibration = sim_rig.calibrate_sim_arm(sim, role, camera_calibration, limits)
        except CalibrationError as err:
            wall, arm_s = time.perf_counter() - start, (sim.clock.now_ns() - arm_start_ns) / 1e9
            results.append(
                StationResult(
                    f"{kind_prefix}{role}/{profile}",
                    seed,
                    attempts,
                    True,
                    wall,
                    arm_s,
                    photos,
                    [],
                    0,
                    str(err)[:200],
                )
            )
            continue
        finally:
            setattr(sim_rig, _COUNTED, original)
            camera.capture = capture  # type: ignore[method-assign]
        wall, arm_s = time.perf_counter() - start, (sim.clock.now_ns() - arm_start_ns) / 1e9
        errors, shallow = landing_errors(calibration.screen_map, sim.truth.station(role).panel_frame)
        results.append(
            StationResult(
                f"{kind_prefix}{role}/{profile}", seed, attempts, False, wall, arm_s, photos, errors, shallow
            )
        )
        placed.append(
            Station(
                role,
                profile,
                camera,
                camera_calibration,
                calibration.screen_map,
                "calibrate-arm",
                body_margin_mm=load_profile(profile).bezel_mm,
            )
        )
    return results


def summarise(results: list[StationResult]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for kind in sorted({r.kind for r in results}):
        group = [r for r in results if r.kind == kind]
        accepted = [r for r in group if not r.refused]
        worst = [max(r.errors_mm) for r in accepted]
        every = [e for r in accepted for e in r.errors_mm]
        out[kind] = {
            "stations": len(group),
            "refused": sum(r.refused for r in group),
            "retried": sum(r.attempts > 1 for r in group),
            "landing_mm": {
                "median": round(float(np.median(every)), 3) if every else None,
                "p95": round(percentile(every, 95), 3) if every else None,
                "max": round(max(every), 3) if every else None,
            },
            "stations_over_limit": sum(w > LIMIT_MM for w in worst),
            "worst_station": max(((round(max(r.errors_mm), 3), r.seed) for r in accepted), default=None),
            "shallow_presses": sum(r.shallow for r in accepted),
            "wall_s": {
                "median": round(float(np.median([r.wall_s for r in group])), 1),
                "max": round(max(r.wall_s for r in group), 1),
            },
            "arm_time_s": {
                "median": round(float(np.median([r.arm_s for r in group])), 1),
                "max": round(max(r.arm_s for r in group), 1),
            },
            "photos_median": float(np.median([r.photos for r in group])),
        }
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--single-seeds", type=int, default=20)
    parser.add_argument("--pair-seeds", type=int, default=10)
    parser.add_argument("--hmi-seeds", type=int, default=5)
    args = parser.parse_args()
    layouts: list[tuple[str, SimRigConfig]] = []
    for seed in range(args.single_seeds):  # the two phones in turn
        dut = ("phone-notch", "phone-regular")[seed % 2]
        layouts.append(("single/", SimRigConfig(app="notes", dut=dut, seed=seed)))
    for seed in range(args.pair_seeds):
        pair = SimRigConfig(app="notes", dut="phone-notch", ref="phone-regular", seed=seed)
        layouts.append(("pair-", pair))
    for seed in range(args.hmi_seeds):
        layouts.append(("single/", SimRigConfig(app="hmi", dut="hmi-7in", seed=seed)))
    results: list[StationResult] = []
    for prefix, config in layouts:
        with build_sim_rig(config) as sim:
            for r in calibrate_layout(sim, prefix, config.seed):
                results.append(r)
                worst = f"{max(r.errors_mm):.3f}" if r.errors_mm else "-"
                print(
                    f"{r.kind:28s} seed {r.seed:2d}: attempts {r.attempts} refused {r.refused!s:5s} "
                    f"worst {worst} mm  wall {r.wall_s:5.1f} s arm {r.arm_s:5.1f} s photos {r.photos} "
                    f"{r.reason}",
                    flush=True,
                )
    everything = [e for r in results for e in r.errors_mm]
    emit(
        {
            "benchmark": "arm_calibration",
            "targets_per_station": len(GRID) ** 2,
            "limit_mm": LIMIT_MM,
            "by_station": summarise(results),
            "overall": {
                "stations": len(results),
                "refused": sum(r.refused for r in results),
                "retried": sum(r.attempts > 1 for r in results),
                "accepted_over_limit": sum(
                    bool(r.errors_mm) and max(r.errors_mm) > LIMIT_MM for r in results
                ),
                "landing_max_mm": round(max(everything), 3) if everything else None,
                "wall_s_total": round(sum(r.wall_s for r in results), 1),
                "arm_time_s_total": round(sum(r.arm_s for r in results), 1),
                "photos_total": sum(r.photos for r in results),
            },
        }
    )


if __name__ == "__main__":
    main()

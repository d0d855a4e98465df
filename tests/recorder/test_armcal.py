"""``calibrate arm`` on the simulated rig: taps land where they are meant to, bad fits are refused.

The calibration sees only the camera and the arm; simulator truth is used here to judge it."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pytest

from robotest.arm import motion as motions
from robotest.arm.kinematics import JointAngles, forward
from robotest.arm.safety import DeviceSurface, SafetyEnvelope, execute
from robotest.arm.screen_map import ScreenToDesk
from robotest.errors import CalibrationError
from robotest.geometry import DeskPoint, ScreenPoint
from robotest.recorder.armcal import ArmCalibration, ArmCalibrationParams, calibrate_arm, fit_screen_map
from robotest.recorder.sim_rig import SimRigRequest, calibrate_sim_arm, calibrate_sim_camera, open_sim_rig
from robotest.sim.rig import SimRig, SimRigConfig, build_sim_rig

SCREEN_MM = (64.0, 139.0)  # phone-regular's active area, from its profile


@dataclass
class Calibrated:
    sim: SimRig
    result: ArmCalibration
    lowest_tip_z: float  # during the calibration, from the arm's own joint samples


@pytest.fixture(scope="module")
def calibrated() -> Calibrated:
    sim = build_sim_rig(SimRigConfig(app="notes", dut="phone-regular", seed=11))
    glass = 8.0  # phone-regular's body thickness, from its profile
    result = calibrate_arm(
        sim.arm,
        sim.cameras["dut"],
        calibrate_sim_camera(sim, "dut"),
        glass,
        SafetyEnvelope(),
        screen_size_mm=SCREEN_MM,
    )
    samples = sim.arm.telemetry.drain_joint_samples()
    lowest = min(forward(sim.config.arm, JointAngles.from_tuple(s.positions)).z for s in samples)
    return Calibrated(sim, result, lowest)


def _worst_miss_mm(mapping: ScreenToDesk, sim: SimRig) -> float:
    """The worst horizontal miss over a grid of taps on the screen, judged by the simulator's truth."""
    frame = sim.truth.station("dut").panel_frame
    width_px, height_px = frame.geometry.resolution_px
    worst = 0.0
    for u in np.linspace(0.0, 1.0, 9):
        for v in np.linspace(0.0, 1.0, 9):
            pressed = mapping.to_desk(ScreenPoint(u, v))
            true = frame.panel_to_desk(u * width_px, v * height_px)
            worst = max(worst, math.hypot(pressed.x - true.x, pressed.y - true.y))
    return worst


def test_the_predicted_miss_bounds_the_real_one_with_or_without_the_screen_size(
    calibrated: Calibrated,
) -> None:
    """What a fit predicts for its worst tap (the refusal rule's measure) is not optimistic."""
    points, params = list(calibrated.result.points), ArmCalibrationParams(max_predicted_error_mm=5.0)
    for size in (SCREEN_MM, None):
        fit = fit_screen_map(points, params, 8.0, size)
        miss = _worst_miss_mm(fit.screen_map, calibrated.sim)
        predicted = params.error_sigmas * fit.corner_sigma_mm
        print(f"worst miss {miss:.3f} mm, predicted {predicted:.3f} mm, screen size {size}")
        assert miss < 0.5
        assert miss <= predicted


def test_taps_land_within_half_a_millimetre_of_the_target(calibrated: Calibrated) -> None:
    sim, result = calibrated.sim, calibrated.result
    frame = sim.truth.station("dut").panel_frame
    width_px, height_px = frame.geometry.resolution_px
    envelope = SafetyEnvelope(devices=(DeviceSurface("dut", result.screen_map, frame.geometry.bezel_mm),))
    rng = np.random.default_rng(5)
    misses, depths = [], []
    for u, v in rng.uniform(0.03, 0.97, size=(25, 2)):
        click = motions.click(result.screen_map, motions.MotionParams(), ScreenPoint(float(u), float(v)))
        execute(sim.arm, click, envelope)
        contact = next(w.point for w in click.waypoints if w.contact)
        true = frame.panel_to_desk(u * width_px, v * height_px)
        misses.append(math.hypot(contact.x - true.x, contact.y - true.y))
        depths.append(frame.glass_z_at(contact.x, contact.y) - contact.z)  # how far into the glass
    print(f"tap error: mean {np.mean(misses):.3f} mm, max {np.max(misses):.3f} mm over {len(misses)} taps")
    assert max(misses) < 0.5
    # The fitted glass slope sends each press to the glass under it, tilted device or not.
    assert min(depths) > 0.0 and max(depths) < 1.5


def test_the_map_is_the_right_way_up_for_a_landscape_hmi() -> None:
    """The screen's up comes from OCR, as in the recorder's perception: without it this HMI's quad is
    taken upside down, and every tap lands turned about the screen's centre (167 mm off)."""
    with build_sim_rig(SimRigConfig(app="hmi", dut="hmi-7in", seed=1)) as sim:
        result = calibrate_sim_arm(sim, "dut", calibrate_sim_camera(sim, "dut"), SafetyEnvelope())
        assert _worst_miss_mm(result.screen_map, sim) < 0.5


def test_the_fit_reports_what_it_measured(calibrated: Calibrated) -> None:
    result = calibrated.result
    truth = calibrated.sim.truth.station("dut")
    params = ArmCalibrationParams()
    assert result.residual_mm < params.max_rms_mm
    assert params.error_sigmas * result.corner_sigma_mm <= params.max_predicted_error_mm
    assert len(result.points) >= ArmCalibrationParams().min_points
    assert result.screen_map.scale_mm == pytest.approx((64.0, 139.0), abs=1.0)  # phone-regular's screen
    assert math.dist(result.camera_position_mm, truth.camera_pose.position) < 10.0


def test_the_stylus_never_came_near_the_glass(calibrated: Calibrated) -> None:
    assert calibrated.lowest_tip_z >= 8.0 + ArmCalibrationParams().hover_low_mm - 1e-6


def test_save_and_load_round_trip(calibrated: Calibrated, tmp_path: Path) -> None:
    path = tmp_path / "arm.yaml"
    calibrated.result.save(path)
    assert ArmCalibration.load(path) == calibrated.result
    path.write_text("format: something-else\n")
    with pytest.raises(CalibrationError, match="not an arm calibration"):
        ArmCalibration.load(path)


def test_a_bad_fit_is_refused_with_its_residual(calibrated: Calibrated) -> None:
    points = list(calibrated.result.points)
    rng = np.random.default_rng(3)

    # The camera or the device knocked during calibration: the sightings scatter by ~1 mm.
    def jolt(point: tuple[float, float]) -> tuple[float, float]:
        dx, dy = rng.normal(0, 0.015, 2)
        return (point[0] + float(dx), point[1] + float(dy))

    shaken = [replace(p, screen_low=jolt(p.screen_low), screen_high=jolt(p.screen_high)) for p in points]
    with pytest.raises(CalibrationError, match=r"RMS residual of \d+\.\d+ mm"):
        fit_screen_map(shaken, ArmCalibrationParams(), 8.0)
    with pytest.raises(CalibrationError, match="measured at 3 points, 8 are needed"):
        fit_screen_map(points[:3], ArmCalibrationParams(), 8.0)
    # Points bunched on one side leave the far corners uncertain.
    bunched = sorted(points, key=lambda p: p.desk_xy[0])[:8]
    with pytest.raises(CalibrationError, match="uncertain by"):
        fit_screen_map(bunched, ArmCalibrationParams(), 8.0)


def test_the_simulated_rig_calibrates_the_arm_at_session_start() -> None:
    rig = open_sim_rig(SimRigRequest("notes", "phone-regular", None, "light", 6))
    try:
        station = rig.station("dut")
        assert station.arm_calibration_source == "calibrate-arm"
        assert any(a.name == "calibration/dut_arm.yaml" for a in rig.attachments)
        # The calibration's moves are not part of the session's log.
        assert rig.arm.telemetry.joint_samples == [] and rig.arm.telemetry.exchanges == []
        centre = station.screen_map.to_desk(ScreenPoint(0.5, 0.5))
        assert isinstance(centre, DeskPoint) and math.hypot(centre.x, centre.y) > 100.0
    finally:
        rig.close()

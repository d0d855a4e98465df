"""The simulated 4-DOF arm and gantry: clock, sample streams, telemetry, travel."""

from __future__ import annotations

import pytest

from robotest.arm.drivers.sim import GantryArm, SimArm
from robotest.arm.kinematics import ArmGeometry, JointAngles, forward
from robotest.clock import NS_PER_MS, SimClock
from robotest.errors import ArmError
from robotest.geometry import DeskPoint

TARGETS = [
    DeskPoint(200.0, 30.0, 20.0),
    DeskPoint(200.0, 30.0, 8.0),
    DeskPoint(200.0, 30.0, 20.0),
    DeskPoint(250.0, -60.0, 20.0),
]


def _drive(arm: SimArm | GantryArm, clock: SimClock) -> list[int]:
    durations = [arm.move_to(t, 150.0).duration_ns for t in TARGETS]
    arm.dwell(300 * NS_PER_MS)
    return durations


def test_sim_arm_advances_the_clock_and_streams_samples() -> None:
    clock = SimClock()
    tips: list[tuple[int, DeskPoint]] = []
    arm = SimArm(clock, tip_listener=lambda stamp, tip: tips.append((stamp, tip)))
    start = clock.now_ns()
    durations = _drive(arm, clock)
    assert clock.now_ns() - start == sum(durations) + 300 * NS_PER_MS
    stamps = [s for s, _ in tips]
    assert stamps == sorted(stamps) and stamps[0] > start and stamps[-1] == clock.now_ns()
    assert max(b - a for a, b in zip([start, *stamps], stamps, strict=False)) <= 5 * NS_PER_MS
    joints = arm.telemetry.joint_samples
    joint_stamps = [s.stamp_ns for s in joints]
    assert max(b - a for a, b in zip([start, *joint_stamps], joint_stamps, strict=False)) <= 20 * NS_PER_MS
    # Joint samples and tip samples describe the same arm.
    tip_at = dict(tips)
    for sample in joints:
        if sample.stamp_ns in tip_at:
            assert (
                forward(arm.geometry, JointAngles.from_tuple(sample.positions)).distance_to(
                    tip_at[sample.stamp_ns]
                )
                < 1e-6
            )
    # Each move ends exactly on its target, and the tip passes below the hover height during the press.
    assert min(t.z for _, t in tips) == pytest.approx(8.0)
    assert arm.position() == TARGETS[-1]
    assert arm.travel_mm == pytest.approx(
        sum(a.distance_to(b) for a, b in zip([DeskPoint(180.0, 0.0, 80.0), *TARGETS], TARGETS, strict=False))
    )


def test_sim_arm_logs_the_commands_a_uarm_would_get() -> None:
    clock = SimClock()
    arm = SimArm(clock)
    result = arm.move_to(DeskPoint(200.0, 30.0, 20.0), 100.0)
    tx, rx = arm.telemetry.drain_exchanges()
    assert tx.direction == "tx" and tx.data == b"#1 G1 X200.00 Y30.00 Z20.00 F6000\n"
    assert rx.direction == "rx" and rx.data == b"$1 ok\n"
    assert rx.stamp_ns - tx.stamp_ns == result.duration_ns
    assert arm.telemetry.exchanges == []


def test_unreachable_move_changes_nothing() -> None:
    clock = SimClock()
    arm = SimArm(clock)
    before = clock.now_ns()
    with pytest.raises(ArmError, match="out of reach"):
        arm.move_to(DeskPoint(600.0, 0.0, 20.0), 100.0)
    assert clock.now_ns() == before and arm.telemetry.joint_samples == [] and arm.travel_mm == 0.0
    with pytest.raises(ArmError):
        SimArm(clock, ArmGeometry(), home=DeskPoint(0.0, 0.0, 0.0))


def test_joint_sample_at_rest_reports_zero_velocity() -> None:
    clock = SimClock()
    arm = SimArm(clock)
    sample = arm.joint_sample()
    assert sample.names == ("yaw", "shoulder", "elbow", "wrist")
    assert sample.velocities == (0.0, 0.0, 0.0, 0.0)
    assert forward(arm.geometry, JointAngles.from_tuple(sample.positions)).distance_to(arm.position()) < 1e-9


def test_gantry_arm_streams_axis_positions_in_metres() -> None:
    clock = SimClock()
    tips: list[tuple[int, DeskPoint]] = []
    arm = GantryArm(clock, tip_listener=lambda stamp, tip: tips.append((stamp, tip)))
    _drive(arm, clock)
    last = arm.telemetry.joint_samples[-1]
    assert last.names == ("x", "y", "z")
    assert last.positions == pytest.approx((0.25, -0.06, 0.02))
    # Axis by axis: the travel is the Manhattan distance between waypoints.
    assert arm.travel_mm == pytest.approx(20 + 30 + 60 + 12 + 12 + 50 + 90)
    assert arm.telemetry.exchanges[0].data == b"G0 X200.00 Y30.00 Z20.00 F9000\n"
    assert tips[-1] == (clock.now_ns(), TARGETS[-1])

"""Trapezoidal profiles, straight-line planning under joint limits, and the gantry's timing."""

from __future__ import annotations

import math

import pytest

from robotest.arm.gantry import GantryGeometry, plan_gantry_move
from robotest.arm.kinematics import ArmGeometry
from robotest.arm.trajectory import ArmDynamics, plan_line, trapezoid
from robotest.errors import ArmError, ConfigError
from robotest.geometry import DeskPoint


def test_trapezoid_reaches_cruise_speed_on_long_moves() -> None:
    profile = trapezoid(100.0, 50.0, 100.0)  # 0.5 s to accelerate over 12.5 mm
    assert profile.peak_velocity == 50.0
    assert profile.duration_s == pytest.approx(100.0 / 50.0 + 50.0 / 100.0)
    assert profile.position_at(profile.duration_s) == 100.0
    assert profile.position_at(0.5) == pytest.approx(12.5)
    assert profile.velocity_at(1.0) == 50.0


def test_trapezoid_is_triangular_on_short_moves() -> None:
    profile = trapezoid(4.0, 50.0, 100.0)
    assert profile.peak_velocity == pytest.approx(20.0)
    assert profile.duration_s == pytest.approx(2 * math.sqrt(4.0 / 100.0))
    samples = [profile.position_at(profile.duration_s * i / 50) for i in range(51)]
    assert samples == sorted(samples) and samples[-1] == pytest.approx(4.0)


def test_line_duration_honours_tip_speed_and_joint_limits() -> None:
    geometry, dynamics = ArmGeometry(), ArmDynamics()
    start, end = DeskPoint(200.0, 60.0, 20.0), DeskPoint(260.0, -50.0, 20.0)
    motion = plan_line(geometry, dynamics, start, end, 150.0)
    assert motion.duration_s >= start.distance_to(end) / 150.0
    assert motion.tip_at(0.0) == start and motion.tip_at(motion.duration_s) == end
    limits = [math.radians(v) for v in dynamics.joint_max_velocity_deg_s]
    for i in range(101):
        rates = motion.joint_velocities_at(motion.duration_s * i / 100)
        for rate, limit in zip(rates, limits, strict=True):
            assert abs(rate) <= limit * 1.05


def test_slow_joints_stretch_the_move() -> None:
    geometry = ArmGeometry()
    slow = ArmDynamics(joint_max_velocity_deg_s=(10.0, 10.0, 10.0, 10.0))
    start, end = DeskPoint(200.0, 80.0, 20.0), DeskPoint(200.0, -80.0, 20.0)
    fast_motion = plan_line(geometry, ArmDynamics(), start, end, 200.0)
    slow_motion = plan_line(geometry, slow, start, end, 200.0)
    assert slow_motion.time_stretch > 1.0
    # The yaw sweeps ~43.6°; at 10°/s that alone takes > 4.3 s.
    assert slow_motion.duration_s > 4.3 > fast_motion.duration_s


def test_a_line_through_the_unreachable_core_is_refused() -> None:
    start, end = DeskPoint(20.0, 200.0, 20.0), DeskPoint(20.0, -200.0, 20.0)
    with pytest.raises(ArmError, match="leaves the workspace"):
        plan_line(ArmGeometry(), ArmDynamics(), start, end, 100.0)


def test_zero_length_move_takes_no_time() -> None:
    point = DeskPoint(200.0, 0.0, 30.0)
    assert plan_line(ArmGeometry(), ArmDynamics(), point, point, 100.0).duration_ns == 0


def test_dynamics_are_validated() -> None:
    with pytest.raises(ConfigError, match="joint_max_velocity_deg_s"):
        ArmDynamics(joint_max_velocity_deg_s=(1.0, 1.0, 0.0, 1.0))
    with pytest.raises(ArmError, match="speed"):
        plan_line(ArmGeometry(), ArmDynamics(), DeskPoint(200, 0, 30), DeskPoint(210, 0, 30), 0.0)


def test_gantry_axis_by_axis_travels_the_manhattan_distance() -> None:
    gantry = GantryGeometry(mode="axis_by_axis")
    start, end = DeskPoint(100.0, 0.0, 30.0), DeskPoint(160.0, 80.0, 10.0)
    motion = plan_gantry_move(gantry, start, end, 150.0)
    assert motion.length_mm == pytest.approx(60.0 + 80.0 + 20.0)
    limits = zip(gantry.axis_max_velocity_mm_s, gantry.axis_accel_mm_s2, strict=True)
    distances = (60.0, 80.0, 20.0)
    pieces = zip(distances, limits, strict=True)
    expected = sum(trapezoid(d, min(150.0, v), a).duration_s for d, (v, a) in pieces)
    assert motion.duration_s == pytest.approx(expected)
    # Going down, the stylus lowers last: halfway through it is still at the start height.
    assert motion.tip_at(motion.duration_s * 0.5).z == 30.0


def test_gantry_simultaneous_moves_in_a_straight_line() -> None:
    gantry = GantryGeometry(mode="simultaneous")
    start, end = DeskPoint(100.0, 0.0, 30.0), DeskPoint(160.0, 80.0, 30.0)
    motion = plan_gantry_move(gantry, start, end, 150.0)
    assert motion.length_mm == pytest.approx(100.0)
    mid = motion.tip_at(motion.duration_s / 2)
    assert mid.x == pytest.approx(130.0) and mid.y == pytest.approx(40.0)
    vx, vy, _ = motion.velocities_at(motion.duration_s / 2)
    assert vx <= gantry.axis_max_velocity_mm_s[0] and vy <= gantry.axis_max_velocity_mm_s[1]


def test_gantry_refuses_targets_outside_its_travel() -> None:
    with pytest.raises(ArmError, match=r"x=500\.00"):
        plan_gantry_move(GantryGeometry(), DeskPoint(100, 0, 30), DeskPoint(500, 0, 30), 100.0)
    with pytest.raises(ConfigError, match="mode"):
        GantryGeometry(mode="diagonal")  # type: ignore[arg-type]

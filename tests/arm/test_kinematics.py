"""IK/FK of the 4-DOF arm: round trips over the envelope, limits, and an ikpy cross-check."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest
from ikpy.chain import Chain
from ikpy.link import OriginLink, URDFLink

from robotest.arm.kinematics import (
    ArmGeometry,
    JointAngles,
    forward,
    inverse,
    limit_violation,
    link_points,
    reach_interval,
)
from robotest.errors import ArmError, ConfigError
from robotest.geometry import DeskPoint

GEOMETRY = ArmGeometry()


def _envelope_points(geometry: ArmGeometry, count: int, seed: int) -> list[DeskPoint]:
    """Random points strictly inside the reachable envelope (heights 0..120 mm, yaw within limits)."""
    rng = random.Random(seed)
    points: list[DeskPoint] = []
    while len(points) < count:
        z = rng.uniform(0.0, 120.0)
        reach = reach_interval(geometry, z)
        assert reach is not None
        radius = rng.uniform(reach[0] + 1.0, reach[1] - 1.0)
        yaw = math.radians(rng.uniform(geometry.yaw_limits_deg[0] + 0.5, geometry.yaw_limits_deg[1] - 0.5))
        point = DeskPoint(radius * math.cos(yaw), radius * math.sin(yaw), z)
        try:
            inverse(geometry, point)
        except ArmError:
            continue  # the reach interval is the hull at that height; a few radii inside it are not reachable
        points.append(point)
    return points


def _ikpy_chain(geometry: ArmGeometry) -> Chain:
    pitch_axis = np.array([0.0, -1.0, 0.0])  # positive pitch raises the link (x toward +z)
    zero = np.zeros(3)
    links = [
        OriginLink(),
        URDFLink("yaw", np.array([0.0, 0.0, geometry.base_z_mm]), zero, rotation=np.array([0.0, 0.0, 1.0])),
        URDFLink(
            "shoulder",
            np.array([geometry.shoulder_offset_mm, 0.0, geometry.shoulder_height_mm]),
            zero,
            rotation=pitch_axis,
        ),
        URDFLink("elbow", np.array([geometry.lower_arm_mm, 0.0, 0.0]), zero, rotation=pitch_axis),
        URDFLink("wrist", np.array([geometry.upper_arm_mm, 0.0, 0.0]), zero, rotation=pitch_axis),
        URDFLink(
            "tip", np.array([geometry.tool_front_mm, 0.0, -geometry.tool_drop_mm]), zero, joint_type="fixed"
        ),
    ]
    return Chain(links, active_links_mask=[False, True, True, True, True, False])


def test_inverse_then_forward_round_trips_over_the_envelope() -> None:
    for point in _envelope_points(GEOMETRY, 400, seed=1):
        joints = inverse(GEOMETRY, point)
        assert limit_violation(GEOMETRY, joints) is None
        assert forward(GEOMETRY, joints).distance_to(point) < 1e-9
        # The stylus stays vertical: the three pitches cancel.
        assert abs(joints.shoulder + joints.elbow + joints.wrist) < 1e-12


def test_forward_then_inverse_recovers_the_joints() -> None:
    rng = random.Random(2)
    checked = elbow_up = 0
    while checked < 300:
        a = math.radians(rng.uniform(*GEOMETRY.lower_arm_limits_deg))
        b = math.radians(rng.uniform(*GEOMETRY.upper_arm_limits_deg))
        yaw = math.radians(rng.uniform(*GEOMETRY.yaw_limits_deg))
        joints = JointAngles(yaw, a, -(a + b), b)
        if limit_violation(GEOMETRY, joints) is not None:
            continue
        tip = forward(GEOMETRY, joints)
        solved = inverse(GEOMETRY, tip)
        assert forward(GEOMETRY, solved).distance_to(tip) < 1e-9
        # Elbow-up poses (elbow above the shoulder-wrist line) are the ones inverse() returns.
        # In the arm's vertical plane: (radius, height) of shoulder, elbow and wrist.
        shoulder, elbow, wrist = ((math.hypot(p.x, p.y), p.z) for p in link_points(GEOMETRY, joints)[1:4])
        cross = (wrist[0] - shoulder[0]) * (elbow[1] - shoulder[1]) - (wrist[1] - shoulder[1]) * (
            elbow[0] - shoulder[0]
        )
        if cross > 1e-6:
            assert solved.as_tuple() == pytest.approx(joints.as_tuple(), abs=1e-9)
            elbow_up += 1
        checked += 1
    assert elbow_up > 250


def test_forward_agrees_with_ikpy_for_any_joint_vector() -> None:
    chain = _ikpy_chain(GEOMETRY)
    rng = random.Random(3)
    for _ in range(200):
        joints = JointAngles(*(rng.uniform(-1.5, 1.5) for _ in range(4)))
        frame = chain.forward_kinematics([0.0, *joints.as_tuple(), 0.0])
        ours = forward(GEOMETRY, joints)
        assert math.dist((ours.x, ours.y, ours.z), tuple(frame[:3, 3])) < 1e-9


def test_ikpy_places_the_tip_where_our_inverse_aims() -> None:
    chain = _ikpy_chain(GEOMETRY)
    for point in _envelope_points(GEOMETRY, 100, seed=4):
        joints = inverse(GEOMETRY, point)
        frame = chain.forward_kinematics([0.0, *joints.as_tuple(), 0.0])
        assert math.dist((point.x, point.y, point.z), tuple(frame[:3, 3])) < 1e-9
        # The end-effector frame is level (its z axis is the desk's z axis): the stylus is vertical.
        assert frame[2, 2] == pytest.approx(1.0, abs=1e-12)


def test_ikpy_numeric_inverse_reaches_the_same_targets() -> None:
    chain = _ikpy_chain(GEOMETRY)
    for point in _envelope_points(GEOMETRY, 10, seed=5):
        ours = inverse(GEOMETRY, point)
        guess = [0.0, *(v + 0.05 for v in ours.as_tuple()), 0.0]
        theirs = chain.inverse_kinematics([point.x, point.y, point.z], initial_position=guess)
        reached = forward(GEOMETRY, JointAngles.from_tuple(list(theirs[1:5])))
        assert reached.distance_to(point) < 1e-3  # a numeric solver, so a looser bound


def test_link_points_have_the_link_lengths() -> None:
    joints = inverse(GEOMETRY, DeskPoint(200.0, 40.0, 10.0))
    base, shoulder, elbow, wrist, tip = link_points(GEOMETRY, joints)
    assert base == DeskPoint(0.0, 0.0, 0.0)
    assert shoulder.z == pytest.approx(GEOMETRY.shoulder_height_mm)
    assert shoulder.distance_to(elbow) == pytest.approx(GEOMETRY.lower_arm_mm)
    assert elbow.distance_to(wrist) == pytest.approx(GEOMETRY.upper_arm_mm)
    assert wrist.z - tip.z == pytest.approx(GEOMETRY.tool_drop_mm)
    assert math.hypot(tip.x, tip.y) - math.hypot(wrist.x, wrist.y) == pytest.approx(GEOMETRY.tool_front_mm)
    assert tip.distance_to(DeskPoint(200.0, 40.0, 10.0)) < 1e-9


def test_reach_interval_bounds_are_tight() -> None:
    for z in (0.0, 10.0, 60.0):
        reach = reach_interval(GEOMETRY, z)
        assert reach is not None
        inverse(GEOMETRY, DeskPoint(reach[1] - 0.5, 0.0, z))
        with pytest.raises(ArmError):
            inverse(GEOMETRY, DeskPoint(reach[1] + 0.5, 0.0, z))
        inverse(GEOMETRY, DeskPoint(reach[0] + 0.5, 0.0, z))
        with pytest.raises(ArmError):
            inverse(GEOMETRY, DeskPoint(reach[0] - 0.5, 0.0, z))
    assert reach_interval(GEOMETRY, 400.0) is None


@pytest.mark.parametrize(
    ("target", "fragment"),
    [
        (DeskPoint(500.0, 0.0, 10.0), "out of reach"),
        (DeskPoint(-150.0, -60.0, 10.0), "yaw"),
        (DeskPoint(60.0, 0.0, 10.0), "out of reach"),
    ],
)
def test_unreachable_targets_name_the_target_and_the_envelope(target: DeskPoint, fragment: str) -> None:
    with pytest.raises(ArmError) as caught:
        inverse(GEOMETRY, target)
    message = str(caught.value)
    assert str(target) in message
    assert fragment in message
    assert "envelope" in message and "radial reach" in message


def test_geometry_is_validated() -> None:
    with pytest.raises(ConfigError, match="lower_arm_mm"):
        ArmGeometry(lower_arm_mm=0.0)
    with pytest.raises(ConfigError, match="yaw_limits_deg"):
        ArmGeometry(yaw_limits_deg=(30.0, 10.0))
    with pytest.raises(ConfigError, match="yaw_limits_deg"):
        ArmGeometry(yaw_limits_deg=(-200.0, 10.0))


def test_joint_angles_from_tuple_checks_length() -> None:
    assert JointAngles.from_tuple([1, 2, 3, 4]).as_tuple() == (1.0, 2.0, 3.0, 4.0)
    with pytest.raises(ArmError, match="4 values"):
        JointAngles.from_tuple([1.0, 2.0])

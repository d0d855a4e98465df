"""Kinematics of a 4-DOF desktop arm whose stylus stays vertical (uArm Swift Pro-like).

Joints: base yaw, then three pitch joints. The shoulder lifts the lower arm, the elbow bends the
upper arm, and the wrist pitch is whatever keeps the end-effector level, so the stylus always
points straight down (on the uArm a parallelogram linkage does this passively).

Joint convention (radians, a chain any solver can rebuild, see tests/arm/test_kinematics.py):
- ``yaw``: rotation about +z, 0 = facing +x, positive turns toward +y (left);
- ``shoulder``: lower-arm elevation above the horizontal (the firmware's angle A);
- ``elbow``: upper-arm pitch relative to the lower arm, positive raises it
  (the firmware's angle B, the upper arm's depression below horizontal, is ``-(shoulder + elbow)``);
- ``wrist``: end-effector pitch relative to the upper arm; level stylus means
  ``shoulder + elbow + wrist == 0``.

Default dimensions and limits come from the uArm Swift Pro firmware
(uArm-Developer/SwiftProForArduino): ``Marlin/uArmParams.h`` gives ``MATH_L1 106.6`` (shoulder
pivot height above the base origin), ``MATH_L2 13.2`` (shoulder pivot ahead of the yaw axis),
``MATH_LOWER_ARM 142.07``, ``MATH_UPPER_ARM 158.81``, ``LOWER_ARM_MIN/MAX_ANGLE 0/135.6``,
``UPPER_ARM_MIN/MAX_ANGLE 0/100.7``, ``LOWER_UPPER_MIN/MAX_ANGLE 10/151`` (the angle between the
arms, ``180 - A - B``); ``Marlin/uArmAPI.h`` gives the pen end-effector offsets
``DEFAULT_PEN_FRONT 69.5`` (wrist to tip, horizontally) and ``DEFAULT_PEN_HEIGHT 74.43`` (wrist
to tip, downward); the firmware's forward map ``getXYZFromAngle`` (``Marlin/uArmAPI.cpp``) is
``stretch = La cos A + Lb cos B + L2 + front``, ``height = La sin A - Lb sin B + L1 - height_offset``.
The base yaw range ±90° is ``BASE_MIN/MAX_ANGLE`` of the v4 firmware's ``uarm_coord_convert.h``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from robotest.errors import ArmError, ConfigError
from robotest.geometry import DeskPoint

JOINT_NAMES: tuple[str, str, str, str] = ("yaw", "shoulder", "elbow", "wrist")

# The envelope scan resolution for reach_interval: 0.05° steps of the shoulder angle.
_REACH_SCAN_STEPS = 2700


@dataclass(frozen=True, slots=True)
class JointAngles:
    """The four joint positions, radians (see the module docstring for the convention)."""

    yaw: float
    shoulder: float
    elbow: float
    wrist: float

    def as_tuple(self) -> tuple[float, float, float, float]:
        return (self.yaw, self.shoulder, self.elbow, self.wrist)

    @classmethod
    def from_tuple(cls, values: tuple[float, ...] | list[float]) -> JointAngles:
        if len(values) != 4:
            raise ArmError(f"JointAngles needs 4 values ({', '.join(JOINT_NAMES)}), got {len(values)}")
        return cls(float(values[0]), float(values[1]), float(values[2]), float(values[3]))

    @property
    def lower_arm_elevation(self) -> float:
        """The firmware's angle A (radians)."""
        return self.shoulder

    @property
    def upper_arm_depression(self) -> float:
        """The firmware's angle B (radians): how far the upper arm points below the horizontal."""
        return -(self.shoulder + self.elbow)


@dataclass(frozen=True, slots=True)
class ArmGeometry:
    """Link lengths (mm) and joint limits (degrees) of the arm; defaults are the uArm Swift Pro's."""

    lower_arm_mm: float = 142.07
    upper_arm_mm: float = 158.81
    shoulder_height_mm: float = 106.6  # shoulder pivot above the base origin (firmware MATH_L1)
    shoulder_offset_mm: float = 13.2  # shoulder pivot ahead of the yaw axis (firmware MATH_L2)
    tool_front_mm: float = 69.5  # wrist pivot to stylus tip, horizontally (DEFAULT_PEN_FRONT)
    tool_drop_mm: float = 74.43  # wrist pivot to stylus tip, downward (DEFAULT_PEN_HEIGHT)
    base_z_mm: float = 0.0  # height of the base origin above the desk surface
    yaw_limits_deg: tuple[float, float] = (-90.0, 90.0)
    lower_arm_limits_deg: tuple[float, float] = (0.0, 135.6)  # angle A
    upper_arm_limits_deg: tuple[float, float] = (0.0, 100.7)  # angle B
    between_arms_limits_deg: tuple[float, float] = (10.0, 151.0)  # 180 - A - B

    def __post_init__(self) -> None:
        for name in ("lower_arm_mm", "upper_arm_mm"):
            if not getattr(self, name) > 0:
                raise ConfigError(f"ArmGeometry.{name} must be > 0 mm, got {getattr(self, name)}")
        for name in ("shoulder_height_mm", "shoulder_offset_mm", "tool_front_mm", "tool_drop_mm"):
            if getattr(self, name) < 0:
                raise ConfigError(f"ArmGeometry.{name} must be >= 0 mm, got {getattr(self, name)}")
        for name in (
            "yaw_limits_deg",
            "lower_arm_limits_deg",
            "upper_arm_limits_deg",
            "between_arms_limits_deg",
        ):
            low, high = getattr(self, name)
            if not low < high:
                raise ConfigError(
                    f"ArmGeometry.{name} must be (low, high) with low < high, got {(low, high)}"
                )
        low_yaw, high_yaw = self.yaw_limits_deg
        if not (low_yaw >= -180.0 and high_yaw <= 180.0):
            raise ConfigError(
                f"ArmGeometry.yaw_limits_deg must lie in [-180, 180], got {self.yaw_limits_deg}"
            )

    def describe_envelope(self) -> str:
        """One line for error messages: the joint limits and the reach at desk height."""
        reach = reach_interval(self, self.base_z_mm)
        reach_text = f"{reach[0]:.1f}-{reach[1]:.1f} mm" if reach else "none"
        return (
            f"yaw {self.yaw_limits_deg[0]:g}..{self.yaw_limits_deg[1]:g}°, "
            f"lower arm {self.lower_arm_limits_deg[0]:g}..{self.lower_arm_limits_deg[1]:g}°, "
            f"upper arm {self.upper_arm_limits_deg[0]:g}..{self.upper_arm_limits_deg[1]:g}°, "
            f"between arms {self.between_arms_limits_deg[0]:g}..{self.between_arms_limits_deg[1]:g}°; "
            f"radial reach at desk level {reach_text}"
        )


def limit_violation(geometry: ArmGeometry, joints: JointAngles, tolerance_deg: float = 1e-9) -> str | None:
    """Which joint limit ``joints`` break (a sentence), or None when all hold."""
    a = math.degrees(joints.lower_arm_elevation)
    b = math.degrees(joints.upper_arm_depression)
    checks = (
        ("yaw", math.degrees(joints.yaw), geometry.yaw_limits_deg),
        ("lower arm angle A", a, geometry.lower_arm_limits_deg),
        ("upper arm angle B", b, geometry.upper_arm_limits_deg),
        ("angle between the arms", 180.0 - a - b, geometry.between_arms_limits_deg),
    )
    for label, value, (low, high) in checks:
        if not low - tolerance_deg <= value <= high + tolerance_deg:
            return f"{label} {value:.2f}° outside {low:g}..{high:g}°"
    return None


def _wrist_in_shoulder_plane(geometry: ArmGeometry, radius_mm: float, z_mm: float) -> tuple[float, float]:
    """Wrist pivot relative to the shoulder pivot in the arm's vertical plane: (forward, up)."""
    forward = radius_mm - geometry.shoulder_offset_mm - geometry.tool_front_mm
    up = z_mm + geometry.tool_drop_mm - geometry.base_z_mm - geometry.shoulder_height_mm
    return forward, up


def inverse(geometry: ArmGeometry, target: DeskPoint) -> JointAngles:
    """Joint angles that put the stylus tip on ``target`` (elbow-up solution, stylus vertical).

    Raises ArmError naming the target and the envelope when no solution respects the limits.
    """
    radius = math.hypot(target.x, target.y)
    yaw = math.atan2(target.y, target.x) if radius > 0 else 0.0
    forward, up = _wrist_in_shoulder_plane(geometry, radius, target.z)
    la, lb = geometry.lower_arm_mm, geometry.upper_arm_mm
    span = math.hypot(forward, up)
    if span == 0.0:
        raise ArmError(
            f"target {target} puts the wrist on the shoulder pivot; envelope: {geometry.describe_envelope()}"
        )
    cos_at_shoulder = (la * la + span * span - lb * lb) / (2.0 * la * span)
    if not -1.0 <= cos_at_shoulder <= 1.0:
        raise ArmError(
            f"target {target} is out of reach: wrist {span:.1f} mm from the shoulder, the arms span "
            f"{abs(la - lb):.1f}-{la + lb:.1f} mm; envelope: {geometry.describe_envelope()}"
        )
    shoulder = math.atan2(up, forward) + math.acos(cos_at_shoulder)
    upper_direction = math.atan2(up - la * math.sin(shoulder), forward - la * math.cos(shoulder))
    elbow = upper_direction - shoulder
    # Keep the elbow angle in (-pi, pi] so the convention is unique.
    elbow = math.atan2(math.sin(elbow), math.cos(elbow))
    joints = JointAngles(yaw=yaw, shoulder=shoulder, elbow=elbow, wrist=-(shoulder + elbow))
    violation = limit_violation(geometry, joints)
    if violation is not None:
        raise ArmError(
            f"target {target} is out of reach: {violation}; envelope: {geometry.describe_envelope()}"
        )
    return joints


def link_points(geometry: ArmGeometry, joints: JointAngles) -> list[DeskPoint]:
    """Base, shoulder, elbow, wrist and stylus tip, in the arm base frame (mm)."""
    cy, sy = math.cos(joints.yaw), math.sin(joints.yaw)

    def at(forward: float, z: float) -> DeskPoint:
        return DeskPoint(forward * cy, forward * sy, z)

    z0 = geometry.base_z_mm
    shoulder_fwd, shoulder_z = geometry.shoulder_offset_mm, z0 + geometry.shoulder_height_mm
    a = joints.shoulder
    elbow_fwd = shoulder_fwd + geometry.lower_arm_mm * math.cos(a)
    elbow_z = shoulder_z + geometry.lower_arm_mm * math.sin(a)
    upper = a + joints.elbow
    wrist_fwd = elbow_fwd + geometry.upper_arm_mm * math.cos(upper)
    wrist_z = elbow_z + geometry.upper_arm_mm * math.sin(upper)
    tool = upper + joints.wrist  # 0 when the end-effector is level
    # The tool is a rigid L: tool_front along its axis, then tool_drop perpendicular (down when level).
    tip_fwd = wrist_fwd + geometry.tool_front_mm * math.cos(tool) + geometry.tool_drop_mm * math.sin(tool)
    tip_z = wrist_z + geometry.tool_front_mm * math.sin(tool) - geometry.tool_drop_mm * math.cos(tool)
    return [
        at(0.0, z0),
        at(shoulder_fwd, shoulder_z),
        at(elbow_fwd, elbow_z),
        at(wrist_fwd, wrist_z),
        at(tip_fwd, tip_z),
    ]


def forward(geometry: ArmGeometry, joints: JointAngles) -> DeskPoint:
    """Where the stylus tip is for ``joints`` (any wrist angle; level when the three pitches sum to 0)."""
    return link_points(geometry, joints)[-1]


def reach_interval(geometry: ArmGeometry, z_mm: float) -> tuple[float, float] | None:
    """The (min, max) horizontal distance of the tip from the yaw axis at height ``z_mm``, or None.

    Found by scanning the lower-arm angle over its limits and solving the upper-arm angle that gives
    this height, keeping the poses inside every limit. Accurate to the scan step (~0.1 mm).
    """
    la, lb = geometry.lower_arm_mm, geometry.upper_arm_mm
    _, up = _wrist_in_shoulder_plane(geometry, 0.0, z_mm)
    a_low, a_high = (math.radians(v) for v in geometry.lower_arm_limits_deg)
    b_low, b_high = (math.radians(v) for v in geometry.upper_arm_limits_deg)
    ab_low, ab_high = (math.radians(v) for v in geometry.between_arms_limits_deg)
    radii: list[float] = []
    for i in range(_REACH_SCAN_STEPS + 1):
        a = a_low + (a_high - a_low) * i / _REACH_SCAN_STEPS
        sin_b = (la * math.sin(a) - up) / lb
        if not -1.0 <= sin_b <= 1.0:
            continue
        for b in (math.asin(sin_b), math.pi - math.asin(sin_b)):
            if b_low <= b <= b_high and ab_low <= math.pi - a - b <= ab_high:
                forward = la * math.cos(a) + lb * math.cos(b)
                radii.append(forward + geometry.shoulder_offset_mm + geometry.tool_front_mm)
    if not radii:
        return None
    return (max(0.0, min(radii)), max(radii))

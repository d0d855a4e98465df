"""Motion timing for the 4-DOF arm: trapezoidal speed profiles along straight tip lines.

A tip move is a straight line. Its path parameter follows a trapezoidal profile (accelerate,
cruise, decelerate) at the requested tip speed; the whole profile is then stretched in time,
uniformly, until no joint exceeds its velocity or acceleration limit. The stretch factor is found
from the joints' path derivatives sampled along the line, so the move's duration honours both the
Cartesian and the joint limits, and every sampled pose is checked against the joint limits (a line
that leaves the workspace between two reachable ends is refused).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from robotest.arm.kinematics import ArmGeometry, JointAngles, inverse
from robotest.clock import NS_PER_S
from robotest.errors import ArmError, ConfigError
from robotest.geometry import DeskPoint

# Poses checked along a line: at least this many, and at least one every _CHECK_SPACING_MM.
_MIN_CHECKS = 16
_CHECK_SPACING_MM = 2.0


@dataclass(frozen=True, slots=True)
class Trapezoid:
    """A 1-D rest-to-rest trapezoidal (or triangular) profile over ``distance``."""

    distance: float
    peak_velocity: float
    accel: float

    @property
    def accel_time_s(self) -> float:
        return self.peak_velocity / self.accel if self.accel > 0 else 0.0

    @property
    def duration_s(self) -> float:
        if self.distance == 0.0:
            return 0.0
        return self.distance / self.peak_velocity + self.accel_time_s

    def position_at(self, t_s: float) -> float:
        """Distance covered after ``t_s`` seconds (clamped to [0, distance])."""
        total = self.duration_s
        if t_s <= 0.0 or total == 0.0:
            return 0.0
        if t_s >= total:
            return self.distance
        ta = self.accel_time_s
        if t_s < ta:
            return 0.5 * self.accel * t_s * t_s
        if t_s <= total - ta:
            return 0.5 * self.accel * ta * ta + self.peak_velocity * (t_s - ta)
        remaining = total - t_s
        return self.distance - 0.5 * self.accel * remaining * remaining

    def velocity_at(self, t_s: float) -> float:
        total = self.duration_s
        if t_s <= 0.0 or t_s >= total:
            return 0.0
        ta = self.accel_time_s
        if t_s < ta:
            return self.accel * t_s
        if t_s <= total - ta:
            return self.peak_velocity
        return self.accel * (total - t_s)


def trapezoid(distance: float, max_velocity: float, max_accel: float) -> Trapezoid:
    """The fastest rest-to-rest profile over ``distance`` within the velocity and acceleration bounds."""
    if distance < 0:
        raise ArmError(f"a profile needs a distance >= 0, got {distance}")
    if not (max_velocity > 0 and max_accel > 0):
        raise ArmError(f"a profile needs velocity and acceleration > 0, got {max_velocity}, {max_accel}")
    # Triangular when the distance is too short to reach max_velocity.
    peak = min(max_velocity, math.sqrt(distance * max_accel))
    return Trapezoid(distance=distance, peak_velocity=peak if distance > 0 else max_velocity, accel=max_accel)


@dataclass(frozen=True, slots=True)
class ArmDynamics:
    """Speed limits of the arm. Joint limits are per joint (yaw, shoulder, elbow, wrist)."""

    joint_max_velocity_deg_s: tuple[float, float, float, float] = (180.0, 180.0, 180.0, 360.0)
    joint_max_accel_deg_s2: tuple[float, float, float, float] = (1200.0, 1200.0, 1200.0, 2400.0)
    tip_max_speed_mm_s: float = 300.0
    tip_accel_mm_s2: float = 2000.0

    def __post_init__(self) -> None:
        for name in ("joint_max_velocity_deg_s", "joint_max_accel_deg_s2"):
            values = getattr(self, name)
            if len(values) != 4 or not all(v > 0 for v in values):
                raise ConfigError(f"ArmDynamics.{name} must be 4 values > 0, got {values}")
        for name in ("tip_max_speed_mm_s", "tip_accel_mm_s2"):
            if not getattr(self, name) > 0:
                raise ConfigError(f"ArmDynamics.{name} must be > 0, got {getattr(self, name)}")


def _lerp(a: DeskPoint, b: DeskPoint, u: float) -> DeskPoint:
    return DeskPoint(a.x + (b.x - a.x) * u, a.y + (b.y - a.y) * u, a.z + (b.z - a.z) * u)


@dataclass(frozen=True, slots=True)
class LineMotion:
    """A planned straight-line tip move: where the tip and joints are at any time of it."""

    geometry: ArmGeometry
    start: DeskPoint
    end: DeskPoint
    profile: Trapezoid  # over the path length, in the unstretched time base
    time_stretch: float  # >= 1: how much the joint limits slowed the profile down

    @property
    def length_mm(self) -> float:
        return self.profile.distance

    @property
    def duration_s(self) -> float:
        return self.profile.duration_s * self.time_stretch

    @property
    def duration_ns(self) -> int:
        return round(self.duration_s * NS_PER_S)

    def _fraction_at(self, t_s: float) -> float:
        if self.profile.distance == 0.0:
            return 1.0
        return self.profile.position_at(t_s / self.time_stretch) / self.profile.distance

    def tip_at(self, t_s: float) -> DeskPoint:
        return _lerp(self.start, self.end, self._fraction_at(t_s))

    def tip_speed_at(self, t_s: float) -> float:
        return self.profile.velocity_at(t_s / self.time_stretch) / self.time_stretch

    def joints_at(self, t_s: float) -> JointAngles:
        return inverse(self.geometry, self.tip_at(t_s))

    def joint_velocities_at(self, t_s: float) -> tuple[float, float, float, float]:
        """Joint rates (rad/s): the joints' path derivative times the tip speed."""
        speed = self.tip_speed_at(t_s)
        if speed == 0.0:
            return (0.0, 0.0, 0.0, 0.0)
        u = self._fraction_at(t_s)
        du = min(1e-4, 0.5 / max(self.profile.distance, 1.0))
        lo, hi = max(0.0, u - du), min(1.0, u + du)
        q_lo = inverse(self.geometry, _lerp(self.start, self.end, lo)).as_tuple()
        q_hi = inverse(self.geometry, _lerp(self.start, self.end, hi)).as_tuple()
        ds = (hi - lo) * self.profile.distance
        return (
            (q_hi[0] - q_lo[0]) / ds * speed,
            (q_hi[1] - q_lo[1]) / ds * speed,
            (q_hi[2] - q_lo[2]) / ds * speed,
            (q_hi[3] - q_lo[3]) / ds * speed,
        )


def plan_line(
    geometry: ArmGeometry, dynamics: ArmDynamics, start: DeskPoint, end: DeskPoint, speed_mm_s: float
) -> LineMotion:
    """Plan a straight tip move at up to ``speed_mm_s``; ArmError if any pose on it is unreachable."""
    if not speed_mm_s > 0:
        raise ArmError(f"move speed must be > 0 mm/s, got {speed_mm_s}")
    length = start.distance_to(end)
    speed = min(speed_mm_s, dynamics.tip_max_speed_mm_s)
    profile = trapezoid(length, speed, dynamics.tip_accel_mm_s2)
    checks = max(_MIN_CHECKS, math.ceil(length / _CHECK_SPACING_MM))
    poses: list[tuple[float, float, float, float]] = []
    for i in range(checks + 1):
        point = _lerp(start, end, i / checks)
        try:
            poses.append(inverse(geometry, point).as_tuple())
        except ArmError as err:
            raise ArmError(f"the line {start} -> {end} leaves the workspace at {point}: {err}") from err
    if length == 0.0:
        return LineMotion(geometry, start, end, profile, 1.0)
    ds = length / checks
    # Path derivatives q'(s), q''(s) by finite differences; joint rate = q' v, accel = q'' v^2 + q' a.
    v_max = [math.radians(v) for v in dynamics.joint_max_velocity_deg_s]
    a_max = [math.radians(a) for a in dynamics.joint_max_accel_deg_s2]
    v, a = profile.peak_velocity, profile.accel
    stretch = 1.0
    for j in range(4):
        series = [pose[j] for pose in poses]
        first = [(series[i + 1] - series[i]) / ds for i in range(checks)]
        second = [(series[i + 1] - 2 * series[i] + series[i - 1]) / (ds * ds) for i in range(1, checks)]
        peak_rate = max(abs(d) for d in first) * v
        peak_accel = max(abs(d) for d in first) * a + (max(abs(d) for d in second) * v * v if second else 0.0)
        stretch = max(stretch, peak_rate / v_max[j], math.sqrt(peak_accel / a_max[j]))
    return LineMotion(geometry, start, end, profile, stretch)

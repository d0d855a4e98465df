"""The safety envelope: every motion is checked as a whole before the arm moves at all.

Whatever a motion came from (a strategy, a replayed log, a hand-written file), :func:`check`
walks each leg in steps of at most ``check_step_mm`` and refuses it with a
:class:`~robotest.errors.SafetyError` naming the waypoint and the limit when:
- a pose is outside the workspace (radius, height, yaw limits of the envelope, or the arm's own
  joint limits);
- the stylus comes closer than ``min_clearance_mm`` to a device's surface or to the desk, except on
  a touch leg (one that ends on, or starts from, a contact waypoint) over a device's screen area,
  and even then never deeper than ``max_touch_depth_mm`` below the glass;
- a contact waypoint lies outside every device's screen;
- a leg is faster than the speed limits.
:func:`execute` checks, then runs the motion on an :class:`~robotest.arm.base.Arm`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from robotest.arm.base import Arm, MoveResult
from robotest.arm.kinematics import ArmGeometry, inverse
from robotest.arm.motion import Motion, Waypoint
from robotest.arm.screen_map import ScreenToDesk
from robotest.errors import ArmError, ConfigError, SafetyError
from robotest.geometry import DeskPoint

_SCREEN_EDGE_TOLERANCE = 1e-9


@dataclass(frozen=True, slots=True)
class DeviceSurface:
    """A device on the desk: its screen (map and glass height) and the body around it."""

    name: str
    screen: ScreenToDesk
    body_margin_mm: float = 6.0  # bezel: the body extends this far beyond the screen on every side
    # The bezel in screen units (u, v); over_body is asked for every sample of every motion.
    _margin_uv: tuple[float, float] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.body_margin_mm < 0:
            raise ConfigError(
                f"DeviceSurface {self.name!r}: body_margin_mm must be >= 0, got {self.body_margin_mm}"
            )
        width, height = self.screen.scale_mm
        object.__setattr__(self, "_margin_uv", (self.body_margin_mm / width, self.body_margin_mm / height))

    def _screen_uv(self, point: DeskPoint) -> tuple[float, float]:
        uv = self.screen.to_screen(point)
        return uv.x, uv.y

    def over_screen(self, point: DeskPoint) -> bool:
        u, v = self._screen_uv(point)
        # A rounding tolerance, so that a screen corner mapped to the desk and back still counts.
        tol = _SCREEN_EDGE_TOLERANCE
        return -tol <= u <= 1.0 + tol and -tol <= v <= 1.0 + tol

    def glass_z_below(self, point: DeskPoint) -> float:
        """Height of the glass plane straight below ``point`` (extended over the bezel)."""
        return self.screen.glass_z_at(self.screen.to_screen(point))

    def over_body(self, point: DeskPoint) -> bool:
        u, v = self._screen_uv(point)
        mu, mv = self._margin_uv
        return -mu <= u <= 1.0 + mu and -mv <= v <= 1.0 + mv


@dataclass(frozen=True, slots=True)
class SafetyEnvelope:
    """Workspace, clearance and speed limits for one rig."""

    geometry: ArmGeometry = field(default_factory=ArmGeometry)
    devices: tuple[DeviceSurface, ...] = ()
    radius_range_mm: tuple[float, float] = (120.0, 340.0)
    z_range_mm: tuple[float, float] = (-2.0, 160.0)
    yaw_range_deg: tuple[float, float] = (-80.0, 80.0)
    min_clearance_mm: float = 3.0
    max_touch_depth_mm: float = 2.0
    max_speed_mm_s: float = 250.0
    max_contact_speed_mm_s: float = 150.0
    check_step_mm: float = 1.0

    def __post_init__(self) -> None:
        for name in ("radius_range_mm", "z_range_mm", "yaw_range_deg"):
            low, high = getattr(self, name)
            if not low < high:
                raise ConfigError(
                    f"SafetyEnvelope.{name} must be (low, high) with low < high, got {(low, high)}"
                )
        for name in (
            "min_clearance_mm",
            "max_touch_depth_mm",
            "max_speed_mm_s",
            "max_contact_speed_mm_s",
            "check_step_mm",
        ):
            if not getattr(self, name) > 0:
                raise ConfigError(f"SafetyEnvelope.{name} must be > 0, got {getattr(self, name)}")
        names = [d.name for d in self.devices]
        if len(set(names)) != len(names):
            raise ConfigError(f"SafetyEnvelope.devices have repeated names: {names}")


def _describe(motion: Motion, index: int) -> str:
    return f"{motion.operation}: waypoint {index} {motion.waypoints[index].point}"


def _check_pose(envelope: SafetyEnvelope, point: DeskPoint) -> str | None:
    radius = math.hypot(point.x, point.y)
    low, high = envelope.radius_range_mm
    if not low <= radius <= high:
        return f"radius {radius:.1f} mm outside the envelope's {low:g}..{high:g} mm"
    low, high = envelope.z_range_mm
    if not low <= point.z <= high:
        return f"height z={point.z:.2f} mm outside the envelope's {low:g}..{high:g} mm"
    yaw = math.degrees(math.atan2(point.y, point.x))
    low, high = envelope.yaw_range_deg
    if not low <= yaw <= high:
        return f"yaw {yaw:.1f}° outside the envelope's {low:g}..{high:g}°"
    try:
        inverse(envelope.geometry, point)
    except ArmError as err:
        return f"the arm cannot reach it ({err})"
    return None


def _check_clearance(envelope: SafetyEnvelope, point: DeskPoint, touch_leg: bool) -> str | None:
    below = [d for d in envelope.devices if d.over_body(point)]
    if not below:
        if point.z < envelope.min_clearance_mm:
            return (
                f"the tip is {point.z:.2f} mm above the desk, under the "
                f"{envelope.min_clearance_mm:g} mm clearance"
            )
        return None
    device = max(below, key=lambda d: d.glass_z_below(point))  # the highest surface under the tip
    height = point.z - device.glass_z_below(point)
    if height >= envelope.min_clearance_mm:
        return None
    if not touch_leg:
        return (
            f"the tip is {height:.2f} mm above {device.name!r}, under the "
            f"{envelope.min_clearance_mm:g} mm clearance outside a touch"
        )
    if not device.over_screen(point):
        return f"a touch leg comes down on {device.name!r} outside its screen area"
    if height < -envelope.max_touch_depth_mm:
        return (
            f"the tip presses {-height:.2f} mm into {device.name!r}'s glass, deeper than "
            f"{envelope.max_touch_depth_mm:g} mm"
        )
    return None


def _check_waypoint(envelope: SafetyEnvelope, waypoint: Waypoint) -> str | None:
    if waypoint.dwell_ns < 0:
        return f"negative dwell {waypoint.dwell_ns} ns"
    if not 0 < waypoint.speed_mm_s <= envelope.max_speed_mm_s:
        return f"speed {waypoint.speed_mm_s:g} mm/s outside 0..{envelope.max_speed_mm_s:g} mm/s"
    if waypoint.contact:
        if waypoint.speed_mm_s > envelope.max_contact_speed_mm_s:
            return (
                f"touch-leg speed {waypoint.speed_mm_s:g} mm/s above the "
                f"{envelope.max_contact_speed_mm_s:g} mm/s contact limit"
            )
        if not any(d.over_screen(waypoint.point) for d in envelope.devices):
            return "a contact waypoint outside every device's screen area"
    return None


def check(envelope: SafetyEnvelope, motion: Motion, start: DeskPoint) -> None:
    """Refuse ``motion``, run from the tip at ``start``, with SafetyError if any part leaves the envelope."""
    previous = start
    previous_contact = False
    for index, waypoint in enumerate(motion.waypoints):
        problem = _check_waypoint(envelope, waypoint)
        if problem is not None:
            raise SafetyError(f"{_describe(motion, index)}: {problem}; the motion was refused before moving")
        touch_leg = waypoint.contact or previous_contact
        steps = max(1, math.ceil(previous.distance_to(waypoint.point) / envelope.check_step_mm))
        # The leg's start was checked as the previous leg's end, except the arm's own start.
        for step in range(0 if index == 0 else 1, steps + 1):
            u = step / steps
            point = DeskPoint(
                previous.x + (waypoint.point.x - previous.x) * u,
                previous.y + (waypoint.point.y - previous.y) * u,
                previous.z + (waypoint.point.z - previous.z) * u,
            )
            problem = _check_pose(envelope, point) or _check_clearance(envelope, point, touch_leg)
            if problem is not None:
                where = (
                    f"{motion.operation}: the arm's start {start}"
                    if step == 0
                    else f"{_describe(motion, index)}, on the leg to it at {point}"
                )
                raise SafetyError(f"{where}: {problem}; the motion was refused before moving")
        previous, previous_contact = waypoint.point, waypoint.contact


@dataclass(frozen=True, slots=True)
class ExecutionResult:
    """What executing a motion cost."""

    operation: str
    moves: tuple[MoveResult, ...]
    duration_ns: int  # moves and dwells
    path_mm: float


def execute(arm: Arm, motion: Motion, envelope: SafetyEnvelope) -> ExecutionResult:
    """Check the whole motion from the arm's current position, then run it leg by leg."""
    duration_ns = 0
    check(envelope, motion, arm.position())
    moves: list[MoveResult] = []
    for waypoint in motion.waypoints:
        result = arm.move_to(waypoint.point, waypoint.speed_mm_s)
        moves.append(result)
        duration_ns += result.duration_ns
        if waypoint.dwell_ns > 0:
            arm.dwell(waypoint.dwell_ns)
            duration_ns += waypoint.dwell_ns
    return ExecutionResult(motion.operation, tuple(moves), duration_ns, sum(m.path_mm for m in moves))

"""The XY-plane gantry (the VTest / RoScript baseline arm): three linear axes carrying a stylus.

Two ways it can move, both common on such machines:
- ``axis_by_axis``: one axis at a time, each with its own trapezoid (lift first when going up,
  lower last when going down, so the stylus never drags); travel is the Manhattan distance;
- ``simultaneous``: a coordinated straight line (the Grbl/Marlin linear move), its speed and
  acceleration capped so that no axis exceeds its own limits; travel is the Euclidean distance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from robotest.arm.trajectory import Trapezoid, trapezoid
from robotest.clock import NS_PER_S
from robotest.errors import ArmError, ConfigError
from robotest.geometry import DeskPoint

GantryMode = Literal["axis_by_axis", "simultaneous"]
GANTRY_AXES: tuple[str, str, str] = ("x", "y", "z")


@dataclass(frozen=True, slots=True)
class GantryGeometry:
    """Travel ranges (mm, desk frame) and per-axis speed limits of the gantry."""

    x_range_mm: tuple[float, float] = (0.0, 400.0)
    y_range_mm: tuple[float, float] = (-200.0, 200.0)
    z_range_mm: tuple[float, float] = (0.0, 120.0)
    axis_max_velocity_mm_s: tuple[float, float, float] = (300.0, 300.0, 100.0)
    axis_accel_mm_s2: tuple[float, float, float] = (2000.0, 2000.0, 1000.0)
    mode: GantryMode = "axis_by_axis"

    def __post_init__(self) -> None:
        for name in ("x_range_mm", "y_range_mm", "z_range_mm"):
            low, high = getattr(self, name)
            if not low < high:
                raise ConfigError(
                    f"GantryGeometry.{name} must be (low, high) with low < high, got {(low, high)}"
                )
        for name in ("axis_max_velocity_mm_s", "axis_accel_mm_s2"):
            values = getattr(self, name)
            if len(values) != 3 or not all(v > 0 for v in values):
                raise ConfigError(f"GantryGeometry.{name} must be 3 values > 0, got {values}")
        if self.mode not in ("axis_by_axis", "simultaneous"):
            raise ConfigError(
                f"GantryGeometry.mode must be 'axis_by_axis' or 'simultaneous', got {self.mode!r}"
            )

    def check_reachable(self, point: DeskPoint) -> None:
        for axis, value, (low, high) in zip(
            GANTRY_AXES,
            (point.x, point.y, point.z),
            (self.x_range_mm, self.y_range_mm, self.z_range_mm),
            strict=True,
        ):
            if not low <= value <= high:
                raise ArmError(
                    f"target {point} is out of the gantry's reach: {axis}={value:.2f} mm outside "
                    f"{low:g}..{high:g} mm (envelope x {self.x_range_mm}, y {self.y_range_mm}, "
                    f"z {self.z_range_mm})"
                )


@dataclass(frozen=True, slots=True)
class _Segment:
    """One straight piece of a gantry move, from ``start`` to ``end`` following ``profile``."""

    start: DeskPoint
    end: DeskPoint
    profile: Trapezoid


@dataclass(frozen=True, slots=True)
class GantryMotion:
    """A planned gantry move: one segment (simultaneous) or up to three (axis by axis)."""

    start: DeskPoint
    end: DeskPoint
    segments: tuple[_Segment, ...]

    @property
    def duration_s(self) -> float:
        return sum(seg.profile.duration_s for seg in self.segments)

    @property
    def duration_ns(self) -> int:
        return round(self.duration_s * NS_PER_S)

    @property
    def length_mm(self) -> float:
        return sum(seg.profile.distance for seg in self.segments)

    def tip_at(self, t_s: float) -> DeskPoint:
        elapsed = 0.0
        for seg in self.segments:
            if t_s <= elapsed + seg.profile.duration_s:
                return _along(seg, t_s - elapsed)
            elapsed += seg.profile.duration_s
        return self.end

    def velocities_at(self, t_s: float) -> tuple[float, float, float]:
        """Axis velocities (mm/s)."""
        elapsed = 0.0
        for seg in self.segments:
            if t_s <= elapsed + seg.profile.duration_s:
                speed = seg.profile.velocity_at(t_s - elapsed)
                length = seg.profile.distance
                if length == 0.0:
                    return (0.0, 0.0, 0.0)
                return (
                    (seg.end.x - seg.start.x) / length * speed,
                    (seg.end.y - seg.start.y) / length * speed,
                    (seg.end.z - seg.start.z) / length * speed,
                )
            elapsed += seg.profile.duration_s
        return (0.0, 0.0, 0.0)


def _along(seg: _Segment, t_s: float) -> DeskPoint:
    if seg.profile.distance == 0.0:
        return seg.end
    u = seg.profile.position_at(t_s) / seg.profile.distance
    return DeskPoint(
        seg.start.x + (seg.end.x - seg.start.x) * u,
        seg.start.y + (seg.end.y - seg.start.y) * u,
        seg.start.z + (seg.end.z - seg.start.z) * u,
    )


def plan_gantry_move(
    gantry: GantryGeometry, start: DeskPoint, end: DeskPoint, speed_mm_s: float
) -> GantryMotion:
    """Plan a gantry move at up to ``speed_mm_s`` (per axis, or along the line when simultaneous)."""
    if not speed_mm_s > 0:
        raise ArmError(f"move speed must be > 0 mm/s, got {speed_mm_s}")
    gantry.check_reachable(end)
    deltas = (end.x - start.x, end.y - start.y, end.z - start.z)
    if gantry.mode == "simultaneous":
        length = math.dist((start.x, start.y, start.z), (end.x, end.y, end.z))
        if length == 0.0:
            return GantryMotion(start, end, ())
        # The line's speed and accel are capped by the axis that would exceed its own limit first.
        v_cap = min(
            [speed_mm_s]
            + [vm * length / abs(d) for vm, d in zip(gantry.axis_max_velocity_mm_s, deltas, strict=True) if d]
        )
        a_cap = min(am * length / abs(d) for am, d in zip(gantry.axis_accel_mm_s2, deltas, strict=True) if d)
        return GantryMotion(start, end, (_Segment(start, end, trapezoid(length, v_cap, a_cap)),))
    # Axis by axis: lift first when going up, lower last when going down; x before y.
    order = (2, 0, 1) if deltas[2] > 0 else (0, 1, 2)
    segments: list[_Segment] = []
    here = [start.x, start.y, start.z]
    for axis in order:
        if deltas[axis] == 0.0:
            continue
        seg_start = DeskPoint(here[0], here[1], here[2])
        here[axis] += deltas[axis]
        seg_end = DeskPoint(here[0], here[1], here[2])
        axis_speed = min(speed_mm_s, gantry.axis_max_velocity_mm_s[axis])
        profile = trapezoid(abs(deltas[axis]), axis_speed, gantry.axis_accel_mm_s2[axis])
        segments.append(_Segment(seg_start, seg_end, profile))
    return GantryMotion(start, end, tuple(segments))

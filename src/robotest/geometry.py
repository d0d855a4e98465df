"""Coordinate frames shared by perception, arm control and the rig (see DESIGN.md, Coordinates).

camera pixels (raw photo) -> undistorted pixels -> screen coordinates (rectified screen, [0,1]^2,
x right, y down) -> desk millimetres (arm base frame) -> joint angles.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class ScreenPoint:
    """A point on the rectified screen, normalised: (0, 0) top-left, (1, 1) bottom-right."""

    x: float
    y: float

    def clamped(self) -> ScreenPoint:
        return ScreenPoint(min(1.0, max(0.0, self.x)), min(1.0, max(0.0, self.y)))


@dataclass(frozen=True, slots=True)
class DeskPoint:
    """A point in the arm base frame, millimetres: x forward, y left, z up, z=0 on the desk surface."""

    x: float
    y: float
    z: float

    def distance_to(self, other: DeskPoint) -> float:
        return math.dist((self.x, self.y, self.z), (other.x, other.y, other.z))

    def with_z(self, z: float) -> DeskPoint:
        return DeskPoint(self.x, self.y, z)


@dataclass(frozen=True, slots=True)
class ScreenBox:
    """An axis-aligned box on the rectified screen, normalised coordinates."""

    x0: float
    y0: float
    x1: float
    y1: float

    def __post_init__(self) -> None:
        if not (self.x0 <= self.x1 and self.y0 <= self.y1):
            raise ValueError(f"ScreenBox corners out of order: {self}")

    @property
    def center(self) -> ScreenPoint:
        return ScreenPoint((self.x0 + self.x1) / 2, (self.y0 + self.y1) / 2)

    @property
    def width(self) -> float:
        return self.x1 - self.x0

    @property
    def height(self) -> float:
        return self.y1 - self.y0

    @property
    def area(self) -> float:
        return self.width * self.height

    def iou(self, other: ScreenBox) -> float:
        ix = max(0.0, min(self.x1, other.x1) - max(self.x0, other.x0))
        iy = max(0.0, min(self.y1, other.y1) - max(self.y0, other.y0))
        inter = ix * iy
        union = self.area + other.area - inter
        return inter / union if union > 0 else 0.0

    def contains(self, point: ScreenPoint) -> bool:
        return self.x0 <= point.x <= self.x1 and self.y0 <= point.y <= self.y1

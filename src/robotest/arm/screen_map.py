"""The map from screen coordinates to desk millimetres: where a screen point lies under the stylus.

A screen lying flat on the desk is a plane at the glass height, so normalised screen coordinates
map to desk XY by a 3x3 homography (an affine map once the camera's perspective is removed, but a
homography also absorbs a small residual tilt). Its rotation is the device's deflection angle and
its column lengths are the scale (mm per screen width / height) that screen recognition reports.
``calibrate arm`` solves it from four (or more) correspondences; the simulated rig builds it from
the device's placement.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from robotest.errors import CalibrationError, ConfigError
from robotest.geometry import DeskPoint, ScreenPoint

Matrix3 = tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]]

SCREEN_CORNERS: tuple[ScreenPoint, ScreenPoint, ScreenPoint, ScreenPoint] = (
    ScreenPoint(0.0, 0.0),
    ScreenPoint(1.0, 0.0),
    ScreenPoint(1.0, 1.0),
    ScreenPoint(0.0, 1.0),
)


def _apply(h: Matrix3, x: float, y: float) -> tuple[float, float]:
    w = h[2][0] * x + h[2][1] * y + h[2][2]
    return ((h[0][0] * x + h[0][1] * y + h[0][2]) / w, (h[1][0] * x + h[1][1] * y + h[1][2]) / w)


def _as_matrix(array: np.ndarray) -> Matrix3:
    rows = [tuple(float(v) for v in row) for row in array]
    return (
        (rows[0][0], rows[0][1], rows[0][2]),
        (rows[1][0], rows[1][1], rows[1][2]),
        (rows[2][0], rows[2][1], rows[2][2]),
    )


@dataclass(frozen=True, slots=True)
class ScreenToDesk:
    """Normalised screen (x right, y down) -> desk XY (mm, arm base frame), plus the glass height.

    The glass is a plane: ``glass_z_mm`` at the screen's centre, rising by ``glass_slope_mm`` (along
    screen x, along screen y) from one edge to the other. A device never lies perfectly flat (a cable,
    a case), and a stylus pressing half a millimetre deep misses a screen that is a millimetre lower.
    """

    homography: Matrix3
    glass_z_mm: float
    glass_slope_mm: tuple[float, float] = (0.0, 0.0)
    _inverse: Matrix3 = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        array = np.array(self.homography, dtype=float)
        if array.shape != (3, 3) or not np.all(np.isfinite(array)):
            raise ConfigError(f"ScreenToDesk.homography must be a finite 3x3 matrix, got {self.homography}")
        if abs(float(np.linalg.det(array))) < 1e-12:
            raise ConfigError("ScreenToDesk.homography is singular: the screen would collapse to a line")
        object.__setattr__(self, "_inverse", _as_matrix(np.linalg.inv(array)))
        if not math.isfinite(self.glass_z_mm) or self.glass_z_mm < 0:
            raise ConfigError(
                f"ScreenToDesk.glass_z_mm must be a finite height >= 0 mm, got {self.glass_z_mm}"
            )

    @classmethod
    def from_correspondences(
        cls, screen: list[ScreenPoint], desk: list[tuple[float, float]], glass_z_mm: float
    ) -> ScreenToDesk:
        """Solve the homography from >= 4 screen/desk pairs (least squares beyond 4, DLT)."""
        if len(screen) != len(desk) or len(screen) < 4:
            raise CalibrationError(
                f"a screen-to-desk map needs >= 4 matching point pairs, got {len(screen)} screen and "
                f"{len(desk)} desk points"
            )
        rows = []
        for s, (dx, dy) in zip(screen, desk, strict=True):
            rows.append([s.x, s.y, 1.0, 0.0, 0.0, 0.0, -dx * s.x, -dx * s.y, -dx])
            rows.append([0.0, 0.0, 0.0, s.x, s.y, 1.0, -dy * s.x, -dy * s.y, -dy])
        _, singular, vt = np.linalg.svd(np.array(rows))
        h = vt[-1].reshape(3, 3)
        degenerate = singular[-2] < 1e-9 * singular[0] or abs(h[2, 2]) < 1e-12
        if degenerate or abs(float(np.linalg.det(h / h[2, 2]))) < 1e-12:
            raise CalibrationError(
                "the point pairs are degenerate (collinear or repeated): no screen-to-desk map fits them; "
                "use corners spread over the screen"
            )
        return cls(_as_matrix(h / h[2, 2]), glass_z_mm)

    @classmethod
    def from_corners(cls, desk_corners: tuple[tuple[float, float], ...], glass_z_mm: float) -> ScreenToDesk:
        """From the desk XY of the screen's top-left, top-right, bottom-right, bottom-left corners."""
        if len(desk_corners) != 4:
            raise CalibrationError(f"from_corners needs the 4 screen corners, got {len(desk_corners)}")
        return cls.from_correspondences(list(SCREEN_CORNERS), list(desk_corners), glass_z_mm)

    @classmethod
    def from_placement(
        cls,
        center_xy_mm: tuple[float, float],
        size_mm: tuple[float, float],
        yaw_deg: float,
        glass_z_mm: float,
    ) -> ScreenToDesk:
        """A screen of ``size_mm`` (width along its x, height along its y) centred at ``center_xy_mm``.

        At ``yaw_deg = 0`` the screen faces the arm like a phone held by the arm's hand: the screen's
        top points forward (+x, away from the base) and its right edge to the arm's right (-y).
        ``yaw_deg`` turns the screen counter-clockwise seen from above.
        """
        width, height = size_mm
        if not (width > 0 and height > 0):
            raise ConfigError(f"screen size must be > 0 mm, got {size_mm}")
        c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
        right = (s * width, -c * width)  # desk vector of the screen's +x over its full width
        down = (-c * height, -s * height)  # desk vector of the screen's +y over its full height
        cx, cy = center_xy_mm
        origin = (cx - 0.5 * right[0] - 0.5 * down[0], cy - 0.5 * right[1] - 0.5 * down[1])
        h = ((right[0], down[0], origin[0]), (right[1], down[1], origin[1]), (0.0, 0.0, 1.0))
        return cls(h, glass_z_mm)

    def glass_z_at(self, point: ScreenPoint) -> float:
        """Height of the glass (mm) at a screen point."""
        sx, sy = self.glass_slope_mm
        return self.glass_z_mm + sx * (point.x - 0.5) + sy * (point.y - 0.5)

    def to_desk(self, point: ScreenPoint, height_above_glass_mm: float = 0.0) -> DeskPoint:
        x, y = _apply(self.homography, point.x, point.y)
        return DeskPoint(x, y, self.glass_z_at(point) + height_above_glass_mm)

    def to_screen(self, point: DeskPoint) -> ScreenPoint:
        x, y = _apply(self._inverse, point.x, point.y)
        return ScreenPoint(x, y)

    @property
    def corners(self) -> tuple[DeskPoint, DeskPoint, DeskPoint, DeskPoint]:
        """Desk points of the screen corners on the glass: top-left, top-right, bottom-right, bottom-left."""
        a, b, c, d = (self.to_desk(p) for p in SCREEN_CORNERS)
        return (a, b, c, d)

    @property
    def deflection_deg(self) -> float:
        """The screen's rotation on the desk: the angle of its +x edge from the arm's -y axis, CCW."""
        top_left, top_right, _, _ = self.corners
        return math.degrees(math.atan2(top_right.x - top_left.x, -(top_right.y - top_left.y)))

    @property
    def scale_mm(self) -> tuple[float, float]:
        """Physical width and height of the screen (mm), measured along its top and left edges."""
        top_left, top_right, _, bottom_left = self.corners
        return (top_left.distance_to(top_right), top_left.distance_to(bottom_left))

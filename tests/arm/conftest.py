"""Rig placements shared by the arm tests: devices lying in front of the arm."""

from __future__ import annotations

from dataclasses import dataclass

import pytest

from robotest.arm.safety import DeviceSurface, SafetyEnvelope
from robotest.arm.screen_map import ScreenToDesk


@dataclass(frozen=True)
class Placement:
    """A screen of ``size_mm`` centred at ``center_xy_mm``, turned ``yaw_deg``, glass at ``glass_z_mm``."""

    name: str
    size_mm: tuple[float, float]
    center_xy_mm: tuple[float, float]
    yaw_deg: float
    glass_z_mm: float

    def mapping(self) -> ScreenToDesk:
        return ScreenToDesk.from_placement(self.center_xy_mm, self.size_mm, self.yaw_deg, self.glass_z_mm)

    def envelope(self) -> SafetyEnvelope:
        return SafetyEnvelope(devices=(DeviceSurface(self.name, self.mapping()),))


PLACEMENTS = [
    Placement("phone", (64.0, 139.0), (220.0, 0.0), 0.0, 8.0),
    Placement("phone-turned", (64.0, 139.0), (215.0, 35.0), 12.0, 8.0),
    # A 7-inch 800x480 HMI in landscape: its long side runs across the arm's reach.
    Placement("hmi", (154.0, 86.0), (225.0, 0.0), 0.0, 25.0),
    Placement("hmi-turned", (154.0, 86.0), (220.0, -20.0), -8.0, 25.0),
]


@pytest.fixture(params=PLACEMENTS, ids=[p.name for p in PLACEMENTS])
def placement(request: pytest.FixtureRequest) -> Placement:
    value: Placement = request.param
    return value

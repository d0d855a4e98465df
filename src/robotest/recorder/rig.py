"""What the recorder is handed: one station (camera + calibrations) per device role, an arm, a clock.

A :class:`Rig` is built either from the simulated rig (``--rig sim``) or from a hardware rig file.
It carries no device: the recorder reaches devices only through their cameras and the arm
(non-intrusive rule). The simulator's truth travels separately, as a :class:`TruthSource` that
only the session log's ``/sim`` topics read, and the Monkey baseline's direct-injection door is a
separate, explicitly intrusive :class:`MonkeyDoor`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal, Protocol

from robotest.arm.base import Arm
from robotest.arm.kinematics import ArmGeometry, inverse, link_points
from robotest.arm.safety import DeviceSurface, SafetyEnvelope
from robotest.arm.screen_map import ScreenToDesk
from robotest.camera.base import Camera
from robotest.clock import Clock
from robotest.geometry import DeskPoint
from robotest.perception.calibration import CameraCalibration
from robotest.schema.messages import Record
from robotest.schema.session import Attachment

RigKind = Literal["sim", "hardware"]


@dataclass(frozen=True)
class Station:
    """One device's place on the rig: the camera that watches it and the calibrations that tie the
    camera and the arm to its screen."""

    role: str
    profile: str
    camera: Camera
    camera_calibration: CameraCalibration
    screen_map: ScreenToDesk  # screen coordinates -> desk mm (the arm-to-screen calibration)
    arm_calibration_source: str  # how screen_map was obtained, recorded in the session metadata
    body_margin_mm: float = 6.0

    @property
    def surface(self) -> DeviceSurface:
        return DeviceSurface(self.role, self.screen_map, self.body_margin_mm)


class TruthSource(Protocol):
    """Simulator truth for the ``/sim`` topics: never handed to perception, strategies or bug finding."""

    def records(self, role: str, stamp_ns: int) -> list[tuple[str, Record]]:
        """(topic, record) pairs describing ``role``'s device now."""
        ...


class MonkeyDoor(Protocol):
    """INTRUSIVE: injects gestures straight into a device (the Monkey baseline only)."""

    def tap(self, x: float, y: float, kind: str) -> None: ...

    def swipe(self, x0: float, y0: float, x1: float, y1: float) -> None: ...

    def key(self, name: Literal["back", "home"]) -> None: ...


def four_dof_links(geometry: ArmGeometry) -> Callable[[DeskPoint], list[DeskPoint]]:
    def links(tip: DeskPoint) -> list[DeskPoint]:
        return link_points(geometry, inverse(geometry, tip))

    return links


def gantry_links(rail_z_mm: float) -> Callable[[DeskPoint], list[DeskPoint]]:
    def links(tip: DeskPoint) -> list[DeskPoint]:
        return [DeskPoint(tip.x, tip.y, rail_z_mm), tip]

    return links


@dataclass
class Rig:
    kind: RigKind
    clock: Clock
    arm: Arm
    stations: dict[str, Station]
    envelope: SafetyEnvelope | None  # None for arms that enforce their own limits (the gantry)
    description: str  # for the session metadata: "sim" or the rig file path
    # The arm's links (base ... tip) when its tip rests at a point: for keeping it out of the photos.
    arm_links: Callable[[DeskPoint], list[DeskPoint]] | None = None
    truth: TruthSource | None = None
    monkey_doors: dict[str, MonkeyDoor] = field(default_factory=dict)
    attachments: list[Attachment] = field(default_factory=list)
    _closers: list[Callable[[], None]] = field(default_factory=list)

    def station(self, role: str) -> Station:
        return self.stations[role]

    def close(self) -> None:
        closers, self._closers = self._closers, []
        for close in closers:
            close()

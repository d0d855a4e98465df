"""The arm interface. Drivers (``sim``, ``uarm``, ``dexarm``, ``dobot``) register by name.

An :class:`Arm` moves the stylus tip in the arm base frame (desk millimetres, see
:mod:`robotest.geometry`). It knows nothing about screens or operations: those are turned into
tip waypoints by :mod:`robotest.arm.motion`, and every waypoint passes the safety envelope before
the arm is asked to move. Every byte a driver exchanges with its controller is kept as an
:class:`ArmExchange` so a session log holds exactly what was sent and received.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Literal, Self

from robotest.geometry import DeskPoint


@dataclass(frozen=True, slots=True)
class JointSample:
    """Joint positions (radians) and velocities (rad/s) at one instant of the session clock."""

    stamp_ns: int
    names: tuple[str, ...]
    positions: tuple[float, ...]
    velocities: tuple[float, ...]


@dataclass(frozen=True, slots=True)
class ArmExchange:
    """Raw bytes one way between a driver and its controller (sim: the modelled command)."""

    stamp_ns: int
    direction: Literal["tx", "rx"]
    data: bytes


@dataclass(frozen=True, slots=True)
class MoveResult:
    """What one straight-line tip move cost."""

    start: DeskPoint
    end: DeskPoint
    duration_ns: int
    path_mm: float


@dataclass
class ArmTelemetry:
    """Buffers a driver fills while it moves; the recorder drains them into the log."""

    joint_samples: list[JointSample] = field(default_factory=list)
    exchanges: list[ArmExchange] = field(default_factory=list)

    def drain_joint_samples(self) -> list[JointSample]:
        out, self.joint_samples = self.joint_samples, []
        return out

    def drain_exchanges(self) -> list[ArmExchange]:
        out, self.exchanges = self.exchanges, []
        return out


class Arm(ABC):
    """A stylus-carrying arm. Moves block until the motion has ended (on the session clock)."""

    name: str
    telemetry: ArmTelemetry

    @abstractmethod
    def move_to(self, target: DeskPoint, speed_mm_s: float) -> MoveResult:
        """Move the tip in a straight line to ``target``; raise ``ArmError``/``DriverError`` on failure."""

    @abstractmethod
    def dwell(self, duration_ns: int) -> None:
        """Hold still for ``duration_ns`` (a long press, a settle); joint states keep streaming."""

    @abstractmethod
    def position(self) -> DeskPoint:
        """Where the tip is now, as the controller reports it."""

    @abstractmethod
    def joint_sample(self) -> JointSample:
        """The joints now."""

    @property
    @abstractmethod
    def travel_mm(self) -> float:
        """Total tip path length since the arm was opened (the paper's distance metric)."""

    def close(self) -> None:  # noqa: B027 - optional hook; drivers with a port override it
        """Release the controller. Closing twice is harmless."""

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

"""Rotrics DexArm over serial: Marlin G-code, plain ``ok`` replies, ``M114`` position, ``M400`` wait.

The DexArm's own frame has +Y forward and +X to the right, with z = 0 at its reference height;
the driver converts to the arm base frame (x forward, y left, z up from the desk). Marlin answers
each command with ``ok`` after any data lines; ``echo:busy`` keep-alives extend the wait up to the
motion timeout; ``Error:`` lines and ``echo:Unknown command`` are errors. Marlin has no sequence
numbers, so a move returns after ``M400`` (which blocks until the planner is empty); the joint
state is sampled when the move has ended (Marlin reports no live position while ``M400`` blocks).
"""

from __future__ import annotations

import re
import time
from dataclasses import dataclass, field

from robotest.arm.base import JointSample, MoveResult
from robotest.arm.drivers.serial_link import SerialArm
from robotest.arm.kinematics import JOINT_NAMES, ArmGeometry, inverse
from robotest.clock import Clock
from robotest.errors import ArmError, ConfigError, DriverError
from robotest.geometry import DeskPoint

_POSITION = re.compile(r"X:(-?\d+(?:\.\d+)?)\s+Y:(-?\d+(?:\.\d+)?)\s+Z:(-?\d+(?:\.\d+)?)")
_DATA_LINE = re.compile(r"^(X:|DEXARM Theta|echo:|busy:|//)")


@dataclass(frozen=True, slots=True)
class DexArmConfig:
    """How to reach a DexArm and how long to wait for it."""

    port: str
    baudrate: int = 115200
    reply_timeout_s: float = 2.0
    motion_timeout_s: float = 30.0
    z_offset_mm: float = 0.0  # desk height of the DexArm's z = 0
    geometry: ArmGeometry = field(default_factory=ArmGeometry)

    def __post_init__(self) -> None:
        if not self.port:
            raise ConfigError("DexArmConfig.port is empty: give the serial port, e.g. /dev/ttyACM0")
        for name in ("reply_timeout_s", "motion_timeout_s"):
            if not getattr(self, name) > 0:
                raise ConfigError(f"DexArmConfig.{name} must be > 0 s, got {getattr(self, name)}")


def desk_to_dexarm(point: DeskPoint, z_offset_mm: float) -> tuple[float, float, float]:
    return (-point.y, point.x, point.z - z_offset_mm)


def dexarm_to_desk(x: float, y: float, z: float, z_offset_mm: float) -> DeskPoint:
    return DeskPoint(y, -x, z + z_offset_mm)


class DexArmDriver(SerialArm):
    """A Rotrics DexArm on a serial port."""

    name = "dexarm"

    def __init__(self, config: DexArmConfig, clock: Clock | None = None) -> None:
        self.config = config
        super().__init__(config.port, config.baudrate, clock)
        try:
            self._tip = self._query_position()
        except DriverError:
            self._link.close()
            raise

    def command(self, text: str, timeout_s: float | None = None) -> list[str]:
        """Send one G-code line; return the data lines before ``ok``. DriverError on errors/timeouts."""
        self._link.write(f"{text}\r\n".encode("ascii"))
        limit = timeout_s if timeout_s is not None else self.config.reply_timeout_s
        deadline = time.monotonic() + limit
        data: list[str] = []
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise DriverError(f"DexArm on {self.config.port}: no 'ok' for {text!r} within {limit:g} s")
            raw = self._link.read_line(remaining)
            try:
                line = raw.decode("ascii").strip()
            except UnicodeDecodeError as err:
                raise DriverError(
                    f"DexArm on {self.config.port}: unreadable reply {raw!r} to {text!r}; check the baud rate"
                ) from err
            if line == "ok":
                return data
            if line.lower().startswith("error") or line.startswith("echo:Unknown command"):
                raise DriverError(f"DexArm on {self.config.port} refused {text!r}: {line}")
            if line.startswith(("busy:", "echo:busy")):
                deadline = max(deadline, time.monotonic() + self.config.reply_timeout_s)
                continue
            if not line:
                continue
            if _DATA_LINE.match(line) is None:
                raise DriverError(
                    f"DexArm on {self.config.port}: unexpected reply {line!r} to {text!r} "
                    "(expected 'ok', data or an error)"
                )
            data.append(line)

    def _query_position(self) -> DeskPoint:
        for line in self.command("M114"):
            match = _POSITION.search(line)
            if match is not None:
                x, y, z = (float(v) for v in match.groups())
                return dexarm_to_desk(x, y, z, self.config.z_offset_mm)
        raise DriverError(f"DexArm on {self.config.port}: M114 gave no 'X:.. Y:.. Z:..' line")

    def _joint_sample_at(self, tip: DeskPoint) -> JointSample:
        try:
            joints = inverse(self.config.geometry, tip).as_tuple()
        except ArmError:
            joints = (float("nan"),) * 4
        return JointSample(self._clock.now_ns(), JOINT_NAMES, joints, (0.0,) * 4)

    def move_to(self, target: DeskPoint, speed_mm_s: float) -> MoveResult:
        if not speed_mm_s > 0:
            raise ArmError(f"move speed must be > 0 mm/s, got {speed_mm_s}")
        start, start_ns = self._tip, self._clock.now_ns()
        x, y, z = desk_to_dexarm(target, self.config.z_offset_mm)
        self.command(f"G1 F{speed_mm_s * 60:.0f} X{x:.2f} Y{y:.2f} Z{z:.2f}")
        self.command("M400", timeout_s=self.config.motion_timeout_s)
        self._tip = self._query_position()
        self.telemetry.joint_samples.append(self._joint_sample_at(self._tip))
        path = start.distance_to(self._tip)
        self._travel_mm += path
        return MoveResult(start, self._tip, self._clock.now_ns() - start_ns, path)

    def dwell(self, duration_ns: int) -> None:
        if duration_ns < 0:
            raise ArmError(f"dwell needs a duration >= 0 ns, got {duration_ns}")
        self._clock.sleep_ns(duration_ns)
        self.telemetry.joint_samples.append(self._joint_sample_at(self._tip))

    def position(self) -> DeskPoint:
        self._tip = self._query_position()
        return self._tip

    def joint_sample(self) -> JointSample:
        return self._joint_sample_at(self.position())

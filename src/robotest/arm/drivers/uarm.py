"""uArm Swift Pro over serial: text G-code with ``#n`` / ``$n`` sequence numbers.

The host sends ``#n <command>\\n``; the firmware answers ``$n ok [values]`` or ``$n E2x`` — and a
move it cannot reach is answered ``$n ok E22``, so the whole reply line is parsed for an error
code, not just its first word. Lines starting with ``@`` are unsolicited reports (``@3`` position
while moving, ``@4`` buttons, ``@5`` power, ``@6``-``@9`` other events) and are logged and skipped.
Moves use ``G1`` (linear) by default. A move returns once ``M2200`` says the arm has stopped;
while waiting, ``P2220`` positions are polled and streamed as joint samples (the joints are solved
from the reported tip position).
"""

from __future__ import annotations

import math
import re
import time
from dataclasses import dataclass, field
from typing import Literal

from robotest.arm.base import JointSample, MoveResult
from robotest.arm.drivers.serial_link import SerialArm
from robotest.arm.kinematics import JOINT_NAMES, ArmGeometry, inverse
from robotest.clock import Clock, seconds_to_ns
from robotest.errors import ArmError, ConfigError, DriverError
from robotest.geometry import DeskPoint

# Error codes of the uArm Swift Pro protocol (developer guide v1.0.6; E26 is not described there).
UARM_ERRORS: dict[str, str] = {
    "E20": "the command does not exist",
    "E21": "parameter error",
    "E22": "the target is out of range (unreachable)",
    "E23": "the command buffer is full",
    "E24": "the arm has no power",
    "E25": "the operation failed",
    "E26": "the firmware refused the command (E26)",
}
_ERROR_TOKEN = re.compile(r"^E2\d$")
_REPLY = re.compile(rb"^\$(\d+)(?:\s+(.*))?$")
_POSITION = re.compile(r"X(-?\d+(?:\.\d+)?)\s+Y(-?\d+(?:\.\d+)?)\s+Z(-?\d+(?:\.\d+)?)")


@dataclass(frozen=True, slots=True)
class UArmConfig:
    """How to reach a uArm Swift Pro and how long to wait for it."""

    port: str
    baudrate: int = 115200
    reply_timeout_s: float = 2.0
    motion_timeout_s: float = 30.0
    poll_interval_s: float = 0.01
    base_z_mm: float = 0.0  # desk height of the firmware's z = 0
    geometry: ArmGeometry = field(default_factory=ArmGeometry)
    # G1 is the firmware's linear move; G0 moves each motor on its own and arcs between the points,
    # which the safety envelope (checked along straight legs) cannot vouch for.
    move_code: Literal["G0", "G1"] = "G1"

    def __post_init__(self) -> None:
        if not self.port:
            raise ConfigError("UArmConfig.port is empty: give the serial port, e.g. /dev/ttyACM0")
        if self.move_code not in ("G0", "G1"):
            raise ConfigError(f"UArmConfig.move_code must be 'G0' or 'G1', got {self.move_code!r}")
        for name in ("reply_timeout_s", "motion_timeout_s", "poll_interval_s"):
            if not getattr(self, name) > 0:
                raise ConfigError(f"UArmConfig.{name} must be > 0 s, got {getattr(self, name)}")


class UArmDriver(SerialArm):
    """A uArm Swift Pro on a serial port."""

    name = "uarm"

    def __init__(self, config: UArmConfig, clock: Clock | None = None) -> None:
        self.config = config
        super().__init__(config.port, config.baudrate, clock)
        self._sequence = 0
        self.reports: list[str] = []  # unsolicited @ lines, newest last
        try:
            self._tip = self._query_position()
        except DriverError:
            self._link.close()
            raise

    # -- protocol ------------------------------------------------------------------------------
    def command(self, text: str) -> list[str]:
        """Send ``#n text`` and return the reply's words after ``$n``; DriverError on any error code."""
        self._sequence += 1
        seq = self._sequence
        self._link.write(f"#{seq} {text}\n".encode("ascii"))
        deadline = time.monotonic() + self.config.reply_timeout_s
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise DriverError(
                    f"uArm on {self.config.port}: no reply to #{seq} {text!r} within "
                    f"{self.config.reply_timeout_s:g} s"
                )
            line = self._link.read_line(remaining)
            if line.startswith(b"@"):
                self.reports.append(line.decode("ascii", "replace"))
                continue
            match = _REPLY.match(line.strip())
            if match is None:
                raise DriverError(
                    f"uArm on {self.config.port}: unreadable reply {line!r} to #{seq} {text!r} "
                    "(expected '$n ok ...'); check the baud rate and that this is a uArm"
                )
            if int(match.group(1)) != seq:
                got = match.group(1).decode()
                raise DriverError(
                    f"uArm on {self.config.port}: reply ${got} to command #{seq} {text!r}: the "
                    "replies are out of step with the commands"
                )
            words = (match.group(2) or b"").decode("ascii", "replace").split()
            errors = [w for w in words if _ERROR_TOKEN.match(w)]
            if errors:
                meaning = UARM_ERRORS.get(errors[0], "an undocumented error code")
                raise DriverError(
                    f"uArm on {self.config.port} refused #{seq} {text!r}: {errors[0]} ({meaning})"
                )
            if not words or words[0] != "ok":
                raise DriverError(
                    f"uArm on {self.config.port}: reply {line!r} to #{seq} {text!r} is neither "
                    "'ok' nor an error code"
                )
            return words[1:]

    def _query_position(self) -> DeskPoint:
        words = self.command("P2220")
        match = _POSITION.search(" ".join(words))
        if match is None:
            raise DriverError(
                f"uArm on {self.config.port}: P2220 reply {' '.join(words)!r} has no X.. Y.. Z.."
            )
        x, y, z = (float(v) for v in match.groups())
        return DeskPoint(x, y, z + self.config.base_z_mm)

    def _is_moving(self) -> bool:
        words = self.command("M2200")
        if words[:1] == ["V1"]:
            return True
        if words[:1] == ["V0"]:
            return False
        raise DriverError(f"uArm on {self.config.port}: M2200 reply {' '.join(words)!r} is neither V0 nor V1")

    def _sample(self, tip: DeskPoint) -> None:
        self.telemetry.joint_samples.append(self._joint_sample_at(tip))

    def _joint_sample_at(self, tip: DeskPoint) -> JointSample:
        try:
            joints = inverse(self.config.geometry, tip).as_tuple()
        except ArmError:
            joints = (math.nan,) * 4  # the arm reports a pose the model cannot solve: keep the gap visible
        return JointSample(self._clock.now_ns(), JOINT_NAMES, joints, (0.0,) * 4)

    # -- the Arm interface ---------------------------------------------------------------------
    def move_to(self, target: DeskPoint, speed_mm_s: float) -> MoveResult:
        if not speed_mm_s > 0:
            raise ArmError(f"move speed must be > 0 mm/s, got {speed_mm_s}")
        start, start_ns = self._tip, self._clock.now_ns()
        z = target.z - self.config.base_z_mm
        code = self.config.move_code
        self.command(f"{code} X{target.x:.2f} Y{target.y:.2f} Z{z:.2f} F{speed_mm_s * 60:.0f}")
        deadline = time.monotonic() + self.config.motion_timeout_s
        while self._is_moving():
            if time.monotonic() > deadline:
                raise DriverError(
                    f"uArm on {self.config.port} still moving to {target} after "
                    f"{self.config.motion_timeout_s:g} s"
                )
            self._sample(self._query_position())
            self._clock.sleep_ns(seconds_to_ns(self.config.poll_interval_s))
        self._tip = self._query_position()
        self._sample(self._tip)
        path = start.distance_to(self._tip)
        self._travel_mm += path
        return MoveResult(start, self._tip, self._clock.now_ns() - start_ns, path)

    def dwell(self, duration_ns: int) -> None:
        if duration_ns < 0:
            raise ArmError(f"dwell needs a duration >= 0 ns, got {duration_ns}")
        end_ns = self._clock.now_ns() + duration_ns
        poll_ns = seconds_to_ns(self.config.poll_interval_s)
        while self._clock.now_ns() < end_ns:
            self._sample(self._query_position())
            self._clock.sleep_ns(min(poll_ns, end_ns - self._clock.now_ns()))

    def position(self) -> DeskPoint:
        self._tip = self._query_position()
        return self._tip

    def joint_sample(self) -> JointSample:
        return self._joint_sample_at(self.position())

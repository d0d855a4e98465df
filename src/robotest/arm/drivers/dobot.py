"""Dobot Magician over serial: binary frames ``AA AA len id ctrl params checksum``.

``len`` counts ``id``, ``ctrl`` and the params; the checksum is ``(-(id + ctrl + Σparams)) & 0xFF``
(the ``% 255`` variant some clients compute, e.g. pydobot 1.3.2, is accepted on input). ``ctrl``
bit 0 marks a write, bit 1 a queued command, whose reply carries its uint64 queue index. A move is a
queued PTP command (MOVL_XYZ, a straight line); it has ended when ``GetQueuedCmdCurrentIndex``
reaches its index, and ``GetPose`` is polled meanwhile for joint samples (the controller's own j1-j4).
An unreachable target does not fail the command: the controller raises an alarm, so the alarm
state is read after every move.
"""

from __future__ import annotations

import math
import struct
import time
from dataclasses import dataclass
from enum import IntEnum

from robotest.arm.base import JointSample, MoveResult
from robotest.arm.drivers.serial_link import SerialArm
from robotest.clock import Clock, seconds_to_ns
from robotest.errors import ArmError, ConfigError, DriverError
from robotest.geometry import DeskPoint

HEADER = b"\xaa\xaa"
DOBOT_JOINT_NAMES: tuple[str, str, str, str] = ("j1", "j2", "j3", "j4")


class DobotCommand(IntEnum):
    """Command ids of the Magician communication protocol used here."""

    GET_POSE = 10
    GET_ALARMS_STATE = 20
    CLEAR_ALL_ALARMS_STATE = 21
    SET_HOME_CMD = 31
    PTP_JOINT_PARAMS = 80
    PTP_COORDINATE_PARAMS = 81
    PTP_JUMP_PARAMS = 82
    PTP_COMMON_PARAMS = 83
    SET_PTP_CMD = 84
    SET_WAIT_CMD = 110
    QUEUED_CMD_START_EXEC = 240
    QUEUED_CMD_STOP_EXEC = 241
    QUEUED_CMD_CLEAR = 245
    GET_QUEUED_CMD_CURRENT_INDEX = 246


CTRL_READ, CTRL_WRITE, CTRL_WRITE_QUEUED = 0x00, 0x01, 0x03
PTP_MOVL_XYZ = 2


def checksum(payload: bytes) -> int:
    return (-sum(payload)) & 0xFF


def checksum_ok(payload: bytes, value: int) -> bool:
    """The protocol's checksum, or the ``(256 - Σ % 256) % 255`` variant of some clients."""
    return value in (checksum(payload), (256 - sum(payload) % 256) % 255)


def encode_frame(command: int, ctrl: int, params: bytes = b"") -> bytes:
    payload = bytes([command, ctrl]) + params
    if len(payload) > 255:
        raise DriverError(f"Dobot frame too long: {len(payload)} payload bytes (max 255)")
    return HEADER + bytes([len(payload)]) + payload + bytes([checksum(payload)])


@dataclass(frozen=True, slots=True)
class DobotConfig:
    """How to reach a Dobot Magician and how long to wait for it."""

    port: str
    baudrate: int = 115200
    reply_timeout_s: float = 1.0
    motion_timeout_s: float = 30.0
    poll_interval_s: float = 0.01
    z_offset_mm: float = 0.0  # desk height of the Dobot's z = 0
    accel_mm_s2: float = 400.0

    def __post_init__(self) -> None:
        if not self.port:
            raise ConfigError("DobotConfig.port is empty: give the serial port, e.g. /dev/ttyUSB0")
        for name in ("reply_timeout_s", "motion_timeout_s", "poll_interval_s", "accel_mm_s2"):
            if not getattr(self, name) > 0:
                raise ConfigError(f"DobotConfig.{name} must be > 0, got {getattr(self, name)}")


@dataclass(frozen=True, slots=True)
class DobotPose:
    tip: DeskPoint
    r_deg: float
    joints_deg: tuple[float, float, float, float]


class DobotDriver(SerialArm):
    """A Dobot Magician on a serial port."""

    name = "dobot"

    def __init__(self, config: DobotConfig, clock: Clock | None = None) -> None:
        self.config = config
        super().__init__(config.port, config.baudrate, clock)
        try:
            self.request(DobotCommand.QUEUED_CMD_CLEAR, CTRL_WRITE)
            self.request(DobotCommand.QUEUED_CMD_START_EXEC, CTRL_WRITE)
            self._pose = self._query_pose()
        except DriverError:
            self._link.close()
            raise

    def request(self, command: DobotCommand, ctrl: int, params: bytes = b"") -> bytes:
        """Send one frame and return the reply's params; DriverError on timeouts or bad frames."""
        self._link.write(encode_frame(command, ctrl, params))
        where = f"Dobot on {self.config.port}, reply to {command.name}"
        timeout = self.config.reply_timeout_s
        header = self._link.read_exact(3, timeout)
        if header[:2] != HEADER:
            rest = self._drain_garbage()
            self._link.log_received(header + rest)
            raise DriverError(
                f"{where}: garbage {(header + rest)[:32].hex(' ')} instead of a frame header "
                "AA AA; check the baud rate and that this is a Dobot"
            )
        body = self._link.read_exact(header[2] + 1, timeout)
        frame = header + body
        self._link.log_received(frame)
        payload, value = body[:-1], body[-1]
        if len(payload) < 2 or not checksum_ok(payload, value):
            raise DriverError(f"{where}: bad checksum in frame {frame.hex(' ')}")
        if payload[0] != command:
            raise DriverError(
                f"{where}: got a reply to command id {payload[0]}: the replies are out of step "
                "with the commands"
            )
        return payload[2:]

    def _drain_garbage(self) -> bytes:
        try:
            return self._link.read_exact(256, 0.05)
        except DriverError:
            return b""  # whatever arrived was logged by read_exact

    def _query_pose(self) -> DobotPose:
        params = self.request(DobotCommand.GET_POSE, CTRL_READ)
        if len(params) < 32:
            raise DriverError(
                f"Dobot on {self.config.port}: GetPose returned {len(params)} bytes, expected 32"
            )
        x, y, z, r, j1, j2, j3, j4 = struct.unpack_from("<8f", params)
        return DobotPose(DeskPoint(x, y, z + self.config.z_offset_mm), r, (j1, j2, j3, j4))

    def _queued_index(self, params: bytes, what: str) -> int:
        if len(params) < 8:
            raise DriverError(
                f"Dobot on {self.config.port}: {what} returned {len(params)} bytes, expected a "
                "uint64 queue index"
            )
        index: int = struct.unpack_from("<Q", params)[0]
        return index

    def _sample(self, pose: DobotPose) -> None:
        self.telemetry.joint_samples.append(self._joint_sample_of(pose))

    def _joint_sample_of(self, pose: DobotPose) -> JointSample:
        joints = tuple(math.radians(j) for j in pose.joints_deg)
        return JointSample(self._clock.now_ns(), DOBOT_JOINT_NAMES, joints, (0.0,) * 4)

    def move_to(self, target: DeskPoint, speed_mm_s: float) -> MoveResult:
        if not speed_mm_s > 0:
            raise ArmError(f"move speed must be > 0 mm/s, got {speed_mm_s}")
        start, start_ns = self._pose.tip, self._clock.now_ns()
        accel = self.config.accel_mm_s2
        self.request(
            DobotCommand.PTP_COORDINATE_PARAMS,
            CTRL_WRITE_QUEUED,
            struct.pack("<4f", speed_mm_s, speed_mm_s, accel, accel),
        )
        z = target.z - self.config.z_offset_mm
        reply = self.request(
            DobotCommand.SET_PTP_CMD,
            CTRL_WRITE_QUEUED,
            struct.pack("<B4f", PTP_MOVL_XYZ, target.x, target.y, z, self._pose.r_deg),
        )
        index = self._queued_index(reply, "SetPTPCmd")
        deadline = time.monotonic() + self.config.motion_timeout_s
        while True:
            current = self._queued_index(
                self.request(DobotCommand.GET_QUEUED_CMD_CURRENT_INDEX, CTRL_READ), "GetQueuedCmdCurrentIndex"
            )
            self._pose = self._query_pose()
            self._sample(self._pose)
            if current >= index:
                break
            if time.monotonic() > deadline:
                raise DriverError(
                    f"Dobot on {self.config.port} still moving to {target} after "
                    f"{self.config.motion_timeout_s:g} s (queue at {current}, move is {index})"
                )
            self._clock.sleep_ns(seconds_to_ns(self.config.poll_interval_s))
        alarms = self.request(DobotCommand.GET_ALARMS_STATE, CTRL_READ)
        if any(alarms):
            self.request(DobotCommand.CLEAR_ALL_ALARMS_STATE, CTRL_WRITE)
            raise DriverError(
                f"Dobot on {self.config.port} raised alarms {alarms.hex()} moving to {target}: "
                "the target is probably out of reach (alarms cleared)"
            )
        path = start.distance_to(self._pose.tip)
        self._travel_mm += path
        return MoveResult(start, self._pose.tip, self._clock.now_ns() - start_ns, path)

    def dwell(self, duration_ns: int) -> None:
        if duration_ns < 0:
            raise ArmError(f"dwell needs a duration >= 0 ns, got {duration_ns}")
        end_ns = self._clock.now_ns() + duration_ns
        poll_ns = seconds_to_ns(self.config.poll_interval_s)
        while self._clock.now_ns() < end_ns:
            self._pose = self._query_pose()
            self._sample(self._pose)
            self._clock.sleep_ns(min(poll_ns, end_ns - self._clock.now_ns()))

    def position(self) -> DeskPoint:
        self._pose = self._query_pose()
        return self._pose.tip

    def joint_sample(self) -> JointSample:
        self._pose = self._query_pose()
        return self._joint_sample_of(self._pose)

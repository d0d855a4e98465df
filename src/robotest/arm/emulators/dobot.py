"""A Dobot Magician firmware emulator: binary frames, a command queue with indices, pose and alarms.

Replies go out as soon as a frame is complete (well within the 100 ms some clients wait before
reading). Queued commands run one after the other in (scaled) real time; ``GetQueuedCmdCurrentIndex``
reports the last finished one. An unreachable PTP target raises an alarm and the arm stays put,
as the controller does. The joints in ``GetPose`` are the emulated arm's (yaw, shoulder, elbow,
wrist) in degrees; the alarm bit used for an unreachable target is this emulator's choice.
"""

from __future__ import annotations

import math
import struct
from collections import deque

from robotest.arm.drivers.dobot import HEADER, DobotCommand, checksum_ok, encode_frame
from robotest.arm.emulators.pty_port import PtyEmulator
from robotest.errors import ArmError
from robotest.geometry import DeskPoint

_ALARM_BYTES = 16
_UNREACHABLE_ALARM = (0, 0x10)  # (byte, bit mask)
_QUEUEABLE = {
    DobotCommand.PTP_JOINT_PARAMS,
    DobotCommand.PTP_COORDINATE_PARAMS,
    DobotCommand.PTP_JUMP_PARAMS,
    DobotCommand.PTP_COMMON_PARAMS,
    DobotCommand.SET_PTP_CMD,
    DobotCommand.SET_WAIT_CMD,
    DobotCommand.SET_HOME_CMD,
}


class DobotEmulator(PtyEmulator):
    """Speaks the Magician's binary protocol."""

    def __init__(self, *args: object, **kwargs: object) -> None:
        super().__init__(*args, **kwargs)  # type: ignore[arg-type]
        self._buffer = bytearray()
        self._queue: deque[tuple[int, int, bytes]] = deque()  # (index, command id, params)
        self._next_index = 1
        self._current_index = 0
        self._running_index: int | None = None
        self._executing = True
        self._alarms = bytearray(_ALARM_BYTES)
        self._home = self.arm.position()
        self._ptp_speed = 100.0  # mm/s, until SetPTPCoordinateParams says otherwise
        self.bad_frames = 0

    def feed(self, data: bytes) -> None:
        self._buffer.extend(data)
        while True:
            start = self._buffer.find(HEADER)
            if start < 0:
                # Keep a trailing 0xAA: it may be the first half of the next header.
                keep = self._buffer[-1:] == b"\xaa"
                del self._buffer[: len(self._buffer) - (1 if keep else 0)]
                return
            del self._buffer[:start]
            if len(self._buffer) < 3 or len(self._buffer) < 3 + self._buffer[2] + 1:
                return
            length = self._buffer[2]
            payload = bytes(self._buffer[3 : 3 + length])
            value = self._buffer[3 + length]
            del self._buffer[: 4 + length]
            if length < 2 or not checksum_ok(payload, value):
                self.bad_frames += 1  # the controller drops frames with a bad checksum
                continue
            self._handle(payload[0], payload[1], payload[2:])

    def _advance(self) -> None:
        """Run the queue up to now: finish the running command, start the next ones."""
        while True:
            if self._running_index is not None:
                if self.arm.moving():
                    return
                self._current_index, self._running_index = self._running_index, None
            if not self._executing or not self._queue:
                return
            index, command, params = self._queue.popleft()
            self._running_index = index
            if command == DobotCommand.SET_PTP_CMD and len(params) >= 17:
                _mode, x, y, z, _r = struct.unpack_from("<B4f", params)
                self._start_move(DeskPoint(x, y, z), self._ptp_speed)
            elif command == DobotCommand.PTP_COORDINATE_PARAMS and len(params) >= 16:
                self._ptp_speed = max(1.0, struct.unpack_from("<4f", params)[0])
            elif command == DobotCommand.SET_HOME_CMD:
                self._start_move(self._home, 50.0)

    def _start_move(self, target: DeskPoint, speed: float) -> None:
        try:
            self.arm.start_move(target, speed)
        except ArmError:
            byte, mask = _UNREACHABLE_ALARM
            self._alarms[byte] |= mask

    def _reply(self, command: int, ctrl: int, params: bytes) -> None:
        fault = self.take_fault()
        if fault == "silent":
            return
        frame = encode_frame(command, ctrl, params)
        if fault == "garbage":
            frame = b"\x13\x37garbage" + bytes(8)
        elif fault == "partial":
            frame = frame[: len(frame) // 2]
        elif fault == "wrong_sequence":
            frame = encode_frame((command + 1) & 0xFF, ctrl, params)
        elif fault == "error":
            byte, mask = _UNREACHABLE_ALARM
            self._alarms[byte] |= mask
        self.send(frame)

    def _handle(self, command: int, ctrl: int, params: bytes) -> None:
        self._advance()
        queued = bool(ctrl & 0x02)
        if queued and command in _QUEUEABLE:
            index = self._next_index
            self._next_index += 1
            self._queue.append((index, command, params))
            self._advance()
            self._reply(command, ctrl, struct.pack("<Q", index))
            return
        if command == DobotCommand.GET_POSE:
            p = self.arm.position()
            joints = tuple(math.degrees(v) for v in self.arm.joints().as_tuple())
            self._reply(command, ctrl, struct.pack("<8f", p.x, p.y, p.z, 0.0, *joints))
        elif command == DobotCommand.GET_QUEUED_CMD_CURRENT_INDEX:
            self._reply(command, ctrl, struct.pack("<Q", self._current_index))
        elif command == DobotCommand.GET_ALARMS_STATE:
            self._reply(command, ctrl, bytes(self._alarms))
        elif command == DobotCommand.CLEAR_ALL_ALARMS_STATE:
            self._alarms = bytearray(_ALARM_BYTES)
            self._reply(command, ctrl, b"")
        elif command == DobotCommand.QUEUED_CMD_START_EXEC:
            self._executing = True
            self._reply(command, ctrl, b"")
        elif command == DobotCommand.QUEUED_CMD_STOP_EXEC:
            self._executing = False
            self._reply(command, ctrl, b"")
        elif command == DobotCommand.QUEUED_CMD_CLEAR:
            self._queue.clear()
            self._reply(command, ctrl, b"")
        else:
            self._reply(command, ctrl, b"")  # parameter writes and reads this emulator does not model

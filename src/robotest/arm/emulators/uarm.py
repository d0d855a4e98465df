"""A uArm Swift Pro firmware emulator: ``#n`` commands in, ``$n`` replies and ``@`` reports out."""

from __future__ import annotations

import re

from robotest.arm.emulators.pty_port import PtyEmulator
from robotest.errors import ArmError
from robotest.geometry import DeskPoint

_COMMAND = re.compile(r"^#(\d+)\s+(\S+)(.*)$")
_PARAM = re.compile(r"([A-Z])(-?\d+(?:\.\d+)?)")


class UArmEmulator(PtyEmulator):
    """Speaks the Swift Pro text protocol: G0/G1 moves, M2200 moving?, P2220 position, M2019/M17 motors."""

    def __init__(self, *args: object, **kwargs: object) -> None:
        super().__init__(*args, **kwargs)  # type: ignore[arg-type]
        self._line = bytearray()

    def feed(self, data: bytes) -> None:
        self._line.extend(data)
        while (end := self._line.find(b"\n")) >= 0:
            raw = bytes(self._line[:end]).strip()
            del self._line[: end + 1]
            if raw:
                self._handle(raw.decode("ascii", "replace"))

    def _reply(self, seq: int, body: str) -> None:
        fault = self.take_fault()
        if fault == "silent":
            return
        if fault == "garbage":
            self.send(b"\xfe\x13#garbage\xff\n")
            return
        if fault == "partial":
            self.send(f"${seq} o".encode("ascii"))
            return
        if fault == "wrong_sequence":
            seq += 1
        if fault == "error":
            body = "E25"
        self.send(f"${seq} {body}\n".encode("ascii"))

    def _handle(self, line: str) -> None:
        match = _COMMAND.match(line)
        if match is None:
            return  # the firmware ignores lines without a sequence number
        seq, code, rest = int(match.group(1)), match.group(2), match.group(3)
        params = {k: float(v) for k, v in _PARAM.findall(rest)}
        if code in ("G0", "G1"):
            self._move(seq, params)
        elif code == "M2200":
            moving = self.arm.moving()
            if moving:
                p = self.arm.position()
                self.send(f"@3 X{p.x:.2f} Y{p.y:.2f} Z{p.z:.2f} R90.00\n".encode("ascii"))
            self._reply(seq, "ok V1" if moving else "ok V0")
        elif code == "P2220":
            p = self.arm.position()
            self._reply(seq, f"ok X{p.x:.2f} Y{p.y:.2f} Z{p.z:.2f}")
        elif code in ("M2019", "M17", "M2120", "M204"):
            self._reply(seq, "ok")
        else:
            self._reply(seq, "E20")

    def _move(self, seq: int, params: dict[str, float]) -> None:
        if not {"X", "Y", "Z"} <= params.keys():
            self._reply(seq, "E21")
            return
        target = DeskPoint(params["X"], params["Y"], params["Z"])
        speed_mm_s = params.get("F", 6000.0) / 60.0
        if speed_mm_s <= 0:
            self._reply(seq, "E21")
            return
        try:
            self.arm.start_move(target, speed_mm_s)
        except ArmError:
            self._reply(seq, "ok E22")  # what the Swift Pro answers to an unreachable move
            return
        self._reply(seq, "ok")

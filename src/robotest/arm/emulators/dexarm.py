"""A Rotrics DexArm (Marlin) firmware emulator: G0/G1, M400, M114, M1112 home; plain ``ok``."""

from __future__ import annotations

import re
import time

from robotest.arm.drivers.dexarm import desk_to_dexarm, dexarm_to_desk
from robotest.arm.emulators.pty_port import PtyEmulator
from robotest.errors import ArmError

_PARAM = re.compile(r"([A-Z])(-?\d+(?:\.\d+)?)")


class DexArmEmulator(PtyEmulator):
    """Speaks the DexArm's Marlin dialect in its own frame (+Y forward, +X right), z offset 0."""

    def __init__(self, *args: object, **kwargs: object) -> None:
        super().__init__(*args, **kwargs)  # type: ignore[arg-type]
        self._line = bytearray()
        self._home = self.arm.position()

    def feed(self, data: bytes) -> None:
        self._line.extend(data)
        while (end := self._line.find(b"\n")) >= 0:
            raw = bytes(self._line[:end]).strip()
            del self._line[: end + 1]
            if raw:
                self._handle(raw.decode("ascii", "replace"))

    def _reply(self, lines: list[str]) -> None:
        fault = self.take_fault()
        if fault == "silent":
            return
        if fault == "garbage":
            self.send(b"\xfe\x13~~garbage\xff\n")
            return
        if fault == "partial":
            self.send(b"o")
            return
        if fault == "error":
            lines = ["Error:Printer halted. kill() called!"]
        self.send("".join(f"{line}\n" for line in lines).encode("ascii"))

    def _handle(self, line: str) -> None:
        code, _, rest = line.partition(" ")
        params = {k: float(v) for k, v in _PARAM.findall(rest)}
        if code in ("G0", "G1"):
            x, y, z = desk_to_dexarm(self.arm.position(), 0.0)
            target = dexarm_to_desk(params.get("X", x), params.get("Y", y), params.get("Z", z), 0.0)
            speed_mm_s = params.get("F", 2000.0) / 60.0
            try:
                self.arm.start_move(target, speed_mm_s)
            except ArmError:
                self._reply(
                    [
                        f"Error:target X{params.get('X', x):.2f} Y{params.get('Y', y):.2f} "
                        f"Z{params.get('Z', z):.2f} is out of reach"
                    ]
                )
                return
            self._reply(["ok"])
        elif code == "M400":
            time.sleep(self.arm.remaining_s())  # Marlin blocks until the planner is empty
            self._reply(["ok"])
        elif code == "M114":
            x, y, z = desk_to_dexarm(self.arm.position(), 0.0)
            yaw, shoulder, elbow, _ = (v * 57.29577951308232 for v in self.arm.joints().as_tuple())
            self._reply(
                [
                    f"X:{x:.2f} Y:{y:.2f} Z:{z:.2f} E:0.00",
                    f"DEXARM Theta:A:{yaw:.2f} B:{shoulder:.2f} C:{elbow:.2f}",
                    "ok",
                ]
            )
        elif code == "M1112":
            self.arm.start_move(self._home, 50.0)
            self._reply(["ok"])
        else:
            self._reply([f'echo:Unknown command: "{line}"', "ok"])

"""A serial port with deadlines and a byte log: what every real arm driver talks through.

Every read has a deadline (no call can hang), every failure of the port becomes a
:class:`~robotest.errors.DriverError` naming the port, and the exact bytes written and read are
appended to the driver's :class:`~robotest.arm.base.ArmTelemetry` as
:class:`~robotest.arm.base.ArmExchange` records (one per write, one per received line or frame).
"""

from __future__ import annotations

import time

import serial

from robotest.arm.base import Arm, ArmExchange, ArmTelemetry
from robotest.clock import Clock, WallClock
from robotest.errors import DriverError

# How long one low-level read may block while waiting for bytes; deadlines are checked in between.
_READ_SLICE_S = 0.01


class SerialLink:
    """An open 8N1 serial port (115200 baud by default) with deadline-bounded reads."""

    def __init__(self, port: str, clock: Clock, telemetry: ArmTelemetry, baudrate: int = 115200) -> None:
        self.port = port
        self._clock = clock
        self._telemetry = telemetry
        self._buffer = bytearray()
        try:
            self._serial = serial.Serial(
                port,
                baudrate=baudrate,
                bytesize=serial.EIGHTBITS,
                parity=serial.PARITY_NONE,
                stopbits=serial.STOPBITS_ONE,
                timeout=_READ_SLICE_S,
                write_timeout=1.0,
            )
        except (serial.SerialException, OSError, ValueError) as err:
            raise DriverError(
                f"cannot open serial port {port!r} at {baudrate} baud: {err}; check the cable, "
                "the port name and that no other program holds it"
            ) from err

    def _log(self, direction: str, data: bytes) -> None:
        if data:
            self._telemetry.exchanges.append(
                ArmExchange(self._clock.now_ns(), "tx" if direction == "tx" else "rx", bytes(data))
            )

    def write(self, data: bytes) -> None:
        self._log("tx", data)
        try:
            self._serial.write(data)
            self._serial.flush()
        except (serial.SerialException, OSError) as err:
            raise DriverError(
                f"writing to {self.port} failed ({err}): the port vanished or the arm was unplugged"
            ) from err

    def _fill(self, deadline: float) -> bool:
        """Read whatever arrives before ``deadline`` into the buffer; False once it has passed."""
        if time.monotonic() >= deadline:
            return False
        try:
            waiting = self._serial.in_waiting
            chunk = self._serial.read(max(1, waiting))
        except (serial.SerialException, OSError, TypeError) as err:
            # pyserial raises TypeError from a read on a port closed under it.
            raise DriverError(
                f"reading from {self.port} failed ({err}): the port vanished or the arm was unplugged"
            ) from err
        self._buffer.extend(chunk)
        return True

    def read_line(self, timeout_s: float) -> bytes:
        """The next line (terminator stripped, ``\\r\\n`` or ``\\n``); DriverError after ``timeout_s``."""
        deadline = time.monotonic() + timeout_s
        while True:
            end = self._buffer.find(b"\n")
            if end >= 0:
                raw = bytes(self._buffer[: end + 1])
                del self._buffer[: end + 1]
                self._log("rx", raw)
                return raw.rstrip(b"\r\n")
            if not self._fill(deadline):
                partial = bytes(self._buffer)
                self._buffer.clear()
                self._log("rx", partial)
                detail = f"; a partial line {partial!r} arrived without its end" if partial else ""
                raise DriverError(f"no complete reply from {self.port} within {timeout_s:g} s{detail}")

    def read_exact(self, count: int, timeout_s: float) -> bytes:
        """Exactly ``count`` bytes (logged by the caller as a frame); DriverError after ``timeout_s``."""
        deadline = time.monotonic() + timeout_s
        while len(self._buffer) < count:
            if not self._fill(deadline):
                got = bytes(self._buffer)
                self._buffer.clear()
                self._log("rx", got)
                raise DriverError(
                    f"no complete reply from {self.port} within {timeout_s:g} s: expected {count} bytes, "
                    f"got {len(got)} ({got.hex(' ')})"
                )
        data = bytes(self._buffer[:count])
        del self._buffer[:count]
        return data

    def log_received(self, data: bytes) -> None:
        """Record a frame the caller assembled from :meth:`read_exact` pieces."""
        self._log("rx", data)

    def close(self) -> None:
        if self._serial.is_open:
            self._serial.close()


class SerialArm(Arm):
    """What every serial-port driver shares: the link, the clock, the telemetry and the travel count."""

    def __init__(self, port: str, baudrate: int, clock: Clock | None) -> None:
        self.telemetry = ArmTelemetry()
        self._clock: Clock = clock if clock is not None else WallClock()
        self._link = SerialLink(port, self._clock, self.telemetry, baudrate)
        self._travel_mm = 0.0

    @property
    def travel_mm(self) -> float:
        return self._travel_mm

    def close(self) -> None:
        self._link.close()

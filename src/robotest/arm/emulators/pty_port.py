"""The pty plumbing and the emulated arm shared by every firmware emulator."""

from __future__ import annotations

import contextlib
import os
import select
import threading
import time
import tty
from abc import ABC, abstractmethod
from collections import deque
from typing import Literal, Self

from robotest.arm.drivers.sim import DEFAULT_HOME
from robotest.arm.kinematics import ArmGeometry, JointAngles, inverse
from robotest.arm.trajectory import ArmDynamics, LineMotion, plan_line
from robotest.errors import DriverError
from robotest.geometry import DeskPoint

# Misbehaviours a test can queue; each applies to the reply of the next command.
Fault = Literal["silent", "garbage", "partial", "wrong_sequence", "error"]


class EmulatedArm:
    """A simulated 4-DOF arm moving in real time (scaled): what the firmware's motors would do."""

    def __init__(
        self, geometry: ArmGeometry, dynamics: ArmDynamics, home: DeskPoint, time_scale: float
    ) -> None:
        if not time_scale > 0:
            raise DriverError(f"emulator time_scale must be > 0, got {time_scale}")
        inverse(geometry, home)
        self.geometry, self.dynamics, self.time_scale = geometry, dynamics, time_scale
        self._motion: LineMotion | None = None
        self._started = 0.0
        self._rest = home

    def _elapsed_s(self) -> float:
        return (time.monotonic() - self._started) / self.time_scale

    def position(self) -> DeskPoint:
        if self._motion is None:
            return self._rest
        if self._elapsed_s() >= self._motion.duration_s:
            self._rest, self._motion = self._motion.end, None
            return self._rest
        return self._motion.tip_at(self._elapsed_s())

    def joints(self) -> JointAngles:
        return inverse(self.geometry, self.position())

    def moving(self) -> bool:
        self.position()
        return self._motion is not None

    def start_move(self, target: DeskPoint, speed_mm_s: float) -> float:
        """Start a straight move (ArmError if unreachable); returns its real duration in seconds."""
        motion = plan_line(self.geometry, self.dynamics, self.position(), target, speed_mm_s)
        self._motion, self._started = motion, time.monotonic()
        return motion.duration_s * self.time_scale

    def remaining_s(self) -> float:
        if not self.moving() or self._motion is None:
            return 0.0
        return max(0.0, (self._motion.duration_s - self._elapsed_s()) * self.time_scale)


class PtyEmulator(ABC):
    """Serve a byte protocol on a pseudo-terminal from a background thread."""

    def __init__(
        self,
        geometry: ArmGeometry | None = None,
        dynamics: ArmDynamics | None = None,
        home: DeskPoint = DEFAULT_HOME,
        time_scale: float = 1.0,
    ) -> None:
        self.arm = EmulatedArm(geometry or ArmGeometry(), dynamics or ArmDynamics(), home, time_scale)
        self.faults: deque[Fault] = deque()
        self.received: list[bytes] = []  # every chunk the host sent, for tests
        self._master, self._slave = os.openpty()
        tty.setraw(self._slave)  # no echo, no line discipline: bytes pass as they are
        self.port = os.ttyname(self._slave)
        self._stop = threading.Event()
        name = f"{type(self).__name__}:{self.port}"
        self._thread = threading.Thread(target=self._serve, name=name, daemon=True)
        self._closed = False

    def start(self) -> PtyEmulator:
        self._thread.start()
        return self

    def __enter__(self) -> Self:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def stop(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=2.0)
        self._close_fds()

    def vanish(self) -> None:
        """Pull the cable: close the pty so the host's next read or write fails."""
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=2.0)
        self._close_fds()

    def _close_fds(self) -> None:
        if not self._closed:
            self._closed = True
            for fd in (self._master, self._slave):
                with contextlib.suppress(OSError):
                    os.close(fd)

    def send(self, data: bytes) -> None:
        os.write(self._master, data)

    def take_fault(self) -> Fault | None:
        return self.faults.popleft() if self.faults else None

    def _serve(self) -> None:
        while not self._stop.is_set():
            ready, _, _ = select.select([self._master], [], [], 0.02)
            if not ready:
                continue
            try:
                data = os.read(self._master, 4096)
            except OSError:
                return  # the host side closed
            if data:
                self.received.append(data)
                self.feed(data)

    @abstractmethod
    def feed(self, data: bytes) -> None:
        """Handle bytes from the host (may be any part of a command, or several)."""

"""Session clocks. Integer nanoseconds everywhere.

Real rigs run on the wall clock; the simulated rig runs on a :class:`SimClock` that only advances
by modelled durations (arm motion, device response, exposure), so an hour of testing takes minutes.
The session metadata records which kind was used (:attr:`Clock.kind`).
"""

from __future__ import annotations

import time
from typing import Literal, Protocol

ClockKind = Literal["wall", "sim"]

NS_PER_S = 1_000_000_000
NS_PER_MS = 1_000_000


def seconds_to_ns(seconds: float) -> int:
    return round(seconds * NS_PER_S)


def ns_to_seconds(ns: int) -> float:
    return ns / NS_PER_S


class Clock(Protocol):
    """What the rig and the recorder need of time."""

    @property
    def kind(self) -> ClockKind: ...

    def now_ns(self) -> int:
        """Current time in nanoseconds since the Unix epoch (sim: since its configured start)."""
        ...

    def sleep_ns(self, duration_ns: int) -> None:
        """Let ``duration_ns`` pass (wall: sleep; sim: advance)."""
        ...


class WallClock:
    """The real clock, for hardware rigs."""

    @property
    def kind(self) -> ClockKind:
        return "wall"

    def now_ns(self) -> int:
        return time.time_ns()

    def sleep_ns(self, duration_ns: int) -> None:
        if duration_ns > 0:
            time.sleep(duration_ns / NS_PER_S)


class SimClock:
    """A clock that moves only when told to; deterministic for a given sequence of advances."""

    # 2026-01-01T00:00:00Z: a fixed, plausible epoch so simulated logs have realistic timestamps.
    DEFAULT_START_NS = 1_767_225_600 * NS_PER_S

    def __init__(self, start_ns: int = DEFAULT_START_NS) -> None:
        if start_ns < 0:
            raise ValueError(f"SimClock start must be >= 0 ns, got {start_ns}")
        self._now_ns = start_ns
        self.start_ns = start_ns

    @property
    def kind(self) -> ClockKind:
        return "sim"

    def now_ns(self) -> int:
        return self._now_ns

    def sleep_ns(self, duration_ns: int) -> None:
        self.advance_ns(duration_ns)

    def advance_ns(self, duration_ns: int) -> None:
        if duration_ns < 0:
            raise ValueError(f"a clock cannot go backwards (advance of {duration_ns} ns)")
        self._now_ns += duration_ns

    def elapsed_ns(self) -> int:
        return self._now_ns - self.start_ns

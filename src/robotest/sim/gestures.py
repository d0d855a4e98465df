"""Touch-gesture recognition from stylus traces (samples at ~100–200 Hz), Android-like thresholds.

A contact that stays within the touch slop is a tap (or, held for 500 ms, a long press; a second
tap soon after and near the first is a double tap). A contact that leaves the slop is a drag: the
recogniser reports every sample while dragging (so content follows the finger) and a swipe on
release.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

GestureKind = Literal["down", "drag", "tap", "double_tap", "long_press", "swipe"]

LONG_PRESS_NS = 500_000_000
DOUBLE_TAP_NS = 300_000_000


@dataclass(frozen=True, slots=True)
class GestureEvent:
    kind: GestureKind
    t_ns: int
    x: float
    y: float
    start_x: float
    start_y: float


@dataclass(frozen=True, slots=True)
class GestureConfig:
    slop_px: float  # movement that turns a press into a drag
    double_tap_slop_px: float  # how close the second tap of a double tap must be
    long_press_ns: int = LONG_PRESS_NS
    double_tap_ns: int = DOUBLE_TAP_NS

    @staticmethod
    def for_density(px_per_mm: float) -> GestureConfig:
        """Thresholds in millimetres of glass, like Android's dp-based ones (8 dp slop ≈ 1.3 mm)."""
        return GestureConfig(slop_px=2.0 * px_per_mm, double_tap_slop_px=8.0 * px_per_mm)


class GestureRecognizer:
    """Stateful: feed every sample in time order, poll while time passes without samples."""

    def __init__(self, config: GestureConfig) -> None:
        self.config = config
        self._down = False
        self._start = (0.0, 0.0, 0)
        self._last = (0.0, 0.0)
        self._dragging = False
        self._long_fired = False
        self._last_tap: tuple[float, float, int] | None = None

    @property
    def pressed(self) -> bool:
        return self._down

    def feed(self, t_ns: int, x: float, y: float, down: bool) -> list[GestureEvent]:
        events = self.poll(t_ns)
        sx, sy, _ = self._start
        if down and not self._down:
            self._down, self._start, self._last = True, (x, y, t_ns), (x, y)
            self._dragging = self._long_fired = False
            return [*events, GestureEvent("down", t_ns, x, y, x, y)]
        if not self._down:
            return events  # hovering samples carry no contact
        if down:
            self._last = (x, y)
            if not self._dragging and not self._long_fired and _dist(x, y, sx, sy) > self.config.slop_px:
                self._dragging = True
            if self._dragging:
                events.append(GestureEvent("drag", t_ns, x, y, sx, sy))
            return events
        # release: the up sample's position is where the stylus lifted
        self._down = False
        if self._dragging:
            return [*events, GestureEvent("swipe", t_ns, x, y, sx, sy)]
        if self._long_fired:
            return events
        last = self._last_tap
        if (
            last is not None
            and t_ns - last[2] <= self.config.double_tap_ns
            and _dist(sx, sy, last[0], last[1]) <= self.config.double_tap_slop_px
        ):
            self._last_tap = None
            return [*events, GestureEvent("double_tap", t_ns, sx, sy, sx, sy)]
        self._last_tap = (sx, sy, t_ns)
        return [*events, GestureEvent("tap", t_ns, sx, sy, sx, sy)]

    def poll(self, t_ns: int) -> list[GestureEvent]:
        """Long press fires while the stylus is still held, once 500 ms have passed without moving."""
        sx, sy, t0 = self._start
        if (
            self._down
            and not self._dragging
            and not self._long_fired
            and t_ns - t0 >= self.config.long_press_ns
        ):
            self._long_fired = True
            return [GestureEvent("long_press", t0 + self.config.long_press_ns, sx, sy, sx, sy)]
        return []


def _dist(x0: float, y0: float, x1: float, y1: float) -> float:
    return float(((x0 - x1) ** 2 + (y0 - y1) ** 2) ** 0.5)


def swipe_trace(
    start_px: tuple[float, float], end_px: tuple[float, float], t0_ns: int, duration_ns: int
) -> list[tuple[int, float, float, bool]]:
    """A straight synthetic swipe as 100 Hz touch samples (stamp, x, y, down), ending with the lift."""
    (x0, y0), (x1, y1) = start_px, end_px
    steps = max(2, duration_ns // 10_000_000)
    fractions = [(k, k / steps) for k in range(steps + 1)]
    samples = [
        (t0_ns + duration_ns * k // steps, x0 + (x1 - x0) * f, y0 + (y1 - y0) * f, True) for k, f in fractions
    ]
    return [*samples, (t0_ns + duration_ns + 10_000_000, x1, y1, False)]

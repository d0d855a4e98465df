"""GUI operations -> arm motions (the paper's section 3.3).

Every operation is a compound of the six atomic moves (forward, backward, up, down, left, right,
in the arm base frame: ±x, ±y, ±z). A :class:`Motion` is a list of straight tip legs, each ending in
a :class:`Waypoint` that records which atomic moves it combines, its speed, whether the stylus is
pressing the glass there, and how long to hold. The IK turns each leg into joint motion when a
driver executes it. Operations arrive in screen coordinates and are placed on the desk by a
:class:`~robotest.arm.screen_map.ScreenToDesk` map, which carries the deflection angle and the
scale found by screen recognition, so every motion follows the device wherever it lies.

A motion starts at hover height above its first target and ends at hover height above its last
contact; the leg from wherever the arm is to the first waypoint is added (and checked) by
:func:`robotest.arm.safety.execute`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from itertools import pairwise
from typing import Literal

from robotest.arm.screen_map import ScreenToDesk
from robotest.clock import NS_PER_MS
from robotest.errors import ArmError, ConfigError
from robotest.geometry import DeskPoint, ScreenPoint

__all__ = [
    "AtomicMove",
    "Direction",
    "KeyLocator",
    "Motion",
    "MotionParams",
    "NavigationLayout",
    "ScreenToDesk",
    "Waypoint",
    "atomic_moves",
    "back",
    "click",
    "double_click",
    "home",
    "input_text",
    "long_click",
    "scroll",
    "slide",
]

Direction = Literal["forward", "backward", "left", "right", "up", "down"]
KeyLocator = Callable[[str], ScreenPoint | None]

# Legs shorter than this along an axis do not count as an atomic move along it.
_ATOMIC_EPSILON_MM = 1e-6


@dataclass(frozen=True, slots=True)
class AtomicMove:
    """One of the six single-direction moves, and how far (mm)."""

    direction: Direction
    distance_mm: float


def atomic_moves(start: DeskPoint, end: DeskPoint) -> tuple[AtomicMove, ...]:
    """The atomic moves a straight leg combines (performed together, decomposed onto the joints)."""
    axes: tuple[tuple[float, Direction, Direction], ...] = (
        (end.x - start.x, "forward", "backward"),
        (end.y - start.y, "left", "right"),
        (end.z - start.z, "up", "down"),
    )
    return tuple(
        AtomicMove(positive if delta > 0 else negative, abs(delta))
        for delta, positive, negative in axes
        if abs(delta) > _ATOMIC_EPSILON_MM
    )


@dataclass(frozen=True, slots=True)
class Waypoint:
    """The end of one straight tip leg."""

    point: DeskPoint
    speed_mm_s: float  # along the leg that ends here
    contact: bool  # the stylus presses the glass at this point
    dwell_ns: int = 0  # hold here after arriving
    moves: tuple[AtomicMove, ...] = ()  # the atomic moves of the leg that ends here


@dataclass(frozen=True, slots=True)
class Motion:
    """An operation turned into tip legs. ``waypoints[0]`` is reached from wherever the arm is."""

    operation: str
    waypoints: tuple[Waypoint, ...]

    def __post_init__(self) -> None:
        if not self.waypoints:
            raise ArmError(f"motion {self.operation!r} has no waypoints")

    @property
    def path_mm(self) -> float:
        """Length of the legs between waypoints (not counting the approach to the first one)."""
        points = [w.point for w in self.waypoints]
        return sum(a.distance_to(b) for a, b in pairwise(points))


@dataclass(frozen=True, slots=True)
class MotionParams:
    """How the stylus touches: the rig's operation parameters."""

    hover_height_mm: float = 10.0  # above the glass between touches
    touch_depth_mm: float = 0.5  # below the glass surface when pressing (the stylus tip gives)
    double_tap_lift_mm: float = 3.0  # lift between the two taps of a double click
    travel_speed_mm_s: float = 150.0
    press_speed_mm_s: float = 60.0  # down and up
    drag_speed_mm_s: float = 80.0  # while pressing, in slides and scrolls
    tap_dwell_ms: float = 60.0
    double_tap_gap_ms: float = 60.0  # hold lifted between the two taps
    long_press_ms: float = 1200.0
    drag_hold_ms: float = 150.0  # press still before dragging, so the gesture starts as a drag
    scroll_span: tuple[float, float] = (0.25, 0.75)  # screen-height fractions a scroll runs between

    def __post_init__(self) -> None:
        for name in ("hover_height_mm", "travel_speed_mm_s", "press_speed_mm_s", "drag_speed_mm_s"):
            if not getattr(self, name) > 0:
                raise ConfigError(f"MotionParams.{name} must be > 0, got {getattr(self, name)}")
        for name in (
            "touch_depth_mm",
            "double_tap_lift_mm",
            "tap_dwell_ms",
            "double_tap_gap_ms",
            "long_press_ms",
            "drag_hold_ms",
        ):
            if getattr(self, name) < 0:
                raise ConfigError(f"MotionParams.{name} must be >= 0, got {getattr(self, name)}")
        if not self.double_tap_lift_mm <= self.hover_height_mm:
            raise ConfigError(
                f"MotionParams.double_tap_lift_mm ({self.double_tap_lift_mm}) must not exceed "
                f"hover_height_mm ({self.hover_height_mm})"
            )
        low, high = self.scroll_span
        if not 0.0 <= low < high <= 1.0:
            raise ConfigError(
                f"MotionParams.scroll_span must satisfy 0 <= low < high <= 1, got {self.scroll_span}"
            )


_ANDROID_BACK = ScreenPoint(0.25, 0.97)
_ANDROID_HOME = ScreenPoint(0.5, 0.97)


@dataclass(frozen=True, slots=True)
class NavigationLayout:
    """Where the device's on-screen back and home buttons are (screen coordinates).

    Perception or the rig file supplies these; the defaults are the common Android three-button bar.
    """

    back: ScreenPoint = _ANDROID_BACK
    home: ScreenPoint = _ANDROID_HOME


def _ms(value: float) -> int:
    return round(value * NS_PER_MS)


class _Builder:
    """Accumulates waypoints, recording each leg's atomic moves."""

    def __init__(self, mapping: ScreenToDesk, params: MotionParams) -> None:
        self.mapping, self.params = mapping, params
        self.waypoints: list[Waypoint] = []

    def _add(self, point: DeskPoint, speed: float, contact: bool, dwell_ns: int = 0) -> None:
        moves = atomic_moves(self.waypoints[-1].point, point) if self.waypoints else ()
        self.waypoints.append(Waypoint(point, speed, contact, dwell_ns, moves))

    def hover_over(self, target: ScreenPoint) -> None:
        point = self.mapping.to_desk(target, self.params.hover_height_mm)
        self._add(point, self.params.travel_speed_mm_s, False)

    def press(self, target: ScreenPoint, hold_ns: int) -> None:
        point = self.mapping.to_desk(target, -self.params.touch_depth_mm)
        self._add(point, self.params.press_speed_mm_s, True, hold_ns)

    def drag_to(self, target: ScreenPoint, hold_ns: int = 0) -> None:
        point = self.mapping.to_desk(target, -self.params.touch_depth_mm)
        self._add(point, self.params.drag_speed_mm_s, True, hold_ns)

    def lift(self, target: ScreenPoint, height_mm: float, hold_ns: int = 0) -> None:
        self._add(self.mapping.to_desk(target, height_mm), self.params.press_speed_mm_s, False, hold_ns)

    def build(self, operation: str) -> Motion:
        return Motion(operation, tuple(self.waypoints))


def _check_on_screen(operation: str, **points: ScreenPoint) -> None:
    for name, point in points.items():
        if not (0.0 <= point.x <= 1.0 and 0.0 <= point.y <= 1.0):
            raise ArmError(f"{operation}: {name} {point} is off the screen (screen coordinates are [0, 1]²)")


def click(mapping: ScreenToDesk, params: MotionParams, target: ScreenPoint) -> Motion:
    """Hover above the target, down, short hold, up."""
    _check_on_screen("click", target=target)
    b = _Builder(mapping, params)
    b.hover_over(target)
    b.press(target, _ms(params.tap_dwell_ms))
    b.lift(target, params.hover_height_mm)
    return b.build("click")


def double_click(mapping: ScreenToDesk, params: MotionParams, target: ScreenPoint) -> Motion:
    """Two down-up pairs in quick succession, lifting only slightly in between."""
    _check_on_screen("double_click", target=target)
    b = _Builder(mapping, params)
    b.hover_over(target)
    b.press(target, _ms(params.tap_dwell_ms))
    b.lift(target, params.double_tap_lift_mm, _ms(params.double_tap_gap_ms))
    b.press(target, _ms(params.tap_dwell_ms))
    b.lift(target, params.hover_height_mm)
    return b.build("double_click")


def long_click(mapping: ScreenToDesk, params: MotionParams, target: ScreenPoint) -> Motion:
    """Down, hold for ``long_press_ms``, up."""
    _check_on_screen("long_click", target=target)
    b = _Builder(mapping, params)
    b.hover_over(target)
    b.press(target, _ms(params.long_press_ms))
    b.lift(target, params.hover_height_mm)
    return b.build("long_click")


def slide(mapping: ScreenToDesk, params: MotionParams, start: ScreenPoint, end: ScreenPoint) -> Motion:
    """Press at ``start``, hold briefly so the gesture is a drag, drag to ``end``, lift."""
    _check_on_screen("slide", start=start, end=end)
    b = _Builder(mapping, params)
    b.hover_over(start)
    b.press(start, _ms(params.drag_hold_ms))
    b.drag_to(end, _ms(params.tap_dwell_ms))
    b.lift(end, params.hover_height_mm)
    return b.build("slide")


def scroll(mapping: ScreenToDesk, params: MotionParams, direction: Literal["up", "down"]) -> Motion:
    """A whole-screen stroke along the vertical centre line.

    ``direction`` is the way the finger travels on the screen: ``"up"`` strokes from the bottom to
    the top (revealing content further down), ``"down"`` from the top to the bottom.
    """
    low, high = params.scroll_span
    bottom, top = ScreenPoint(0.5, high), ScreenPoint(0.5, low)
    if direction not in ("up", "down"):
        raise ArmError(f"scroll direction must be 'up' or 'down', got {direction!r}")
    start, end = (bottom, top) if direction == "up" else (top, bottom)
    b = _Builder(mapping, params)
    b.hover_over(start)
    b.press(start, 0)
    b.drag_to(end)
    b.lift(end, params.hover_height_mm)
    return b.build(f"scroll_{direction}")


def back(mapping: ScreenToDesk, params: MotionParams, layout: NavigationLayout | None = None) -> Motion:
    """Tap the on-screen back button."""
    layout = layout if layout is not None else NavigationLayout()
    return _renamed(click(mapping, params, layout.back), "back")


def home(mapping: ScreenToDesk, params: MotionParams, layout: NavigationLayout | None = None) -> Motion:
    """Tap the on-screen home button."""
    layout = layout if layout is not None else NavigationLayout()
    return _renamed(click(mapping, params, layout.home), "home")


def _renamed(motion: Motion, operation: str) -> Motion:
    return Motion(operation, motion.waypoints)


def input_text(
    mapping: ScreenToDesk, params: MotionParams, field: ScreenPoint, text: str, key_locator: KeyLocator
) -> Iterator[Motion]:
    """Tap the field, then type ``text`` key by key on the device's soft keyboard.

    Yields two motions: the field tap, then all the key taps. ``key_locator`` is asked for the keys
    only when the second motion is requested, i.e. after the caller has executed the field tap and
    can look at the keyboard that appeared (the recorder answers from OCR). Every key is located
    before any is typed, so a missing key stops the input before a half-typed text.
    """
    if not text:
        raise ArmError("input: the text to type is empty")
    yield _renamed(click(mapping, params, field), "input_field")
    keys: list[ScreenPoint] = []
    for index, char in enumerate(text):
        key = key_locator(char)
        if key is None:
            raise ArmError(
                f"input: no key for {char!r} (character {index} of {text!r}) on the soft keyboard; "
                "the keyboard may be hidden, on another layer (symbols, shift) or not recognised"
            )
        _check_on_screen("input", **{f"key {char!r}": key})
        keys.append(key)
    b = _Builder(mapping, params)
    for key in keys:
        b.hover_over(key)
        b.press(key, _ms(params.tap_dwell_ms))
        b.lift(key, params.hover_height_mm)
    yield b.build("input_keys")

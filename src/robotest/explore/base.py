"""The strategy interface and registry. A strategy sees only what perception made of the camera
frames and where the arm's stylus is; it never sees a device's internals (non-intrusive rule)."""

from __future__ import annotations

import math
import random
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar, Literal

from robotest.errors import ExploreError
from robotest.explore.operations import (
    Decision,
    OperationKind,
    applicable_operations,
    scroll_endpoints,
    slide_endpoints,
)
from robotest.geometry import ScreenPoint
from robotest.perception.types import Widget

# What `input` types: plausible values for the fields of everyday apps (names, numbers, amounts).
INPUT_VOCABULARY = ("alice", "bob42", "hello", "1234", "25.50", "test note", "secret1")


@dataclass(frozen=True)
class Observation:
    """What a strategy knows before a step."""

    step: int
    widgets: tuple[Widget, ...]
    fingerprint: str  # the visual GUI state (perception.state)
    screen_aspect: float  # physical height / width of the screen, to measure distances isotropically
    tip: ScreenPoint | None  # the stylus over this screen, from the arm's own position; None if elsewhere
    last_changed: bool | None  # whether the previous operation changed the screen (None before the first)


ArmKind = Literal["4dof", "gantry", "none"]


class Strategy(ABC):
    """Chooses the next operation. Subclasses register themselves by ``name``."""

    name: ClassVar[str]
    arm_kind: ClassVar[ArmKind] = "4dof"  # which arm the strategy's approach drives
    needs_perception: ClassVar[bool] = True

    def __init__(self, seed: int) -> None:
        self.seed = seed
        self.rng = random.Random(seed)

    @abstractmethod
    def decide(self, observation: Observation) -> Decision:
        """The next operation."""

    def distance(self, a: ScreenPoint, b: ScreenPoint, aspect: float) -> float:
        return math.hypot(a.x - b.x, (a.y - b.y) * aspect)

    def operation_on(self, widget: Widget, state: dict[str, object]) -> Decision:
        """A random applicable operation on ``widget`` (the paper: widget first, then operation)."""
        kinds = applicable_operations(widget.kind)
        if not kinds:
            raise ExploreError(f"no operation applies to widget {widget.widget_id} of kind {widget.kind}")
        kind = self.rng.choice(kinds)
        if kind is OperationKind.SLIDE:
            start, end = slide_endpoints(widget, forward=self.rng.random() < 0.5)
            return Decision(kind, start, end, widget, strategy_state=state)
        if kind is OperationKind.INPUT:
            text = self.rng.choice(INPUT_VOCABULARY)
            return Decision(kind, widget.box.center, None, widget, text, state)
        return Decision(kind, widget.box.center, None, widget, strategy_state=state)

    def dead_end(self, state: dict[str, object]) -> Decision:
        """Nothing to operate: go back (leave the dead end) or scroll (maybe reveal content)."""
        if self.rng.random() < 0.5:
            return Decision(OperationKind.BACK, ScreenPoint(0.25, 0.97), strategy_state=state)
        return self.scroll(state)

    def scroll(self, state: dict[str, object]) -> Decision:
        start, end = scroll_endpoints(up=self.rng.random() < 0.5)
        return Decision(OperationKind.SCROLL, start, end, None, strategy_state=state)


StrategyFactory = Callable[[int], Strategy]
_REGISTRY: dict[str, type[Strategy]] = {}


def register(cls: type[Strategy]) -> type[Strategy]:
    if cls.name in _REGISTRY:
        raise ExploreError(f"strategy name {cls.name!r} registered twice")
    _REGISTRY[cls.name] = cls
    return cls


def strategy_names() -> list[str]:
    _load_builtin()
    return sorted(_REGISTRY)


def strategy_class(name: str) -> type[Strategy]:
    _load_builtin()
    try:
        return _REGISTRY[name]
    except KeyError:
        known = ", ".join(sorted(_REGISTRY))
        raise ExploreError(f"unknown strategy {name!r}; choose one of: {known}") from None


def make_strategy(name: str, seed: int) -> Strategy:
    return strategy_class(name)(seed)


def _load_builtin() -> None:
    import robotest.explore.strategies  # noqa: F401 - registers the built-in strategies on import

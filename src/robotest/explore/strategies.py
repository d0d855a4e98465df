"""The built-in strategies: the paper's RoboTest variants, its baselines, and our own."""

from __future__ import annotations

import math
from collections import defaultdict

from robotest.explore.base import Observation, Strategy, register
from robotest.explore.operations import Decision, OperationKind, applicable_operations
from robotest.geometry import ScreenPoint
from robotest.perception.types import Widget

SCROLL_SHARE = 0.08  # how often a widget strategy scrolls the screen instead of operating a widget


def _operable(widgets: tuple[Widget, ...]) -> list[Widget]:
    return [w for w in widgets if applicable_operations(w.kind)]


@register
class RandomStrategy(Strategy):
    """RoboTest-Random: a random widget, then a random operation that applies to it."""

    name = "random"

    def decide(self, observation: Observation) -> Decision:
        widgets = _operable(observation.widgets)
        state: dict[str, object] = {"candidates": len(widgets)}
        if not widgets:
            return self.dead_end(state)
        if self.rng.random() < SCROLL_SHARE:
            return self.scroll(state)
        return self.operation_on(self.rng.choice(widgets), state)


@register
class VTestStrategy(RandomStrategy):
    """The VTest baseline: random widgets, driven through an XY-plane gantry instead of a 4-DOF arm."""

    name = "vtest"
    arm_kind = "gantry"


@register
class MonkeyStrategy(Strategy):
    """The Monkey baseline: random pixels and random events, no perception, injected straight into the
    device's touch input like the intrusive tool (no arm, hence no travel: the paper's "N/A")."""

    name = "monkey"
    arm_kind = "none"
    needs_perception = False
    # Event mix in the spirit of Monkey's defaults: mostly touches, some motions, a few navigation keys.
    EVENTS = (
        OperationKind.CLICK,
        OperationKind.LONG_CLICK,
        OperationKind.DOUBLE_CLICK,
        OperationKind.SCROLL,
        OperationKind.BACK,
    )
    EVENT_WEIGHTS = (0.55, 0.08, 0.05, 0.22, 0.10)

    def decide(self, observation: Observation) -> Decision:
        kind = self.rng.choices(self.EVENTS, self.EVENT_WEIGHTS)[0]
        point = ScreenPoint(self.rng.random(), self.rng.random())
        if kind is OperationKind.SCROLL:
            end = ScreenPoint(self.rng.random(), self.rng.random())
            return Decision(kind, point, end)
        return Decision(kind, point)


class PopStrategy(Strategy):
    """RoboTest's Principle-of-Proximity guidance (paper, section 3.4).

    The last two operation points give the exploration direction; the next target is the nearest widget
    ahead along it (within a cone); when nothing lies ahead, the arm has reached the screen edge and a new
    random direction guides the exploration. Starts from the screen centre or from an edge.
    """

    start: str = "center"
    CONE_HALF_ANGLE = math.radians(60)
    SAME_PLACE = 0.02  # a widget this close to the last point is the one just operated

    def __init__(self, seed: int) -> None:
        super().__init__(seed)
        self.history: list[ScreenPoint] = []
        self.direction: tuple[float, float] | None = None

    def decide(self, observation: Observation) -> Decision:
        widgets = _operable(observation.widgets)
        state: dict[str, object] = {"candidates": len(widgets)}
        if not widgets:
            return self.dead_end(state)
        if self.rng.random() < SCROLL_SHARE:
            return self.scroll(state)
        aspect = observation.screen_aspect
        target = self._next_target(widgets, aspect)
        state["direction"] = list(self.direction) if self.direction else None
        decision = self.operation_on(target, state)
        self.history = [*self.history[-1:], target.box.center]
        return decision

    def _anchor(self) -> ScreenPoint:
        if self.start == "center":
            return ScreenPoint(0.5, 0.5)
        side = self.rng.randrange(4)
        t = self.rng.random()
        return (ScreenPoint(t, 0.0), ScreenPoint(1.0, t), ScreenPoint(t, 1.0), ScreenPoint(0.0, t))[side]

    def _next_target(self, widgets: list[Widget], aspect: float) -> Widget:
        if not self.history:
            anchor = self._anchor()
            return min(widgets, key=lambda w: self.distance(w.box.center, anchor, aspect))
        last = self.history[-1]
        if len(self.history) >= 2:
            prev = self.history[-2]
            dx, dy = last.x - prev.x, (last.y - prev.y) * aspect
            norm = math.hypot(dx, dy)
            if norm > 1e-9:
                self.direction = (dx / norm, dy / norm)
        for _ in range(8):
            if self.direction is None:
                self.direction = self._random_direction()
            ahead = self._ahead(widgets, last, self.direction, aspect)
            if ahead:
                return min(ahead, key=lambda w: self.distance(w.box.center, last, aspect))
            self.direction = self._random_direction()  # the edge: turn somewhere new
        return self.rng.choice(widgets)

    def _ahead(
        self, widgets: list[Widget], origin: ScreenPoint, direction: tuple[float, float], aspect: float
    ) -> list[Widget]:
        cos_limit = math.cos(self.CONE_HALF_ANGLE)
        out = []
        for w in widgets:
            c = w.box.center
            vx, vy = c.x - origin.x, (c.y - origin.y) * aspect
            dist = math.hypot(vx, vy)
            if dist < self.SAME_PLACE:
                continue
            if (vx * direction[0] + vy * direction[1]) / dist >= cos_limit:
                out.append(w)
        return out

    def _random_direction(self) -> tuple[float, float]:
        angle = self.rng.uniform(0, 2 * math.pi)
        return (math.cos(angle), math.sin(angle))


@register
class PopCenterStrategy(PopStrategy):
    """RoboTest-Center: PoP guidance starting at the screen centre."""

    name = "pop-center"
    start = "center"


@register
class PopEdgeStrategy(PopStrategy):
    """RoboTest-Edge: PoP guidance starting at a screen edge."""

    name = "pop-edge"
    start = "edge"


@register
class NoveltyProximityStrategy(Strategy):
    """Ours: proximity weighted by novelty in this GUI state.

    PoP keeps the arm's travel short but happily re-taps what it has already tried, including texts and
    images that never respond. Here each candidate widget ``w`` in the current visual GUI state ``s``
    scores ``novelty(s, w) / (d(tip, w) + d0)``: the nearer the stylus and the less tried, the better.
    ``novelty`` is ``1 / (1 + tries(s, w))``, cut by ``DEAD_PENALTY`` for every try that left the screen
    unchanged (a widget that does not react is probably a label). ``d0`` (a fraction of the screen)
    keeps a novel widget a little farther away preferable to a stale one under the stylus. Among near-equal
    scores the choice is random, so the exploration does not lock into one path.
    """

    name = "pop-novelty"
    D0 = 0.15
    DEAD_PENALTY = 0.2
    TIE_MARGIN = 0.9  # candidates scoring within 90 % of the best are equally good

    def __init__(self, seed: int) -> None:
        super().__init__(seed)
        self.tries: defaultdict[tuple[str, str], int] = defaultdict(int)
        self.dead: defaultdict[tuple[str, str], int] = defaultdict(int)
        self.pending: tuple[str, str] | None = None
        self.last_point = ScreenPoint(0.5, 0.5)

    def decide(self, observation: Observation) -> Decision:
        if self.pending is not None and observation.last_changed is False:
            self.dead[self.pending] += 1
        self.pending = None
        widgets = _operable(observation.widgets)
        state: dict[str, object] = {"candidates": len(widgets)}
        if not widgets:
            return self.dead_end(state)
        here = observation.tip or self.last_point
        novelties = [self._novelty(observation.fingerprint, w) for w in widgets]
        scores = [
            n / (self.distance(w.box.center, here, observation.screen_aspect) + self.D0)
            for w, n in zip(widgets, novelties, strict=True)
        ]
        if self.rng.random() < SCROLL_SHARE * max(novelties):  # scroll more while this screen is fresh
            return self.scroll(state)
        best = max(scores)
        pool = [w for w, s in zip(widgets, scores, strict=True) if s >= best * self.TIE_MARGIN]
        target = self.rng.choice(pool)
        key = (observation.fingerprint, self._widget_key(target))
        self.tries[key] += 1
        self.pending = key
        self.last_point = target.box.center
        state["score"] = round(best, 4)
        state["tries"] = self.tries[key]
        return self.operation_on(target, state)

    def _novelty(self, fingerprint: str, widget: Widget) -> float:
        key = (fingerprint, self._widget_key(widget))
        return float(self.DEAD_PENALTY ** self.dead[key]) / (1 + self.tries[key])

    @staticmethod
    def _widget_key(widget: Widget) -> str:
        # Text and a coarse position name a widget across re-photographs of the same screen.
        c = widget.box.center
        return f"{widget.kind}:{widget.text}:{round(c.x * 20)}:{round(c.y * 40)}"

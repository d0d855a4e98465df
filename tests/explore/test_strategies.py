import itertools
import math
import statistics

import pytest

from robotest.errors import ExploreError
from robotest.explore.base import Observation, make_strategy, strategy_names
from robotest.explore.operations import OperationKind, applicable_operations
from robotest.geometry import ScreenBox, ScreenPoint
from robotest.perception.types import Widget, WidgetKind


def grid_widgets(cols: int = 4, rows: int = 6, kind: WidgetKind = WidgetKind.BUTTON) -> tuple[Widget, ...]:
    out = []
    for r in range(rows):
        for c in range(cols):
            x0, y0 = (c + 0.2) / cols, (r + 0.3) / rows
            box = ScreenBox(x0, y0, x0 + 0.5 / cols, y0 + 0.4 / rows)
            out.append(Widget(f"w{r}{c}", kind, box, f"item {r}{c}", 0.95))
    return tuple(out)


def observe(widgets: tuple[Widget, ...], step: int, changed: bool | None = None) -> Observation:
    return Observation(step, widgets, "screen-a", 2.0, None, changed)


def run(name: str, widgets: tuple[Widget, ...], steps: int, seed: int = 3) -> list[ScreenPoint]:
    strategy = make_strategy(name, seed)
    return [strategy.decide(observe(widgets, i, False if i else None)).point for i in range(steps)]


def mean_hop(points: list[ScreenPoint]) -> float:
    return statistics.mean(math.hypot(a.x - b.x, (a.y - b.y) * 2.0) for a, b in itertools.pairwise(points))


def test_operations_follow_the_widget_kind() -> None:
    assert applicable_operations(WidgetKind.INPUT) == (OperationKind.INPUT,)
    assert applicable_operations(WidgetKind.SLIDER) == (OperationKind.SLIDE,)
    assert OperationKind.SLIDE in applicable_operations(WidgetKind.SWITCH)
    assert OperationKind.INPUT not in applicable_operations(WidgetKind.BUTTON)
    assert applicable_operations(WidgetKind.KEY) == ()


def test_every_strategy_is_deterministic_for_a_seed() -> None:
    widgets = grid_widgets()
    for name in strategy_names():
        assert run(name, widgets, 30, seed=7) == run(name, widgets, 30, seed=7), name
        assert run(name, widgets, 30, seed=7) != run(name, widgets, 30, seed=8), name


def test_input_is_only_chosen_on_text_fields() -> None:
    fields = grid_widgets(2, 2, WidgetKind.INPUT)
    strategy = make_strategy("random", 1)
    decisions = [strategy.decide(observe(fields, i)) for i in range(40)]
    kinds = {d.kind for d in decisions}
    assert kinds <= {OperationKind.INPUT, OperationKind.SCROLL}
    assert all(d.text for d in decisions if d.kind is OperationKind.INPUT)


def test_pop_center_starts_at_the_widget_nearest_the_centre() -> None:
    widgets = grid_widgets()
    first = make_strategy("pop-center", 0).decide(observe(widgets, 0))
    assert first.target is not None
    nearest = min(widgets, key=lambda w: math.hypot(w.box.center.x - 0.5, (w.box.center.y - 0.5) * 2))
    assert first.target.widget_id == nearest.widget_id


def test_pop_hops_are_shorter_than_random_hops() -> None:
    widgets = grid_widgets()
    pop = statistics.median(mean_hop(run("pop-center", widgets, 60, seed)) for seed in range(5))
    rnd = statistics.median(mean_hop(run("random", widgets, 60, seed)) for seed in range(5))
    assert pop < 0.6 * rnd


def test_novelty_tries_every_unresponsive_widget_before_repeating_one() -> None:
    widgets = grid_widgets(3, 4)
    strategy = make_strategy("pop-novelty", 5)
    targets = []
    for i in range(len(widgets) + 4):
        decision = strategy.decide(observe(widgets, i, False if i else None))
        if decision.target is not None:
            targets.append(decision.target.widget_id)
    first = targets[: len(set(targets))]
    assert len(set(targets)) == len(widgets)
    assert len(first) == len(set(first))


def test_monkey_needs_no_perception_and_uses_no_arm() -> None:
    strategy = make_strategy("monkey", 2)
    assert not strategy.needs_perception
    assert strategy.arm_kind == "none"
    decision = strategy.decide(observe((), 0))
    assert 0 <= decision.point.x <= 1 and 0 <= decision.point.y <= 1


def test_unknown_strategy_names_the_known_ones() -> None:
    with pytest.raises(ExploreError, match="pop-center"):
        make_strategy("pop-centre", 0)

"""Reachability check of an app spec: breadth-first search over the engine's abstract states.

Text inputs take their ``sample`` text (or stay empty), sliders their min, middle and max; every
operable widget, list row, tab and the navigation bar's back is tried. The result gives, for every
screen and every injected bug, the shortest input sequence found (used by tests to drive a real
simulated device there), and the code units any exploration could cover at best.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

from robotest.sim.apps.engine import AppEngine, AppState, Outcome
from robotest.sim.apps.expr import Value
from robotest.sim.apps.spec import AppSpec, Gesture


@dataclass(frozen=True, slots=True)
class Step:
    """One abstract input: ``type`` sets an input's text, ``back`` is the navigation bar."""

    kind: Gesture | str  # "tap", "long", "double", "type", "back"
    screen: str
    widget: str = ""
    item: int | None = None
    value: Value | None = None


@dataclass(frozen=True, slots=True)
class ReachReport:
    screen_paths: dict[str, tuple[Step, ...]]
    bug_paths: dict[str, tuple[Step, ...]]
    unreachable_screens: tuple[str, ...]
    untriggerable_bugs: tuple[str, ...]
    reachable_lines: frozenset[str]
    reachable_branches: frozenset[str]
    states_explored: int
    complete: bool  # True only if the whole state space was searched (reachable_* are then exact)

    @property
    def ok(self) -> bool:
        return not self.unreachable_screens and not self.untriggerable_bugs


def candidate_steps(engine: AppEngine, state: AppState, nav_back: bool = True) -> list[Step]:
    """Every abstract input worth trying in ``state``; ``back`` is the nav bar's or the app bar's."""
    sid = state.screen
    steps: list[Step] = []
    for w in engine.visible_widgets(state):
        if w.kind == "input" and w.bind is not None:
            for text in (w.sample, ""):
                if engine.value(state, w.bind) != text:
                    steps.append(Step("type", sid, w.id, value=text))
        elif w.kind == "slider":
            for v in (w.min_value, (w.min_value + w.max_value) // 2, w.max_value):
                steps.append(Step("tap", sid, w.id, value=v))
        elif w.kind == "list" and w.row_action is not None:
            steps += [Step("tap", sid, w.id, item=k) for k in range(len(w.rows))]
        elif w.kind == "tabbar":
            steps += [Step("tap", sid, w.id, item=k) for k in range(len(w.tabs))]
        elif w.kind in ("switch", "checkbox") or w.action is not None:
            steps.append(Step("tap", sid, w.id))
        if w.long_action is not None:
            steps.append(Step("long", sid, w.id))
        if w.double_action is not None:
            steps.append(Step("double", sid, w.id))
    if nav_back or engine.screen(state).back_button:
        steps.append(Step("back", sid))
    return steps


def apply_step(engine: AppEngine, state: AppState, step: Step) -> Outcome | None:
    if step.kind == "back":
        return engine.back(state)
    if step.kind == "type":
        w = engine.screen(state).widget(step.widget)
        assert w.bind is not None and isinstance(step.value, str)
        return Outcome(engine.with_value(state, w.bind, step.value), frozenset())
    gesture: Gesture = "tap" if step.kind == "tap" else "long" if step.kind == "long" else "double"
    return engine.fire(state, step.widget, gesture, item=step.item, value=step.value)


def check_reachability(
    spec: AppSpec, max_states: int = 20000, exhaustive: bool = False, nav_back: bool | None = None
) -> ReachReport:
    """Search the spec's state space. Without ``exhaustive`` it stops once every screen and bug is
    found (then ``reachable_*`` are lower bounds). ``nav_back`` defaults to whether the app's device
    class has a navigation bar (phones do, HMI panels do not)."""
    engine = AppEngine(spec)
    has_nav = spec.device_class == "phone" if nav_back is None else nav_back
    n_targets = len(spec.screens) + len(spec.crashes) + len(spec.freezes)
    launch = engine.launch()
    start = launch.state
    paths: dict[AppState, tuple[Step, ...]] = {start: ()}
    screen_paths: dict[str, tuple[Step, ...]] = {start.screen: ()}
    bug_paths: dict[str, tuple[Step, ...]] = {}
    covered = set(launch.covered)
    queue = deque([start])
    complete = True
    while queue:
        if not exhaustive and len(screen_paths) + len(bug_paths) == n_targets:
            complete = False
            break
        state = queue.popleft()
        for step in candidate_steps(engine, state, has_nav):
            outcome = apply_step(engine, state, step)
            if outcome is None:
                continue
            covered |= outcome.covered
            path = (*paths[state], step)
            bug = outcome.crash or outcome.freeze
            if bug is not None and bug.id not in bug_paths:
                bug_paths[bug.id] = path
            if outcome.crash is not None or outcome.left_app:
                continue  # the process restarts from launch, already explored
            nxt = outcome.state
            if nxt in paths:
                continue
            if len(paths) >= max_states:
                complete = False
                continue
            paths[nxt] = path
            screen_paths.setdefault(nxt.screen, path)
            queue.append(nxt)
    bug_ids = [b.id for b in spec.crashes] + [f.id for f in spec.freezes]
    return ReachReport(
        screen_paths=screen_paths,
        bug_paths=bug_paths,
        unreachable_screens=tuple(s.id for s in spec.screens if s.id not in screen_paths),
        untriggerable_bugs=tuple(b for b in bug_ids if b not in bug_paths),
        reachable_lines=frozenset(covered & spec.line_ids),
        reachable_branches=frozenset(covered & spec.branch_ids),
        states_explored=len(paths),
        complete=complete,
    )


def state_after(spec: AppSpec, path: tuple[Step, ...]) -> AppState:
    """The app state a path of abstract steps leads to from a fresh launch (for tooling and docs)."""
    engine = AppEngine(spec)
    state = engine.launch().state
    for step in path:
        outcome = apply_step(engine, state, step)
        if outcome is not None and not outcome.left_app and outcome.crash is None:
            state = outcome.state
    return state

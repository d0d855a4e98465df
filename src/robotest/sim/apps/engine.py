"""The app engine: pure transitions of an :class:`AppSpec` (state in, outcome out).

The device drives it with recognised gestures; the reachability check explores it exhaustively.
Both see the same semantics because both call :meth:`AppEngine.fire` and :meth:`AppEngine.back`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from robotest.errors import AppSpecError
from robotest.sim.apps import expr
from robotest.sim.apps.expr import Value
from robotest.sim.apps.spec import Action, AppSpec, CrashBug, Freeze, Gesture, Screen, Widget

MAX_STACK = 12
_PLACEHOLDER = re.compile(r"\{([A-Za-z_][A-Za-z0-9_.]*)\}")


@dataclass(frozen=True, slots=True)
class AppState:
    """Navigation stack (top last) and state-variable values in spec order. Hashable."""

    stack: tuple[str, ...]
    values: tuple[Value, ...]

    @property
    def screen(self) -> str:
        return self.stack[-1]


@dataclass(frozen=True, slots=True)
class Outcome:
    state: AppState
    covered: frozenset[str]
    crash: CrashBug | None = None
    freeze: Freeze | None = None
    left_app: bool = False
    navigated: bool = False


class AppEngine:
    def __init__(self, spec: AppSpec) -> None:
        self.spec = spec
        self._index = {name: i for i, name in enumerate(spec.var_names)}
        self._screens = {s.id: s for s in spec.screens}

    def launch(self) -> Outcome:
        """A fresh process: initial values, start screen, its enter lines covered."""
        start = self._screens[self.spec.start]
        return Outcome(
            AppState((start.id,), self.spec.initial), frozenset(start.enter_line_ids), navigated=True
        )

    def screen(self, state: AppState) -> Screen:
        return self._screens[state.screen]

    def under(self, state: AppState) -> Screen | None:
        """The screen a modal dialog is drawn over."""
        return self._screens[state.stack[-2]] if len(state.stack) > 1 and self.screen(state).modal else None

    def env(self, state: AppState, **extra: Value) -> dict[str, Value]:
        env: dict[str, Value] = dict(zip(self.spec.var_names, state.values, strict=True))
        env.update(extra)
        return env

    def value(self, state: AppState, var: str) -> Value:
        return state.values[self._index[var]]

    def with_value(self, state: AppState, var: str, value: Value) -> AppState:
        i = self._index[var]
        old = state.values[i]
        if type(old) is not type(value):
            raise AppSpecError(
                f"app spec {self.spec.source!r}: state variable {var!r} is a {type(old).__name__}"
                f" but was assigned {value!r}"
            )
        return AppState(state.stack, (*state.values[:i], value, *state.values[i + 1 :]))

    def visible_widgets(self, state: AppState) -> list[Widget]:
        env = self.env(state)
        return [
            w
            for w in self.screen(state).widgets
            if w.visible_if is None or self._eval(w.visible_if, env, w.id)
        ]

    def text(self, widget: Widget, state: AppState) -> str:
        """Widget text with ``{var}`` placeholders filled in."""
        return self.fill(widget.text, state)

    def fill(self, text: str, state: AppState) -> str:
        """``text`` with ``{var}`` placeholders replaced by the variables' values."""
        if "{" not in text:
            return text
        env = self.env(state)
        return _PLACEHOLDER.sub(lambda m: _show(env[m.group(1)]), text)

    def _eval(self, node: expr.Node, env: dict[str, Value], where: str) -> Value:
        try:
            return expr.evaluate(node, env)
        except expr.ExprError as err:
            raise AppSpecError(
                f"app spec {self.spec.source!r}: expression of {where!r} failed: {err}"
            ) from err

    def fire(
        self,
        state: AppState,
        widget_id: str,
        gesture: Gesture,
        item: int | None = None,
        value: Value | None = None,
    ) -> Outcome | None:
        """What ``gesture`` on a widget of the top screen does; None if it does nothing.

        ``item`` is the list row / tab index; ``value`` the new value of a slider (switches and
        checkboxes toggle by themselves).
        """
        w = self.screen(state).widget(widget_id)
        new_state = state
        extra: dict[str, Value] = {}
        if w.bind is not None and gesture == "tap" and w.kind in ("switch", "checkbox", "slider"):
            if w.kind == "slider":
                if value is None:
                    return None
                new_value: Value = max(w.min_value, min(w.max_value, int(value)))
            else:
                new_value = not self.value(state, w.bind)
            new_state = self.with_value(state, w.bind, new_value)
            extra["value"] = new_value
        if item is not None:
            extra["item"] = item
        action = self._action_for(w, gesture, item)
        env = self.env(new_state, **extra)
        for bug in self.spec.crashes:
            if (bug.screen, bug.widget, bug.gesture) == (state.screen, w.id, gesture) and self._eval(
                bug.when, env, bug.id
            ):
                entry = frozenset(action.entry_line_ids) if action else frozenset()
                return Outcome(new_state, entry, crash=bug)
        if action is None:
            return Outcome(new_state, frozenset()) if new_state != state else None
        outcome = self._run(new_state, action, env)
        for freeze in self.spec.freezes:
            if (freeze.screen, freeze.widget, freeze.gesture) == (state.screen, w.id, gesture) and self._eval(
                freeze.when, env, freeze.id
            ):
                return Outcome(
                    outcome.state,
                    outcome.covered,
                    freeze=freeze,
                    left_app=outcome.left_app,
                    navigated=outcome.navigated,
                )
        return outcome

    def _action_for(self, w: Widget, gesture: Gesture, item: int | None) -> Action | None:
        if gesture == "long":
            return w.long_action
        if gesture == "double":
            return w.double_action
        if w.kind == "tabbar":
            return w.tabs[item].action if item is not None and 0 <= item < len(w.tabs) else None
        if w.kind == "list":
            return w.row_action if item is not None else None
        return w.action

    def _run(self, state: AppState, action: Action, env: dict[str, Value]) -> Outcome:
        covered = set(action.entry_line_ids)
        effect = action.then
        if action.guard is not None:
            taken = self._eval(action.guard, env, action.handler)
            if not isinstance(taken, bool):
                raise AppSpecError(
                    f"app spec {self.spec.source!r}: guard of {action.handler!r} is not a boolean"
                )
            covered.add(action.branch_ids[0] if taken else action.branch_ids[1])
            effect = action.then if taken else action.otherwise
        covered.update(effect.line_ids)
        new_values = [
            (var, self._eval(node, env, f"{action.handler}.set.{var}")) for var, node in effect.sets
        ]
        for var, val in new_values:
            state = self.with_value(state, var, val)
        if effect.back:
            outcome = self.back(state)
            return Outcome(
                outcome.state, frozenset(covered | outcome.covered), left_app=outcome.left_app, navigated=True
            )
        if effect.goto is not None:
            stack = state.stack[:-1] if effect.replace else state.stack
            stack = (*stack, effect.goto)[-MAX_STACK:]
            covered.update(self._screens[effect.goto].enter_line_ids)
            return Outcome(AppState(stack, state.values), frozenset(covered), navigated=True)
        return Outcome(state, frozenset(covered))

    def back(self, state: AppState) -> Outcome:
        """The navigation bar's back (or an action's ``back``): pop, or leave the app at the root."""
        if len(state.stack) == 1:
            return Outcome(state, frozenset(), left_app=True)
        return Outcome(AppState(state.stack[:-1], state.values), frozenset(), navigated=True)


def _show(value: Value) -> str:
    if isinstance(value, bool):
        return "on" if value else "off"
    return str(value)

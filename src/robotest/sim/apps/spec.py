"""The declarative app spec (documented in docs/app-spec.md): data model, loader and validator.

Every malformed value raises :class:`~robotest.errors.AppSpecError` naming the file, the field path
(``screens[2].widgets[0].action.goto``) and what was expected. Expressions are parsed here with the
safe mini-language of :mod:`robotest.sim.apps.expr`, so the engine never sees unparsed text.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import yaml

from robotest.errors import AppSpecError
from robotest.sim.apps import expr
from robotest.sim.apps.expr import Node, Value

DeviceClass = Literal["phone", "hmi"]
Gesture = Literal["tap", "long", "double"]
WIDGET_KINDS = (
    "button",
    "text",
    "image",
    "icon",
    "input",
    "switch",
    "checkbox",
    "slider",
    "list",
    "tabbar",
)
OPERABLE_BY_NATURE = ("button", "input", "switch", "checkbox", "slider", "tabbar")
DATA_DIR = Path(__file__).parent.parent / "data" / "apps"


@dataclass(frozen=True, slots=True)
class Layout:
    """Design-resolution layout constants of a device class (the app's own pixel grid)."""

    size: tuple[int, int]
    status_bar: int
    app_bar: int
    tab_bar: int
    nav_bar: int
    unit: float  # scale of default widget heights, fonts and margins

    @property
    def content_top(self) -> int:
        return self.status_bar + self.app_bar

    def content_bottom(self, has_tabs: bool) -> int:
        return self.size[1] - self.nav_bar - (self.tab_bar if has_tabs else 0)


LAYOUTS: dict[str, Layout] = {
    "phone": Layout((720, 1560), 48, 112, 112, 96, 1.0),
    "hmi": Layout((800, 480), 0, 64, 64, 0, 0.55),
}
_DEFAULT_HEIGHT = {
    "button": 96,
    "text": 56,
    "image": 220,
    "icon": 96,
    "input": 96,
    "switch": 80,
    "checkbox": 80,
    "slider": 96,
    "tabbar": 112,
}


@dataclass(frozen=True, slots=True)
class Effect:
    """What an action does on one path: state updates, navigation, and the code lines that path runs."""

    sets: tuple[tuple[str, Node], ...] = ()
    goto: str | None = None
    back: bool = False
    replace: bool = False
    line_ids: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class Action:
    """A handler: entry lines always run; with a guard, ``then`` or ``otherwise`` runs (two outcomes)."""

    handler: str
    entry_line_ids: tuple[str, ...]
    guard: Node | None
    then: Effect
    otherwise: Effect

    @property
    def branch_ids(self) -> tuple[str, ...]:
        return (f"{self.handler}:B:T", f"{self.handler}:B:F") if self.guard is not None else ()


@dataclass(frozen=True, slots=True)
class Row:
    text: str
    subtitle: str = ""
    icon: str = ""


@dataclass(frozen=True, slots=True)
class Tab:
    text: str
    icon: str
    action: Action


@dataclass(frozen=True, slots=True)
class Widget:
    id: str
    kind: str
    text: str
    box: tuple[int, int, int, int]  # design px
    icon: str = ""
    bind: str | None = None
    secret: bool = False
    sample: str = "test"
    min_value: int = 0
    max_value: int = 100
    rows: tuple[Row, ...] = ()
    row_height: int = 120
    tabs: tuple[Tab, ...] = ()
    action: Action | None = None
    long_action: Action | None = None
    double_action: Action | None = None
    row_action: Action | None = None
    visible_if: Node | None = None

    @property
    def operable(self) -> bool:
        return self.kind in OPERABLE_BY_NATURE or any(
            a is not None for a in (self.action, self.long_action, self.double_action, self.row_action)
        )


@dataclass(frozen=True, slots=True)
class Screen:
    id: str
    title: str
    back_button: bool
    modal: bool
    enter_line_ids: tuple[str, ...]
    widgets: tuple[Widget, ...]

    def widget(self, widget_id: str) -> Widget:
        for w in self.widgets:
            if w.id == widget_id:
                return w
        raise KeyError(widget_id)


@dataclass(frozen=True, slots=True)
class CrashBug:
    """An injected crash: when ``widget`` on ``screen`` gets ``gesture`` while ``when`` holds."""

    id: str
    screen: str
    widget: str
    gesture: Gesture
    when: Node
    when_text: str


@dataclass(frozen=True, slots=True)
class Freeze:
    """An injected app-not-responding: the UI freezes for ``seconds``, optionally with the ANR dialog."""

    id: str
    screen: str
    widget: str
    gesture: Gesture
    when: Node
    seconds: float
    dialog: bool


@dataclass(frozen=True, slots=True)
class AppSpec:
    name: str
    title: str
    device_class: DeviceClass
    icon: str
    var_names: tuple[str, ...]
    initial: tuple[Value, ...]
    start: str
    screens: tuple[Screen, ...]
    crashes: tuple[CrashBug, ...]
    freezes: tuple[Freeze, ...]
    source: str
    line_ids: frozenset[str] = field(default=frozenset())
    branch_ids: frozenset[str] = field(default=frozenset())

    @property
    def layout(self) -> Layout:
        return LAYOUTS[self.device_class]

    def screen(self, screen_id: str) -> Screen:
        for s in self.screens:
            if s.id == screen_id:
                return s
        raise KeyError(screen_id)


def bundled_apps() -> list[str]:
    """Names of the apps shipped with robotest."""
    return sorted(p.stem for p in DATA_DIR.glob("*.yaml"))


def load_app(name_or_path: str | Path) -> AppSpec:
    """A bundled app by name, or an app spec YAML file by path."""
    path = Path(name_or_path)
    if not path.suffix and not path.exists():
        path = DATA_DIR / f"{name_or_path}.yaml"
        if not path.exists():
            raise AppSpecError(
                f"unknown app {name_or_path!r}: bundled ones are {', '.join(bundled_apps())};"
                " or pass the path of an app spec YAML file (see docs/app-spec.md)"
            )
    try:
        raw = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as err:
        raise AppSpecError(f"app spec {str(path)!r} cannot be read: {err}") from err
    except yaml.YAMLError as err:
        raise AppSpecError(f"app spec {str(path)!r} is not valid YAML: {err}") from err
    return app_from_mapping(raw, str(path))


_ID = re.compile(r"^[A-Za-z_][A-Za-z0-9_.\-]*$")


class _Reader:
    """Typed access to the raw document that names the file and field path in every error."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.var_names: set[str] = set()
        self.screen_ids: set[str] = set()

    def fail(self, path: str, expected: str, got: object = None) -> AppSpecError:
        tail = f", got {got!r}" if got is not None else ""
        return AppSpecError(f"app spec {self.source!r}: field {path}: expected {expected}{tail}")

    def get(
        self, raw: dict[str, Any], key: str, path: str, kind: type | tuple[type, ...], default: Any = ...
    ) -> Any:
        where = f"{path}.{key}" if path else key
        if key not in raw or raw[key] is None:
            if default is ...:
                raise self.fail(where, "a value (it is required)")
            return default
        value = raw[key]
        kinds = kind if isinstance(kind, tuple) else (kind,)
        if float in kinds and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if not isinstance(value, kinds) or (isinstance(value, bool) and bool not in kinds):
            names = " or ".join(k.__name__ for k in kinds)
            raise self.fail(where, f"a {names}", value)
        return value

    def ident(self, raw: dict[str, Any], key: str, path: str) -> str:
        value: str = self.get(raw, key, path, str)
        if not _ID.match(value):
            raise self.fail(f"{path}.{key}", "an identifier (letters, digits, _ . -)", value)
        return value

    def expression(self, text: object, path: str, extra_names: frozenset[str] = frozenset()) -> Node:
        if isinstance(text, bool):
            text = "true" if text else "false"
        if isinstance(text, int):
            text = str(text)
        if not isinstance(text, str):
            raise self.fail(path, "an expression string", text)
        try:
            node = expr.parse(text)
        except expr.ExprError as err:
            raise self.fail(path, f"a valid expression ({err})", text) from err
        unknown = expr.names(node) - self.var_names - extra_names
        if unknown:
            raise self.fail(
                path, f"only declared state variables ({', '.join(sorted(unknown))} are not)", text
            )
        return node

    def keys(self, raw: dict[str, Any], path: str, allowed: set[str]) -> None:
        extra = set(raw) - allowed
        if extra:
            raise self.fail(
                f"{path}.{sorted(extra)[0]}" if path else sorted(extra)[0], f"one of {sorted(allowed)}"
            )


_ACTION_KEYS = {"handler", "lines", "guard", "set", "goto", "back", "replace", "then_lines", "else"}
_EFFECT_KEYS = {"set", "goto", "back", "replace", "lines"}
_WIDGET_KEYS = {
    "id",
    "kind",
    "text",
    "box",
    "height",
    "icon",
    "bind",
    "secret",
    "sample",
    "min",
    "max",
    "rows",
    "row_height",
    "tabs",
    "action",
    "long_action",
    "double_action",
    "row_action",
    "visible_if",
}


def _effect(
    r: _Reader, raw: dict[str, Any], path: str, line_ids: tuple[str, ...], extra: frozenset[str]
) -> Effect:
    screen_ids = r.screen_ids
    sets_raw = r.get(raw, "set", path, dict, {})
    sets = []
    for var, text in sets_raw.items():
        if var not in r.var_names:
            raise r.fail(f"{path}.set.{var}", "a declared state variable (see 'state')", var)
        sets.append((str(var), r.expression(text, f"{path}.set.{var}", extra)))
    goto = r.get(raw, "goto", path, str, None)
    if goto is not None and goto not in screen_ids:
        raise r.fail(f"{path}.goto", f"a screen id (one of {sorted(screen_ids)})", goto)
    back = r.get(raw, "back", path, bool, False)
    if back and goto is not None:
        raise r.fail(f"{path}.back", "either 'goto' or 'back', not both")
    return Effect(tuple(sets), goto, back, r.get(raw, "replace", path, bool, False), line_ids)


def _action(
    r: _Reader,
    raw: object,
    path: str,
    default_handler: str,
    extra: frozenset[str] = frozenset(),
) -> Action:
    if not isinstance(raw, dict):
        raise r.fail(path, "a mapping (handler, lines, guard, set, goto, back, else)", raw)
    r.keys(raw, path, _ACTION_KEYS)
    handler = r.get(raw, "handler", path, str, default_handler)
    n_entry = r.get(raw, "lines", path, int, 1)
    n_then = r.get(raw, "then_lines", path, int, 0)
    if n_entry < 1 or n_then < 0:
        raise r.fail(f"{path}.lines", "at least 1 entry line and non-negative then_lines")
    guard = r.expression(raw["guard"], f"{path}.guard", extra) if "guard" in raw else None
    then = _effect(r, raw, path, _line_ids(handler, n_entry, n_then), extra)
    else_raw = r.get(raw, "else", path, dict, {})
    if else_raw and guard is None:
        raise r.fail(f"{path}.else", "an 'else' only together with a 'guard'")
    r.keys(else_raw, f"{path}.else", _EFFECT_KEYS)
    n_else = r.get(else_raw, "lines", f"{path}.else", int, 0)
    otherwise = _effect(r, else_raw, f"{path}.else", _line_ids(handler, n_entry + n_then, n_else), extra)
    entry = tuple(f"{handler}:L{i + 1}" for i in range(n_entry))
    return Action(handler, entry, guard, then, otherwise)


def _line_ids(handler: str, before: int, count: int) -> tuple[str, ...]:
    """Line units of a handler are numbered in order: entry lines, then-lines, else-lines."""
    return tuple(f"{handler}:L{before + i + 1}" for i in range(count))


def _box(r: _Reader, raw: object, path: str, size: tuple[int, int]) -> tuple[int, int, int, int]:
    if not (isinstance(raw, list) and len(raw) == 4 and all(isinstance(v, int) for v in raw)):
        raise r.fail(path, "[x0, y0, x1, y1] integers in design pixels", raw)
    x0, y0, x1, y1 = raw
    if not (0 <= x0 < x1 <= size[0] and 0 <= y0 < y1 <= size[1]):
        raise r.fail(path, f"0 <= x0 < x1 <= {size[0]} and 0 <= y0 < y1 <= {size[1]}", raw)
    return (x0, y0, x1, y1)


def _widgets(r: _Reader, screen_raw: dict[str, Any], path: str, layout: Layout) -> tuple[Widget, ...]:
    """The screen's widgets, boxed by the spec or by the auto layout (stacked in the content area)."""
    raw_list = r.get(screen_raw, "widgets", path, list)
    path = f"{path}.widgets"
    screen_id = str(screen_raw["id"])
    modal = r.get(screen_raw, "modal", path, bool, False)
    has_title = bool(r.get(screen_raw, "title", path, str, "")) and not modal
    if not isinstance(raw_list, list):
        raise r.fail(path, "a list of widgets", raw_list)
    has_tabs = any(isinstance(w, dict) and w.get("kind") == "tabbar" for w in raw_list)
    w_total, _ = layout.size
    margin = round(32 * layout.unit)
    top = layout.content_top if has_title else layout.status_bar
    bottom = layout.content_bottom(has_tabs)
    if modal:  # dialog card: centred, widgets stacked inside
        card_h = (
            round(
                sum(_DEFAULT_HEIGHT.get(str(w.get("kind")), 96) + 24 for w in raw_list if isinstance(w, dict))
                * layout.unit
            )
            + 2 * margin
        )
        top = (layout.size[1] - card_h) // 2 + margin
        bottom = top + card_h
        margin *= 3
    cursor = top + round(16 * layout.unit)
    seen: set[str] = set()
    out = []
    for i, raw in enumerate(raw_list):
        wp = f"{path}[{i}]"
        if not isinstance(raw, dict):
            raise r.fail(wp, "a widget mapping", raw)
        r.keys(raw, wp, _WIDGET_KEYS)
        wid = r.ident(raw, "id", wp)
        if wid in seen:
            raise r.fail(f"{wp}.id", "an id unique within the screen", wid)
        seen.add(wid)
        kind = r.get(raw, "kind", wp, str)
        if kind not in WIDGET_KINDS:
            raise r.fail(f"{wp}.kind", f"one of {', '.join(WIDGET_KINDS)}", kind)
        if "box" in raw:
            box = _box(r, raw["box"], f"{wp}.box", layout.size)
        elif kind == "tabbar":
            box = (0, layout.content_bottom(True), w_total, layout.content_bottom(False))
        elif kind == "list":
            box = (0, cursor, w_total, bottom)
            cursor = bottom
        else:
            height = round(r.get(raw, "height", wp, int, _DEFAULT_HEIGHT[kind]) * layout.unit)
            if cursor + height > bottom:
                raise r.fail(f"{wp}.box", f"an explicit box: auto layout ran out of room (bottom {bottom})")
            box = (margin, cursor, w_total - margin, cursor + height)
            cursor += height + round(24 * layout.unit)
        default_handler = f"{screen_id}.{wid}"
        bind = r.get(raw, "bind", wp, str, None)
        if kind in ("input", "switch", "checkbox", "slider"):
            if bind is None:
                raise r.fail(f"{wp}.bind", f"a state variable: a {kind} must be bound to one")
            if bind not in r.var_names:
                raise r.fail(f"{wp}.bind", "a declared state variable", bind)
        actions: dict[str, Action | None] = {}
        for key, suffix in (("action", ""), ("long_action", ".long"), ("double_action", ".double")):
            actions[key] = (
                _action(r, raw[key], f"{wp}.{key}", default_handler + suffix, frozenset({"value"}))
                if key in raw
                else None
            )
        rows: tuple[Row, ...] = ()
        row_action = None
        tabs: tuple[Tab, ...] = ()
        if kind == "list":
            rows_raw = r.get(raw, "rows", wp, list)
            if not rows_raw:
                raise r.fail(f"{wp}.rows", "at least one row")
            rows = tuple(_row(r, row, f"{wp}.rows[{k}]") for k, row in enumerate(rows_raw))
            if "row_action" in raw:
                row_action = _action(
                    r,
                    raw["row_action"],
                    f"{wp}.row_action",
                    default_handler + ".row",
                    frozenset({"item"}),
                )
        if kind == "tabbar":
            tabs_raw = r.get(raw, "tabs", wp, list)
            if not 2 <= len(tabs_raw) <= 5:
                raise r.fail(f"{wp}.tabs", "2 to 5 tabs", len(tabs_raw))
            tabs = tuple(_tab(r, t, f"{wp}.tabs[{k}]") for k, t in enumerate(tabs_raw))
        minimum = r.get(raw, "min", wp, int, 0)
        maximum = r.get(raw, "max", wp, int, 100)
        if kind == "slider" and minimum >= maximum:
            raise r.fail(f"{wp}.max", f"greater than min ({minimum})", maximum)
        visible_if = r.expression(raw["visible_if"], f"{wp}.visible_if") if "visible_if" in raw else None
        text = str(r.get(raw, "text", wp, (str, int, float), ""))
        _check_placeholders(r, text, f"{wp}.text")
        out.append(
            Widget(
                id=wid,
                kind=kind,
                text=text,
                box=box,
                icon=r.get(raw, "icon", wp, str, ""),
                bind=bind,
                secret=r.get(raw, "secret", wp, bool, False),
                sample=_sample(r, raw, wp),
                min_value=minimum,
                max_value=maximum,
                rows=rows,
                row_height=round(r.get(raw, "row_height", wp, int, 120) * layout.unit),
                tabs=tabs,
                action=actions["action"],
                long_action=actions["long_action"],
                double_action=actions["double_action"],
                row_action=row_action,
                visible_if=visible_if,
            )
        )
    return tuple(out)


KEYBOARD_CHARS = frozenset("1234567890qwertyuiopasdfghjklzxcvbnm @.")
MAX_INPUT_LEN = 24


def _check_placeholders(r: _Reader, text: str, path: str) -> None:
    for name in re.findall(r"\{([A-Za-z_][A-Za-z0-9_.]*)\}", text):
        if name not in r.var_names:
            raise r.fail(path, f"placeholders naming declared state variables ({name!r} is not)")


def _sample(r: _Reader, raw: dict[str, Any], path: str) -> str:
    """The text the reachability check types: it must be typeable on the soft keyboard."""
    sample: str = r.get(raw, "sample", path, str, "test")
    if not sample or len(sample) > MAX_INPUT_LEN or set(sample) - KEYBOARD_CHARS:
        raise r.fail(
            f"{path}.sample", f"1 to {MAX_INPUT_LEN} characters from a-z, 0-9, space, '@', '.'", sample
        )
    return sample


def _row(r: _Reader, raw: object, path: str) -> Row:
    if isinstance(raw, str):
        return Row(raw)
    if not isinstance(raw, dict):
        raise r.fail(path, "a row text or a mapping with text, subtitle, icon", raw)
    r.keys(raw, path, {"text", "subtitle", "icon"})
    return Row(
        str(r.get(raw, "text", path, (str, int))),
        str(r.get(raw, "subtitle", path, (str, int), "")),
        r.get(raw, "icon", path, str, ""),
    )


def _tab(r: _Reader, raw: object, path: str) -> Tab:
    if not isinstance(raw, dict):
        raise r.fail(path, "a tab mapping with text, icon, action", raw)
    r.keys(raw, path, {"text", "icon", "action"})
    text = r.get(raw, "text", path, str)
    action = _action(r, r.get(raw, "action", path, dict), f"{path}.action", f"tabs.{text}")
    return Tab(text, r.get(raw, "icon", path, str, ""), action)


def _trigger(
    r: _Reader, raw: object, path: str, screens: dict[str, Screen]
) -> tuple[str, str, str, str, Node, Gesture]:
    if not isinstance(raw, dict):
        raise r.fail(path, "a mapping", raw)
    bug_id = r.ident(raw, "id", path)
    screen_id = r.get(raw, "screen", path, str)
    if screen_id not in screens:
        raise r.fail(f"{path}.screen", f"a screen id (one of {sorted(screens)})", screen_id)
    widget_id = r.get(raw, "widget", path, str)
    try:
        widget = screens[screen_id].widget(widget_id)
    except KeyError as err:
        ids = [w.id for w in screens[screen_id].widgets]
        raise r.fail(f"{path}.widget", f"a widget of screen {screen_id!r} (one of {ids})", widget_id) from err
    gesture = r.get(raw, "gesture", path, str, "tap")
    if gesture not in ("tap", "long", "double"):
        raise r.fail(f"{path}.gesture", "tap, long or double", gesture)
    if not widget.operable and gesture == "tap":
        raise r.fail(f"{path}.widget", "an operable widget (a crash needs an input to trigger it)", widget_id)
    when_text = str(r.get(raw, "when", path, (str, bool), "true"))
    extra = frozenset({"item"}) if widget.kind == "list" else frozenset({"value"})
    return (
        bug_id,
        screen_id,
        widget_id,
        when_text,
        r.expression(raw.get("when", True), f"{path}.when", extra),
        gesture,
    )


def app_from_mapping(raw: object, source: str) -> AppSpec:
    """Validate a parsed app document (``source`` names it in errors)."""
    r = _Reader(source)
    if not isinstance(raw, dict):
        raise r.fail("<top level>", "a mapping with name, title, device_class, state, start, screens")
    r.keys(
        raw,
        "",
        {
            "name",
            "title",
            "device_class",
            "icon",
            "state",
            "start",
            "screens",
            "crashes",
            "freezes",
            "templates",
        },
    )
    name = r.ident(raw, "name", "")
    device_class = r.get(raw, "device_class", "", str)
    if device_class not in LAYOUTS:
        raise r.fail("device_class", f"one of {sorted(LAYOUTS)}", device_class)
    layout = LAYOUTS[device_class]
    state_raw = r.get(raw, "state", "", dict, {})
    for var, value in state_raw.items():
        if not (isinstance(var, str) and _ID.match(var)):
            raise r.fail(f"state.{var}", "a variable name (letters, digits, _ .)")
        if not isinstance(value, (int, str, bool)) or value is None:
            raise r.fail(f"state.{var}", "an initial value that is an int, a string or a boolean", value)
    r.var_names = set(state_raw)
    screens_raw = r.get(raw, "screens", "", list)
    if not screens_raw:
        raise r.fail("screens", "at least one screen")
    screen_ids = r.screen_ids
    for i, s in enumerate(screens_raw):
        if not isinstance(s, dict):
            raise r.fail(f"screens[{i}]", "a screen mapping", s)
        sid = r.ident(s, "id", f"screens[{i}]")
        if sid in screen_ids:
            raise r.fail(f"screens[{i}].id", "a unique screen id", sid)
        screen_ids.add(sid)
    screens = []
    for i, s in enumerate(screens_raw):
        sp = f"screens[{i}]"
        r.keys(s, sp, {"id", "title", "back_button", "modal", "enter_lines", "widgets"})
        title = r.get(s, "title", sp, str, "")
        _check_placeholders(r, title, f"{sp}.title")
        modal = r.get(s, "modal", sp, bool, False)
        n_enter = r.get(s, "enter_lines", sp, int, 1)
        widgets = _widgets(r, s, sp, layout)
        enter = tuple(f"{s['id']}.onEnter:L{k + 1}" for k in range(n_enter))
        screens.append(
            Screen(s["id"], title, r.get(s, "back_button", sp, bool, False), modal, enter, widgets)
        )
    by_id = {s.id: s for s in screens}
    start = r.get(raw, "start", "", str)
    if start not in by_id:
        raise r.fail("start", f"a screen id (one of {sorted(by_id)})", start)
    if by_id[start].modal:
        raise r.fail("start", "a screen that is not modal", start)
    crashes = []
    for i, c in enumerate(r.get(raw, "crashes", "", list, [])):
        bug_id, sid, wid, text, when, gesture = _trigger(r, c, f"crashes[{i}]", by_id)
        crashes.append(CrashBug(bug_id, sid, wid, gesture, when, text))
    freezes = []
    for i, f in enumerate(r.get(raw, "freezes", "", list, [])):
        bug_id, sid, wid, _, when, gesture = _trigger(r, f, f"freezes[{i}]", by_id)
        seconds = r.get(f, "seconds", f"freezes[{i}]", float)
        if not 0.5 <= seconds <= 60:
            raise r.fail(f"freezes[{i}].seconds", "0.5 to 60 seconds", seconds)
        freezes.append(
            Freeze(bug_id, sid, wid, gesture, when, seconds, r.get(f, "dialog", f"freezes[{i}]", bool, True))
        )
    all_ids = [c.id for c in crashes] + [f.id for f in freezes]
    if len(set(all_ids)) != len(all_ids):
        raise r.fail("crashes", "crash and freeze ids that are unique")
    lines, branches = _units(screens)
    return AppSpec(
        name=name,
        title=r.get(raw, "title", "", str),
        device_class=device_class,
        icon=r.get(raw, "icon", "", str, "app"),
        var_names=tuple(state_raw),
        initial=tuple(state_raw.values()),
        start=start,
        screens=tuple(screens),
        crashes=tuple(crashes),
        freezes=tuple(freezes),
        source=source,
        line_ids=frozenset(lines),
        branch_ids=frozenset(branches),
    )


def all_actions(screen: Screen) -> list[Action]:
    """Every handler reachable from a screen's widgets, tabs and list rows."""
    found: list[Action] = []
    for w in screen.widgets:
        found += [a for a in (w.action, w.long_action, w.double_action, w.row_action) if a is not None]
        found += [t.action for t in w.tabs]
    return found


def _units(screens: list[Screen]) -> tuple[set[str], set[str]]:
    lines: set[str] = set()
    branches: set[str] = set()
    for s in screens:
        lines.update(s.enter_line_ids)
        for a in all_actions(s):
            lines.update(a.entry_line_ids + a.then.line_ids + a.otherwise.line_ids)
            branches.update(a.branch_ids)
    return lines, branches

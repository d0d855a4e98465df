"""App spec validation and the guard expression language."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import pytest
import yaml

from robotest.errors import AppSpecError
from robotest.sim.apps import load_app
from robotest.sim.apps.expr import ExprError, Value, evaluate, names, parse

MINIMAL: dict[str, Any] = {
    "name": "mini",
    "title": "Mini",
    "device_class": "phone",
    "state": {"user": "", "count": 0, "on": False},
    "start": "home",
    "screens": [
        {
            "id": "home",
            "title": "Home",
            "widgets": [
                {"id": "name", "kind": "input", "bind": "user"},
                {"id": "go", "kind": "button", "text": "Go", "action": {"lines": 2, "goto": "second"}},
            ],
        },
        {"id": "second", "title": "Second", "widgets": [{"id": "t", "kind": "text", "text": "Hi {user}"}]},
    ],
    "crashes": [{"id": "c1", "screen": "home", "widget": "go", "when": "count > 3"}],
}


def _write(tmp_path: Path, doc: dict[str, Any]) -> Path:
    path = tmp_path / "app.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def test_minimal_user_spec_loads_with_units(tmp_path: Path) -> None:
    spec = load_app(_write(tmp_path, MINIMAL))
    assert spec.name == "mini" and [s.id for s in spec.screens] == ["home", "second"]
    assert "home.go:L2" in spec.line_ids and "home.onEnter:L1" in spec.line_ids
    assert spec.branch_ids == frozenset()


def _broken(path: tuple[Any, ...], value: Any) -> dict[str, Any]:
    doc = copy.deepcopy(MINIMAL)
    node: Any = doc
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return doc


@pytest.mark.parametrize(
    ("path", "value", "field", "expected"),
    [
        (
            ("screens", 0, "widgets", 1, "action", "goto"),
            "nowhere",
            "screens[0].widgets[1].action.goto",
            "screen id",
        ),
        (("screens", 0, "widgets", 1, "kind"), "knob", "screens[0].widgets[1].kind", "one of"),
        (("screens", 0, "widgets", 0, "bind"), "missing_var", "screens[0].widgets[0].bind", "declared state"),
        (
            ("screens", 0, "widgets", 1, "action", "guard"),
            "count >",
            "screens[0].widgets[1].action.guard",
            "valid",
        ),
        (("screens", 0, "widgets", 1, "action", "guard"), "__import__", "action.guard", "state variables"),
        (("screens", 0, "widgets", 1, "box"), [0, 0, 9000, 10], "screens[0].widgets[1].box", "x1 <= 720"),
        (("screens", 1, "widgets", 0, "text"), "Hi {nobody}", "screens[1].widgets[0].text", "placeholders"),
        (("crashes", 0, "widget"), "ghost", "crashes[0].widget", "widget of screen"),
        (("start",), "second_screen", "start", "screen id"),
        (("screens", 0, "widgets", 0, "sample"), "Ünïcode!", "screens[0].widgets[0].sample", "a-z, 0-9"),
        (("device_class",), "watch", "device_class", "one of"),
        (("state", "count"), [1, 2], "state.count", "int, a string or a boolean"),
    ],
)
def test_malformed_spec_names_file_field_and_expectation(
    tmp_path: Path, path: tuple[Any, ...], value: Any, field: str, expected: str
) -> None:
    with pytest.raises(AppSpecError) as err:
        load_app(_write(tmp_path, _broken(path, value)))
    message = str(err.value)
    assert "app.yaml" in message and field in message and expected in message


def test_unknown_top_level_key_and_bad_yaml(tmp_path: Path) -> None:
    with pytest.raises(AppSpecError, match="screns"):
        load_app(_write(tmp_path, {**MINIMAL, "screns": []}))
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed")
    with pytest.raises(AppSpecError, match="not valid YAML"):
        load_app(bad)


def test_expression_language_evaluates_guards() -> None:
    env: dict[str, Value] = {"form.user": "ann", "form.pass": "", "n": 3, "on": True}
    assert evaluate(parse('form.user != "" and form.pass != ""'), env) is False
    assert evaluate(parse("not on or n >= 3"), env) is True
    assert evaluate(parse("n + 2 - 1"), env) == 4
    assert evaluate(parse("len(form.user) == 3 and (n < 4)"), env) is True
    assert evaluate(parse("-n + 5"), env) == 2
    assert evaluate(parse("'a' + form.user"), env) == "aann"
    assert evaluate(parse('n == "3"'), env) is False  # no implicit conversions
    assert names(parse("a.b and len(c) > d")) == {"a.b", "c", "d"}


@pytest.mark.parametrize("text", ["", "1 +", "(a", "a ==", "a; b", "os.system('x')", "a * 2", "true true"])
def test_expression_language_rejects_anything_else(text: str) -> None:
    with pytest.raises(ExprError):
        parse(text)


def test_expression_type_errors_are_reported() -> None:
    with pytest.raises(ExprError, match="integers"):
        evaluate(parse('n + "x"'), {"n": 1})
    with pytest.raises(ExprError, match="booleans"):
        evaluate(parse("n and true"), {"n": 1})

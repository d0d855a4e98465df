from __future__ import annotations

import pytest

from robotest.geometry import ScreenBox
from robotest.perception.state import (
    DialogKind,
    FreezeDetector,
    ScreenRegistry,
    find_system_dialog,
    fingerprint,
    is_launcher,
)
from robotest.perception.types import Comparison, Widget, WidgetKind


def w(text: str, x0: float, y0: float, x1: float, y1: float, kind: WidgetKind = WidgetKind.TEXT) -> Widget:
    return Widget(f"{text}{x0}{y0}", kind, ScreenBox(x0, y0, x1, y1), text, 0.95)


SETTINGS = [
    w("Settings", 0.05, 0.05, 0.4, 0.1),
    w("Network", 0.05, 0.2, 0.4, 0.25),
    w("Display", 0.05, 0.3, 0.4, 0.35),
]


def test_fingerprint_is_robust_to_jitter_and_digits() -> None:
    jittered = [
        Widget(
            x.widget_id,
            x.kind,
            ScreenBox(x.box.x0 + 0.004, x.box.y0, x.box.x1 + 0.004, x.box.y1),
            x.text,
            0.9,
        )
        for x in SETTINGS
    ]
    clock_a = fingerprint([*SETTINGS, w("12:30", 0.0, 0.0, 0.1, 0.02)])
    clock_b = fingerprint([*jittered, w("12:31", 0.0, 0.0, 0.1, 0.02)])
    assert clock_a.similarity(clock_b) > 0.9


def test_registry_counts_distinct_screens() -> None:
    registry = ScreenRegistry()
    other = [
        w("Battery", 0.05, 0.05, 0.4, 0.1),
        w("Usage", 0.05, 0.6, 0.4, 0.65),
        w("Saver", 0.5, 0.8, 0.9, 0.9),
    ]
    ids = [registry.observe(fingerprint(s)) for s in (SETTINGS, other, SETTINGS, other)]
    assert ids == [0, 1, 0, 1] and registry.count == 2


@pytest.mark.parametrize(
    ("title", "kind"),
    [
        ("Maps has stopped", DialogKind.CRASH),
        ("ShopNow has stopp", DialogKind.CRASH),  # OCR cut a small title short
        ("ShopNow has st0pped", DialogKind.CRASH),  # and read an o as a zero
        ("Notes keeps stopping", DialogKind.CRASH),
        ("Unfortunately, Maps has stopped", DialogKind.CRASH),
        ("Maps isn't responding", DialogKind.ANR),
        ("Maps isnt responding", DialogKind.ANR),
    ],
)
def test_a_system_dialog_is_found_by_its_title(title: str, kind: DialogKind) -> None:
    dialog = [
        *SETTINGS,
        w(title, 0.1, 0.4, 0.9, 0.45),
        w("Close app", 0.1, 0.5, 0.5, 0.55, WidgetKind.BUTTON),
    ]
    found = find_system_dialog(dialog)
    assert found is not None and found.kind is kind and found.title is dialog[3]


def test_a_crash_title_wins_over_a_not_responding_one_and_ordinary_screens_are_no_dialog() -> None:
    anr = w("Maps isn't responding", 0.1, 0.3, 0.9, 0.35)
    crash = w("Notes has stopped", 0.1, 0.4, 0.9, 0.45)
    found = find_system_dialog([anr, crash])
    assert found is not None and (found.kind, found.title) == (DialogKind.CRASH, crash)
    assert find_system_dialog(SETTINGS) is None
    stopwatch = [w("Stop watch", 0.1, 0.4, 0.9, 0.45), w("Stopped", 0.1, 0.5, 0.9, 0.55)]
    assert find_system_dialog(stopwatch) is None


def test_launcher_is_a_grid_of_labelled_icons() -> None:
    grid = []
    for r in range(3):
        for c in range(4):
            x, y = 0.05 + c * 0.24, 0.2 + r * 0.18
            grid.append(w("", x, y, x + 0.14, y + 0.07, WidgetKind.IMAGE))
            grid.append(w(f"App{r}{c}", x - 0.01, y + 0.075, x + 0.15, y + 0.1))
    assert is_launcher(grid)
    assert not is_launcher(SETTINGS)


def test_freeze_needs_several_ineffective_operations_over_time() -> None:
    detector = FreezeDetector(patience=3, min_duration_ns=3_000_000_000)
    same = Comparison(False, 1.0, ())
    assert not detector.observe(same, True, 0)
    assert not detector.observe(same, True, 1_000_000_000)
    assert not detector.observe(same, False, 2_000_000_000)  # a tap on plain text proves nothing
    assert detector.observe(same, True, 3_000_000_000)
    assert not detector.observe(Comparison(True, 0.4, (ScreenBox(0, 0, 1, 1),)), True, 4_000_000_000)

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from robotest.errors import PerceptionError
from robotest.geometry import ScreenBox
from robotest.perception.ocr import OcrConfig, TextLine, TextReader
from robotest.perception.types import WidgetKind
from robotest.perception.widgets import (
    WidgetConfig,
    WidgetExtractor,
    apply_nesting_rule,
    attach_captions,
    containment,
    detect_non_text,
    is_icon_glyph,
    split_key_rows,
)
from tests.perception.conftest import ScriptedBackend
from tests.perception.synth import Gui, render_gui


def truth_boxes(gui: Gui) -> list[tuple[str, str, ScreenBox]]:
    h, w = gui.image.shape[:2]
    return [
        (b.kind, b.text, ScreenBox(b.box[0] / w, b.box[1] / h, b.box[2] / w, b.box[3] / h)) for b in gui.boxes
    ]


def test_nesting_rule_replaces_an_outline_by_its_fill() -> None:
    boxes = np.array([[0, 0, 100, 50], [2, 2, 98, 48], [10, 10, 20, 20], [200, 0, 300, 50]], np.int64)
    kept = apply_nesting_rule(boxes, 0.85)
    rows = {tuple(int(v) for v in b) for b in kept}
    assert (0, 0, 100, 50) not in rows  # nested box covers > 85 % of it
    assert {(2, 2, 98, 48), (10, 10, 20, 20), (200, 0, 300, 50)} <= rows


def test_containment_is_vectorised_and_strict() -> None:
    boxes = np.array([[0, 0, 10, 10], [1, 1, 9, 9], [20, 20, 30, 30]], np.int64)
    c = containment(boxes, tolerance=0)
    assert c[0, 1] and not c[1, 0] and not c[0, 2] and not c.diagonal().any()


def test_nesting_rule_scales_to_thousands_of_candidates() -> None:
    rng = np.random.default_rng(0)
    xy = rng.integers(0, 900, size=(3000, 2))
    boxes = np.hstack([xy, xy + rng.integers(4, 60, size=(3000, 2))]).astype(np.int64)
    assert len(apply_nesting_rule(boxes, 0.85)) <= 3000


def test_non_text_candidates_cover_the_rendered_widgets(light_gui: Gui) -> None:
    boxes = detect_non_text(light_gui.image)
    h, w = light_gui.image.shape[:2]
    found = [ScreenBox(b[0] / w, b[1] / h, b[2] / w, b[3] / h) for b in boxes]
    for kind, _, box in truth_boxes(light_gui):
        if kind in ("button", "input", "slider", "image"):  # switch rows join their label later
            assert max(f.iou(box) for f in found) >= 0.5, (kind, box)


@pytest.mark.parametrize("theme", ["light", "dark"])
def test_extractor_finds_and_types_the_widgets(theme: str, scripted: Callable[..., ScriptedBackend]) -> None:
    gui = render_gui(theme=theme, seed=9, items=("Network", "Display", "Sound", "Storage"))
    extractor = WidgetExtractor(TextReader(OcrConfig(), scripted(gui)))
    widgets = extractor.extract(gui.image).widgets
    truth = truth_boxes(gui)
    recall = sum(any(w.box.iou(t) >= 0.5 for w in widgets) for _, _, t in truth) / len(truth)
    precision = sum(any(w.box.iou(t) >= 0.5 for _, _, t in truth) for w in widgets) / len(widgets)
    assert recall >= 0.9 and precision >= 0.9, (recall, precision)
    by_text = {w.text: w for w in widgets if w.text}
    assert by_text["Done"].kind is WidgetKind.BUTTON
    assert by_text["Search"].kind is WidgetKind.INPUT
    assert sum(w.kind is WidgetKind.SWITCH for w in widgets) >= 2
    assert any(w.kind is WidgetKind.SLIDER for w in widgets)
    thumbnail = next(b for b in truth_boxes(gui) if b[0] == "image" and b[2].area > 0.01)[2]
    assert max(widgets, key=lambda w: w.box.iou(thumbnail)).kind is WidgetKind.IMAGE


def test_ids_are_stable_and_only_changes_are_reread(scripted: Callable[..., ScriptedBackend]) -> None:
    gui = render_gui(seed=3, items=("Alpha", "Beta", "Gamma", "Delta", "Omega"))
    backend = scripted(gui)
    extractor = WidgetExtractor(TextReader(OcrConfig(), backend))
    first = extractor.extract(gui.image)
    noisy = np.clip(
        gui.image.astype(np.int16) + np.random.default_rng(1).integers(-3, 4, gui.image.shape), 0, 255
    )
    second = extractor.extract(noisy.astype(np.uint8))
    assert second.reread_fraction == 0.0 and backend.calls == 1
    assert [w.widget_id for w in first.widgets] == [w.widget_id for w in second.widgets]
    changed = render_gui(seed=3, items=("Alpha", "Beta", "Kappa", "Delta", "Omega"))
    backend.gui = changed
    third = extractor.extract(changed.image)
    assert 0.0 < third.reread_fraction < 0.3
    assert backend.calls == 2 and backend.regions[-1][1] < gui.image.shape[0] // 3
    ids_before = {w.text: w.widget_id for w in first.widgets if w.text}
    ids_after = {w.text: w.widget_id for w in third.widgets if w.text}
    assert ids_after["Alpha"] == ids_before["Alpha"] and ids_after["Omega"] == ids_before["Omega"]


@pytest.mark.parametrize("remembered", [8, 1])
def test_a_screen_visited_before_is_not_read_again(
    remembered: int, scripted: Callable[..., ScriptedBackend]
) -> None:
    home = render_gui(seed=3, items=("Alpha", "Beta", "Gamma", "Delta", "Omega"))
    other = render_gui(theme="dark", seed=5, items=("Network", "Display"))
    backend = scripted(home)
    extractor = WidgetExtractor(TextReader(OcrConfig(), backend), WidgetConfig(remembered_frames=remembered))
    first = extractor.extract(home.image)
    backend.gui = other
    assert extractor.extract(other.image).reread_fraction == 1.0 and backend.calls == 2
    backend.gui = home
    again = extractor.extract(home.image)
    if remembered == 1:  # only the previous frame is remembered: the whole screen is read again
        assert again.reread_fraction == 1.0 and backend.calls == 3
    else:
        assert again.reread_fraction == 0.0 and backend.calls == 2
        assert [w.widget_id for w in again.widgets] == [w.widget_id for w in first.widgets]
    assert [w.text for w in again.widgets] == [w.text for w in first.widgets]


def test_a_keyboard_row_read_as_one_text_is_split_into_its_keys() -> None:
    letters = TextLine("qwertyuiop", (10, 900, 530, 950), 0.9, ())
    digits = TextLine("1 2 3 4 5 6 7 8 9 0", (10, 840, 530, 890), 0.9, ())
    pair = TextLine("n m", (360, 960, 450, 990), 0.9, ())  # two keys read as one text
    words = TextLine("Coffee beans", (20, 700, 200, 730), 0.9, ())  # letters a word apart
    ok = TextLine("OK", (200, 700, 270, 730), 0.9, ())  # a button's word, however wide its letters
    title = TextLine("qwertyuiop", (10, 100, 530, 150), 0.9, ())  # the upper half holds no keyboard
    out = split_key_rows([letters, digits, pair, words, ok, title], (540, 1170))
    texts = [*"qwertyuiop", *"1234567890", "n", "m", "Coffee beans", "OK", "qwertyuiop"]
    assert [t.text for t in out] == texts
    assert out[0].box == (10, 900, 62, 950) and out[9].box == (478, 900, 530, 950)


def test_an_icon_and_its_caption_below_are_one_widget() -> None:
    # a phone screen 540 x 1170 px; boxes in screen fractions
    aspect = 540 / 1170
    tab_icon = (WidgetKind.BUTTON, ScreenBox(0.15, 0.880, 0.18, 0.894), "", 1.0)  # 16 x 16 px
    tab_caption = (WidgetKind.TEXT, ScreenBox(0.10, 0.898, 0.23, 0.912), "Library", 0.9)
    unread_icon = (WidgetKind.BUTTON, ScreenBox(0.45, 0.880, 0.48, 0.894), "", 1.0)
    unread_caption = (WidgetKind.SWITCH, ScreenBox(0.40, 0.898, 0.53, 0.912), "", 1.0)  # a wide, short blob
    row_icon = (WidgetKind.BUTTON, ScreenBox(0.05, 0.300, 0.08, 0.314), "", 1.0)
    beside = (WidgetKind.TEXT, ScreenBox(0.10, 0.300, 0.40, 0.314), "Wi-Fi", 0.9)  # beside, not below
    far_below = (WidgetKind.TEXT, ScreenBox(0.03, 0.340, 0.20, 0.354), "Network", 0.9)  # a row further down
    off_centre = (WidgetKind.BUTTON, ScreenBox(0.70, 0.500, 0.73, 0.514), "", 1.0)
    shifted = (WidgetKind.TEXT, ScreenBox(0.76, 0.518, 0.90, 0.532), "Share", 0.9)
    found = [tab_icon, tab_caption, unread_icon, unread_caption]
    found += [row_icon, beside, far_below, off_centre, shifted]
    out = attach_captions(found, aspect)
    merged = [f for f in out if f[0] is WidgetKind.BUTTON and f[1].y1 > 0.9]
    assert [(f[2], f[1]) for f in merged] == [
        ("Library", ScreenBox(0.10, 0.880, 0.23, 0.912)),
        ("", ScreenBox(0.40, 0.880, 0.53, 0.912)),
    ]
    assert len(out) == len(found) - 2
    for kept in (row_icon, beside, far_below, off_centre, shifted):
        assert kept in out


def test_icon_glyphs_are_not_text() -> None:
    assert is_icon_glyph("口") and is_icon_glyph(" □ ") and not is_icon_glyph("OK") and not is_icon_glyph("A")


def test_config_is_validated() -> None:
    with pytest.raises(PerceptionError, match="nest_threshold"):
        WidgetConfig(nest_threshold=0.0)
    with pytest.raises(PerceptionError, match="remembered_frames"):
        WidgetConfig(remembered_frames=0)

from __future__ import annotations

from collections.abc import Callable

import cv2
import numpy as np
import pytest
from numpy.typing import NDArray

from robotest.errors import PerceptionError
from robotest.geometry import ScreenBox
from robotest.perception.ocr import OcrConfig, TextLine, TextReader
from robotest.perception.types import WidgetKind
from robotest.perception.widgets import (
    WidgetConfig,
    WidgetExtractor,
    _cut_across,
    _is_cutout,
    _long_slant,
    _Raw,
    apply_nesting_rule,
    arm_cover,
    attach_captions,
    attach_labels,
    containment,
    detect_non_text,
    group_list_rows,
    guess_kind,
    ink_box,
    is_icon_glyph,
    join_unread_text,
    list_row_extent,
    merge_text_and_boxes,
    outlined_boxes,
    slider_track,
    split_key_rows,
    split_tab_bar,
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


def _blurred_card(page: int, fill: int) -> tuple[NDArray[np.uint8], ScreenBox]:
    """A 960 x 580 page with a card 91 % wide holding an icon, defocused as a far webcam shows it:
    the card's outline ramps over some 10 px."""
    screen = np.full((580, 960, 3), page, np.uint8)
    cv2.rectangle(screen, (43, 64), (916, 183), (fill, fill, fill), -1)
    cv2.circle(screen, (480, 124), 16, (230, 140, 120), -1)
    blurred = np.asarray(cv2.GaussianBlur(screen, (0, 0), 4.0), np.uint8)
    return blurred, ScreenBox(43 / 960, 64 / 580, 917 / 960, 184 / 580)


def test_a_defocused_card_is_found_on_a_dark_page_but_a_pale_one_on_a_light_page_is_not() -> None:
    dark, card = _blurred_card(page=30, fill=62)
    h, w = dark.shape[:2]
    found = [ScreenBox(b[0] / w, b[1] / h, b[2] / w, b[3] / h) for b in detect_non_text(dark)]
    assert max(f.iou(card) for f in found) >= 0.9
    # on a light page a card 10 % darker hardly shows: its icon is what a user sees
    light, card = _blurred_card(page=235, fill=212)
    found = [ScreenBox(b[0] / w, b[1] / h, b[2] / w, b[3] / h) for b in detect_non_text(light)]
    assert found and max(f.iou(card) for f in found) < 0.5
    assert max(f.iou(ScreenBox(464 / 960, 108 / 580, 497 / 960, 141 / 580)) for f in found) >= 0.5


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


def test_an_icon_read_as_a_letter_still_takes_its_caption() -> None:
    aspect = 540 / 1170
    cart = (WidgetKind.TEXT, ScreenBox(0.35, 0.880, 0.40, 0.903), "b", 0.9)  # a cart icon read as "b"
    caption = (WidgetKind.BUTTON, ScreenBox(0.33, 0.911, 0.42, 0.929), "", 1.0)  # "Cart", unread
    word = (WidgetKind.TEXT, ScreenBox(0.60, 0.880, 0.75, 0.903), "Orders", 0.9)  # a word is no icon
    under_word = (WidgetKind.BUTTON, ScreenBox(0.62, 0.911, 0.72, 0.929), "", 1.0)
    out = attach_captions([cart, caption, word, under_word], aspect)
    assert (WidgetKind.BUTTON, ScreenBox(0.33, 0.880, 0.42, 0.929), "", 0.9) in out
    assert word in out and under_word in out and len(out) == 3


def test_a_thin_icon_off_its_caption_s_centre_still_takes_it() -> None:
    # 442 x 960 px: a note glyph 11 x 17 px, its box 8 px right of its caption's centre
    w, h = 442, 960
    note = (WidgetKind.BUTTON, ScreenBox(216 / w, 845 / h, 227 / w, 862 / h), "", 1.0)
    caption = (WidgetKind.TEXT, ScreenBox(187 / w, 876 / h, 240 / w, 893 / h), "Playlists", 0.9)
    out = attach_captions([note, caption], w / h)
    assert [(f[0], f[2]) for f in out] == [(WidgetKind.BUTTON, "Playlists")]


def test_a_small_icon_takes_a_caption_many_times_its_width() -> None:
    # 960 x 566 px (an HMI's tab bar): an icon 18 px wide over "Overview", 95 px
    w, h = 960, 566
    icon = (WidgetKind.BUTTON, ScreenBox(114 / w, 505 / h, 132 / w, 525 / h), "", 1.0)
    caption = (WidgetKind.TEXT, ScreenBox(74 / w, 538 / h, 169 / w, 554 / h), "Overview", 0.99)
    assert [(f[0], f[2]) for f in attach_captions([icon, caption], w / h)] == [
        (WidgetKind.BUTTON, "Overview")
    ]


def test_a_launcher_glyph_takes_its_caption_below_the_tile_the_edges_missed() -> None:
    # 444 x 960 px (a launcher): the app's glyph, 32 x 36 px, on a faint tile no edge outlines;
    # its caption 68 px (1.9 glyph heights) below, alone on its row
    w, h = 444, 960
    glyph = (WidgetKind.BUTTON, ScreenBox(206 / w, 445 / h, 238 / w, 481 / h), "", 1.0)
    caption = (WidgetKind.TEXT, ScreenBox(170 / w, 549 / h, 275 / w, 569 / h), "Tiny Town", 0.95)
    assert attach_captions([glyph, caption], w / h) == [
        (WidgetKind.BUTTON, ScreenBox(170 / w, 445 / h, 275 / w, 569 / h), "Tiny Town", 0.95)
    ]
    # with a text between them (not centred under the glyph: no caption of it), they are two
    between = (WidgetKind.TEXT, ScreenBox(100 / w, 500 / h, 260 / w, 520 / h), "Welcome", 0.95)
    assert attach_captions([glyph, between, caption], w / h) == [glyph, between, caption]
    # a caption that far must be read: an unread blob there is the next row's text
    unread = (WidgetKind.SLIDER, ScreenBox(170 / w, 549 / h, 275 / w, 565 / h), "", 1.0)
    assert attach_captions([glyph, unread], w / h) == [glyph, unread]


def test_a_tab_bar_s_glyphs_take_their_unread_captions_far_below() -> None:
    # 960 x 576 px (a dark HMI, bench seed 1 #51): each tab's thin glyph, 14 x 14 px, its caption too
    # small to read boxed as a line 1.5 glyph heights below; the tab's tile is too faint to see
    w, h = 960, 576
    glyphs = [
        (WidgetKind.BUTTON, ScreenBox(x / w, 516 / h, (x + 14) / w, 530 / h), "", 1.0) for x in (150, 600)
    ]
    captions = [
        (WidgetKind.TEXT, ScreenBox(x / w, 551 / h, (x + 68) / w, 565 / h), "", 1.0) for x in (123, 573)
    ]
    assert attach_captions([*glyphs, *captions], w / h) == [
        (WidgetKind.BUTTON, ScreenBox(x / w, 516 / h, (x + 68) / w, 565 / h), "", 1.0) for x in (123, 573)
    ]
    # a glyph alone on its row takes no unread line that far below (it is the next row's text)
    assert attach_captions([glyphs[0], captions[0]], w / h) == [glyphs[0], captions[0]]


def test_a_keyboard_s_key_takes_no_key_of_the_next_row_as_its_caption() -> None:
    # 960 x 632 px (an HMI's keyboard): unread letter keys on a row, "DEL" read on the row below,
    # two key heights under the "n" key; the row's other keys have nothing under them
    w, h = 960, 632
    keys = [
        (WidgetKind.BUTTON, ScreenBox(x / w, 538 / h, (x + 16) / w, 554 / h), "", 1.0)
        for x in (203, 410, 515, 618, 722)
    ]
    delete = (WidgetKind.TEXT, ScreenBox(711 / w, 590 / h, 750 / w, 607 / h), "DEL", 0.9)
    assert attach_captions([*keys, delete], w / h) == [*keys, delete]
    # a lone key there would take it, as a launcher's glyph does
    assert len(attach_captions([keys[-1], delete], w / h)) == 1


def test_the_next_icon_of_a_list_s_column_is_no_caption() -> None:
    # 960 x 570 px (an HMI's list): a gear 24 x 26 px, a star 18 x 18 px below it; an unread
    # caption is a line, wider than tall
    w, h = 960, 570
    gear = (WidgetKind.BUTTON, ScreenBox(20 / w, 257 / h, 44 / w, 283 / h), "", 1.0)
    star = (WidgetKind.BUTTON, ScreenBox(23 / w, 304 / h, 41 / w, 322 / h), "", 1.0)
    assert attach_captions([gear, star], w / h) == [gear, star]


def test_an_image_takes_no_caption() -> None:
    # 960 x 619 px (an HMI, bench seed 0 #75): an image 412 x 289 px, a switch's label "Run" below its
    # corner; an icon's tile takes it, an image does not
    w, h = 960, 619
    image = (WidgetKind.IMAGE, ScreenBox(546 / w, 100 / h, 960 / w, 389 / h), "", 1.0)
    label = (WidgetKind.TEXT, ScreenBox(876 / w, 437 / h, 930 / w, 480 / h), "Run", 0.99)
    assert attach_captions([image, label], w / h) == [image, label]


def test_a_row_s_two_lines_boxed_as_one_take_no_caption() -> None:
    # 449 x 960 px: "Apples" over "$2 per kg", unread, one blob 77 x 48 px; the next row's title below
    w, h = 449, 960
    block = (WidgetKind.BUTTON, ScreenBox(65 / w, 314 / h, 142 / w, 362 / h), "", 1.0)
    title = (WidgetKind.TEXT, ScreenBox(66 / w, 398 / h, 131 / w, 415 / h), "Bread", 0.85)
    assert attach_captions([block, title], w / h) == [block, title]


def test_rows_of_a_list_are_one_widget_each() -> None:
    aspect = 540 / 1170
    found = []
    for k, title in enumerate(("Apples", "Bread", "Coffee beans")):
        y = 0.30 + 0.08 * k
        found.append((WidgetKind.BUTTON, ScreenBox(0.04, y, 0.10, y + 0.028), "", 1.0))  # the icon
        found.append((WidgetKind.TEXT, ScreenBox(0.15, y, 0.45, y + 0.016), title, 0.95))
        subtitle = ScreenBox(0.15, y + 0.019, 0.30, y + 0.027)  # boxed, not read
        found.append((WidgetKind.SLIDER, subtitle, "", 1.0))
    switch = (WidgetKind.SWITCH, ScreenBox(0.85, 0.38, 0.95, 0.40), "", 1.0)  # far right: not the row's
    out = group_list_rows([*found, switch], aspect)
    rows = [f for f in out if f[0] is WidgetKind.LIST]
    assert [f[2] for f in rows] == ["Apples", "Bread", "Coffee beans"]
    b = rows[1][1]
    assert (b.x0, b.y0, b.x1, b.y1) == pytest.approx((0.04, 0.38, 0.45, 0.408))
    assert out == [*rows, switch]


def test_short_subtitles_boxed_alike_are_their_rows_texts() -> None:
    # 438 x 960 px: each row's price ("$39") is a squat blob, and the prices stack like icons
    w, h = 438, 960
    found = []
    for k, title in enumerate(("Desk lamp", "Notebook", "Water bottle")):
        y = 629 + 80 * k
        found.append((WidgetKind.BUTTON, ScreenBox(14 / w, y / h, 51 / w, (y + 36) / h), "", 1.0))
        found.append((WidgetKind.TEXT, ScreenBox(65 / w, y / h, 172 / w, (y + 20) / h), title, 0.99))
        found.append((WidgetKind.SWITCH, ScreenBox(65 / w, (y + 27) / h, 97 / w, (y + 46) / h), "", 1.0))
    out = group_list_rows(found, w / h)
    assert [f[2] for f in out] == ["Desk lamp", "Notebook", "Water bottle"]
    assert all(f[0] is WidgetKind.LIST and f[1].y1 * h == pytest.approx(f[1].y0 * h + 46) for f in out)


def test_the_letters_of_an_unread_subtitle_are_their_row_s() -> None:
    # 449 x 960 px (a dark list, bench seed 0 #63): "$2 per kg", unread, boxed letter by letter
    w, h = 449, 960
    found = []
    for k, title in enumerate(("Apples", "Bread")):
        y = 319 + 79 * k
        found.append((WidgetKind.BUTTON, ScreenBox(21 / w, y / h, 52 / w, (y + 32) / h), "", 1.0))
        found.append((WidgetKind.TEXT, ScreenBox(66 / w, y / h, 140 / w, (y + 18) / h), title, 0.95))
        for x in (68, 93, 133):
            found.append(
                (WidgetKind.BUTTON, ScreenBox(x / w, (y + 24) / h, (x + 10) / w, (y + 37) / h), "", 1.0)
            )
    out = group_list_rows(found, w / h)
    assert [(f[0], f[2]) for f in out] == [(WidgetKind.LIST, "Apples"), (WidgetKind.LIST, "Bread")]
    assert out[0][1].y1 * h == pytest.approx(319 + 37)


def _found(
    kind: WidgetKind, box_px: tuple[int, int, int, int], size: tuple[int, int], text: str = ""
) -> tuple[WidgetKind, ScreenBox, str, float]:
    """A found widget as group_list_rows takes it, from its box in px of a ``size`` screen."""
    (x0, y0, x1, y1), (w, h) = box_px, size
    return (kind, ScreenBox(x0 / w, y0 / h, x1 / w, y1 / h), text, 0.95 if text else 1.0)


def test_a_list_s_icons_of_two_sizes_are_one_column_and_reach_its_titles() -> None:
    # 960 x 576 px (an HMI's settings list, bench seed 1 #126): a round icon 25 x 23 px, two glyphs
    # 12 px wide and half as tall, unread titles boxed by the edge detector 26 px right of the glyphs:
    # further than twice a glyph's size, within twice the round icon's
    w, h = 960, 576
    rows = [
        (
            _found(WidgetKind.BUTTON, (21, 261, 46, 284), (w, h)),
            _found(WidgetKind.BUTTON, (66, 263, 114, 274), (w, h)),
        ),
        (
            _found(WidgetKind.BUTTON, (28, 356, 40, 368), (w, h)),
            _found(WidgetKind.SWITCH, (66, 351, 104, 375), (w, h)),
        ),
        (
            _found(WidgetKind.BUTTON, (28, 400, 40, 415), (w, h)),
            _found(WidgetKind.BUTTON, (66, 396, 111, 409), (w, h)),
        ),
    ]
    out = group_list_rows([part for row in rows for part in row], w / h)
    assert [f[0] for f in out] == [WidgetKind.LIST] * 3
    for (icon, title), (_, union, _, _) in zip(rows, out, strict=True):
        assert (union.x0, union.y0, union.x1, union.y1) == pytest.approx(
            (icon[1].x0, min(icon[1].y0, title[1].y0), title[1].x1, max(icon[1].y1, title[1].y1))
        )


def test_a_list_s_last_row_cut_by_the_tab_bar_is_a_row_too() -> None:
    # 442 x 960 px (a music app's library, bench seed 0 #84): note icons 23 x 31 px beside their
    # titles; the tab bar covers the last row but for its icon's top 12 px and its title
    w, h = 442, 960
    rows = [
        (
            _found(WidgetKind.BUTTON, (20, y, 43, y + 31), (w, h)),
            _found(WidgetKind.TEXT, (62, y + 2, 150, y + 20), (w, h), title),
        )
        for y, title in ((378, "Slow River"), (451, "Paper Planes"), (526, "Static Heart"))
    ]
    cut_icon = _found(WidgetKind.BUTTON, (27, 820, 44, 832), (w, h))  # the icon's top 12 px
    rows.append((cut_icon, _found(WidgetKind.TEXT, (62, 819, 154, 834), (w, h), "Lost Tide")))
    out = group_list_rows([p for row in rows for p in row], w / h)
    assert [(f[0], f[2]) for f in out] == [(WidgetKind.LIST, title[2]) for _, title in rows]
    last = out[-1][1]
    assert (last.x0 * w, last.y0 * h, last.x1 * w, last.y1 * h) == pytest.approx((27, 819, 154, 834))
    # a card's piece beside a list's column, as wide as two of its icons, is no icon of it cut short
    card = _found(WidgetKind.BUTTON, (16, 100, 91, 204), (w, h))
    assert not _cut_across(card[1], rows[0][0][1])


def draw_dark_list_row(subtitle_level: int, icon: int = 20, next_row_at: int = 400) -> np.ndarray:
    """960 x 600 px of a dark list whose background glows from 40 to 70 grey levels across the width:
    a row's icon (``icon`` px high from 330 px) and bright title, under the title its subtitle
    ``subtitle_level`` over the background and longer than it, a divider across the screen below,
    the next row's title from ``next_row_at``."""
    grey = np.repeat(np.linspace(40, 70, 960)[None, :], 600, axis=0)
    cv2.circle(grey, (40, 330 + icon // 2), icon // 2, 180, -1)
    grey[333:345, 70:140] = 200
    grey[350:356, 70:200] += subtitle_level
    grey[358:360] += 24
    grey[next_row_at : next_row_at + 12, 70:150] = 200
    noisy = grey + np.random.default_rng(0).normal(0, 2.0, grey.shape)
    return np.asarray(cv2.GaussianBlur(np.clip(noisy, 0, 255), (0, 0), 1.0), np.uint8)


def test_a_list_row_s_box_takes_its_dim_subtitle_but_not_a_divider_or_the_next_row() -> None:
    # a row boxed over its icon and title (30-140 px): a dark theme's dim subtitle under it is taken,
    # one as faint as the camera's grain is not
    row = ScreenBox(30 / 960, 330 / 600, 140 / 960, 350 / 600)
    for level, right, bottom in ((17, 200, 357), (5, 140, 350)):
        grown = list_row_extent(draw_dark_list_row(level), row)
        assert (grown.x0, grown.y0) == (row.x0, row.y0)
        assert abs(grown.x1 * 960 - right) <= 3 and abs(grown.y1 * 600 - bottom) <= 2
    # a row 40 px high with no subtitle: the next row's title 14 px under it is another row's
    row = ScreenBox(30 / 960, 330 / 600, 140 / 960, 370 / 600)
    grown = list_row_extent(draw_dark_list_row(0, icon=40, next_row_at=384), row)
    assert abs(grown.x1 * 960 - 140) <= 3 and abs(grown.y1 * 600 - 370) <= 2


def test_the_tabs_under_a_list_are_no_row_of_it() -> None:
    aspect = 540 / 1170
    found = []
    for k, title in enumerate(("Apples", "Bread")):
        y = 0.30 + 0.08 * k
        found.append((WidgetKind.BUTTON, ScreenBox(0.04, y, 0.10, y + 0.028), "", 1.0))
        found.append((WidgetKind.TEXT, ScreenBox(0.15, y, 0.45, y + 0.016), title, 0.95))
    # the tab bar: the first tab (caption unread) in the icons' column, the next one beside it
    home = (WidgetKind.BUTTON, ScreenBox(0.04, 0.88, 0.10, 0.915), "", 1.0)
    cart = (WidgetKind.BUTTON, ScreenBox(0.20, 0.88, 0.26, 0.915), "Cart", 0.9)  # within a row's reach
    out = group_list_rows([*found, home, cart], aspect)
    assert [f[2] for f in out if f[0] is WidgetKind.LIST] == ["Apples", "Bread"]
    assert home in out and cart in out


def _tab_bar(
    page: int, ink: int, caption_gap: int = 7
) -> tuple[NDArray[np.uint8], list[tuple[int, int, int, int]]]:
    """A 440 x 960 screen with 4 tabs at its foot, each an icon over a caption ``caption_gap`` px
    below it: the grey image and each tab's ink box in px."""
    screen = np.full((960, 440), page, np.uint8)
    tabs = []
    top = 878 - caption_gap - 21
    for k in range(4):
        cx = 55 + 110 * k
        cv2.rectangle(screen, (cx - 10, top), (cx + 10, top + 20), ink, -1)  # the icon
        for letter in range(5):  # the caption's letters
            x = cx - 22 + 9 * letter
            cv2.rectangle(screen, (x, 878), (x + 5, 887), ink, -1)
        tabs.append((cx - 22, top, cx + 23, 888))
    return screen, tabs


def _bar_box(x0: float, y0: float, x1: float, y1: float) -> ScreenBox:
    """A box in px of :func:`_tab_bar`'s screen as fractions of it."""
    return ScreenBox(x0 / 440, y0 / 960, x1 / 440, y1 / 960)


def test_a_tab_bar_s_pieces_crossing_its_tabs_are_split_into_the_tabs() -> None:
    for page, ink in ((30, 170), (245, 60)):  # dark and light themes
        screen, tabs = _tab_bar(page, ink)
        found = [
            (WidgetKind.BUTTON, _bar_box(33, 850, 78, 888), "Home", 0.9),  # the first tab, whole
            (WidgetKind.BUTTON, _bar_box(155, 850, 176, 871), "", 1.0),  # the second's icon alone
            # the captions of the second to fourth tabs, unread and joined along the row
            (WidgetKind.SWITCH, _bar_box(143, 878, 408, 888), "", 1.0),
            (WidgetKind.TEXT, _bar_box(40, 400, 200, 420), "Hello", 0.95),  # far above the bar
        ]
        out = split_tab_bar(found, screen)
        got = sorted((f[1] for f in out if f[1].y0 > 0.8), key=lambda b: b.x0)
        assert len(got) == 4, page
        for found_box, (x0, y0, x1, y1) in zip(got, tabs, strict=True):
            assert found_box.iou(_bar_box(x0, y0, x1, y1)) > 0.8, page
        assert [f[2] for f in out if f[1].y0 > 0.8 and f[2]] == ["Home"]
        assert found[3] in out


def test_a_tab_s_icon_well_above_its_caption_is_of_the_tab() -> None:
    # an HMI's tab bar: the icon 18 px over its caption on a screen 574 px tall (bench seed 1 #171),
    # here 30 px on one 960 px tall; two tabs boxed whole, the others' icons and captions apart,
    # the two captions joined
    screen, tabs = _tab_bar(30, 170, caption_gap=30)
    whole = [(WidgetKind.BUTTON, _bar_box(*tab), "", 1.0) for tab in tabs[:2]]
    icons = [
        (WidgetKind.BUTTON, _bar_box(x0 + 12, y0, x0 + 33, y0 + 21), "", 1.0) for x0, y0, _, _ in tabs[2:]
    ]
    captions = [(WidgetKind.TEXT, _bar_box(tabs[2][0], 878, tabs[3][2], 888), "", 1.0)]
    out = split_tab_bar(whole + icons + captions, screen)
    got = sorted((f[1] for f in out), key=lambda b: b.x0)
    assert len(got) == 4
    for found_box, tab in zip(got, tabs, strict=True):
        assert found_box.iou(_bar_box(*tab)) > 0.8


def test_a_tab_bar_already_one_piece_per_tab_or_ink_no_piece_reaches_stays_as_it_is() -> None:
    grey, tabs = _tab_bar(30, 170)
    whole = [(WidgetKind.BUTTON, _bar_box(*tab), "", 1.0) for tab in tabs]
    assert split_tab_bar(whole, grey) == whole
    # the third tab's ink reaches no piece (the arm's end over the bar, say): no tab is made of it
    without_third = [whole[0], whole[1], (WidgetKind.SWITCH, ScreenBox(0.70, 0.914, 0.93, 0.925), "", 1.0)]
    assert split_tab_bar(without_third, grey) == without_third


def test_a_lone_icon_with_its_text_or_a_grid_of_icons_is_no_list() -> None:
    aspect = 540 / 1170
    back = (WidgetKind.BUTTON, ScreenBox(0.03, 0.05, 0.09, 0.078), "", 1.0)
    title = (WidgetKind.TEXT, ScreenBox(0.14, 0.05, 0.40, 0.075), "Settings", 0.95)
    assert group_list_rows([back, title], aspect) == [back, title]  # one icon: no column
    grid = [
        (WidgetKind.BUTTON, ScreenBox(x, y, x + 0.12, y + 0.055), "", 1.0)
        for x in (0.1, 0.4, 0.7)
        for y in (0.2, 0.3)
    ]
    assert group_list_rows(grid, aspect) == grid  # icons stacked, but no text beside them


def test_a_text_box_is_shrunk_to_its_ink() -> None:
    screen = np.full((100, 300, 3), 240, np.uint8)
    screen[40:56, 60:200] = 30  # the ink
    screen[44:52, 70:80] = 240  # a counter inside a letter
    assert ink_box(screen, (50, 30, 210, 66)) == (60, 40, 200, 56)
    faint = np.full((100, 300, 3), 240, np.uint8)
    faint[40:56, 60:200] = 225  # too little stands out to tell ink from noise
    assert ink_box(faint, (50, 30, 210, 66)) == (50, 30, 210, 66)
    status = np.full((100, 300, 3), 240, np.uint8)
    status[0:3] = 150  # the bezel's blur along the screen's top edge, caught in a status text's box
    status[8:20, 250:290] = 30
    assert ink_box(status, (245, 0, 295, 24)) == (250, 8, 290, 20)
    # a status text's box reaching into the app bar below it (bench seed 0 #57): the bar differs
    # from the status bar by 165 levels, the blurred glyphs by 60, under half of it
    bar = np.full((100, 300, 3), 205, np.uint8)
    cv2.putText(bar, "87%", (252, 21), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (100, 100, 100), 1)
    bar = np.asarray(cv2.GaussianBlur(bar, (0, 0), 1.0), np.uint8)
    rows, cols = np.nonzero(np.abs(bar[..., 0].astype(int) - 205) > 30)  # the glyphs' ink
    bar[27:] = 40
    found = np.array(ink_box(bar, (245, 3, 295, 34)))
    glyphs = np.array([cols.min(), rows.min(), cols.max() + 1, rows.max() + 1])
    assert np.abs(found - glyphs).max() <= 1


def test_a_status_text_s_box_is_shrunk_to_its_ink_above_a_blurred_bar_edge() -> None:
    # bench seed 0 #97, #124, #132, #137: the app bar's edge is blurred over rows that are each
    # mostly ink at the glyphs' threshold, and the box kept them (IoU with the truth under 0.5)
    bar = np.full((100, 300, 3), 210, np.uint8)
    cv2.putText(bar, "87%", (252, 21), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (120, 120, 120), 1)
    glyphs_alone = np.asarray(cv2.GaussianBlur(bar, (0, 0), 1.5), np.uint8)
    rows, cols = np.nonzero(np.abs(glyphs_alone[..., 0].astype(int) - 210) > 30)
    bar[28:] = 90
    bar = np.asarray(cv2.GaussianBlur(bar, (0, 0), 1.5), np.uint8)
    found = np.array(ink_box(bar, (245, 0, 295, 34)))
    glyphs = np.array([cols.min(), rows.min(), cols.max() + 1, rows.max() + 1])
    assert np.abs(found - glyphs).max() <= 1


def test_what_the_top_or_bottom_edge_cuts_is_no_widget_but_what_a_side_does_is() -> None:
    screen = np.full((960, 440, 3), 235, np.uint8)
    screen[:22, :22] = 0  # a rounded corner's black
    cv2.rectangle(screen, (300, 900), (439, 959), (60, 60, 60), -1)  # something reaching up from the bottom
    cv2.rectangle(screen, (360, 400), (439, 440), (60, 60, 60), -1)  # a switch flush with the right edge
    cv2.rectangle(screen, (22, 600), (439, 660), (80, 80, 80), -1)  # a button whose end the housing covers
    cv2.rectangle(screen, (40, 200), (140, 260), (80, 80, 80), -1)  # an ordinary button
    bezel = screen.copy()
    cv2.rectangle(bezel, (0, 0), (439, 959), (20, 20, 20), 2)  # its outline in the outermost pixels
    for photo in (screen, bezel):
        boxes = {tuple(int(v) for v in b) for b in detect_non_text(photo)}
        assert any(b[0] <= 23 and b[1] <= 601 and b[2] >= 439 and b[3] >= 660 for b in boxes)
        assert any(abs(b[0] - 40) <= 2 and abs(b[1] - 200) <= 2 for b in boxes)
        assert any(abs(b[0] - 360) <= 2 and abs(b[1] - 400) <= 2 and b[2] >= 439 for b in boxes)
        assert not any(b[2] <= 30 and b[3] <= 30 for b in boxes)
        assert not any(b[0] >= 290 and b[1] >= 890 for b in boxes)


def test_an_image_card_with_its_icon_is_one_widget_and_a_panel_of_widgets_is_none() -> None:
    size = (442, 960)
    card = [18, 107, 423, 232]  # 12 % of the screen
    star = [[196, 142, 247, 191], [200, 149, 242, 189]]  # the icon's outer and inner contours
    raws = merge_text_and_boxes([], np.array([card, *star], np.int64), size, WidgetConfig())
    assert {r.box for r in raws} == {tuple(card)}  # the icon is the card's, as a tap on it is
    buttons = [[40, 120, 200, 160], [220, 120, 400, 160]]
    raws = merge_text_and_boxes([], np.array([card, *buttons], np.int64), size, WidgetConfig())
    assert {r.box for r in raws} == {tuple(b) for b in buttons}


def test_an_image_card_whose_outline_and_icon_are_in_pieces_is_one_widget() -> None:
    # 440 x 960 px (a dark HMI, bench seed 0 #27): a faint card outlined in part (a piece of its left
    # side), its icon two strokes apart; it holds them, no widgets spread across it
    size = (440, 960)
    card = [237, 158, 431, 597]
    pieces = [[237, 161, 245, 597], [317, 361, 327, 371], [326, 377, 335, 384]]
    raws = merge_text_and_boxes([], np.array([card, *pieces], np.int64), size, WidgetConfig())
    assert {r.box for r in raws} == {tuple(card)}


def test_a_button_framing_a_row_of_texts_is_one_widget_and_a_card_s_lines_are_two() -> None:
    # 441 x 960 px (bench seed 0 #29): a full-width button whose icon is read as "+" beside its label
    size = (441, 960)
    button = [19, 156, 422, 217]
    plus = TextLine("+", (25, 166, 73, 210), 0.98, ())
    label = TextLine("Add task", (173, 164, 276, 212), 0.98, ())
    raws = merge_text_and_boxes([label, plus], np.array([button], np.int64), size, WidgetConfig())
    assert [(r.box, r.text, r.has_frame) for r in raws] == [(tuple(button), "+ Add task", True)]
    # a card with a title over its subtitle frames neither: they are two texts
    card = [19, 300, 422, 380]
    title = TextLine("Morning light", (30, 310, 200, 335), 0.95, ())
    subtitle = TextLine("Living room", (30, 345, 180, 368), 0.95, ())
    raws = merge_text_and_boxes([title, subtitle], np.array([card], np.int64), size, WidgetConfig())
    assert sorted((r.box, r.text, r.has_frame) for r in raws if r.text) == [
        (title.box, title.text, False),
        (subtitle.box, subtitle.text, False),
    ]


def test_an_icon_read_as_a_letter_takes_the_icon_s_outline_not_the_ocr_s_wide_box() -> None:
    # 429 x 960 px (a tab bar, bench seed 0 #3): a bar chart read as "山", boxed 134 px wide with
    # the gap up to the next tab's gear; the edge detector outlines the chart, 32 px, and its bars
    size = (429, 960)
    chart = TextLine("山", (15, 838, 149, 906), 0.98, ())
    boxes = np.array([[35, 859, 67, 892], [36, 877, 43, 890], [47, 860, 56, 883], [138, 849, 185, 896]])
    raws = merge_text_and_boxes([chart], boxes, size, WidgetConfig())
    assert (35, 859, 67, 892) in [r.box for r in raws if r.text == "山"]
    # a word keeps the box the OCR gave it
    word = TextLine("Tab", (15, 838, 149, 906), 0.98, ())
    raws = merge_text_and_boxes([word], boxes, size, WidgetConfig())
    assert (15, 838, 149, 906) in [r.box for r in raws if r.text == "Tab"]


def test_the_pieces_of_a_line_the_ocr_could_not_read_are_one_text() -> None:
    size = (440, 960)
    words = [(30, 400, 80, 414), (86, 401, 110, 414), (116, 400, 170, 415)]  # a word's gap apart
    icon = (220, 399, 236, 415)  # on the line, but far
    heading = (30, 440, 60, 470)  # below, and taller
    read = _Raw((30, 500, 170, 514), "Coffee beans", 0.95, False)
    raws = [_Raw(b, "", 1.0, True) for b in [*words, icon, heading]] + [read]
    out = join_unread_text(raws, size)
    assert _Raw((30, 400, 170, 415), "", 1.0, False, unread=True) in out
    assert {r.box for r in out} == {(30, 400, 170, 415), icon, heading, read.box}
    screen = np.full((960, 440, 3), 235, np.uint8)
    assert guess_kind(screen, out[-1], False) is WidgetKind.TEXT


def test_a_status_text_missing_a_thin_glyph_is_still_one_text() -> None:
    # 431 x 960 px (bench seed 1 #77): "87%" unread, its 7 lost: the 8 and the % boxed 11 px tall
    # and 15 px apart in the status bar; two pieces as far apart below it stay two
    size = (431, 960)
    eight, percent = (345, 10, 354, 21), (369, 11, 378, 22)
    out = join_unread_text([_Raw(eight, "", 1.0, True), _Raw(percent, "", 1.0, True)], size)
    assert [r.box for r in out] == [(345, 10, 378, 22)] and out[0].unread
    apart = [_Raw((45, 400, 54, 411), "", 1.0, True), _Raw((69, 401, 78, 412), "", 1.0, True)]
    assert [r.box for r in join_unread_text(apart, size)] == [r.box for r in apart]


def test_a_front_camera_s_hole_is_no_widget_but_a_dark_round_button_is() -> None:
    for page, bar in ((235, 250), (30, 45)):  # light and dark themes
        screen = np.full((960, 440, 3), page, np.uint8)
        screen[:45] = bar  # the status bar
        cv2.circle(screen, (220, 22), 12, (5, 5, 5), -1, cv2.LINE_AA)  # the punch hole: unlit
        cv2.circle(screen, (220, 930), 12, (40, 40, 40) if page > 128 else (200, 200, 200), -1, cv2.LINE_AA)
        boxes = [tuple(int(v) for v in b) for b in detect_non_text(screen)]
        assert not any(b[1] < 40 for b in boxes), page
        assert any(abs((b[0] + b[2]) / 2 - 220) <= 2 and abs((b[1] + b[3]) / 2 - 930) <= 2 for b in boxes), (
            page
        )


def test_a_notch_is_a_cutout_but_a_dark_button_in_the_app_bar_is_not() -> None:
    # 444 x 960 px (bench seed 0 #17): the notch, unlit, hangs from the top edge's middle between the
    # status bar's two ends into a blue app bar; the edges see its lower outline, a U 34-66 px down
    screen = np.full((960, 444, 3), 235, np.uint8)
    screen[36:120] = (181, 81, 63)
    cv2.rectangle(screen, (150, 0), (315, 63), (20, 20, 20), -1)
    cv2.rectangle(screen, (380, 60), (420, 100), (60, 60, 60), -1)  # a dark button, at the bar's end
    cv2.rectangle(screen, (20, 40), (110, 63), (20, 20, 20), -1)  # a black chip, at its start
    grey = np.asarray(cv2.cvtColor(cv2.GaussianBlur(screen, (0, 0), 1.5), cv2.COLOR_BGR2GRAY), np.uint8)
    unlit = float(np.percentile(grey, 0.5))
    assert _is_cutout(grey, np.array([149, 34, 316, 66]), unlit)
    assert not _is_cutout(grey, np.array([379, 59, 421, 101]), unlit)
    # as dark as the notch, but off the edge's middle: the app bar's
    assert not _is_cutout(grey, np.array([19, 39, 111, 64]), unlit)
    # the notch boxed with the bars' boundary the edges followed 70 px left of it (seed 1 #57): the
    # box is off the middle, the unlit part of it is not
    assert _is_cutout(grey, np.array([80, 34, 316, 66]), unlit)


def test_a_slider_and_the_label_above_its_start_are_one_widget() -> None:
    slider = (WidgetKind.SLIDER, ScreenBox(0.05, 0.300, 0.95, 0.315), "", 1.0)
    label = (WidgetKind.TEXT, ScreenBox(0.06, 0.275, 0.30, 0.292), "Volume 50", 0.95)
    title = (WidgetKind.TEXT, ScreenBox(0.05, 0.05, 0.30, 0.07), "Settings", 0.95)  # far above
    other = (WidgetKind.SLIDER, ScreenBox(0.05, 0.500, 0.95, 0.515), "", 1.0)
    caption = (WidgetKind.TEXT, ScreenBox(0.50, 0.475, 0.70, 0.492), "Bass", 0.95)  # not at its start
    out = attach_labels([slider, label, title, other, caption], 540 / 1170)
    assert (WidgetKind.SLIDER, ScreenBox(0.05, 0.275, 0.95, 0.315), "Volume 50", 0.95) in out
    assert title in out and other in out and caption in out and len(out) == 4


def test_a_slider_takes_an_unread_label_above_its_start_but_an_unread_line_takes_none() -> None:
    # 960 x 574 px (an HMI under the arm, bench seed 0 #196): "Volume 50", unread, boxed as a line
    # 64 x 12 px above the start of a track 850 px long
    w, h = 960, 574
    line = (WidgetKind.BUTTON, ScreenBox(44 / w, 371 / h, 108 / w, 383 / h), "", 1.0)
    track = (WidgetKind.SLIDER, ScreenBox(55 / w, 387 / h, 905 / w, 401 / h), "", 1.0)
    assert attach_labels([line, track], w / h) == [
        (WidgetKind.SLIDER, ScreenBox(44 / w, 371 / h, 905 / w, 401 / h), "", 1.0)
    ]
    # an unread line taken for a slider (a caption 8 times as wide as tall) is no slider to label
    caption = (WidgetKind.SLIDER, ScreenBox(55 / w, 387 / h, 151 / w, 399 / h), "", 1.0)
    assert attach_labels([line, caption], w / h) == [line, caption]


def test_a_slider_s_box_runs_along_its_faint_unfilled_track_to_its_end() -> None:
    # 441 x 960 px (a light phone, bench seed 0 #164): the filled part and the knob are clear, the
    # unfilled track 15 levels under the page, which the edge detector loses
    screen = np.full((960, 441, 3), 250, np.uint8)
    cv2.line(screen, (25, 660), (415, 660), (235, 235, 235), 6)
    cv2.line(screen, (25, 660), (195, 660), (200, 90, 60), 6)
    cv2.circle(screen, (195, 660), 10, (200, 90, 60), -1)
    cv2.rectangle(screen, (25, 700), (415, 770), (200, 90, 60), -1)  # a button below: not the track's
    blurred = cv2.GaussianBlur(screen, (0, 0), 1.5)
    grey = np.asarray(cv2.cvtColor(blurred, cv2.COLOR_BGR2GRAY), np.uint8)
    grey = np.asarray(np.clip(grey + np.random.default_rng(0).normal(0, 2.5, grey.shape), 0, 255), np.uint8)
    x0, x1 = slider_track(grey, (20, 648, 208, 673))
    assert abs(x0 - 22) <= 3 and abs(x1 - 418) <= 3
    photo = np.repeat(grey[:, :, None], 3, axis=2)
    widgets = WidgetExtractor(TextReader(backend=ScriptedBackend())).extract(photo).widgets
    sliders = [wd.box for wd in widgets if wd.kind is WidgetKind.SLIDER]
    assert len(sliders) == 1 and sliders[0].x1 * 441 >= 410
    # a track that stops short ends where its line does
    plain = grey.copy()
    plain[640:680, 240:441] = 250
    assert abs(slider_track(plain, (20, 648, 208, 673))[1] - 240) <= 3


def test_a_checkbox_at_its_row_s_end_is_a_toggle() -> None:
    screen = np.full((575, 960, 3), 240, np.uint8)
    cv2.rectangle(screen, (880, 300), (912, 332), (90, 90, 90), 3)  # an empty checkbox, far right
    box = _Raw((880, 300, 913, 333), "", 1.0, True)
    row_label = np.array([[40, 306, 230, 327]])  # its label, at the row's start
    assert guess_kind(screen, box, False, row_label) is WidgetKind.SWITCH
    tab_caption = np.array([[700, 330, 800, 350]])  # on the row below: not its label
    assert guess_kind(screen, box, False, tab_caption) is WidgetKind.BUTTON
    inner = _Raw((883, 303, 910, 330), "", 1.0, True)  # the contour along the outline's inner edge
    assert guess_kind(screen, inner, False, row_label) is WidgetKind.SWITCH


def test_a_blurred_dark_checkbox_is_a_toggle_and_a_status_icon_is_not() -> None:
    # 441 x 960 px (a dark phone, bench seed 0 #82): a 24 px checkbox whose outline the webcam
    # blurs to 38 levels over the page, 4 px inside its contour's box, which is 31 px (7 % of the width)
    screen = np.full((960, 441, 3), 32, np.uint8)
    cv2.rectangle(screen, (388, 367), (411, 390), (80, 80, 80), 3)
    cv2.rectangle(screen, (379, 8), (402, 31), (80, 80, 80), 3)  # a battery's outline, in the status bar
    screen = np.asarray(cv2.GaussianBlur(screen, (0, 0), 2), np.uint8)
    box = _Raw((385, 363, 416, 393), "", 1.0, True)
    label = np.array([[20, 368, 120, 388]])  # "I am vegan", read, at the row's start
    assert guess_kind(screen, box, False, label) is WidgetKind.SWITCH
    battery = _Raw((376, 4, 407, 35), "", 1.0, True)
    clock = np.array([[20, 9, 80, 30]])
    assert guess_kind(screen, battery, False, clock) is WidgetKind.BUTTON


def test_an_hmi_s_checkbox_on_a_phone_13_percent_of_its_width_is_a_toggle() -> None:
    # 428 x 960 px (the HMI app on a dark phone, bench seed 1 #83): "Automatic mode" and its
    # checkbox, 56 px across, at the row's end
    screen = np.full((960, 428, 3), 45, np.uint8)
    cv2.rectangle(screen, (214, 506), (262, 554), (120, 120, 120), 3)
    screen = np.asarray(cv2.GaussianBlur(screen, (0, 0), 2), np.uint8)
    label = np.array([[13, 518, 182, 552]])  # as the OCR boxes it
    assert guess_kind(screen, _Raw((210, 502, 266, 558), "", 1.0, True), False, label) is WidgetKind.SWITCH


def test_an_hmi_s_slider_is_one_and_a_full_width_button_is_not() -> None:
    # 960 x 569 px (a dark HMI, bench seed 0 #11): a slider's track 550 px long with its knob, 27 px
    # tall (0.047 of the screen), textured enough to pass for an image; a full-width button, 36 px
    w, h = 960, 569
    screen = np.full((h, w, 3), 40, np.uint8)
    cv2.line(screen, (50, 152), (590, 152), (90, 90, 90), 5)
    cv2.line(screen, (50, 152), (300, 152), (220, 140, 90), 5)
    cv2.circle(screen, (300, 152), 12, (220, 140, 90), -1)
    cv2.rectangle(screen, (46, 300), (914, 336), (200, 120, 80), -1)
    screen = np.asarray(cv2.GaussianBlur(screen, (0, 0), 1.5), np.uint8)
    assert guess_kind(screen, _Raw((46, 139, 596, 166), "", 1.0, True), False) is WidgetKind.SLIDER
    assert guess_kind(screen, _Raw((46, 300, 914, 336), "", 1.0, True), False) is WidgetKind.BUTTON


def test_an_hmi_s_toggle_as_tall_as_7_percent_of_its_screen_is_a_switch() -> None:
    # 960 x 574 px (a dark HMI, bench seed 1 #171): the "Run" toggle, its knob over a lit track,
    # 71 x 42 px (0.073 of the screen's height)
    w, h = 960, 574
    screen = np.full((h, w, 3), 45, np.uint8)
    cv2.rectangle(screen, (910, 413), (958, 437), (120, 120, 120), -1)
    cv2.circle(screen, (910, 425), 20, (70, 70, 70), -1)
    cv2.circle(screen, (910, 425), 20, (110, 110, 110), 2)
    screen = np.asarray(cv2.GaussianBlur(screen, (0, 0), 1.5), np.uint8)
    assert guess_kind(screen, _Raw((889, 404, 960, 446), "", 1.0, True), False) is WidgetKind.SWITCH


def test_a_switch_takes_its_label_running_on_under_its_knob() -> None:
    # the HMI app on a phone (bench seed 1 #83): "Hydraulic pump" reaches 51 px under the knob at
    # the toggle's left end; text past the toggle's middle is no label of it
    toggle = (WidgetKind.SWITCH, ScreenBox(0.266, 0.375, 0.621, 0.4375), "", 1.0)
    label = (WidgetKind.TEXT, ScreenBox(0.030, 0.407, 0.386, 0.427), "Hydraulic pump", 0.9)
    assert attach_labels([toggle, label], 428 / 960) == [
        (WidgetKind.SWITCH, ScreenBox(0.030, 0.375, 0.621, 0.4375), "Hydraulic pump", 0.9)
    ]
    across = (WidgetKind.TEXT, ScreenBox(0.030, 0.407, 0.500, 0.427), "Hydraulic pump", 0.9)
    assert attach_labels([toggle, across], 428 / 960) == [toggle, across]


def test_a_checkbox_takes_an_unread_label_centred_on_its_row() -> None:
    # 960 x 571 px (an HMI): "Show tutorial", too small to read, boxed as a line 81 x 12 px at the
    # row's start; the checkbox 19 px at its end, 0.8 of the width away
    w, h = 960, 571
    screen = np.full((h, w, 3), 245, np.uint8)
    cv2.rectangle(screen, (892, 109), (908, 124), (120, 120, 120), 2)
    checkbox = _Raw((890, 108, 910, 125), "", 1.0, True)
    unread = np.array([[42, 111, 123, 123]])
    assert guess_kind(screen, checkbox, False, None, unread) is WidgetKind.SWITCH
    below = np.array([[42, 126, 123, 138]])  # a line on the row below is no label
    assert guess_kind(screen, checkbox, False, None, below) is WidgetKind.BUTTON
    toggle = (WidgetKind.SWITCH, ScreenBox(890 / w, 108 / h, 910 / w, 125 / h), "", 1.0)
    line = (WidgetKind.SLIDER, ScreenBox(42 / w, 111 / h, 123 / w, 123 / h), "", 1.0)
    assert attach_labels([line, toggle], w / h) == [
        (WidgetKind.SWITCH, ScreenBox(42 / w, 108 / h, 910 / w, 125 / h), "", 1.0)
    ]
    # a squat blob taken for a switch (an unread tab caption) takes no unread line beside it
    caption = (WidgetKind.SWITCH, ScreenBox(400 / w, 530 / h, 440 / w, 545 / h), "", 1.0)
    other = (WidgetKind.SLIDER, ScreenBox(100 / w, 531 / h, 180 / w, 544 / h), "", 1.0)
    assert attach_labels([other, caption], w / h) == [other, caption]


def test_a_toggle_takes_an_unread_label_at_the_other_end_of_its_row() -> None:
    # 960 x 571 px (an HMI, bench seed 0 #1): "Music", unread, boxed as a line 35 x 10 px at the
    # row's start; its toggle, 33 x 17 px, at the row's end, nothing between them
    w, h = 960, 571
    line = (WidgetKind.BUTTON, ScreenBox(42 / w, 75 / h, 77 / w, 85 / h), "", 1.0)
    toggle = (WidgetKind.SWITCH, ScreenBox(882 / w, 71 / h, 915 / w, 88 / h), "", 1.0)
    assert attach_labels([line, toggle], w / h) == [
        (WidgetKind.SWITCH, ScreenBox(42 / w, 71 / h, 915 / w, 88 / h), "", 1.0)
    ]
    # with something between them on the row (an icon), the line is not its label
    between = (WidgetKind.BUTTON, ScreenBox(400 / w, 72 / h, 420 / w, 88 / h), "", 1.0)
    assert len(attach_labels([line, between, toggle], w / h)) == 3
    # a tab bar's unread captions, squat blobs taken for toggles, take none of each other's
    captions = [
        (WidgetKind.SWITCH, ScreenBox(x / w, 540 / h, (x + 50) / w, 556 / h), "", 1.0) for x in (60, 440, 850)
    ]
    assert attach_labels(captions, w / h) == captions


def test_a_speck_with_no_text_is_no_widget_but_a_dot_standing_out_of_a_bar_is() -> None:
    screen = np.full((960, 440, 3), 235, np.uint8)
    cv2.rectangle(screen, (200, 500), (206, 506), (190, 190, 190), -1)  # 7 x 7 px: grain, not a widget
    cv2.rectangle(screen, (40, 200), (200, 250), (80, 80, 80), -1)  # a button
    widgets = WidgetExtractor(TextReader(backend=ScriptedBackend())).extract(screen).widgets
    assert [w.kind for w in widgets] == [WidgetKind.BUTTON]
    assert widgets[0].box.x0 == pytest.approx(40 / 440, abs=0.01)
    # an app bar's icon, a blurred 7 x 7 px dot far brighter than the bar's plain fill
    screen[:80] = (200, 90, 60)
    cv2.circle(screen, (400, 40), 3, (255, 250, 250), -1)
    screen[:80] = cv2.GaussianBlur(screen[:80], (5, 5), 1.0)
    widgets = WidgetExtractor(TextReader(backend=ScriptedBackend())).extract(screen).widgets
    dots = [w for w in widgets if w.box.y1 < 80 / 960]
    assert len(dots) == 1 and dots[0].box.center.x == pytest.approx(400 / 440, abs=0.01)
    assert len(widgets) == 2


def test_dividers_are_no_widgets_but_a_slider_and_an_unread_line_are() -> None:
    screen = np.full((960, 440, 3), 235, np.uint8)
    cv2.line(screen, (20, 400), (420, 400), (190, 190, 190), 2)  # a list's divider
    cv2.line(screen, (300, 450), (300, 560), (150, 150, 150), 2)  # an upright one
    cv2.line(screen, (40, 600), (400, 600), (120, 120, 120), 4)  # a slider's track ...
    cv2.circle(screen, (150, 600), 10, (120, 60, 40), -1)  # ... and knob
    cv2.putText(screen, "Signed in as guest", (40, 300), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (90, 90, 90), 1)
    blurred = np.asarray(cv2.GaussianBlur(screen, (5, 5), 0), np.uint8)
    widgets = WidgetExtractor(TextReader(backend=ScriptedBackend())).extract(blurred).widgets
    rows = sorted(round((w.box.y0 + w.box.y1) / 2 * 960) for w in widgets)
    assert len(rows) == 2 and abs(rows[0] - 296) <= 4 and abs(rows[1] - 600) <= 4


def test_a_small_icon_on_a_landscape_screen_is_found() -> None:
    # 960 x 575 px (an HMI): the app bar's back arrow is 16 x 10 px
    screen = np.full((575, 960, 3), 240, np.uint8)
    screen[:50] = (181, 81, 63)
    cv2.rectangle(screen, (20, 20), (35, 29), (255, 255, 255), -1)
    boxes = [tuple(int(v) for v in b) for b in detect_non_text(screen)]
    assert any(abs(b[0] - 20) <= 2 and abs(b[1] - 20) <= 2 and b[3] <= 32 for b in boxes)


def test_an_icon_under_a_camera_cutout_is_found_though_it_touches_the_bar_boundary() -> None:
    # a phone's light status bar over its app bar, and under the punch hole an icon whose visible part
    # is as white as the status bar and touches it: the boundary from side to side bends around the
    # icon, and the contour would be dropped across the screen with it
    screen = np.full((960, 432, 3), 240, np.uint8)
    screen[:42] = 250
    screen[42:96] = (181, 81, 63)
    cv2.rectangle(screen, (208, 42), (223, 57), (250, 250, 250), -1)
    cv2.rectangle(screen, (40, 300), (431, 340), (181, 81, 63), -1)  # a button flush with the right side
    blurred = np.asarray(cv2.GaussianBlur(screen, (5, 5), 0), np.uint8)
    boxes = [tuple(int(v) for v in b) for b in detect_non_text(blurred)]
    assert any(
        abs(b[0] - 208) <= 2 and abs(b[2] - 224) <= 2 and 42 <= b[1] <= 47 and abs(b[3] - 58) <= 2
        for b in boxes
    )
    assert any(abs(b[0] - 40) <= 2 and abs(b[1] - 300) <= 2 and b[2] >= 429 for b in boxes)


def test_the_arm_s_slanting_stripes_are_not_widgets() -> None:
    screen = np.full((960, 440, 3), 235, np.uint8)
    stripe = np.array([[100, 700], [130, 715], [330, 315], [300, 300]], np.int32)  # 27 deg off vertical
    cv2.fillPoly(screen, [stripe], (90, 90, 90))
    cv2.rectangle(screen, (40, 100), (400, 108), (120, 120, 120), -1)  # a slider's track: long, level
    cv2.rectangle(screen, (40, 820), (200, 880), (80, 80, 80), -1)  # a button
    boxes = [tuple(int(v) for v in b) for b in detect_non_text(screen)]
    assert any(abs(b[0] - 40) <= 2 and abs(b[1] - 820) <= 2 for b in boxes)
    assert any(abs(b[0] - 40) <= 2 and abs(b[1] - 100) <= 2 and b[2] >= 398 for b in boxes)
    assert not any(b[1] < 700 and b[3] > 320 for b in boxes)  # nothing spans the stripe


def _grey(screen: np.ndarray) -> np.ndarray:
    return np.asarray(cv2.cvtColor(screen, cv2.COLOR_BGR2GRAY), np.uint8)


def _draw_arm(screen: np.ndarray, start: tuple[int, int], end: tuple[int, int], width: int) -> None:
    """A link of the arm as the simulator draws it: a dark round-ended bar with a highlight stripe
    along it; then the camera's blur over all of the screen."""
    cv2.line(screen, start, end, (50, 48, 46), width, cv2.LINE_AA)
    off = round(width * 0.2)
    stripe_start, stripe_end = (start[0] - off, start[1] - off), (end[0] - off, end[1] - off)
    cv2.line(screen, stripe_start, stripe_end, (105, 102, 100), max(1, width // 4), cv2.LINE_AA)
    screen[:] = cv2.GaussianBlur(screen, (0, 0), 2)


def test_the_arm_reaching_over_buttons_is_masked_and_the_pieces_it_leaves_are_one_button() -> None:
    # 960 x 580 px (an HMI): three full-width buttons, the arm's forearm reaching over all three
    screen = np.full((580, 960, 3), 245, np.uint8)
    buttons = [(43, y, 916, y + 35) for y in (235, 280, 325)]
    for x0, y0, x1, y1 in buttons:
        cv2.rectangle(screen, (x0, y0), (x1, y1), (181, 81, 63), -1)
    assert not arm_cover(_grey(screen)).any()  # no arm, no mask
    _draw_arm(screen, (180, -40), (440, 330), 130)
    truth = np.zeros(screen.shape[:2], np.uint8)
    cv2.line(truth, (180, -40), (440, 330), 1, 130)
    on_arm = truth.astype(bool)
    mask = arm_cover(_grey(screen))
    assert mask[on_arm].mean() > 0.8 and mask[~on_arm].mean() < 0.05
    boxes = detect_non_text(screen)
    for button in buttons:  # the arm's blurred rim may stay on a piece, a few px below it
        assert any((np.abs(b - np.array(button)) <= (3, 3, 3, 6)).all() for b in boxes)
    for x0, y0, x1, y1 in boxes:  # nothing is left of the arm itself
        assert on_arm[y0:y1, x0:x1].mean() < 0.5


def test_small_pieces_beside_the_arm_are_no_widgets_but_those_clear_of_it_are() -> None:
    # 960 x 580 px (an HMI): icons 22 px across, the arm's forearm reaching down over x 335-488 at
    # the row of the first two; one 3 px left of it and one 3 px right of it further up are pieces
    # of what the arm hides, as the first letters of list rows peeking out beside it are (bench
    # seed 0 #133: 'Sh', 'M', 'Re' left of the arm)
    screen = np.full((580, 960, 3), 245, np.uint8)
    clear, beside = [(100, 420), (800, 420)], [(310, 420), (439, 190)]
    for x, y in clear + beside:
        cv2.rectangle(screen, (x, y), (x + 22, y + 22), (181, 81, 63), -1)
    _draw_arm(screen, (300, -60), (450, 600), 150)
    assert arm_cover(_grey(screen)).any()
    widgets = WidgetExtractor(TextReader(backend=ScriptedBackend())).extract(screen).widgets
    found = [(round(w.box.x0 * 960), round(w.box.y0 * 580)) for w in widgets]
    for x, y in clear:
        assert any(abs(fx - x) <= 4 and abs(fy - y) <= 4 for fx, fy in found), (x, y)
    assert len(found) == 2


def test_a_faint_outline_on_a_dark_theme_is_found() -> None:
    # a webcam's photo of a dark theme: an input field's outline 12 levels above the page is still
    # a candidate (Canny's thresholds follow the screen's contrast) ...
    screen = np.full((960, 440, 3), 28, np.uint8)
    cv2.rectangle(screen, (30, 300), (410, 350), (40, 40, 40), 2)
    cv2.putText(screen, "Log in", (40, 120), cv2.FONT_HERSHEY_SIMPLEX, 1.0, (160, 160, 160), 2)
    boxes = detect_non_text(screen)
    assert any(abs(int(b[0]) - 30) <= 3 and abs(int(b[3]) - 351) <= 3 for b in boxes)
    # ... and one 30 levels above it (the bench's dark photos: 35 and up) a widget; a smudge 10 levels
    # off the page (noise, shading) none
    cv2.rectangle(screen, (30, 300), (410, 350), (58, 58, 58), 2)
    cv2.rectangle(screen, (60, 600), (200, 640), (38, 38, 38), -1)
    widgets = WidgetExtractor(TextReader(backend=ScriptedBackend())).extract(screen).widgets
    rows = sorted(round(w.box.y1 * 960) for w in widgets)
    assert any(abs(y - 351) <= 3 for y in rows) and not any(590 < y < 650 for y in rows)


def test_a_wide_box_s_outline_broken_into_two_corners_is_no_slant() -> None:
    # the closed edges of a wide card came apart at two corners: one contour is its left side and
    # its bottom, an L whose least rectangle lies along the L's diagonal, 13 degrees off level, but
    # is no smaller than its level box; an arm's 3:1 stripe is a slant
    card = np.zeros((240, 460), np.uint8)
    cv2.polylines(card, [np.array([[20, 20], [20, 116], [440, 116]], np.int32)], False, 255, 3)
    contours, _ = cv2.findContours(card, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    (_, _), (a, b), angle = cv2.minAreaRect(contours[0])
    assert 12 <= abs(angle) % 90 <= 78 and max(a, b) > 3 * min(a, b)  # a slant, by these alone
    assert not _long_slant(contours[0])
    stripe = np.zeros((400, 400), np.uint8)
    cv2.line(stripe, (60, 340), (300, 60), 255, 40)
    contours, _ = cv2.findContours(stripe, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    assert _long_slant(contours[0])


def _light_form(field_depth: int) -> np.ndarray:
    """A light theme's form as a webcam sees it: a filled button, a label, and a text field drawn as
    a 1-px grey line ``field_depth`` levels under its white fill; blurred, with grain."""
    screen = np.full((960, 440, 3), 246, np.uint8)
    cv2.rectangle(screen, (20, 420), (420, 480), (181, 81, 63), -1)  # a button: the strongest edges
    cv2.putText(screen, "Enter your PIN", (20, 300), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (60, 60, 60), 1)
    cv2.rectangle(screen, (20, 330), (419, 389), (255, 255, 255), -1)
    grey = 255 - field_depth
    cv2.rectangle(screen, (20, 330), (419, 389), (grey, grey, grey), 1)
    blurred = cv2.GaussianBlur(screen, (0, 0), 2.0).astype(np.float64)
    grain = np.random.default_rng(3).normal(0.0, 2.0, blurred.shape)
    return np.asarray(np.clip(blurred + grain, 0, 255), np.uint8)


def test_a_light_theme_s_text_field_drawn_as_a_faint_line_is_found() -> None:
    # the line, blurred to 4 levels under the page, is under Canny's thresholds (the button's
    # edges set them), and too faint to pass for a widget by its contrast
    form = _light_form(field_depth=36)
    field = np.array([20, 330, 420, 390])
    assert not any((np.abs(b - field) <= 4).all() for b in detect_non_text(form))
    found = outlined_boxes(_grey(form))
    assert len(found) == 1 and (np.abs(found[0] - field) <= 2).all()
    widgets = WidgetExtractor(TextReader(backend=ScriptedBackend())).extract(form).widgets
    assert any(w.box.iou(ScreenBox(20 / 440, 330 / 960, 420 / 440, 390 / 960)) >= 0.9 for w in widgets)


def test_grain_text_and_a_filled_button_are_no_outlined_box() -> None:
    assert len(outlined_boxes(_grey(_light_form(field_depth=0)))) == 0


def test_icon_glyphs_are_not_text() -> None:
    assert is_icon_glyph("口") and is_icon_glyph(" □ ") and not is_icon_glyph("OK") and not is_icon_glyph("A")
    assert is_icon_glyph("←") and is_icon_glyph("‹") and is_icon_glyph("✕")  # a back button, a close one
    assert not is_icon_glyph("←→") and not is_icon_glyph("a") and not is_icon_glyph("7")


def test_config_is_validated() -> None:
    with pytest.raises(PerceptionError, match="nest_threshold"):
        WidgetConfig(nest_threshold=0.0)
    with pytest.raises(PerceptionError, match="min_contrast"):
        WidgetConfig(min_contrast=-1.0)
    with pytest.raises(PerceptionError, match="min_widget_contrast"):
        WidgetConfig(min_contrast=30.0, min_widget_contrast=20.0)  # a widget less than its pieces
    with pytest.raises(PerceptionError, match="remembered_frames"):
        WidgetConfig(remembered_frames=0)


def test_a_widget_with_nothing_read_is_kept_only_if_it_stands_out_of_its_surround() -> None:
    # a dark page with two cards of one size, 30 grey levels over the page (the shading of a card, a
    # stretch of the arm: under min_widget_contrast) and 60 over it, and a text field's outline 30
    # over it (faint by design)
    grey = np.full((960, 440), 40.0)
    grey[200:260, 60:160] = 70
    grey[400:460, 60:160] = 100
    cv2.rectangle(grey, (40, 600), (400, 650), 70, 2)
    noisy = grey + np.random.default_rng(1).normal(0, 2.0, grey.shape)
    blurred = cv2.GaussianBlur(np.clip(noisy, 0, 255), (0, 0), 1.0)
    screen = np.asarray(cv2.cvtColor(blurred.astype(np.uint8), cv2.COLOR_GRAY2BGR), np.uint8)
    widgets = WidgetExtractor(TextReader(backend=ScriptedBackend())).extract(screen).widgets
    tops = sorted(round(w.box.y0 * 960) for w in widgets)
    assert not any(190 <= y <= 210 for y in tops)  # the faint card
    assert any(390 <= y <= 410 for y in tops)  # the one that stands out
    assert [w.kind for w in widgets if 590 <= w.box.y0 * 960 <= 610] == [WidgetKind.INPUT]
    # with the bar lowered to the pieces' own, the faint card is a widget
    lowered = WidgetConfig(min_contrast=24.0, min_widget_contrast=24.0)
    widgets = WidgetExtractor(TextReader(backend=ScriptedBackend()), lowered).extract(screen).widgets
    assert any(190 <= w.box.y0 * 960 <= 210 for w in widgets)


def test_an_icon_boxed_in_pieces_is_one_widget_and_buttons_apart_are_two() -> None:
    # 440 x 960 px (a city app's banner, bench seed 1 #9): a bar chart drawn as two bars 6 px apart,
    # each boxed on its own; below, two buttons 19 px apart stay two
    screen = np.full((960, 440, 3), 246, np.uint8)
    cv2.rectangle(screen, (182, 208), (212, 262), (181, 81, 63), -1)
    cv2.rectangle(screen, (219, 175), (259, 262), (181, 81, 63), -1)
    cv2.rectangle(screen, (40, 600), (200, 650), (181, 81, 63), -1)
    cv2.rectangle(screen, (220, 600), (400, 650), (181, 81, 63), -1)
    blurred = np.asarray(cv2.GaussianBlur(screen, (0, 0), 1.5), np.uint8)
    widgets = WidgetExtractor(TextReader(backend=ScriptedBackend())).extract(blurred).widgets
    boxes = np.array([(w.box.x0 * 440, w.box.y0 * 960, w.box.x1 * 440, w.box.y1 * 960) for w in widgets])
    for drawn in ((182, 175, 260, 263), (40, 600, 201, 651), (220, 600, 401, 651)):
        assert np.abs(boxes - drawn).max(axis=1).min() <= 2
    assert len(boxes) == 3

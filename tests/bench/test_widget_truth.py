"""The accuracy bench's widget truth: what of a widget a camera can see (bench/perception_accuracy)."""

from __future__ import annotations

import itertools
import sys
from pathlib import Path

import cv2
import numpy as np

from robotest.geometry import ScreenBox
from robotest.sim import render

sys.path.insert(0, str(Path(__file__).parents[2] / "bench"))
from perception_accuracy import drawn_box, one_to_one_matches, truth_rectified, word_inks

PAGE, BAR, INK = (250, 250, 250), (181, 81, 63), (255, 255, 255)


def panel_with_bar() -> np.ndarray:
    """A page with a status strip (rows 0-14), an app bar (rows 15-48) and a title in the bar."""
    panel = np.full((300, 400, 3), PAGE, np.uint8)
    panel[15:49] = BAR
    panel[24:40, 30:110] = INK  # the title's ink
    return panel


def test_a_title_whose_box_reaches_over_its_bar_is_its_ink() -> None:
    panel = panel_with_bar()
    shown = np.ones(panel.shape[:2], bool)
    # the view box spans the bar's height and one row of the status strip above
    assert drawn_box(panel, shown, (20, 14, 300, 49), 1, []) == (30, 24, 110, 40)
    assert drawn_box(panel, shown, (20, 14, 300, 49), 3, []) == (29, 23, 111, 41)  # a camera's blur


def test_a_filled_button_is_its_fill_and_a_row_on_the_page_its_ink() -> None:
    panel = np.full((300, 400, 3), PAGE, np.uint8)
    panel[100:140, 40:360] = BAR  # a button's fill
    panel[115:125, 150:250] = INK  # its label
    panel[200:230, 40:60] = BAR  # a row's icon ...
    panel[205:215, 80:200] = (30, 30, 30)  # ... and title
    panel[239, :] = (224, 224, 224)  # the row's divider, 26 levels off the page
    shown = np.ones(panel.shape[:2], bool)
    assert drawn_box(panel, shown, (30, 90, 370, 150), 1, []) == (40, 100, 360, 140)
    assert drawn_box(panel, shown, (0, 195, 400, 240), 1, []) == (40, 200, 200, 230)


def test_a_faint_hairline_fades_at_the_camera_s_scale() -> None:
    panel = np.full((300, 400, 3), PAGE, np.uint8)
    panel[205:215, 80:200] = (30, 30, 30)
    panel[225, :] = (214, 214, 214)  # a rule across the row, 36 levels off the page when emitted
    shown = np.ones(panel.shape[:2], bool)
    assert drawn_box(panel, shown, (0, 195, 400, 240), 1, []) == (0, 205, 400, 226)
    seen = drawn_box(panel, shown, (0, 195, 400, 240), 4, [])  # photographed at 1/4 of the panel's px
    assert seen is not None and seen[3] <= 217 and 76 <= seen[0] <= 80


def test_a_cutout_and_a_smaller_widget_drawn_over_are_not_the_widget() -> None:
    panel = panel_with_bar()
    panel[20:30, 250:270] = INK  # an icon drawn over the title's box: another widget
    shown = np.ones(panel.shape[:2], bool)
    assert drawn_box(panel, shown, (20, 15, 300, 49), 1, []) == (30, 20, 270, 40)
    assert drawn_box(panel, shown, (20, 15, 300, 49), 1, [(245, 18, 275, 32)]) == (30, 24, 110, 40)
    panel[15:49, 180:220] = 0  # a notch: no pixels there
    shown[15:49, 180:220] = False
    assert drawn_box(panel, shown, (20, 15, 300, 49), 1, [(245, 18, 275, 32)]) == (30, 24, 110, 40)


def test_the_screen_rectified_with_its_true_corners_is_upright_and_fills_the_image() -> None:
    photo = np.zeros((400, 600, 3), np.uint8)
    corners = np.array([[200.0, 60.0], [500.0, 110.0], [450.0, 350.0], [150.0, 300.0]])  # TL TR BR BL
    cv2.fillConvexPoly(photo, np.round(corners).astype(np.int32), (255, 255, 255))
    top, left = (corners[0] + corners[1]) / 2, (corners[0] + corners[3]) / 2
    top_left = np.array([corners[0], top, corners.mean(axis=0), left])
    cv2.fillConvexPoly(photo, np.round(top_left).astype(np.int32), (0, 0, 255))  # the TL quarter red
    screen = truth_rectified(photo, corners)
    h, w = screen.shape[:2]
    assert max(h, w) == 960 and w > h  # the long side as perception rectifies it, landscape as drawn
    assert tuple(screen[h // 4, w // 4]) == (0, 0, 255)  # not turned or mirrored
    assert tuple(screen[3 * h // 4, 3 * w // 4]) == (255, 255, 255)
    inner = screen[3:-3, 3:-3]
    assert (inner.max(axis=2) > 200).all()  # the quad fills it: no desk within 3 px of its border


def test_matching_pairs_each_prediction_with_at_most_one_truth_best_overlap_first() -> None:
    truths = [ScreenBox(0.0, 0.0, 0.2, 0.1), ScreenBox(0.5, 0.5, 0.7, 0.6)]
    predicted = [
        ScreenBox(0.01, 0.0, 0.21, 0.1),  # the first truth, nearly exactly
        ScreenBox(0.0, 0.0, 0.18, 0.1),  # the first truth too, less well: left unmatched
        ScreenBox(0.8, 0.8, 0.9, 0.9),  # nothing there
        ScreenBox(0.52, 0.5, 0.72, 0.6),
    ]
    assert sorted(one_to_one_matches(predicted, truths, 0.5)) == [(0, 0), (3, 1)]
    assert one_to_one_matches(predicted[2:3], truths, 0.5) == []


def test_each_word_of_a_centred_label_is_its_own_ink_left_to_right() -> None:
    box = (40, 100, 360, 160)
    inks = word_inks("button", "Log in now", box, (400, 300))
    assert [w for w, _ in inks] == ["log", "in", "now"]
    spans = []
    for _, ink in inks:
        rows, cols = np.nonzero(ink)
        assert len(cols) > 20 and box[1] <= rows.min() and rows.max() < box[3]
        spans.append((cols.min(), cols.max()))
    assert all(a[1] < b[0] for a, b in itertools.pairwise(spans))  # apart, in reading order
    # where the renderer centres the label: the words together sit in the middle of the button
    middle = (spans[0][0] + spans[-1][1]) / 2
    assert abs(middle - (box[0] + box[2]) / 2) <= 3
    ((_, whole),) = word_inks("button", "Lognow", box, (400, 300))
    assert abs((np.nonzero(whole)[1].min() + np.nonzero(whole)[1].max()) / 2 - 200) <= 3


def test_a_view_the_renderer_draws_no_text_for_has_no_word_ink() -> None:
    assert word_inks("button", "", (40, 100, 360, 160), (400, 300)) == []


def test_a_text_field_s_outline_is_the_field_even_where_the_housing_hides_a_side() -> None:
    panel = np.full((300, 400, 3), PAGE, np.uint8)
    render.rounded_rect(panel, (40, 100, 360, 130), (130, 130, 130), 8, 2)  # the field's outline
    panel[110:120, 60:90] = (120, 120, 120)  # its placeholder's ink
    shown = np.ones(panel.shape[:2], bool)
    assert drawn_box(panel, shown, (40, 100, 360, 130), 1, []) == (40, 100, 360, 130)
    shown[:, 340:] = False  # a housing over the panel's right edge
    assert drawn_box(panel, shown, (40, 100, 360, 130), 1, []) == (40, 100, 340, 130)
    # one line above and one below, the sides plain: a row between dividers is its ink
    panel = np.full((300, 400, 3), PAGE, np.uint8)
    panel[100, :] = panel[129, :] = (130, 130, 130)
    panel[110:120, 60:90] = (30, 30, 30)
    assert drawn_box(panel, np.ones(panel.shape[:2], bool), (40, 100, 360, 130), 1, []) == (60, 110, 90, 120)

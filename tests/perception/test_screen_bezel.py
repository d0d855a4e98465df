"""The bezel model of screen recognition on drawn devices: the screen's edge is the inner edge of a
uniform dark band before the body's outline; an invisible edge (a dark UI on a black bezel) is put
where the other sides' bezel width says, or where the panel's unlit border shows as a faint line;
unlit glass along a side is not screen; text orientation and which way is up."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from robotest.perception.screen import (
    ScreenConfig,
    ScreenTracker,
    _bezel_inside,
    _bezels,
    _desk_between,
    _flank_of,
    _in_order_of,
    _Line,
    _out_to_panel_edge,
    _outline_around,
    _PanelEdge,
    _scan_side,
    _settled_fit,
    _stepping_into_the_ui,
    _to_unlit_line,
    _unlit_strip,
    _value_float,
    choose_orientation,
    detect_screen,
    extend_to_body,
    fit_screen_in_body,
    panel_edge_quad,
    polygon_area,
    refine_quad,
    text_line_mass,
    top_heaviness,
)

DESK = (150, 160, 170)
BODY = (24, 24, 24)
SCREEN = (240, 60, 160, 340)  # x0, y0 of the screen, then width and height in px
BEZEL = 12
DARK_UI = 34  # a dark theme's background, a little lighter than the housing (24)


def draw_device(
    screen_colour: int, strip: int = 0, invisible_right: bool = False, right_side: int = 0
) -> np.ndarray:
    """A portrait device on a desk: body, bezel, a screen with rows of text-like strokes; ``strip`` px
    of unlit black glass along the screen's bottom; the right edge the bezel's colour if asked; the
    body's side seen ``right_side`` px wide past the right bezel (a tilt shows it)."""
    image = np.full((480, 640, 3), DESK, np.uint8)
    x, y, w, h = SCREEN
    right = x + w + BEZEL + right_side - 1
    cv2.rectangle(image, (x - BEZEL, y - BEZEL), (right, y + h + BEZEL - 1), BODY, -1)
    cv2.rectangle(image, (x, y), (x + w - 1, y + h - 1), (screen_colour,) * 3, -1)
    ink = (235, 235, 235) if screen_colour < 128 else (30, 30, 30)
    for row in range(y + 30, y + h - 40, 28):
        for col in range(x + 12, x + w - 60, 46):
            cv2.rectangle(image, (col, row), (col + 34, row + 7), ink, -1)
    if strip:
        cv2.rectangle(image, (x, y + h - strip), (x + w - 1, y + h - 1), (8, 8, 8), -1)
    if invisible_right:
        cv2.rectangle(image, (x + w - 20, y), (x + w - 1, y + h - 1), BODY, -1)
    rng = np.random.default_rng(0)
    noisy = image.astype(np.float32) + rng.normal(0, 2.0, image.shape)
    return np.asarray(cv2.GaussianBlur(np.clip(noisy, 0, 255), (0, 0), 0.8), dtype=np.uint8)


def corners(x: float, y: float, w: float, h: float) -> np.ndarray:
    return np.array([[x, y], [x + w, y], [x + w, y + h], [x, y + h]], np.float64)


def test_the_screen_edge_is_the_bezels_inner_edge_not_the_body_outline() -> None:
    image = draw_device(200)
    x, y, w, h = SCREEN
    body = corners(x - BEZEL, y - BEZEL, w + 2 * BEZEL, h + 2 * BEZEL)
    fitted = fit_screen_in_body(_value_float(image), body, 48)
    assert fitted is not None
    quad, evidence = fitted
    assert np.abs(quad - corners(x, y, w, h)).max() < 1.0
    assert evidence > 0.7


def test_a_weaker_line_crossing_a_blurred_edge_is_its_flank() -> None:
    u = np.linspace(-80.0, 80.0, 33)  # along the side
    edge = _Line(-8.0, 0.0, 67.0, -1)
    # tilted 3 degrees, it crosses the edge 44 px from the side's middle (seed 0 #133, the arm over it)
    assert _flank_of(_Line(-5.7, -0.0524, 29.0, -1), edge, u)
    assert not _flank_of(_Line(-5.7, -0.0524, 40.0, -1), edge, u)  # over half as strong: an edge itself
    assert not _flank_of(_Line(-5.7, -0.0524, 29.0, 1), edge, u)  # rising: an edge of another kind
    assert not _flank_of(_Line(-2.0, 0.0, 29.0, -1), edge, u)  # parallel to it, never crossing


def test_an_invisible_edge_is_placed_by_the_other_sides_bezel() -> None:
    # the right 20 px of the screen show the bezel's own black: no edge there at all
    image = draw_device(60, invisible_right=True)
    x, y, w, h = SCREEN
    rough = corners(x, y, w, h) + np.array([[-5, -5], [5, -5], [5, 5], [-5, 5]], np.float64)
    fitted = fit_screen_in_body(_value_float(image), rough, 48)
    assert fitted is not None
    assert np.abs(fitted[0] - corners(x, y, w, h)).max() < 1.5


@pytest.mark.parametrize("strip", [BEZEL, 30])
def test_unlit_glass_along_a_side_is_not_screen(strip: int) -> None:
    image = draw_device(200, strip=strip)
    x, y, w, h = SCREEN
    fitted = fit_screen_in_body(
        _value_float(image), corners(x - BEZEL, y - BEZEL, w + 2 * BEZEL, h + 2 * BEZEL), 48
    )
    assert fitted is not None
    assert np.abs(fitted[0] - corners(x, y, w, h - strip)).max() < 1.0


def test_unlit_glass_lifted_by_glare_more_than_its_bezel_is_still_not_screen() -> None:
    # bench seed 0 #15, #170: a framed HMI's right end, a dark UI (50), then 30 px of unlit glass and
    # 30 px of bezel; a reflection over the side's middle lifts the glass by 22 and the bezel by 13,
    # so the glass lies 12 levels under the bezel at the ends and 3 in the middle. By its level on the
    # rows where the bezel is steady (out of the reflection's ends) against the bezel's along all of
    # them, the glass was not dark enough (27-31 px off); beside the bezel, row by row, it is
    rows, cols = np.mgrid[0:300, 0:200].astype(np.float32)
    glow = np.interp(np.clip((rows - 30.0) / 240.0, 0.0, 1.0), [0.0, 0.45, 0.7, 1.0], [0.0, 1.0, 1.0, 0.25])
    levels = np.where(
        cols < 80,
        50.0,
        np.where(cols < 110, 18.0 + 22.0 * glow, np.where(cols < 140, 30.0 + 13.0 * glow, 120.0)),
    )
    noisy = cv2.GaussianBlur(levels.astype(np.float32), (0, 0), 0.8) + np.random.default_rng(3).normal(
        0, 1.0, levels.shape
    )
    value = np.clip(noisy, 0, 255).astype(np.float32)
    scan = _scan_side(value, np.array([140.0, 30.0]), np.array([140.0, 270.0]), 80.0, 48, 0.5, 1.2)
    bezel = next(b for b in _bezels(scan, 80.0) if b.gap is not None and abs(b.gap - 30.0) < 1.0)
    strip = _unlit_strip(scan, bezel, 30.0)
    assert strip is not None
    assert abs(strip.offset - -60.0) < 1.5  # the UI's end, 60 px inside the outline


@pytest.mark.parametrize("turn_deg", [0.0, 6.0])
def test_a_fit_with_a_side_turned_past_the_tilts_tried_settles_when_fitted_again(turn_deg: float) -> None:
    # bench seed 1 #29: a rough quad with a side turned 9 degrees off the screen's (a candidate's
    # outline beside the arm) left that side turned 4 degrees, 9 px off at its end; fitted again from
    # itself the fit settles on the screen's edge (seed 0 #46 and seed 1 #169, off 9-10 px by other
    # first fits, settle too). A fit that is right stays
    image = draw_device(200)
    x, y, w, h = SCREEN
    truth = corners(x, y, w, h)
    rough = truth.copy()
    rough[2, 0] -= h * np.tan(np.radians(turn_deg))  # the right side turned about its top end
    value = _value_float(image)

    def judged(quad: np.ndarray) -> tuple[float, float, np.ndarray] | None:
        fitted = fit_screen_in_body(value, quad, 48)
        return None if fitted is None else (fitted[1], fitted[1], fitted[0])

    first = judged(rough)
    assert first is not None
    if turn_deg:
        assert np.abs(first[2] - truth).max() > 3.0  # what this test is about: the first fit is off
    assert np.abs(_settled_fit(first[2], judged) - truth).max() < 1.0


def test_a_refit_far_off_stands_only_where_a_fit_from_another_rough_found_it_too() -> None:
    # seed 0 #98: the best fit, from a rough 68 px off, kept a long side turned 18 px off at its end;
    # fitted again it settles 15 px away, where the fits from the body's outline and another
    # candidate lie too. Seed 1 #7: a right fit moved as far onto a dark UI's bar, found by nothing else
    x, y, w, h = SCREEN
    best = corners(x, y, w, h)
    best[2, 1] += 15.0
    settled = corners(x, y, w, h)

    def judged(quad: np.ndarray) -> tuple[float, float, np.ndarray] | None:
        return 0.8, 0.9, settled  # from either, the fit lands on the settled quad

    assert np.array_equal(_settled_fit(best, judged), best)
    far_away = settled + 200.0
    assert np.array_equal(_settled_fit(best, judged, [best, far_away]), best)
    assert np.array_equal(_settled_fit(best, judged, [best, far_away, settled + 1.5]), settled)
    too_far = corners(x, y, w, h)
    too_far[2, 1] += 25.0
    assert np.array_equal(_settled_fit(too_far, judged, [settled + 1.5]), too_far)


def test_a_dark_uis_margin_darker_than_its_bezel_is_screen() -> None:
    # bench seed 0 #95, seed 1 #6 #111 #186: a dark UI's own band along a side, darker than the
    # bezel, taken for unlit glass (7-14 px off); unlit glass is as wide as the housing over it,
    # about a bezel, and this band is a third of one
    image = draw_device(DARK_UI, strip=4)
    x, y, w, h = SCREEN
    fitted = fit_screen_in_body(
        _value_float(image), corners(x - BEZEL, y - BEZEL, w + 2 * BEZEL, h + 2 * BEZEL), 48
    )
    assert fitted is not None
    assert np.abs(fitted[0] - corners(x, y, w, h)).max() < 1.0


def test_a_light_uis_long_side_keeps_its_clear_edge_past_the_bodys_side_seen_beyond_its_bezel() -> None:
    # bench seed 1 #176: a tilt shows the body's side past one long side's bezel, so its band is 1.3x
    # the others'; a dark UI's margin would be taken for such a band, a light UI's lit page is not
    side = round(0.6 * BEZEL)
    image = draw_device(200, right_side=side)
    x, y, w, h = SCREEN
    body = corners(x - BEZEL, y - BEZEL, w + 2 * BEZEL + side, h + 2 * BEZEL)
    fitted = fit_screen_in_body(_value_float(image), body, 48)
    assert fitted is not None
    assert np.abs(fitted[0] - corners(x, y, w, h)).max() < 1.0


@pytest.mark.parametrize("kept", ["top", "bottom"])
def test_a_dark_ui_cut_short_at_its_own_boundary_is_extended_to_the_body(kept: str) -> None:
    # the part of a dark screen taken for the screen: its sides on the screen's edges but one, which
    # lies across the UI (a bar's or card's boundary)
    image = draw_device(DARK_UI)
    x, y, w, h = SCREEN
    part = corners(x, y, w, 0.4 * h) if kept == "top" else corners(x, y + 0.6 * h, w, 0.4 * h)
    extended = extend_to_body(_value_float(image), part, 48)
    assert extended is not None
    assert np.abs(extended - corners(x, y, w, h)).max() < 2.0


def test_a_dark_ui_with_an_empty_part_as_dark_as_its_housing_is_extended_over_it() -> None:
    # bench seed 0 #114: below its cards a dark UI shows nothing, 3 levels under the housing and as
    # uniform, 175 px up to the body's outline (the other sides' bezels are 19 px): no chin is that
    # wide, and unlit glass is black
    image = draw_device(BODY[0] + 2)
    x, y, w, h = SCREEN
    empty = (x, round(y + 0.4 * h), x + w - 1, y + h - 1)
    cv2.rectangle(image, empty[:2], empty[2:], (BODY[0] - 3,) * 3, -1)
    part = corners(x, y, w, 0.4 * h)
    extended = extend_to_body(_value_float(image), part, 48)
    assert extended is not None
    assert np.abs(extended - corners(x, y, w, h)).max() < 2.0


def test_a_light_ui_cut_short_is_extended_to_its_body_lying_on_paper() -> None:
    # the light below a bar taken for the screen (the arm cut the rest off); beyond the body's bottom
    # outline lies a sheet of paper, not the desk the other sides' outlines border on
    image = draw_device(200)
    x, y, w, h = SCREEN
    cv2.rectangle(image, (x - 60, y + h + BEZEL), (x + w + 60, 479), (240, 240, 240), -1)
    part = corners(x, y, w, 0.4 * h)
    extended = extend_to_body(_value_float(image), part, 48)
    assert extended is not None
    assert np.abs(extended - corners(x, y, w, h)).max() < 2.0


def test_a_screen_found_whole_is_not_extended() -> None:
    x, y, w, h = SCREEN
    assert extend_to_body(_value_float(draw_device(DARK_UI)), corners(x, y, w, h), 48) is None


def test_a_screen_beside_paper_is_not_extended_to_a_dark_object_beyond_it() -> None:
    # the body's left outline borders on a sheet of paper, and past the paper lies a dark notebook on
    # the desk: its far outline rises from a housing-dark band onto the desk like a body's would
    image = draw_device(200)
    x, y, w, h = SCREEN
    cv2.rectangle(image, (110, y - 40), (x - BEZEL - 1, y + h + 40), (240, 240, 240), -1)
    cv2.rectangle(image, (20, y - 40), (109, y + h + 40), BODY, -1)
    assert extend_to_body(_value_float(image), corners(x, y, w, h), 48) is None


def test_a_screen_is_not_extended_over_unlit_glass() -> None:
    # 80 px of black glass below the lit screen, then the bezel: as uniform as housing, not screen
    image = draw_device(DARK_UI, strip=80)
    x, y, w, h = SCREEN
    assert extend_to_body(_value_float(image), corners(x, y, w, h - 80), 48) is None


def test_detect_screen_finds_the_drawn_device() -> None:
    image = draw_device(200)
    detection = detect_screen(image)
    assert detection.found
    x, y, w, h = SCREEN
    found = np.asarray(detection.corners_px)
    error = min(np.abs(np.roll(found, k, 0) - corners(x, y, w, h)).max() for k in range(4))
    assert error < 1.0


def test_text_lines_run_along_the_rows_of_an_upright_screen() -> None:
    image = draw_device(200)
    x, y, w, h = SCREEN
    screen = np.ascontiguousarray(image[y : y + h, x : x + w])
    assert text_line_mass(screen) > 2 * text_line_mass(np.ascontiguousarray(np.rot90(screen)))


def test_a_landscape_screen_keeps_its_text_horizontal() -> None:
    image = np.ascontiguousarray(np.rot90(draw_device(200)))  # the device turned: its text vertical
    x, y, w, h = SCREEN
    # np.rot90 takes (x, y) to (y, 639 - x): the screen spans columns y..y+h, rows 640-x-w..640-x
    quad = corners(y, 640 - x - w, h, w)
    oriented = choose_orientation(image, quad, ScreenConfig())
    top = oriented[1] - oriented[0]
    # the screen's top side runs along the text, which is vertical in this image
    assert abs(top[1]) > abs(top[0])


def test_a_configured_orientation_overrides_the_text_lines() -> None:
    image = draw_device(200)  # portrait, its text along the rows
    x, y, w, h = SCREEN
    for orientation, top_is_long in (("portrait", False), ("landscape", True)):
        oriented = choose_orientation(image, corners(x, y, w, h), ScreenConfig(orientation=orientation))
        top, left = np.linalg.norm(oriented[1] - oriented[0]), np.linalg.norm(oriented[3] - oriented[0])
        assert bool(top > left) == top_is_long


def draw_sparse_panel() -> np.ndarray:
    """An HMI-like page filled from the top: an app bar and three rows, blank below. The rows' labels
    end at a common right margin (values, or a right-to-left UI), which the left-margin cue
    (``alignment_score``) reads as upside down."""
    image = np.full((320, 480, 3), 236, np.uint8)
    cv2.rectangle(image, (0, 0), (479, 30), (180, 60, 40), -1)
    cv2.rectangle(image, (360, 10), (440, 20), (255, 255, 255), -1)
    for row in (50, 80, 110):
        cv2.rectangle(image, (464 - 40 - row, row), (464, row + 8), (40, 40, 40), -1)
        cv2.line(image, (0, row + 20), (479, row + 20), (200, 200, 200), 1)
    return image


def test_a_ui_filled_from_the_top_is_top_heavy() -> None:
    panel = draw_sparse_panel()
    assert top_heaviness(panel) > 0.5
    assert top_heaviness(np.ascontiguousarray(panel[::-1, ::-1])) < -0.5


def test_an_unsure_reading_is_tipped_by_where_the_ui_lies() -> None:
    # the panel photographed upside down: an unsure text reading (0.5 both ways) leaves the layout
    # to decide, and the rotation that puts the app bar at the top wins (left margins alone lose)
    image = np.full((480, 640, 3), DESK, np.uint8)
    image[80:400, 80:560] = draw_sparse_panel()[::-1, ::-1]
    quad = corners(80, 80, 480, 320)
    oriented = choose_orientation(image, quad, ScreenConfig(), up_scorer=lambda _: 0.5)
    assert np.abs(oriented[0] - [560, 400]).max() < 1.0  # the screen's top-left is the photo's bottom-right
    by_margins = choose_orientation(image, quad, ScreenConfig())  # no scorer: left margins decide
    assert np.abs(by_margins[0] - [80, 80]).max() < 1.0


def test_a_camera_cutout_marks_the_top_whatever_the_layout_says() -> None:
    # the panel filled from its bottom (a chat's latest messages), the camera's notch at its top: an
    # unsure reading would leave the layout to put the top at the photo's bottom; the notch decides
    panel = np.ascontiguousarray(draw_sparse_panel()[::-1, ::-1])
    cv2.rectangle(panel, (190, 0), (290, 14), (0, 0, 0), -1)
    image = np.full((480, 640, 3), DESK, np.uint8)
    image[80:400, 80:560] = panel
    quad = corners(80, 80, 480, 320)
    oriented = choose_orientation(image, np.roll(quad, 2, axis=0), ScreenConfig(), up_scorer=lambda _: 0.5)
    assert np.abs(oriented[0] - [80, 80]).max() < 1.0


def test_a_camera_cutout_tells_the_axis_of_a_screen_with_no_text_lines() -> None:
    # a dark phone screen with no text (a lock screen), the arm's stripe down it: its rows are seldom
    # blank, so the layout cue would call it landscape; the punch hole at its top edge says portrait
    panel = np.full((480, 240, 3), (60, 35, 30), np.uint8)
    cv2.circle(panel, (120, 14), 7, (0, 0, 0), -1)
    cv2.line(panel, (70, 70), (150, 440), (150, 150, 150), 28)
    image = np.full((640, 640, 3), DESK, np.uint8)
    image[80:560, 200:440] = panel
    quad = corners(200, 80, 240, 480)
    for up_scorer in (None, lambda _: 0.5):
        oriented = choose_orientation(image, np.roll(quad, 1, axis=0), ScreenConfig(), up_scorer=up_scorer)
        assert np.abs(oriented[0] - [200, 80]).max() < 1.0


def draw_dark_device_with_a_faint_screen_edge() -> np.ndarray:
    """A dark UI (dim text on near-black) whose edge fades softly into the black bezel: the fall
    from screen to bezel is ~1.6 grey levels per px, below what a lit screen's edge shows."""
    image = np.full((480, 640, 3), DESK, np.float32)
    x, y, w, h = SCREEN
    cv2.rectangle(image, (x - BEZEL, y - BEZEL), (x + w + BEZEL - 1, y + h + BEZEL - 1), BODY, -1)
    screen = np.zeros((480, 640), np.float32)
    cv2.rectangle(screen, (x, y), (x + w - 1, y + h - 1), 1.0, -1)
    soft = cv2.GaussianBlur(screen, (0, 0), 4.0) * (cv2.dilate(screen, np.ones((15, 15), np.uint8)) > 0)
    lit = np.full((480, 640), 40.0, np.float32)
    for row in range(y + 30, y + h - 40, 28):
        for col in range(x + 12, x + w - 60, 46):
            cv2.rectangle(lit, (col, row), (col + 34, row + 7), 70.0, -1)
    image = image * (1 - soft[..., None]) + lit[..., None] * soft[..., None]
    noisy = image + np.random.default_rng(0).normal(0, 1.0, image.shape)
    return np.asarray(np.clip(noisy, 0, 255), dtype=np.uint8)


def test_a_dark_uis_faint_edge_against_its_bezel_is_the_screen_edge() -> None:
    image = draw_dark_device_with_a_faint_screen_edge()
    x, y, w, h = SCREEN
    body = corners(x - BEZEL, y - BEZEL, w + 2 * BEZEL, h + 2 * BEZEL)
    fitted = fit_screen_in_body(_value_float(image), body, 48)
    assert fitted is not None
    # the soft edge's steepest fall is at the screen's boundary
    assert np.abs(fitted[0] - corners(x, y, w, h)).max() < 2.0


def draw_dark_device_under_glare(peak: float) -> np.ndarray:
    """A dark UI (dim text on a dark grey) in a black body, a room light's reflection on the glass
    over its right side: a soft blob adding up to ``peak`` grey levels to bezel and screen alike."""
    image = np.full((480, 640), DESK[0], np.float32)
    x, y, w, h = SCREEN
    cv2.rectangle(image, (x - BEZEL, y - BEZEL), (x + w + BEZEL - 1, y + h + BEZEL - 1), BODY[0], -1)
    cv2.rectangle(image, (x, y), (x + w - 1, y + h - 1), 40.0, -1)
    for row in range(y + 30, y + h - 40, 28):
        for col in range(x + 12, x + w - 60, 46):
            cv2.rectangle(image, (col, row), (col + 34, row + 7), 80.0, -1)
    glass = np.zeros(image.shape, np.float32)
    cv2.rectangle(glass, (x - BEZEL, y - BEZEL), (x + w + BEZEL - 1, y + h + BEZEL - 1), 1.0, -1)
    rows, cols = np.mgrid[: image.shape[0], : image.shape[1]]
    blob = peak * np.exp(-((cols - (x + w + BEZEL / 2)) ** 2 + (rows - (y + h / 2)) ** 2) / (2 * 70.0**2))
    noisy = image + blob * glass + np.random.default_rng(0).normal(0, 1.5, image.shape)
    grey = np.asarray(cv2.GaussianBlur(np.clip(noisy, 0, 255), (0, 0), 0.8), np.uint8)
    return np.repeat(grey[..., None], 3, axis=2)


@pytest.mark.parametrize("peak", [30.0, 55.0])
def test_a_bezel_lifted_by_glare_over_a_dark_uis_light_is_still_the_bezel(peak: float) -> None:
    # the right bezel's middle is brighter than half the dim UI's light; its ends, out of the glare,
    # are not
    image = draw_dark_device_under_glare(peak)
    x, y, w, h = SCREEN
    body = corners(x - BEZEL, y - BEZEL, w + 2 * BEZEL, h + 2 * BEZEL)
    fitted = fit_screen_in_body(_value_float(image), body, 48)
    assert fitted is not None
    assert np.abs(fitted[0] - corners(x, y, w, h)).max() < 1.0


def draw_blurred_device_with_a_thin_chin(chin: int) -> np.ndarray:
    """A dim UI (grey 88, a few dimmer-than-white strokes) in a black body with a ``chin`` px bezel at
    the bottom, on a bright desk, photographed out of focus (blur sigma 3 px): the thin bezel's band
    is lifted over the 52 a bezel of a screen this dim (its light at 94) may reach."""
    image = np.full((480, 640, 3), 160, np.uint8)
    x, y, w, h = SCREEN
    cv2.rectangle(image, (x - BEZEL, y - BEZEL), (x + w + BEZEL - 1, y + h + chin - 1), (30, 30, 30), -1)
    cv2.rectangle(image, (x, y), (x + w - 1, y + h - 1), (88, 88, 88), -1)
    for row in range(y + 30, y + h - 40, 40):
        cv2.rectangle(image, (x + 12, row), (x + 70, row + 6), (140, 140, 140), -1)
    noisy = image.astype(np.float32) + np.random.default_rng(0).normal(0, 2.0, image.shape)
    return np.asarray(cv2.GaussianBlur(np.clip(noisy, 0, 255), (0, 0), 3.0), dtype=np.uint8)


@pytest.mark.parametrize("chin", [6, 7])
def test_a_thin_bezel_the_blur_lifts_between_a_lit_screen_and_a_bright_desk_is_the_bezel(chin: int) -> None:
    # seed 1 #147: a phone's 8 px short bezel at 65 between its nav bar (88) and a yellow desk (155),
    # its long bezels at 35; without that side no bezel width agrees and nothing is found
    image = draw_blurred_device_with_a_thin_chin(chin)
    x, y, w, h = SCREEN
    body = corners(x - BEZEL, y - BEZEL, w + 2 * BEZEL, h + BEZEL + chin)
    fitted = fit_screen_in_body(_value_float(image), body, 48)
    assert fitted is not None
    # the blur of a band this thin pulls its edges a px or so
    assert np.abs(fitted[0] - corners(x, y, w, h)).max() < 2.0


def _inset_quad(body: np.ndarray, insets: tuple[float, float, float, float]) -> np.ndarray:
    """``body`` (an axis-aligned rectangle, clockwise from top left) with its top, right, bottom and
    left sides moved in by ``insets`` shares of its size."""
    size = float(np.sqrt(abs(polygon_area(body))))
    top, right, bottom, left = (size * i for i in insets)
    (x0, y0), (x1, y1) = body[0], body[2]
    return corners(x0 + left, y0 + top, x1 - right - x0 - left, y1 - bottom - y0 - top)


@pytest.mark.parametrize(
    ("insets", "inside"),
    [
        ((0.035, 0.04, 0.038, 0.033), True),  # a phone's thin bezel
        ((0.08, 0.08, 0.08, 0.08), True),  # an HMI's thick one (0.08 of its size: 12 mm on 176 mm)
        ((0.08, 0.17, 0.08, 0.08), True),  # the same with its housing over one side of the panel
        ((0.03, 0.15, 0.03, 0.03), True),  # a thin bezel with a housing over one side
        ((0.13, 0.03, 0.12, 0.125), False),  # a UI region, not the bezel's width from every side
        ((0.08, 0.25, 0.08, 0.08), False),  # no bezel is that wide
        ((0.04, -0.06, 0.04, 0.04), False),  # running out over the desk
    ],
)
def test_a_screen_fitted_in_a_body_lies_a_bezels_width_inside_it(
    insets: tuple[float, float, float, float], inside: bool
) -> None:
    body = corners(100, 50, 300, 460)
    assert _bezel_inside(body, _inset_quad(body, insets)) is inside


def test_the_desk_between_a_screen_and_a_dark_object_is_no_part_of_the_screen() -> None:
    image = draw_device(200)
    x, y, w, h = SCREEN
    cv2.rectangle(image, (20, y), (140, y + h), BODY, -1)  # a dark slab on the desk beside the device
    value = np.asarray(cv2.cvtColor(image, cv2.COLOR_BGR2GRAY), np.uint8)
    edges = np.asarray(cv2.Canny(cv2.GaussianBlur(value, (3, 3), 0), 40, 120), np.uint8)
    screen = corners(x, y, w, h)
    grown = corners(140, y, x + w - 140, h)  # the screen grown across the desk to the slab
    assert _desk_between(value, edges, grown, screen)
    # a light card on a dark UI: what lies between the card and the screen around it is the dark UI
    dark = draw_device(18)
    x0, y0 = x + 40, y + 80
    cv2.rectangle(dark, (x0, y0), (x0 + 120, y0 + 90), (230, 230, 230), -1)
    value = np.asarray(cv2.cvtColor(dark, cv2.COLOR_BGR2GRAY), np.uint8)
    edges = np.asarray(cv2.Canny(cv2.GaussianBlur(value, (3, 3), 0), 40, 120), np.uint8)
    assert not _desk_between(value, edges, screen, corners(x0, y0, 120, 90))


PANEL_BODY = corners(200, 40, 240, 400)
PANEL_BEZEL = 24


def draw_dark_device_showing_its_panel_edge(housing: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A dark UI exactly as dark as its bezel, around a lighter card 16 px in from the panel's edge,
    and between the two the panel's unlit border: a 1-px line 6 levels darker (3 once blurred); the
    photo, the panel's corners and the card's. ``housing``: px of housing over the panel's bottom,
    which hide the line there."""
    image = np.full((480, 640), float(DESK[0]), np.float32)
    (x0, y0), (x1, y1) = PANEL_BODY[0].astype(int), PANEL_BODY[2].astype(int)
    cv2.rectangle(image, (x0, y0), (x1 - 1, y1 - 1), 30.0, -1)
    px0, py0, px1, py1 = x0 + PANEL_BEZEL, y0 + PANEL_BEZEL, x1 - PANEL_BEZEL, y1 - PANEL_BEZEL - housing
    cv2.rectangle(image, (px0 - 1, py0 - 1), (px1, py1), 24.0, 1)
    if housing:
        cv2.rectangle(image, (px0 - 1, py1 - 1), (px1, py1 + 1), 30.0, -1)
    margin = 16
    cv2.rectangle(image, (px0 + margin, py0 + margin), (px1 - margin - 1, py1 - margin - 1), 60.0, -1)
    for row in range(py0 + margin + 20, py1 - margin - 20, 26):
        cv2.rectangle(image, (px0 + margin + 12, row), (px0 + margin + 120, row + 7), 110.0, -1)
    noisy = image + np.random.default_rng(0).normal(0, 1.5, image.shape)
    grey = np.asarray(cv2.GaussianBlur(np.clip(noisy, 0, 255), (0, 0), 0.8), np.uint8)
    panel = corners(px0, py0, px1 - px0, py1 - py0)
    card = corners(px0 + margin, py0 + margin, px1 - px0 - 2 * margin, py1 - py0 - 2 * margin)
    return np.repeat(grey[..., None], 3, axis=2), panel, card


def test_a_dark_ui_as_dark_as_its_bezel_is_found_by_its_panels_edge() -> None:
    # the card's outline, 16 px inside the panel on every side, is as good a bezel as the real one
    image, panel, card = draw_dark_device_showing_its_panel_edge()
    detection = detect_screen(image)
    assert detection.found
    found = np.asarray(detection.corners_px)
    assert min(float(np.abs(np.roll(found, k, 0) - panel).max()) for k in range(4)) < 1.5, found
    moved = panel_edge_quad(_value_float(image), PANEL_BODY, card, 48)
    assert moved is not None
    assert np.abs(moved - panel).max() < 1.5


def test_a_side_under_a_housing_keeps_its_place_when_the_panels_edge_is_moved() -> None:
    image, panel, _ = draw_dark_device_showing_its_panel_edge(housing=30)
    moved = panel_edge_quad(_value_float(image), PANEL_BODY, panel, 48)
    assert moved is not None
    assert np.abs(moved - panel).max() < 1.5
    # without a screen found to keep a side of, the side is put as far in as the others
    placed = panel_edge_quad(_value_float(image), PANEL_BODY, None, 48)
    assert placed is not None
    assert abs(placed[2, 1] - (panel[2, 1] + 30)) < 1.5


@pytest.mark.parametrize("screen_colour", [200, DARK_UI])
def test_a_lit_screens_edge_is_no_panel_edge(screen_colour: int) -> None:
    # the bezel between a screen lighter than it and the desk is a dark band between two rises
    x, y, w, h = SCREEN
    body = corners(x - BEZEL, y - BEZEL, w + 2 * BEZEL, h + 2 * BEZEL)
    assert panel_edge_quad(_value_float(draw_device(screen_colour)), body, None, 48) is None


BLACK_UI = 18  # a dark theme's background darker than the housing (24)


def test_a_dark_ui_darker_than_its_bezel_steps_down_at_the_panels_edge_beside_a_screen_found() -> None:
    x, y, w, h = SCREEN
    body = corners(x - BEZEL, y - BEZEL, w + 2 * BEZEL, h + 2 * BEZEL)
    value = _value_float(draw_device(BLACK_UI))
    found = panel_edge_quad(value, body, corners(x + 20, y + 20, w - 40, h / 2), 48)
    assert found is not None
    assert np.abs(found - corners(x, y, w, h)).max() < 1.5, found
    # with no screen found, a panel that is off (as dark) steps down from its bezel as well
    assert panel_edge_quad(value, body, None, 48) is None


@pytest.mark.parametrize("strip", [BEZEL, 30])
def test_a_step_into_unlit_glass_is_no_panel_edge_and_the_lit_screen_keeps_its_side(strip: int) -> None:
    # a housing over the panel's bottom: from the bezel down into unlit glass darker than the UI
    # (seed 0 #50, a framed HMI); its other sides step down into the UI
    image = draw_device(BLACK_UI, strip=strip)
    x, y, w, h = SCREEN
    body = corners(x - BEZEL, y - BEZEL, w + 2 * BEZEL, h + 2 * BEZEL)
    lit = corners(x, y, w, h - strip)
    found = panel_edge_quad(_value_float(image), body, lit, 48)
    assert found is not None
    assert np.abs(found - lit).max() < 1.5, found


def test_a_step_is_the_panels_edge_only_from_the_bezel_into_the_ui_the_other_sides_show() -> None:
    into_the_ui = _PanelEdge(26.0, True, 21.0, 25.0)
    line = _PanelEdge(27.0, False, 25.0, 25.0)
    from_glare = _PanelEdge(26.0, True, 33.8, 44.9)  # a UI's boundary under glare (seed 0 #70)
    into_unlit_glass = _PanelEdge(27.3, True, 13.8, 26.8)  # a housing's edge (seed 0 #50)
    assert _stepping_into_the_ui((into_the_ui, into_the_ui, into_the_ui, None)) == (
        into_the_ui,
        into_the_ui,
        into_the_ui,
        None,
    )
    assert _stepping_into_the_ui((line, line, from_glare, line)) == (line, line, None, line)
    assert _stepping_into_the_ui((into_the_ui, into_unlit_glass, into_the_ui, into_the_ui)) == (
        into_the_ui,
        None,
        into_the_ui,
        into_the_ui,
    )


@pytest.mark.parametrize(("out_in_the_bezel", "moved"), [(4, True), (BEZEL // 2 + 2, False)])
def test_a_screen_found_in_part_moves_to_the_panels_edge_unless_far_out_in_the_bezel(
    out_in_the_bezel: int, moved: bool
) -> None:
    # the upper half of the screen, its left side fitted a little out in the bezel (seed 0 #86: a
    # bright button across a black UI, its edge taken for the screen's)
    image = draw_device(BLACK_UI)
    x, y, w, h = SCREEN
    body = corners(x - BEZEL, y - BEZEL, w + 2 * BEZEL, h + 2 * BEZEL)
    part = corners(x - out_in_the_bezel, y, w + out_in_the_bezel, h / 2)
    area = float(image.shape[0] * image.shape[1])
    result = _out_to_panel_edge(_value_float(image), part, [body], area, ScreenConfig())
    if moved:
        assert np.abs(result - corners(x, y, w, h)).max() < 1.5, result
    else:
        assert result is part


def test_a_screens_body_outline_is_found_around_it_with_one_side_in_shadow() -> None:
    # the body around a found screen, from the screen itself: the nearest rise to the desk outside
    # each side; the arm's shadow darkening the desk along one side hides that side's, which is put
    # as far out as the other three; with two hidden there is no outline
    image = draw_device(200)
    x, y, w, h = SCREEN
    screen, body = corners(x, y, w, h), corners(x - BEZEL, y - BEZEL, w + 2 * BEZEL, h + 2 * BEZEL)
    outline = _outline_around(_value_float(image), screen, 48)
    assert outline is not None and np.abs(outline - body).max() < 1.5
    cv2.rectangle(image, (x + w + BEZEL, 0), (639, 479), BODY, -1)  # the desk right of it in shadow
    outline = _outline_around(_value_float(image), screen, 48)
    assert outline is not None and np.abs(outline - body).max() < 1.5
    cv2.rectangle(image, (0, y + h + BEZEL), (639, 479), BODY, -1)  # and below it
    assert _outline_around(_value_float(image), screen, 48) is None


def draw_dark_hmi_with_a_dim_status_bar(
    status: int, blur: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A landscape HMI in a wide bezel (28 px) showing a dark UI: along its top a status bar 5 px
    high only ``status`` levels over the bezel, then the app bar and the page, much lighter. Returns
    the photo, the screen and the body."""
    x, y, w, h, bezel = 150, 90, 360, 240, 28
    image = np.full((480, 640, 3), DESK, np.uint8)
    cv2.rectangle(image, (x - bezel, y - bezel), (x + w + bezel - 1, y + h + bezel - 1), BODY, -1)
    cv2.rectangle(image, (x, y), (x + w - 1, y + h - 1), (57, 57, 57), -1)
    cv2.rectangle(image, (x, y), (x + w - 1, y + 4), (BODY[0] + status,) * 3, -1)
    for row in range(y + 30, y + h - 30, 24):
        for col in range(x + 12, x + w - 60, 46):
            cv2.rectangle(image, (col, row), (col + 34, row + 6), (150, 150, 150), -1)
    noisy = image.astype(np.float32) + np.random.default_rng(0).normal(0, 2.0, image.shape)
    photo = np.asarray(cv2.GaussianBlur(np.clip(noisy, 0, 255), (0, 0), blur), dtype=np.uint8)
    return photo, corners(x, y, w, h), corners(x - bezel, y - bezel, w + 2 * bezel, h + 2 * bezel)


@pytest.mark.parametrize(("status", "blur"), [(7, 0.8), (7, 1.5), (10, 1.5)])
def test_a_dark_uis_dim_status_bar_is_screen_not_bezel(status: int, blur: float) -> None:
    # the status bar's own edge against the bezel is faint, the app bar's below it clear: a band
    # from there to the outline holds the status bar, brighter than the bezel beyond it, so the
    # screen's edge lies the bezel's width (the other sides') inside the outline, not the strip in
    image, screen, body = draw_dark_hmi_with_a_dim_status_bar(status, blur)
    fitted = fit_screen_in_body(_value_float(image), body, 48)
    assert fitted is not None and np.abs(fitted[0] - screen).max() < 1.0


def draw_dark_hmi_with_a_margin_as_dark_as_its_bezel(
    bars: bool, arm: bool = False
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A landscape HMI in a wide bezel (28 px) showing a dark UI whose page ends 14 px before the
    screen's right edge: that margin is the bezel's colour, and its status bar (top) and tab bar
    (bottom) run across it to the edge, if ``bars``; the arm's lit stripe ends over the right bezel
    if ``arm``. Returns the photo, the screen and the body."""
    x, y, w, h, bezel, margin = 150, 90, 360, 240, 28, 14
    image = np.full((480, 640, 3), DESK, np.uint8)
    cv2.rectangle(image, (x - bezel, y - bezel), (x + w + bezel - 1, y + h + bezel - 1), BODY, -1)
    cv2.rectangle(image, (x, y), (x + w - margin - 1, y + h - 1), (57, 57, 57), -1)
    for row in range(y + 40, y + h - 50, 24):
        for col in range(x + 12, x + w - 70, 46):
            cv2.rectangle(image, (col, row), (col + 34, row + 6), (150, 150, 150), -1)
    bar_ends = x + w - 1 if bars else x + w - margin - 1
    cv2.rectangle(image, (x, y), (bar_ends, y + 13), (BODY[0] + 20,) * 3, -1)
    cv2.rectangle(image, (x, y + h - 30), (bar_ends, y + h - 1), (BODY[0] + 16,) * 3, -1)
    if arm:
        cv2.rectangle(image, (x + w - 60, y + 100), (x + w + 10, y + 118), (95, 95, 95), -1)
    noisy = image.astype(np.float32) + np.random.default_rng(0).normal(0, 2.0, image.shape)
    photo = np.asarray(cv2.GaussianBlur(np.clip(noisy, 0, 255), (0, 0), 1.2), dtype=np.uint8)
    return photo, corners(x, y, w, h), corners(x - bezel, y - bezel, w + 2 * bezel, h + 2 * bezel)


def test_a_dark_uis_margin_crossed_by_its_bars_is_screen_not_a_chin() -> None:
    # the right side's band (margin and bezel, 42 px) is wider than the other sides' 28 px, and a short
    # side's may be a chin; but the status and tab bars light it where they cross it, and the bezel
    # beyond stays dark there: the screen's edge lies the bezel's width inside the outline
    image, screen, body = draw_dark_hmi_with_a_margin_as_dark_as_its_bezel(bars=True)
    fitted = fit_screen_in_body(_value_float(image), body, 48)
    assert fitted is not None and np.abs(fitted[0] - screen).max() < 1.5
    # without bars across it the margin is as uniform as a chin; the arm's stripe, ending over the
    # bezel, lights the margin but lifts the bezel beyond it too: the page's edge is the screen's
    for arm in (False, True):
        image, screen, body = draw_dark_hmi_with_a_margin_as_dark_as_its_bezel(bars=False, arm=arm)
        fitted = fit_screen_in_body(_value_float(image), body, 48)
        assert fitted is not None
        assert np.abs(fitted[0][[1, 2], 0] - (screen[1, 0] - 14)).max() < 1.5


def draw_dark_ui_in_its_unlit_border(
    ui: int,
    bezel: int,
    line: int,
    desk: int = DESK[0],
    top_margin: tuple[int, int] = (0, 0),
) -> tuple[np.ndarray, np.ndarray]:
    """A UI of grey ``ui`` ringed by the panel's unlit border, a ``line``-grey line 1 px wide, in a
    bezel of grey ``bezel``, on a ``desk``-grey desk; the UI's top ``top_margin[0]`` px are its
    margin, of grey ``top_margin[1]``. Drawn at 4x and averaged down, blurred as a webcam's photo is.
    Returns the photo and the corners of the line's centre (pixel centres at integers)."""
    k = 4
    x, y, w, h = SCREEN
    big = np.full((480 * k, 640 * k), float(desk), np.float32)

    def screen_grown_by(grow: int, grey: int) -> None:  # ``grow`` px of the 4x drawing
        x0, y0, x1, y1 = k * x - grow, k * y - grow, k * (x + w) + grow, k * (y + h) + grow
        cv2.rectangle(big, (x0, y0), (x1 - 1, y1 - 1), grey, -1)

    screen_grown_by(k * BEZEL, bezel)
    screen_grown_by(k, line)
    screen_grown_by(0, ui)
    big[k * y : k * (y + top_margin[0]), k * x : k * (x + w)] = top_margin[1]
    for row in range(y + 30, y + h - 40, 28):
        for col in range(x + 12, x + w - 60, 46):
            cv2.rectangle(big, (k * col, k * row), (k * (col + 34) - 1, k * (row + 7) - 1), 90.0, -1)
    small = cv2.resize(big, (640, 480), interpolation=cv2.INTER_AREA)
    noisy = cv2.GaussianBlur(small, (0, 0), 1.0) + np.random.default_rng(0).normal(0, 1.0, small.shape)
    grey = np.asarray(np.clip(noisy, 0, 255), np.uint8)
    return np.repeat(grey[..., None], 3, axis=2), corners(x - 1, y - 1, w + 1, h + 1)


def _side_offsets(quad: np.ndarray, screen: np.ndarray) -> np.ndarray:
    """How far each corner of ``quad`` lies outside ``screen``'s side through it (two per side)."""
    offsets = []
    for i in range(4):
        a, b = screen[i], screen[(i + 1) % 4]
        tangent = (b - a) / np.linalg.norm(b - a)
        outward = np.array([tangent[1], -tangent[0]])
        offsets += [float(np.dot(quad[i] - a, outward)), float(np.dot(quad[(i + 1) % 4] - b, outward))]
    return np.array(offsets)


def test_a_dark_ui_on_a_brighter_bezel_ends_at_its_unlit_border_not_at_the_step_up_beyond_it() -> None:
    image, screen = draw_dark_ui_in_its_unlit_border(ui=26, bezel=32, line=8)
    value = _value_float(image)
    # the strongest edge at each side is the step up from the line to the bezel, over 1.5 px outside;
    # the line's darkest lies a little toward the darker UI, within 1 px of its centre
    stepped = refine_quad(value, screen, 2.0, 48, outermost=False)
    assert stepped is not None and _side_offsets(stepped[0], screen).min() > 1.5
    assert np.abs(_side_offsets(_to_unlit_line(value, stepped[0], 48), screen)).max() < 1.0
    detection = detect_screen(image)
    assert detection.found
    found = _in_order_of(np.asarray(detection.corners_px), screen)
    assert np.abs(_side_offsets(found, screen)).max() < 1.0, _side_offsets(found, screen)


@pytest.mark.parametrize("line", [18, 22])
def test_a_side_on_a_flank_of_an_unlit_line_between_equal_levels_is_fitted_to_the_line(line: int) -> None:
    # the UI as bright as its bezel: either flank of the line may be the strongest edge, and a side
    # fitted to flank points is moved or turned; the line's darkest, sample by sample, is its centre
    image, screen = draw_dark_ui_in_its_unlit_border(ui=30, bezel=30, line=line)
    value = _value_float(image)
    inside = screen + np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]])  # every side 1 px inside
    turned = screen + np.array([[0, 1.2], [0, -0.8], [0, 0], [0, 0]])  # the top side turned
    for start in (inside, turned):
        assert np.abs(_side_offsets(_to_unlit_line(value, start, 48), screen)).max() < 0.25


@pytest.mark.parametrize(("ui", "bezel"), [(26, 32), (200, 24)], ids=["dark-ui", "light-ui"])
def test_a_screen_edge_with_no_unlit_line_beside_it_stays(ui: int, bezel: int) -> None:
    # no line between the UI and its bezel: the UI reaches the unlit border's outer edge, and the step
    # there is the screen's edge, on a bezel brighter than a dark UI as on one darker than a light UI
    # (whose blurred step still falls 3 px out, but by 9 levels from 2 to 3 px: no margin, and the
    # bezel's least past it, before the desk's rise, is no unlit line)
    image, _ = draw_dark_ui_in_its_unlit_border(ui=ui, bezel=bezel, line=ui)
    x, y, w, h = SCREEN
    edge = corners(x - 1.5, y - 1.5, w + 2, h + 2)
    assert np.array_equal(_to_unlit_line(_value_float(image), edge, 48), edge)


@pytest.mark.parametrize("margin_px", [5, 8])
def test_a_dark_uis_margin_as_dark_as_its_bezel_is_screen_out_to_its_unlit_line(margin_px: int) -> None:
    # an HMI app's margin above its title bar, unlit but for the UI's background, lies a level or
    # two under its bezel: the strongest edge is the title bar's, ``margin_px`` inside the screen;
    # the unlit line past the margin is the screen's edge
    image, screen = draw_dark_ui_in_its_unlit_border(ui=60, bezel=32, line=22, top_margin=(margin_px, 30))
    value = _value_float(image)
    stepped = refine_quad(value, screen + np.array([[0, margin_px], [0, margin_px], [0, 0], [0, 0]]), 2.0, 48)
    assert stepped is not None and _side_offsets(stepped[0], screen)[:2].max() < -margin_px + 1.5
    assert np.abs(_side_offsets(_to_unlit_line(value, stepped[0], 48), screen)).max() < 1.0


def test_the_tracker_keeps_a_dark_ui_at_its_unlit_border_when_it_refines_the_edges() -> None:
    image, screen = draw_dark_ui_in_its_unlit_border(ui=26, bezel=32, line=8)
    tracker = ScreenTracker()
    assert tracker.update(image).found
    # the desk lit otherwise: the surroundings changed, the sides are refined from the last quad,
    # and the strongest edge there is the step up to the bezel
    relit, _ = draw_dark_ui_in_its_unlit_border(ui=26, bezel=32, line=8, desk=110)
    followed = tracker.update(relit)
    assert followed.found
    found = _in_order_of(np.asarray(followed.corners_px), screen)
    assert np.abs(_side_offsets(found, screen)).max() < 0.75, _side_offsets(found, screen)

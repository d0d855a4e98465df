"""Operations -> motions: structure, atomic moves, parameters, and the soft-keyboard input."""

from __future__ import annotations

import pytest

from robotest.arm.motion import (
    AtomicMove,
    MotionParams,
    NavigationLayout,
    atomic_moves,
    back,
    click,
    double_click,
    home,
    input_text,
    long_click,
    scroll,
    slide,
)
from robotest.arm.screen_map import ScreenToDesk
from robotest.clock import NS_PER_MS
from robotest.errors import ArmError, ConfigError
from robotest.geometry import DeskPoint, ScreenPoint

MAPPING = ScreenToDesk.from_placement((220.0, 0.0), (64.0, 139.0), 0.0, 8.0)
PARAMS = MotionParams()
CENTER = ScreenPoint(0.5, 0.5)


def test_atomic_moves_decompose_a_leg_into_the_six_directions() -> None:
    moves = atomic_moves(DeskPoint(200.0, 0.0, 20.0), DeskPoint(190.0, 5.0, 8.0))
    assert moves == (AtomicMove("backward", 10.0), AtomicMove("left", 5.0), AtomicMove("down", 12.0))
    assert atomic_moves(DeskPoint(1.0, 2.0, 3.0), DeskPoint(1.0, 2.0, 3.0)) == ()


def test_click_is_hover_down_hold_up() -> None:
    motion = click(MAPPING, PARAMS, CENTER)
    hover, press, lift = motion.waypoints
    assert hover.point == pytest.approx(DeskPoint(220.0, 0.0, 18.0)) and not hover.contact
    assert press.contact and press.point.z == pytest.approx(8.0 - PARAMS.touch_depth_mm)
    assert press.dwell_ns == round(PARAMS.tap_dwell_ms * NS_PER_MS)
    assert [m.direction for m in press.moves] == ["down"]
    assert press.moves[0].distance_mm == pytest.approx(PARAMS.hover_height_mm + PARAMS.touch_depth_mm)
    assert [m.direction for m in lift.moves] == ["up"] and lift.point == hover.point
    assert motion.path_mm == pytest.approx(2 * (PARAMS.hover_height_mm + PARAMS.touch_depth_mm))


def test_double_click_taps_twice_with_a_small_lift() -> None:
    motion = double_click(MAPPING, PARAMS, CENTER)
    contacts = [w for w in motion.waypoints if w.contact]
    assert len(contacts) == 2
    between = motion.waypoints[2]
    assert not between.contact and between.point.z == pytest.approx(8.0 + PARAMS.double_tap_lift_mm)
    assert between.dwell_ns == round(PARAMS.double_tap_gap_ms * NS_PER_MS)


def test_long_click_holds_for_the_long_press_time() -> None:
    params = MotionParams(long_press_ms=2000.0)
    (press,) = [w for w in long_click(MAPPING, params, CENTER).waypoints if w.contact]
    assert press.dwell_ns == 2000 * NS_PER_MS


def test_slide_drags_while_pressing() -> None:
    motion = slide(MAPPING, PARAMS, ScreenPoint(0.2, 0.5), ScreenPoint(0.8, 0.5))
    _hover, press, drag, lift = motion.waypoints
    assert press.contact and drag.contact and not lift.contact
    assert press.dwell_ns == round(PARAMS.drag_hold_ms * NS_PER_MS)
    # Screen right is the arm's right (-y) for this placement: the drag is one "right" atomic move.
    assert drag.moves == (AtomicMove("right", pytest.approx(0.6 * 64.0)),)  # type: ignore[arg-type]
    assert drag.speed_mm_s == PARAMS.drag_speed_mm_s


def test_scroll_up_strokes_from_the_bottom_to_the_top() -> None:
    up = scroll(MAPPING, PARAMS, "up")
    down = scroll(MAPPING, PARAMS, "down")
    start_up, end_up = (MAPPING.to_screen(w.point) for w in up.waypoints[1:3])
    assert start_up.y == pytest.approx(0.75) and end_up.y == pytest.approx(0.25)
    # The screen's top is forward: an upward stroke is a "forward" atomic move on the desk.
    assert [m.direction for m in up.waypoints[2].moves] == ["forward"]
    assert [m.direction for m in down.waypoints[2].moves] == ["backward"]
    with pytest.raises(ArmError, match="direction"):
        scroll(MAPPING, PARAMS, "sideways")  # type: ignore[arg-type]


def test_back_and_home_tap_the_navigation_buttons() -> None:
    layout = NavigationLayout(back=ScreenPoint(0.2, 0.95), home=ScreenPoint(0.5, 0.95))
    back_press = back(MAPPING, PARAMS, layout).waypoints[1]
    home_press = home(MAPPING, PARAMS, layout).waypoints[1]
    assert MAPPING.to_screen(back_press.point).x == pytest.approx(0.2)
    assert MAPPING.to_screen(home_press.point).y == pytest.approx(0.95)
    assert back(MAPPING, PARAMS).operation == "back"


def test_the_mapping_carries_deflection_and_scale_into_every_motion() -> None:
    turned = ScreenToDesk.from_placement((210.0, 20.0), (70.0, 150.0), 15.0, 9.0)
    press = click(turned, PARAMS, ScreenPoint(1.0, 0.0)).waypoints[1].point
    top_right = turned.corners[1]
    assert (press.x, press.y) == pytest.approx((top_right.x, top_right.y))


def test_input_taps_the_field_then_each_key_found_by_the_locator() -> None:
    keys = {"h": ScreenPoint(0.6, 0.8), "i": ScreenPoint(0.75, 0.72)}
    asked: list[str] = []

    def locate(char: str) -> ScreenPoint | None:
        asked.append(char)
        return keys.get(char)

    motions = input_text(MAPPING, PARAMS, ScreenPoint(0.5, 0.3), "hi", locate)
    field = next(motions)
    assert field.operation == "input_field" and asked == []  # the keyboard is not looked at before the tap
    typing = next(motions)
    assert asked == ["h", "i"]
    presses = [MAPPING.to_screen(w.point) for w in typing.waypoints if w.contact]
    assert [(p.x, p.y) for p in presses] == [pytest.approx((0.6, 0.8)), pytest.approx((0.75, 0.72))]
    assert next(motions, None) is None


def test_input_with_a_missing_key_stops_before_typing() -> None:
    keys = {"h": ScreenPoint(0.5, 0.8)}
    motions = input_text(MAPPING, PARAMS, ScreenPoint(0.5, 0.3), "h?", keys.get)
    next(motions)
    with pytest.raises(ArmError, match=r"no key for '\?' \(character 1 of 'h\?'\)"):
        next(motions)


def test_operations_refuse_off_screen_targets_and_bad_params() -> None:
    with pytest.raises(ArmError, match="off the screen"):
        click(MAPPING, PARAMS, ScreenPoint(1.2, 0.5))
    with pytest.raises(ConfigError, match="hover_height_mm"):
        MotionParams(hover_height_mm=0.0)
    with pytest.raises(ConfigError, match="double_tap_lift_mm"):
        MotionParams(hover_height_mm=2.0, double_tap_lift_mm=3.0)
    with pytest.raises(ArmError, match="empty"):
        next(input_text(MAPPING, PARAMS, CENTER, "", lambda _c: CENTER))

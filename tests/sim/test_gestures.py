from __future__ import annotations

from collections.abc import Sequence

from robotest.sim.gestures import GestureConfig, GestureEvent, GestureRecognizer

MS = 1_000_000


def _trace(rec: GestureRecognizer, points: Sequence[tuple[int, float, float, bool]]) -> list[GestureEvent]:
    events: list[GestureEvent] = []
    for t, x, y, down in points:
        events += rec.feed(t * MS, x, y, down)
    return events


def _press(
    t0: int, x: float, y: float, hold_ms: int, step_ms: int = 5
) -> list[tuple[int, float, float, bool]]:
    pts = [(t0 + k, x, y, True) for k in range(0, hold_ms + 1, step_ms)]
    return [*pts, (t0 + hold_ms + step_ms, x, y, False)]


def _kinds(events: list[GestureEvent]) -> list[str]:
    return [e.kind for e in events if e.kind != "down"]


def _rec() -> GestureRecognizer:
    return GestureRecognizer(GestureConfig(slop_px=20.0, double_tap_slop_px=80.0))


def test_short_press_is_a_tap_at_the_touch_down_point() -> None:
    events = _trace(_rec(), _press(0, 100, 200, 80))
    assert _kinds(events) == ["tap"]
    assert (events[-1].x, events[-1].y) == (100, 200)


def test_jitter_inside_the_slop_is_still_a_tap() -> None:
    pts = [(0, 100, 200, True), (5, 104, 203, True), (10, 98, 207, True), (15, 98, 207, False)]
    assert _kinds(_trace(_rec(), pts)) == ["tap"]


def test_two_quick_taps_make_a_double_tap_but_far_apart_do_not() -> None:
    rec = _rec()
    assert _kinds(_trace(rec, _press(0, 100, 200, 60) + _press(200, 110, 205, 60))) == ["tap", "double_tap"]
    rec = _rec()
    assert _kinds(_trace(rec, _press(0, 100, 200, 60) + _press(200, 400, 205, 60))) == ["tap", "tap"]
    rec = _rec()
    assert _kinds(_trace(rec, _press(0, 100, 200, 60) + _press(700, 100, 200, 60))) == ["tap", "tap"]


def test_long_press_fires_while_held_after_500_ms_and_no_tap_follows() -> None:
    rec = _rec()
    held = _trace(rec, [(t, 50, 50, True) for t in range(0, 700, 10)])
    assert _kinds(held) == ["long_press"] and held[-1].t_ns == 500 * MS
    assert _kinds(rec.feed(710 * MS, 50, 50, False)) == []
    short = _trace(_rec(), _press(0, 50, 50, 450))
    assert _kinds(short) == ["tap"]


def test_long_press_is_polled_without_new_samples() -> None:
    rec = _rec()
    rec.feed(0, 10, 10, True)
    assert rec.poll(499 * MS) == []
    assert [e.kind for e in rec.poll(501 * MS)] == ["long_press"]


def test_moving_beyond_the_slop_is_a_drag_then_a_swipe() -> None:
    pts = [(t, 300.0, 800.0 - t * 2, True) for t in range(0, 200, 10)] + [(200, 300.0, 400.0, False)]
    events = _trace(_rec(), pts)
    kinds = _kinds(events)
    assert kinds[-1] == "swipe" and "tap" not in kinds and set(kinds[:-1]) == {"drag"}
    swipe = events[-1]
    assert (swipe.start_x, swipe.start_y, swipe.y) == (300.0, 800.0, 400.0)
    drags = [e for e in events if e.kind == "drag"]
    assert [d.y for d in drags] == sorted((d.y for d in drags), reverse=True)  # follows the finger


def test_density_config_scales_with_pixels_per_mm() -> None:
    low, high = GestureConfig.for_density(5.0), GestureConfig.for_density(10.0)
    assert high.slop_px == 2 * low.slop_px

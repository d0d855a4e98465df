"""Device OS behaviour: crash dialog, launcher, ANR, keyboard, back/home, latency, animation, scrolling."""

from __future__ import annotations

import numpy as np

from robotest.sim.apps import check_reachability, load_app
from robotest.sim.device import SimDevice
from robotest.sim.profiles import load_profile
from tests.sim.device_driver import Driver

S = 1_000_000_000


def _device(app: str = "notes", profile: str = "phone-regular", seed: int = 0) -> tuple[SimDevice, Driver]:
    device = SimDevice(load_profile(profile), load_app(app), seed=seed)
    return device, Driver(device)


def _run(driver: Driver, target: str) -> None:
    report = check_reachability(driver.device.app)
    path = report.screen_paths.get(target) or report.bug_paths[target]
    for step in path:
        driver.step(step)


def test_crash_shows_dialog_then_launcher_and_relaunch_starts_fresh() -> None:
    device, driver = _device()
    _run(driver, "crash_pinned_save")
    truth = device.truth()
    assert truth.screen_id == "crash_dialog" and truth.crashed
    assert any(w.text == "Jotter has stopped" for w in truth.widgets)
    assert device.crash_log() == ["crash_pinned_save"]
    driver.tap_widget("crash.close")
    driver.settle()
    assert device.truth().screen_id == "launcher"
    driver.tap_widget("launcher.app")
    driver.settle()
    assert device.truth().screen_id == "notes"
    count = next(w for w in device.truth().widgets if w.widget_id == "count")
    assert count.text == "0 notes"  # the process restarted with initial state


def test_home_then_icon_resumes_where_the_app_was() -> None:
    device, driver = _device()
    driver.tap_widget("tabs[1]")
    driver.settle()
    assert device.truth().screen_id == "todo"
    driver.tap_widget("nav.home")
    driver.settle()
    assert device.truth().screen_id == "launcher" and not device.truth().crashed
    driver.tap_widget("launcher.app")
    driver.settle()
    assert device.truth().screen_id == "todo"


def test_back_pops_then_leaves_the_app_at_its_root() -> None:
    device, driver = _device()
    driver.tap_widget("new_note")
    driver.settle()
    assert device.truth().screen_id == "edit"
    driver.tap_widget("nav.back")
    driver.settle()
    assert device.truth().screen_id == "notes"
    driver.tap_widget("nav.back")
    driver.settle()
    assert device.truth().screen_id == "launcher"


def test_soft_keyboard_types_into_the_focused_input() -> None:
    device, driver = _device("banking")
    assert driver.find("key.q") is None
    driver.tap_widget("pin")
    driver.settle()
    for key in ("1", "2", "9", "DEL", "3", "4"):
        driver.tap_widget(f"key.{key}")
    driver.settle()
    pin = driver.find("pin")
    assert pin is not None and pin.text == "1234"
    driver.tap_widget("key.Done")
    driver.settle()
    assert driver.find("key.q") is None
    driver.tap_widget("unlock")
    driver.settle()
    assert device.truth().screen_id == "accounts"


def test_anr_freezes_the_screen_then_offers_wait() -> None:
    device, driver = _device("shopping")
    report = check_reachability(device.app)
    path = report.bug_paths["anr_track"]
    for step in path[:-1]:
        driver.step(step)
    driver.tap_widget("track")
    driver.settle(2 * S)  # the tap's reaction came due, the UI thread is now blocked
    assert device.truth().frozen and device.truth().screen_id == "order_detail"
    before = device.render().copy()
    driver.tap_widget("nav.back")  # dropped while frozen
    driver.settle(1 * S)
    assert np.array_equal(device.render(), before)
    driver.settle(8 * S)
    assert device.truth().screen_id == "anr_dialog" and not device.truth().frozen
    driver.tap_widget("anr.wait")
    driver.settle()
    assert device.truth().screen_id == "order_detail" and "anr_track" in device.crash_log()


def test_reaction_waits_for_the_sampled_latency_and_the_transition_animates() -> None:
    device, driver = _device("notes", seed=5)
    driver.tap_widget("new_note")
    t_tap = driver.now
    device.advance_to(t_tap + 90_000_000)  # below the 0.1 s latency floor
    assert device.truth().screen_id == "notes"
    start = device.render().copy()
    t = t_tap
    while device.truth().screen_id == "notes":
        t += 5_000_000
        device.advance_to(t)
    mid = device.render().copy()
    device.advance_to(t + round(device.profile.animation_s * S) + 1)
    assert device.settled
    end = device.render()
    assert not np.array_equal(mid, start) and not np.array_equal(mid, end)  # a cross-fade frame
    blend_error = np.abs(mid.astype(int) - (start.astype(int) + end.astype(int)) / 2).mean()
    assert blend_error < np.abs(start.astype(int) - end.astype(int)).mean()


def test_scrolling_moves_content_with_the_finger_and_reveals_rows() -> None:
    device, driver = _device("shopping")
    row0 = driver.find("products[0]")
    assert row0 is not None and driver.find("products[9]") is None
    driver.drag(360, 1200, 360, 900)
    assert driver.find("products[1]") is None  # scrolled out of the list's viewport
    moved = driver.find("products[3]")
    assert moved is not None
    # content followed the finger by exactly the drag distance
    assert moved.box_px[1] == row0.box_px[1] + 3 * 128 - 300
    driver.reveal_row("products", 9)
    driver.tap_widget("products[9]")
    driver.settle()
    assert device.truth().screen_id == "product"
    name = driver.find("name")
    assert name is not None and name.text == "Product #9"


def test_slider_drag_and_switch_drag_set_values() -> None:
    device, driver = _device("settings")
    driver.tap_widget("display_btn")
    driver.settle()
    slider = driver.find("bright")
    assert slider is not None and slider.text == "Brightness 60"
    x0, y0, x1, y1 = slider.box_px
    y = y0 + (y1 - y0) * 0.7
    driver.drag(x0 + 12 + 0.6 * (x1 - x0 - 24), y, x0 + 12 + 0.25 * (x1 - x0 - 24), y)
    driver.settle()
    slider = driver.find("bright")
    assert slider is not None and slider.text == "Brightness 25"
    switch = driver.find("dark")
    assert switch is not None
    _, sy0, sx1, sy1 = switch.box_px
    driver.drag(sx1 - 70, (sy0 + sy1) / 2, sx1 - 10, (sy0 + sy1) / 2, duration_ns=200_000_000)
    driver.settle()
    assert "display.dark:L1" in device.coverage().covered_ids


def test_long_press_and_double_tap_reach_their_handlers() -> None:
    device, driver = _device("music")
    driver.tap_widget("songs[0]")
    driver.settle()
    driver.tap_widget("like")
    driver.settle()
    driver.tap_widget("like", hold_ns=700_000_000)  # long press: no long handler, nothing happens
    driver.settle()
    covered = device.coverage().covered_ids
    assert "player.like:L1" in covered and "player.like.double:L1" not in covered
    driver.tap_widget("like")
    driver.now += 80_000_000
    driver.tap_widget("like")
    driver.settle()
    assert "player.like.double:L1" in device.coverage().covered_ids


def test_coverage_counts_like_jacoco() -> None:
    device, driver = _device("notes")
    cov = device.coverage()
    assert cov.lines_total == len(device.app.line_ids) and cov.branches_total == len(device.app.branch_ids)
    assert cov.lines_covered == 7 and cov.branches_covered == 0
    driver.tap_widget("tabs[1]")
    driver.settle()
    driver.tap_widget("add_todo")
    driver.settle()
    cov = device.coverage()
    assert "todo.add_todo:B:T" in cov.covered_ids and cov.branches_covered == 1
    assert 0 < cov.line_ratio < 1 and cov.branch_ratio == 1 / cov.branches_total


def test_intrusive_injection_api_reaches_widgets_without_traces() -> None:
    device, _ = _device("notes")
    box = next(w for w in device.truth().widgets if w.widget_id == "new_note").box_px
    device.inject_touch_event("tap", (box[0] + box[2]) / 2, (box[1] + box[3]) / 2, at_ns=S)
    device.advance_to(20 * S)
    assert device.truth().screen_id == "edit"
    device.inject_swipe((360, 1000), (360, 600), at_ns=21 * S)
    device.advance_to(30 * S)
    assert device.truth().screen_id == "edit"

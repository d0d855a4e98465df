"""Cutout physics: hidden pixels are black, touches there are not sensed, the truth says so."""

from __future__ import annotations

import numpy as np

from robotest.sim.apps import load_app
from robotest.sim.device import SimDevice
from robotest.sim.profiles import load_profile
from tests.sim.device_driver import Driver


def test_cutout_and_corner_pixels_are_black() -> None:
    device = SimDevice(load_profile("phone-notch"), load_app("shopping"))
    frame = device.render()
    mask = device.profile.emitting_mask()
    assert frame.shape == (1560, 720, 3) and frame.dtype == np.uint8
    assert not frame[~mask].any()
    assert frame[mask].any()
    assert not frame[50, 360].any() and not frame[0, 0].any()


def test_widget_under_the_notch_is_hidden_and_untouchable_on_the_notch_phone_only() -> None:
    app = load_app("shopping")
    for profile, expected in (("phone-notch", False), ("phone-regular", True)):
        device = SimDevice(load_profile(profile), app)
        search = next(w for w in device.truth().widgets if w.widget_id == "search")
        assert search.operable
        assert search.visible is expected and search.touchable is expected
        driver = Driver(device)
        driver.tap_widget("search")
        driver.settle()
        assert (device.truth().screen_id == "search") is expected


def test_touches_in_the_cutout_are_not_sensed_even_mid_gesture() -> None:
    device = SimDevice(load_profile("phone-notch"), load_app("shopping"))
    driver = Driver(device)
    driver.press(360, 60)  # inside the notch, over the hidden search icon
    driver.settle()
    assert device.truth().screen_id == "home" and device.coverage().lines_covered == 6


def test_hmi_switch_partly_under_the_frame_cannot_be_operated() -> None:
    app = load_app("hmi")
    for profile, operable in (("hmi-7in", True), ("hmi-7in-framed", False)):
        device = SimDevice(load_profile(profile), app)
        switch = next(w for w in device.truth().widgets if w.widget_id == "main_switch")
        assert switch.visible and switch.touchable is operable
        driver = Driver(device)
        driver.tap_widget("main_switch")
        driver.settle()
        running = next(w for w in device.truth().widgets if w.widget_id == "state_text")
        covered = device.coverage().covered_ids
        assert ("overview.main_switch:L1" in covered) is operable, running

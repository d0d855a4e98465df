"""Renderer: cached frames, text and widgets drawn where the truth says, both themes."""

from __future__ import annotations

import time

import numpy as np
import pytest

from robotest.errors import ConfigError
from robotest.sim.apps import bundled_apps, load_app
from robotest.sim.device import SimDevice
from robotest.sim.profiles import load_profile
from robotest.sim.render import theme_named


def test_render_is_cached_while_nothing_changes() -> None:
    device = SimDevice(load_profile("phone-regular"), load_app("music"))
    first = device.render()
    device.advance_to(10_000_000_000)  # same minute on the status bar clock
    assert device.render() is first
    start = time.perf_counter()
    for _ in range(50):
        device.render()
    assert (time.perf_counter() - start) / 50 < 0.001
    device.advance_to(61_000_000_000)  # the clock ticks: a new frame
    assert device.render() is not first


@pytest.mark.parametrize("name", bundled_apps())
@pytest.mark.parametrize("theme", ["light", "dark"])
def test_every_truth_widget_with_text_has_ink_in_its_box(name: str, theme: str) -> None:
    spec = load_app(name)
    profile = load_profile("hmi-7in" if spec.device_class == "hmi" else "phone-regular")
    device = SimDevice(profile, spec, theme=theme)
    frame = device.render()
    background = np.array(theme_named(theme).background, np.uint8)
    for w in device.truth().widgets:
        if not w.text or not w.visible:
            continue
        x0, y0, x1, y1 = w.box_px
        patch = frame[y0:y1, x0:x1].reshape(-1, 3)
        shades = np.unique(patch[:, 0] // 4 * 64 + patch[:, 1] // 4)
        assert len(shades) > 8, f"{w.widget_id} shows no text"  # anti-aliased glyphs blend many shades
        assert (patch != background).any()


def test_unknown_theme_is_a_config_error() -> None:
    with pytest.raises(ConfigError, match="light"):
        SimDevice(load_profile("phone-regular"), load_app("notes"), theme="sepia")

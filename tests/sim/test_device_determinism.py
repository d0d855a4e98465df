"""Same seed, same inputs → byte-identical frames and truth; other seeds change the timing."""

from __future__ import annotations

import numpy as np

from robotest.sim.apps import load_app
from robotest.sim.device import SimDevice
from robotest.sim.profiles import load_profile
from tests.sim.device_driver import Driver


def _session(seed: int, app: str = "shopping", theme: str = "light") -> tuple[list[bytes], list[str]]:
    device = SimDevice(load_profile("phone-notch"), load_app(app), theme=theme, seed=seed)
    driver = Driver(device)
    taps = np.random.default_rng(99).uniform((20, 60), (700, 1540), size=(25, 2))
    frames, screens = [], []
    for x, y in taps:
        driver.press(float(x), float(y))
        driver.settle(400_000_000)
        frames.append(device.render().tobytes())
        screens.append(device.truth().screen_id)
    return frames, screens


def test_same_seed_gives_byte_identical_frames() -> None:
    assert _session(3) == _session(3)


def test_other_seed_changes_latencies_and_so_what_photos_catch() -> None:
    frames_a, _ = _session(3)
    frames_b, _ = _session(4)
    assert frames_a != frames_b


def test_themes_differ_and_dark_is_darker() -> None:
    light = SimDevice(load_profile("phone-regular"), load_app("notes"), theme="light").render()
    dark = SimDevice(load_profile("phone-regular"), load_app("notes"), theme="dark").render()
    assert light.mean() > dark.mean() + 80

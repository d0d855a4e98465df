from __future__ import annotations

import numpy as np
import pytest

from robotest.errors import PerceptionError
from robotest.perception.calibration import Undistorter
from robotest.perception.compare import CompareConfig, compare_screens, tolerant_diff
from robotest.perception.screen import detect_screen, rectify
from tests.perception.synth import Gui, photograph, render_gui

ITEMS = ("Network", "Accounts", "Apps", "Display", "Backup")


def shot(gui: Gui, seed: int) -> np.ndarray:
    photo = photograph(gui.image, seed=seed, yaw_deg=20.0, decoys=False)
    undistorted = Undistorter(photo.calibration).undistort(photo.raw)
    detection = detect_screen(undistorted, previous=None)
    return rectify(undistorted, detection)


@pytest.fixture(scope="module", params=["light", "dark"])
def before(request: pytest.FixtureRequest) -> tuple[str, np.ndarray]:
    theme = str(request.param)
    return theme, shot(render_gui(theme=theme, seed=2, items=ITEMS, title="Settings"), 101)


def test_identical_frames_take_the_fast_path() -> None:
    image = render_gui(seed=1).image
    result = compare_screens(image, image.copy())
    assert not result.changed and result.similarity > 0.999 and result.changed_regions == ()


def test_same_screen_rephotographed_is_unchanged(before: tuple[str, np.ndarray]) -> None:
    theme, a = before
    b = shot(render_gui(theme=theme, seed=2, items=ITEMS, title="Settings"), 102)
    result = compare_screens(a, b)
    assert not result.changed, result


def test_one_changed_word_is_seen_where_it_is(before: tuple[str, np.ndarray]) -> None:
    theme, a = before
    gui = render_gui(
        theme=theme, seed=2, items=("Network", "Accounts", "Music", "Display", "Backup"), title="Settings"
    )
    result = compare_screens(a, shot(gui, 102))
    assert result.changed
    word = next(b for b in gui.boxes if b.text == "Music")
    h = gui.image.shape[0]
    centre_y = (word.box[1] + word.box[3]) / 2 / h
    assert any(r.y0 - 0.02 <= centre_y <= r.y1 + 0.02 for r in result.changed_regions)
    assert result.similarity > 0.9


def test_dialog_and_other_screen_are_changes(before: tuple[str, np.ndarray]) -> None:
    theme, a = before
    dialog = compare_screens(
        a,
        shot(render_gui(theme=theme, seed=2, items=ITEMS, title="Settings", dialog="Maps has stopped"), 103),
    )
    other = compare_screens(a, shot(render_gui(theme=theme, seed=40), 104))
    assert dialog.changed and other.changed
    assert other.similarity < 0.95 and dialog.similarity < 0.95


def test_different_aspect_is_a_change_without_alignment() -> None:
    result = compare_screens(np.zeros((960, 440, 3), np.uint8), np.zeros((440, 960, 3), np.uint8))
    assert result.changed and result.similarity == 0.0


def test_tolerant_diff_forgives_a_one_pixel_shift() -> None:
    a = np.zeros((40, 40), np.float32)
    a[10:30, 20] = 200
    shifted = np.roll(a, 1, axis=1)
    assert tolerant_diff(a, shifted).max() == 0
    moved = np.roll(a, 5, axis=1)
    assert tolerant_diff(a, moved).max() >= 100


def test_bad_input_and_config() -> None:
    with pytest.raises(PerceptionError):
        compare_screens(np.zeros((0, 0, 3), np.uint8), np.zeros((10, 10, 3), np.uint8))
    with pytest.raises(PerceptionError, match="ratio_test"):
        CompareConfig(ratio_test=1.5)

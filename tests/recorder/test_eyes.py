"""Cross-device likeness of a screen region: the evidence that a widget is hidden on one device."""

import cv2
import numpy as np
import pytest
from numpy.typing import NDArray

from robotest.camera.base import Frame
from robotest.geometry import ScreenBox
from robotest.perception.calibration import CameraCalibration
from robotest.perception.types import ScreenDetection, Widget, WidgetKind
from robotest.recorder.eyes import (
    Eyes,
    Look,
    ScreenKind,
    classify_screen,
    region_likeness,
    screen_thumbnail,
    screens_agree,
    thumbnail_likeness,
    unknown_response,
)
from robotest.schema import messages as msg

ICON = ScreenBox(0.44, 0.035, 0.56, 0.064)


def app_bar(rng: np.random.Generator, shift_px: int = 0, gain: float = 1.0) -> NDArray[np.uint8]:
    """A rectified phone screen with a white magnifier icon on a blue bar, photographed with noise."""
    screen = np.full((960, 441, 3), 245, np.uint8)
    screen[30:92] = (180, 80, 60)
    cx, cy = 221 + shift_px, 47 + shift_px
    cv2.circle(screen, (cx - 3, cy - 3), 8, (255, 255, 255), 3, cv2.LINE_AA)
    cv2.line(screen, (cx + 3, cy + 3), (cx + 10, cy + 10), (255, 255, 255), 3, cv2.LINE_AA)
    noisy = screen.astype(np.float64) * gain + rng.normal(0, 3, screen.shape)
    return np.clip(noisy, 0, 255).astype(np.uint8)


def test_the_same_widget_on_two_photos_is_alike_despite_offset_and_exposure() -> None:
    rng = np.random.default_rng(0)
    assert region_likeness(app_bar(rng), app_bar(rng, shift_px=3, gain=0.8), ICON) > 0.8


def test_a_widget_under_a_cutout_is_not_alike() -> None:
    rng = np.random.default_rng(1)
    notched = app_bar(rng)
    cv2.rectangle(notched, (130, 0), (310, 66), (8, 8, 8), -1)  # the notch: no light where the icon is
    assert region_likeness(app_bar(rng), notched, ICON) < 0.3


def test_a_widget_replaced_by_another_is_not_alike() -> None:
    rng = np.random.default_rng(2)
    other = app_bar(rng)
    other[30:92, 190:260] = (180, 80, 60)
    cv2.rectangle(other, (205, 38), (237, 56), (255, 255, 255), 2)
    assert region_likeness(app_bar(rng), other, ICON) < 0.6


def test_screens_of_different_resolution_are_compared_in_the_reference_grid() -> None:
    rng = np.random.default_rng(3)
    small = np.asarray(cv2.resize(app_bar(rng), (400, 871), interpolation=cv2.INTER_AREA), np.uint8)
    assert region_likeness(app_bar(rng), small, ICON) > 0.7


def launcher(rng: np.random.Generator, minute: int) -> NDArray[np.uint8]:
    """A launcher: a blue gradient wallpaper, a large clock and one labelled icon."""
    ramp = np.linspace(0, 1, 960)[:, None, None]
    screen = (np.array([200.0, 90, 50]) * (1 - ramp) + np.array([140.0, 60, 90]) * ramp).repeat(441, 1)
    image = np.clip(screen + rng.normal(0, 3, screen.shape), 0, 255).astype(np.uint8)
    cv2.putText(image, f"10:{minute:02d}", (40, 200), cv2.FONT_HERSHEY_SIMPLEX, 2.2, (255, 255, 255), 4)
    cv2.rectangle(image, (190, 520), (250, 580), (230, 120, 90), -1)
    return image


def test_a_launcher_is_like_its_learned_photo_whatever_the_clock_says() -> None:
    rng = np.random.default_rng(4)
    learned = screen_thumbnail(launcher(rng, 11))
    assert thumbnail_likeness(learned, screen_thumbnail(launcher(rng, 58))) > 0.95
    assert thumbnail_likeness(learned, screen_thumbnail(app_bar(rng))) < 0.5
    assert thumbnail_likeness(learned, screen_thumbnail(np.zeros((960, 441, 3), np.uint8))) == 0.0


def _text(text: str, y: float) -> Widget:
    return Widget(f"w{y}", WidgetKind.TEXT, ScreenBox(0.2, y, 0.8, y + 0.03), text, 0.9)


def test_a_crash_dialog_is_known_by_a_title_ocr_cut_short() -> None:
    kind, evidence = classify_screen((_text("ShopNow has stopp", 0.45), _text("C", 0.55)))
    assert (kind, evidence) == (ScreenKind.CRASH_DIALOG, "ShopNow has stopp")
    assert classify_screen((_text("Stop watch", 0.45),))[0] is ScreenKind.APP


def test_a_not_responding_dialog_gives_its_title_as_evidence() -> None:
    # the title is the evidence: the recorder finds the dialog's buttons below it when OCR misread them
    title = "ShopNow isn't responding"
    widgets = (_text(title, 0.4), _text("Wait", 0.5), _text("Close app", 0.55))
    assert classify_screen(widgets, launcher=["ShopNow"]) == (ScreenKind.ANR_DIALOG, title)


@pytest.mark.parametrize(("text", "responded"), [("10:{minute:02d}", False), ("Sale {minute}", True)])
def test_a_clock_ticking_on_a_launcher_is_no_response(text: str, responded: bool) -> None:
    rng = np.random.default_rng(5)
    clock_box = ScreenBox(0.08, 0.15, 0.63, 0.22)  # around the launcher's big clock text

    def look(minute: int) -> Look:
        image = launcher(rng, minute)
        widget = Widget("clock", WidgetKind.TEXT, clock_box, text.format(minute=minute), 0.9)
        detection = ScreenDetection.not_found()
        return Look(Frame(image, minute), detection, image, (widget,), "", ScreenKind.APP, "", 0)

    eyes = Eyes(CameraCalibration.identity((441, 960)))
    comparison = eyes.compare(look(11), look(12))
    assert comparison.changed is responded
    assert bool(comparison.changed_regions) is responded


def test_a_soft_keyboard_on_one_device_only_is_another_screen() -> None:
    form = (_text("Enter your PIN", 0.3), _text("Unlock", 0.45))

    def key(i: int) -> Widget:
        x, y = 0.1 * (i % 10), 0.7 + 0.06 * (i // 10)
        return Widget(
            f"k{i}", WidgetKind.KEY, ScreenBox(x, y, x + 0.08, y + 0.05), "qwertyuiopasdfghjkl"[i], 0.9
        )

    keys = tuple(key(i) for i in range(19))

    def look(widgets: tuple[Widget, ...]) -> Look:
        image = np.full((960, 441, 3), 240, np.uint8)
        return Look(Frame(image, 0), ScreenDetection.not_found(), image, widgets, "", ScreenKind.APP, "", 0)

    assert screens_agree(look(form), look(form))
    assert screens_agree(look(form + keys), look(form + keys))
    assert not screens_agree(look(form + keys), look(form))


def test_a_screen_found_elsewhere_after_an_operation_tells_nothing_of_a_response() -> None:
    def found(dx: float) -> ScreenDetection:
        corners = ((400.0 + dx, 100.0), (700.0 + dx, 100.0), (700.0 + dx, 600.0), (400.0 + dx, 600.0))
        return ScreenDetection(True, corners, np.eye(3), (441, 960), 0.0, 0.0, 0.9)

    assert unknown_response(found(0), found(2.5)) is None  # the tracker's sub-pixel settling
    assert unknown_response(found(0), found(40)) == msg.OUTCOME_SCREEN_MOVED  # re-detected on a decoy
    assert unknown_response(found(0), ScreenDetection.not_found()) == msg.OUTCOME_SCREEN_LOST

"""Shared fixtures: synthetic screens and photos with ground truth, and a scripted OCR backend."""

from __future__ import annotations

from collections.abc import Callable

import cv2
import numpy as np
import pytest
from numpy.typing import NDArray

from robotest.errors import PerceptionError
from robotest.perception.ocr import Box
from tests.perception.synth import Gui, Photo, photograph, render_gui


@pytest.fixture(scope="session")
def light_gui() -> Gui:
    return render_gui(theme="light", seed=1)


@pytest.fixture(scope="session")
def dark_gui() -> Gui:
    return render_gui(theme="dark", seed=2)


@pytest.fixture(scope="session")
def light_photo(light_gui: Gui) -> Photo:
    return photograph(light_gui.image, seed=11)


class ScriptedBackend:
    """An OCR backend that reads the truth boxes of a rendered GUI scaled to the image it is given,
    or fails on demand: exercises the extraction logic without the OCR model."""

    def __init__(self, gui: Gui | None = None, fail: bool = False) -> None:
        self.gui = gui
        self.fail = fail
        self.calls = 0
        self.regions: list[tuple[int, int]] = []

    def detect_and_read(
        self, image: NDArray[np.uint8]
    ) -> list[tuple[NDArray[np.float64], str, float, list[tuple[str, Box]]]]:
        self.calls += 1
        self.regions.append((image.shape[1], image.shape[0]))
        if self.fail:
            raise PerceptionError("the OCR engine failed (scripted)")
        if self.gui is None:
            return []
        h, w = self.gui.image.shape[:2]
        ox, oy, sx, sy = 0.0, 0.0, image.shape[1] / w, image.shape[0] / h
        same_aspect = abs(image.shape[1] / image.shape[0] - w / h) < 0.02 * w / h
        if not same_aspect and image.shape[0] <= h and image.shape[1] <= w:
            # a region of the screen: find where it was cut from
            scores = cv2.matchTemplate(self.gui.image, image, cv2.TM_SQDIFF)
            _, _, (ox, oy), _ = cv2.minMaxLoc(scores)
            sx = sy = 1.0
        out: list[tuple[NDArray[np.float64], str, float, list[tuple[str, Box]]]] = []
        for b in self.gui.boxes:
            if not b.text:
                continue
            tb = b.label_box or b.box
            x0, y0, x1, y1 = tb[0] * sx - ox, tb[1] * sy - oy, tb[2] * sx - ox, tb[3] * sy - oy
            if x0 < 0 or y0 < 0 or x1 > image.shape[1] or y1 > image.shape[0]:
                continue
            quad = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], np.float64)
            out.append((quad, b.text, 0.99, []))
        return out

    def read(self, crop: NDArray[np.uint8]) -> tuple[str, float]:
        return "", 0.0


@pytest.fixture
def scripted() -> Callable[..., ScriptedBackend]:
    return ScriptedBackend

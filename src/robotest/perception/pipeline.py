"""``perceive``: one frame in, everything the recorder needs out (detection, rectified screen,
widgets, fingerprint), with per-stage timings. A missing screen or an OCR failure is a result."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from robotest.errors import PerceptionError
from robotest.perception._image import BgrImage, as_bgr
from robotest.perception.calibration import CameraCalibration, Undistorter
from robotest.perception.ocr import OcrBackend, OcrConfig, RapidOcrBackend, TextReader, ocr_up_scorer
from robotest.perception.screen import ScreenConfig, ScreenTracker, rectify
from robotest.perception.state import ScreenFingerprint, fingerprint
from robotest.perception.types import ScreenDetection, Widget
from robotest.perception.widgets import WidgetConfig, WidgetExtractor


@dataclass(frozen=True, slots=True)
class Perception:
    detection: ScreenDetection
    rectified: BgrImage | None  # None when the screen was not found
    widgets: tuple[Widget, ...]
    fingerprint: ScreenFingerprint | None
    timings_ms: dict[str, float]  # undistort, screen, rectify, widgets, total
    error: str = ""  # why widgets are missing although the screen was found (an OCR failure), else ""


@dataclass
class PerceptionState:
    """What perception keeps between frames of one camera: undistortion maps, the screen tracker and
    the incremental widget extractor."""

    calibration: CameraCalibration
    screen_config: ScreenConfig = field(default_factory=ScreenConfig)
    widget_config: WidgetConfig = field(default_factory=WidgetConfig)
    ocr_config: OcrConfig = field(default_factory=OcrConfig)
    backend: OcrBackend | None = None

    def __post_init__(self) -> None:
        self.undistorter = Undistorter(self.calibration)
        backend = self.backend if self.backend is not None else RapidOcrBackend(self.ocr_config)
        self.reader = TextReader(self.ocr_config, backend)
        self.tracker = ScreenTracker(self.screen_config, up_scorer=ocr_up_scorer(backend))
        self.extractor = WidgetExtractor(self.reader, self.widget_config)


def perceive(frame: BgrImage, state: PerceptionState) -> Perception:
    """Undistort, find/track the screen, rectify, extract widgets, fingerprint."""
    timings: dict[str, float] = {}
    start = time.perf_counter()
    image = as_bgr(frame, "frame")
    t = time.perf_counter()
    undistorted = state.undistorter.undistort(image)
    timings["undistort"] = (time.perf_counter() - t) * 1000
    t = time.perf_counter()
    detection = state.tracker.update(undistorted)
    timings["screen"] = (time.perf_counter() - t) * 1000
    if not detection.found:
        timings["total"] = (time.perf_counter() - start) * 1000
        return Perception(detection, None, (), None, timings)
    t = time.perf_counter()
    rectified = rectify(undistorted, detection)
    timings["rectify"] = (time.perf_counter() - t) * 1000
    t = time.perf_counter()
    error = ""
    try:
        widgets = state.extractor.extract(rectified).widgets
    except PerceptionError as err:
        widgets, error = (), str(err)
        state.extractor.reset()
    timings["widgets"] = (time.perf_counter() - t) * 1000
    fp = fingerprint(widgets) if widgets else None
    timings["total"] = (time.perf_counter() - start) * 1000
    return Perception(detection, np.ascontiguousarray(rectified), widgets, fp, timings, error)

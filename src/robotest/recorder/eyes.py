"""Perception as the recorder uses it: one :class:`Eyes` per station keeps the state that makes
per-frame perception cheap (the undistortion map, the tracked screen quad, the previous widgets)."""

from __future__ import annotations

import difflib
import re
import time
from dataclasses import dataclass
from enum import StrEnum

import numpy as np
from numpy.typing import NDArray

from robotest.camera.base import Frame
from robotest.geometry import ScreenPoint
from robotest.perception.calibration import CameraCalibration
from robotest.perception.compare import CompareConfig, compare_screens
from robotest.perception.ocr import OcrBackend, OcrConfig
from robotest.perception.pipeline import PerceptionState, perceive
from robotest.perception.screen import ScreenConfig
from robotest.perception.state import ScreenFingerprint, ScreenRegistry
from robotest.perception.types import Comparison, ScreenDetection, Widget
from robotest.perception.widgets import WidgetConfig


class ScreenKind(StrEnum):
    """What kind of screen a photo shows, recognised visually (by OCR'd text and layout)."""

    APP = "app"
    CRASH_DIALOG = "crash_dialog"
    ANR_DIALOG = "anr_dialog"
    LAUNCHER = "launcher"
    UNKNOWN = "unknown"  # no screen found


STATUS_BAND = 0.045  # top fraction of a screen where phones keep their status bar
_CRASH = re.compile(r"(has stopped|keeps stopping|unfortunately)", re.IGNORECASE)
_ANR = re.compile(r"(isn.?t responding|not responding)", re.IGNORECASE)
_DIGITS = re.compile(r"\d")


@dataclass(frozen=True)
class Look:
    """One perceived photo."""

    frame: Frame
    detection: ScreenDetection
    rectified: NDArray[np.uint8] | None
    widgets: tuple[Widget, ...]
    fingerprint: str  # the visual screen's name within this station's session ("screen-3"), "" if none
    kind: ScreenKind
    kind_evidence: str  # the text that made ``kind`` (for the event log)
    perception_ns: int  # wall time perception took
    error: str = ""  # why the widgets are missing on a found screen (an OCR engine failure), else ""
    signature: ScreenFingerprint | None = None  # words and layout, for telling two looks' screens apart

    @staticmethod
    def blind(frame: Frame, why: str) -> Look:
        return Look(frame, ScreenDetection.not_found(), None, (), "", ScreenKind.UNKNOWN, why, 0)


def classify_screen(
    widgets: tuple[Widget, ...], app_label: str | None = None, launcher: list[str] | None = None
) -> tuple[ScreenKind, str]:
    """Crash and ANR dialogs are recognised by their text. The launcher, when its look was learned at
    the start of the session (``launcher``: its texts), by looking like it; otherwise by a grid of
    short labels in rows, one of which is ``app_label``."""
    texts = [w.text for w in widgets if w.text]
    for text in texts:
        if _CRASH.search(text):
            return ScreenKind.CRASH_DIALOG, text
    for text in texts:
        if _ANR.search(text):
            return ScreenKind.ANR_DIALOG, text
    if launcher is not None:
        if launcher and texts_agree(_texts_below_status_bar(widgets), launcher):
            return ScreenKind.LAUNCHER, f"looks like the launcher ({', '.join(launcher[:4])})"
        return ScreenKind.APP, ""
    if app_label is not None and any(t.strip().lower() == app_label.lower() for t in texts):
        labels = [w for w in widgets if w.text and len(w.text) <= 14]
        rows = {round(w.box.center.y * 20) for w in labels}
        if len(labels) >= 4 and len(rows) >= 2 and len(labels) >= 0.6 * len(texts):
            return ScreenKind.LAUNCHER, f"icons labelled {', '.join(sorted(w.text for w in labels)[:6])}"
    return ScreenKind.APP, ""


SAME_SCREEN_SIMILARITY = 0.4  # measured: same-screen pairs across two phones 0.57+ (p10), others <= 0.29


def screens_agree(a: Look, b: Look) -> bool:
    """Whether two devices show the same screen: by their texts below the status bar, or by words and
    layout together (a cutout hides a few words on one device; the layout still agrees)."""
    sa, sb = a.signature, b.signature
    if sa is not None and sb is not None and sa.similarity(sb) >= SAME_SCREEN_SIMILARITY:
        return True
    texts_a, texts_b = _texts_below_status_bar(a.widgets), _texts_below_status_bar(b.widgets)
    if not texts_a or not texts_b:
        return not texts_a and not texts_b and a.detection.found == b.detection.found
    return texts_agree(texts_a, texts_b)


def texts_agree(texts_a: list[str], texts_b: list[str], threshold: float = 0.6) -> bool:
    """The two carry similar amounts of text, and most texts of the sparser have a close match on the
    other. Tolerant on purpose: a cutout hides some text on one device, and OCR of two photos misreads
    different letters."""
    if not texts_a or not texts_b:
        return not texts_a and not texts_b
    fewer, more = sorted((texts_a, texts_b), key=len)
    if len(fewer) < threshold * len(more):
        return False
    matched = sum(1 for t in fewer if difflib.get_close_matches(t, more, n=1, cutoff=0.75))
    return matched / len(fewer) >= threshold


def _texts_below_status_bar(widgets: tuple[Widget, ...]) -> list[str]:
    """Texts to compare two looks by, digits masked: a clock or a counter does not make another screen."""
    return [
        _DIGITS.sub("#", w.text.strip().lower())
        for w in widgets
        if len(w.text.strip()) >= 2 and w.box.y0 > STATUS_BAND
    ]


class Eyes:
    """Perception state for one station (see :func:`robotest.perception.pipeline.perceive`)."""

    def __init__(
        self,
        calibration: CameraCalibration,
        backend: OcrBackend | None = None,
        app_label: str | None = None,
        screen: ScreenConfig | None = None,
        widgets: WidgetConfig | None = None,
        compare: CompareConfig | None = None,
        ocr: OcrConfig | None = None,
    ) -> None:
        self.state = PerceptionState(
            calibration, screen or ScreenConfig(), widgets or WidgetConfig(), ocr or OcrConfig(), backend
        )
        self.compare_config = compare or CompareConfig()
        self.app_label = app_label
        self.launcher: list[str] | None = None  # the launcher's texts, once learned (see learn_launcher)
        self.launcher_icon: ScreenPoint | None = None
        # Screens seen so far: a look's fingerprint names the most similar one (or a new one), so the
        # same screen re-photographed, with a word misread here and there, keeps its name.
        self.screens = ScreenRegistry()

    def learn_launcher(self, look: Look, app_icon: ScreenPoint) -> None:
        """Remember what this device's launcher looks like (a photo taken after pressing home) and
        where the app's icon is on it."""
        self.launcher = _texts_below_status_bar(look.widgets)
        self.launcher_icon = app_icon

    def look(self, frame: Frame) -> Look:
        start = time.perf_counter_ns()
        seen = perceive(frame.image, self.state)
        elapsed = time.perf_counter_ns() - start
        if seen.rectified is None:
            return Look(frame, seen.detection, None, (), "", ScreenKind.UNKNOWN, "screen not found", elapsed)
        kind, evidence = classify_screen(seen.widgets, self.app_label, self.launcher)
        name = f"screen-{self.screens.observe(seen.fingerprint)}" if seen.fingerprint is not None else ""
        return Look(
            frame,
            seen.detection,
            seen.rectified,
            seen.widgets,
            name,
            kind,
            evidence,
            elapsed,
            seen.error,
            seen.fingerprint,
        )

    def compare(self, before: Look, after: Look) -> Comparison:
        """Whether the screen responded between two looks.

        Without a screen in one of the photos nothing can be told: that is no evidence of a response
        (the step's outcome says the screen was lost). Changes confined to the status bar band (the
        clock ticking, the battery draining) happen with or without an operation: not a response."""
        if before.rectified is None or after.rectified is None:
            return Comparison(False, 0.0, ())
        comparison = compare_screens(before.rectified, after.rectified, self.compare_config)
        regions = tuple(r for r in comparison.changed_regions if r.y1 > STATUS_BAND)
        if comparison.changed and not regions and comparison.changed_regions:
            return Comparison(False, comparison.similarity, ())
        return Comparison(comparison.changed, comparison.similarity, regions)

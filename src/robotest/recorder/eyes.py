"""Perception as the recorder uses it: one :class:`Eyes` per station keeps the state that makes
per-frame perception cheap (the undistortion map, the tracked screen quad, the previous widgets)."""

from __future__ import annotations

import difflib
import math
import re
import time
from dataclasses import dataclass
from enum import StrEnum

import cv2
import numpy as np
from numpy.typing import NDArray

from robotest.camera.base import Frame
from robotest.geometry import ScreenBox, ScreenPoint
from robotest.perception.calibration import CameraCalibration
from robotest.perception.compare import CompareConfig, compare_screens
from robotest.perception.ocr import OcrBackend, OcrConfig
from robotest.perception.pipeline import PerceptionState, perceive
from robotest.perception.screen import ScreenConfig
from robotest.perception.state import DialogKind, ScreenFingerprint, ScreenRegistry, find_system_dialog
from robotest.perception.types import Comparison, ScreenDetection, Widget, WidgetKind
from robotest.perception.widgets import WidgetConfig
from robotest.schema import messages as msg


class ScreenKind(StrEnum):
    """What kind of screen a photo shows, recognised visually (by OCR'd text and layout)."""

    APP = "app"
    CRASH_DIALOG = "crash_dialog"
    ANR_DIALOG = "anr_dialog"
    LAUNCHER = "launcher"
    UNKNOWN = "unknown"  # no screen found


STATUS_BAND = 0.045  # top fraction of a screen where phones keep their status bar
SCREEN_MOVED_PX = 12.0  # photo px a corner may move between the detections before and after an operation
LIKENESS_MARGIN = 0.015  # of the screen width: how far two devices' rectified screens may be offset
FLAT_STD = 4.0  # grey levels: a crop this uniform shows nothing
THUMBNAIL_SIZE = (32, 72)  # width, height of a screen thumbnail (a phone's aspect)
# Measured over one 200-step session's 460 photos of two phones: the launcher against its learned photo
# 0.999 or more, every other screen 0.49 at most.
LAUNCHER_LIKENESS = 0.9
_DIGITS = re.compile(r"\d")
# a time of day as a clock shows it (OCR may read the colon as a dot); it ticks with no operation
_CLOCK_TEXT = re.compile(r"^\s*\d{1,2}\s*[:.]\s*\d{2}\s*$")
CLOCK_SHARE = 0.3  # a changed region this much inside a clock's text is the clock ticking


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
    """Crash and ANR dialogs are recognised by their title (:func:`find_system_dialog`), which is the
    evidence returned. The launcher, when its look was learned at the start of the session
    (``launcher``: its texts), by looking like it; otherwise by a grid of short labels in rows, one of
    which is ``app_label``."""
    dialog = find_system_dialog(widgets)
    if dialog is not None:
        kind = ScreenKind.CRASH_DIALOG if dialog.kind is DialogKind.CRASH else ScreenKind.ANR_DIALOG
        return kind, dialog.title.text
    texts = [w.text for w in widgets if w.text]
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


KEYBOARD_KEYS = 10  # keys of a soft keyboard perception must see before it counts as shown


def keyboard_shown(look: Look) -> bool:
    """Whether a soft keyboard covers part of the screen (its keys were found)."""
    return sum(w.kind is WidgetKind.KEY for w in look.widgets) >= KEYBOARD_KEYS


def unknown_response(before: ScreenDetection, after: ScreenDetection) -> str | None:
    """Why the photos before and after an operation cannot tell whether the screen responded (the
    step outcome ``msg.OUTCOME_SCREEN_LOST`` or ``msg.OUTCOME_SCREEN_MOVED``), or None when they can."""
    if not (before.found and after.found):
        return msg.OUTCOME_SCREEN_LOST
    shift = np.linalg.norm(np.asarray(before.corners_px) - np.asarray(after.corners_px), axis=1)
    return msg.OUTCOME_SCREEN_MOVED if float(shift.max()) > SCREEN_MOVED_PX else None


def screens_agree(a: Look, b: Look) -> bool:
    """Whether two devices show the same screen: by their texts below the status bar, or by words and
    layout together (a cutout hides a few words on one device; the layout still agrees). A soft
    keyboard on one only is another state: its keys are single letters, which the texts leave out,
    and a tap on the field under it answers on one device only."""
    if keyboard_shown(a) != keyboard_shown(b):
        return False
    sa, sb = a.signature, b.signature
    if sa is not None and sb is not None and sa.similarity(sb) >= SAME_SCREEN_SIMILARITY:
        return True
    texts_a, texts_b = _texts_below_status_bar(a.widgets), _texts_below_status_bar(b.widgets)
    if not texts_a or not texts_b:
        return not texts_a and not texts_b and a.detection.found == b.detection.found
    return texts_agree(texts_a, texts_b)


def region_likeness(reference: NDArray[np.uint8], other: NDArray[np.uint8], box: ScreenBox) -> float:
    """How alike ``box`` of the ``reference`` rectified screen looks on ``other`` (another device showing
    the same screen), as the best normalised cross-correlation over a small search margin: two
    photographs of one widget score about 0.9 even where OCR read them differently; a widget covered by a
    cutout scores near 0."""
    h, w = reference.shape[:2]
    x0, y0 = max(0, int(box.x0 * w)), max(0, int(box.y0 * h))
    x1, y1 = min(w, math.ceil(box.x1 * w)), min(h, math.ceil(box.y1 * h))
    if x1 - x0 < 3 or y1 - y0 < 3:
        return 1.0  # too small to tell: no evidence of a difference
    template = cv2.cvtColor(reference[y0:y1, x0:x1], cv2.COLOR_BGR2GRAY)
    resized = cv2.resize(other, (w, h), interpolation=cv2.INTER_AREA) if other.shape[:2] != (h, w) else other
    margin = max(2, round(LIKENESS_MARGIN * w))
    sx0, sy0, sx1, sy1 = max(0, x0 - margin), max(0, y0 - margin), min(w, x1 + margin), min(h, y1 + margin)
    search = cv2.cvtColor(resized[sy0:sy1, sx0:sx1], cv2.COLOR_BGR2GRAY)
    flat_template, flat_search = template.std() < FLAT_STD, search.std() < FLAT_STD
    if flat_template or flat_search:
        return 1.0 if flat_template and flat_search else 0.0
    return float(cv2.matchTemplate(search, template, cv2.TM_CCOEFF_NORMED).max())


def _clock_ticking(region: ScreenBox, clocks: list[ScreenBox]) -> bool:
    """Whether a changed region is mostly a clock's text (the comparator's cells are coarser)."""
    for clock in clocks:
        ix = max(0.0, min(region.x1, clock.x1) - max(region.x0, clock.x0))
        iy = max(0.0, min(region.y1, clock.y1) - max(region.y0, clock.y0))
        if ix * iy >= CLOCK_SHARE * region.area:
            return True
    return False


def screen_thumbnail(rectified: NDArray[np.uint8]) -> NDArray[np.float32]:
    """A tiny blurred grey version of a rectified screen: its overall look, without its small print."""
    grey = cv2.cvtColor(rectified, cv2.COLOR_BGR2GRAY) if rectified.ndim == 3 else rectified
    small = cv2.resize(grey, THUMBNAIL_SIZE, interpolation=cv2.INTER_AREA).astype(np.float32)
    return np.asarray(cv2.GaussianBlur(small, (3, 3), 0), np.float32)


def thumbnail_likeness(a: NDArray[np.float32], b: NDArray[np.float32]) -> float:
    """Zero-mean normalised correlation of two screen thumbnails, in [-1, 1] (0 if one is uniform)."""
    da, db = a - a.mean(), b - b.mean()
    scale = float(np.sqrt(float((da * da).sum()) * float((db * db).sum())))
    return float((da * db).sum()) / scale if scale > 0 else 0.0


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
        self.launcher_thumbnail: NDArray[np.float32] | None = None
        # Screens seen so far: a look's fingerprint names the most similar one (or a new one), so the
        # same screen re-photographed, with a word misread here and there, keeps its name.
        self.screens = ScreenRegistry()

    def learn_launcher(self, look: Look, app_icon: ScreenPoint) -> None:
        """Remember what this device's launcher looks like (a photo taken after pressing home) and
        where the app's icon is on it."""
        self.launcher = _texts_below_status_bar(look.widgets)
        self.launcher_icon = app_icon
        self.launcher_thumbnail = screen_thumbnail(look.rectified) if look.rectified is not None else None

    def look(self, frame: Frame) -> Look:
        start = time.perf_counter_ns()
        seen = perceive(frame.image, self.state)
        elapsed = time.perf_counter_ns() - start
        if seen.rectified is None:
            return Look(frame, seen.detection, None, (), "", ScreenKind.UNKNOWN, "screen not found", elapsed)
        kind, evidence = classify_screen(seen.widgets, self.app_label, self.launcher)
        if kind is ScreenKind.APP and self.launcher_thumbnail is not None:
            # OCR may miss a launcher's few small labels; its wallpaper and layout are unmistakable
            likeness = thumbnail_likeness(self.launcher_thumbnail, screen_thumbnail(seen.rectified))
            if likeness >= LAUNCHER_LIKENESS:
                kind, evidence = ScreenKind.LAUNCHER, f"looks like the learned launcher ({likeness:.2f})"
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
        clock ticking, the battery draining) happen with or without an operation: not a response;
        nor do changes confined to a clock elsewhere (a launcher's big clock)."""
        if before.rectified is None or after.rectified is None:
            return Comparison(False, 0.0, ())
        comparison = compare_screens(before.rectified, after.rectified, self.compare_config)
        clocks = [w.box for w in (*before.widgets, *after.widgets) if _CLOCK_TEXT.match(w.text)]
        regions = tuple(
            r for r in comparison.changed_regions if r.y1 > STATUS_BAND and not _clock_ticking(r, clocks)
        )
        if comparison.changed and not regions and comparison.changed_regions:
            return Comparison(False, comparison.similarity, ())
        return Comparison(comparison.changed, comparison.similarity, regions)

"""Results of perception. Plain frozen values: the recorder logs them, the analyzer recomputes them,
strategies choose among them. Screen coordinates are normalised (see :mod:`robotest.geometry`).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import numpy as np
from numpy.typing import NDArray

from robotest.geometry import ScreenBox


class WidgetKind(StrEnum):
    """What a widget looks like it is; decides which operations a strategy may apply to it."""

    BUTTON = "button"
    TEXT = "text"
    INPUT = "input"
    SWITCH = "switch"  # switches and checkboxes: toggled by click or slide
    SLIDER = "slider"
    LIST = "list"
    IMAGE = "image"
    KEY = "key"  # a key of the soft keyboard


@dataclass(frozen=True, slots=True)
class Widget:
    """One widget found on a rectified screen."""

    widget_id: str  # stable across frames of the same screen (derived from position and content)
    kind: WidgetKind
    box: ScreenBox
    text: str  # OCR text, "" for non-text widgets
    confidence: float  # 0..1


@dataclass(frozen=True, slots=True)
class ScreenDetection:
    """Where the screen is in a photo. ``found=False`` is a result, not an error."""

    found: bool
    corners_px: tuple[tuple[float, float], ...]  # TL, TR, BR, BL, undistorted camera px; () if none
    homography: NDArray[np.float64] | None  # 3x3, undistorted camera px -> rectified screen px
    rectified_size: tuple[int, int]  # (width, height) of the rectified screen image
    deflection_deg: float  # in-plane rotation of the screen in the photo
    px_per_mm: float  # scale of the rectified image if the physical size is known, else 0.0
    score: float  # 0..1, how screen-like the chosen quadrilateral is

    @staticmethod
    def not_found(score: float = 0.0) -> ScreenDetection:
        return ScreenDetection(False, (), None, (0, 0), 0.0, 0.0, score)


@dataclass(frozen=True, slots=True)
class Comparison:
    """Whether and where a screen changed between two rectified images."""

    changed: bool
    similarity: float  # 0..1, 1 = identical
    changed_regions: tuple[ScreenBox, ...]

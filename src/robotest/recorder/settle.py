"""Waiting for the screen to settle after an operation, by frame differencing on the camera's photos.

Devices take 0.1–8 s to respond and animate their transitions; a photo taken too early shows the old
screen or one half-way between two states, and the response is then blamed on the next operation.
So the wait has two parts: up to ``response_window_ns`` for a change to begin (no change by then means
no response), and once the screen is changing, until ``stable_pairs`` consecutive photos agree.

Photos are compared on a small, blurred grey thumbnail of the screen's region of the photo, by their
largest pixel difference: the area mean and the blur divide sensor noise away, and cropping to the
screen keeps the desk around it out of the comparison.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from robotest.errors import ConfigError

THUMBNAIL_WIDTH = 96
Region = tuple[int, int, int, int]  # x0, y0, x1, y1 in photo pixels


@dataclass(frozen=True)
class SettleParams:
    interval_ns: int = 200_000_000  # between photos while waiting
    response_window_ns: int = 1_000_000_000  # no change by then: the device did not respond
    timeout_ns: int = 10_000_000_000  # give up waiting (a looping animation, a video): take the last photo
    min_wait_ns: int = 100_000_000  # a device never answers faster than this; photograph after it
    threshold: float = 24.0  # largest thumbnail pixel difference (grey levels) at which two photos agree
    stable_pairs: int = 2  # how many agreeing consecutive pairs end a change

    def __post_init__(self) -> None:
        if self.interval_ns <= 0 or self.timeout_ns <= 0 or self.min_wait_ns < 0:
            raise ConfigError(f"settle intervals must be positive: {self}")
        if not 0 < self.response_window_ns <= self.timeout_ns:
            raise ConfigError(f"the response window must be > 0 and within the timeout: {self}")
        if self.threshold <= 0 or self.stable_pairs < 1:
            raise ConfigError(f"settle threshold must be > 0 and stable_pairs >= 1: {self}")


def thumbnail(image: NDArray[np.uint8], region: Region | None = None) -> NDArray[np.float32]:
    """A small blurred grey version of (a region of) a photo, for cheap change detection."""
    if region is not None:
        x0, y0, x1, y1 = region
        image = image[max(0, y0) : max(y0 + 1, y1), max(0, x0) : max(x0 + 1, x1)]
    grey = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY) if image.ndim == 3 else image
    height = max(1, round(grey.shape[0] * THUMBNAIL_WIDTH / max(1, grey.shape[1])))
    small = cv2.resize(grey, (THUMBNAIL_WIDTH, height), interpolation=cv2.INTER_AREA)
    return np.asarray(cv2.GaussianBlur(small.astype(np.float32), (3, 3), 0), dtype=np.float32)


def thumbnail_difference(a: NDArray[np.float32], b: NDArray[np.float32]) -> float:
    """The largest pixel difference: a ticked box changes a few thumbnail pixels a lot, while noise,
    averaged by the thumbnail's area mean and blur, changes every pixel a little."""
    if a.shape != b.shape:
        return float("inf")
    return float(np.max(np.abs(a - b)))


class SettleDetector:
    """Feeds on consecutive photos (with the time each was taken); says when the wait is over."""

    def __init__(self, params: SettleParams, region: Region | None = None) -> None:
        self.params = params
        self.region = region
        self._previous: NDArray[np.float32] | None = None
        self._first_ns: int | None = None
        self._agreeing = 0
        self.changing = False  # a change was seen since the first photo
        self.last_difference = float("inf")

    def feed(self, image: NDArray[np.uint8], stamp_ns: int) -> bool:
        """True when the screen has settled (or clearly did not respond)."""
        current = thumbnail(image, self.region)
        if self._first_ns is None:
            self._first_ns = stamp_ns
        if self._previous is not None:
            self.last_difference = thumbnail_difference(self._previous, current)
            if self.last_difference < self.params.threshold:
                self._agreeing += 1
            else:
                self._agreeing = 0
                self.changing = True
        self._previous = current
        if self.changing:
            return self._agreeing >= self.params.stable_pairs
        return stamp_ns - self._first_ns >= self.params.response_window_ns and self._agreeing >= 1


def sharpness(image: NDArray[np.uint8], region: Region | None = None) -> float:
    """Variance of the Laplacian over (a region of) a photo: low for a shaken or defocused shot."""
    if region is not None:
        x0, y0, x1, y1 = region
        image = image[max(0, y0) : max(y0 + 1, y1), max(0, x0) : max(x0 + 1, x1)]
    grey = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY) if image.ndim == 3 else image
    return float(cv2.Laplacian(grey, cv2.CV_32F).var())


class SharpnessGate:
    """Remembers how sharp a station's photos usually are, to retake one that came out blurred."""

    def __init__(self, ratio: float = 0.6, memory: int = 15) -> None:
        self.ratio = ratio
        self.memory = memory
        self._history: list[float] = []

    def acceptable(self, value: float) -> bool:
        if len(self._history) < 3:
            return True
        return value >= self.ratio * float(np.median(self._history))

    def remember(self, value: float) -> None:
        self._history = [*self._history[-(self.memory - 1) :], value]

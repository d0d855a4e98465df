"""Waiting for the screen to settle, by frame differencing on the camera's photos.

Devices take 0.1–8 s to respond and animate their transitions; a photo taken too early shows a
screen half-way between two states. Consecutive photos are compared on a small, blurred grey
thumbnail, which averages sensor noise away (a 16×16 area mean divides its deviation by 16) while
a moving transition still changes many thumbnail pixels.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from robotest.errors import ConfigError

THUMBNAIL_WIDTH = 96


@dataclass(frozen=True)
class SettleParams:
    interval_ns: int = 250_000_000  # between photos while waiting
    timeout_ns: int = 10_000_000_000  # give up waiting (a looping animation, a video): take the last photo
    min_wait_ns: int = 100_000_000  # a device never answers faster than this; photograph after it
    threshold: float = 1.5  # mean absolute thumbnail difference (grey levels) below which two photos agree
    stable_pairs: int = 1  # how many agreeing consecutive pairs make "settled"

    def __post_init__(self) -> None:
        if self.interval_ns <= 0 or self.timeout_ns <= 0 or self.min_wait_ns < 0:
            raise ConfigError(f"settle intervals must be positive: {self}")
        if self.threshold <= 0 or self.stable_pairs < 1:
            raise ConfigError(f"settle threshold must be > 0 and stable_pairs >= 1: {self}")


def thumbnail(image: NDArray[np.uint8]) -> NDArray[np.float32]:
    """A small blurred grey version of a photo, for cheap change detection."""
    grey = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY) if image.ndim == 3 else image
    height = max(1, round(grey.shape[0] * THUMBNAIL_WIDTH / grey.shape[1]))
    small = cv2.resize(grey, (THUMBNAIL_WIDTH, height), interpolation=cv2.INTER_AREA)
    return np.asarray(cv2.GaussianBlur(small.astype(np.float32), (3, 3), 0), dtype=np.float32)


def thumbnail_difference(a: NDArray[np.float32], b: NDArray[np.float32]) -> float:
    if a.shape != b.shape:
        return float("inf")
    return float(np.mean(np.abs(a - b)))


class SettleDetector:
    """Feeds on consecutive photos; says when the last ``stable_pairs`` pairs agreed."""

    def __init__(self, params: SettleParams) -> None:
        self.params = params
        self._previous: NDArray[np.float32] | None = None
        self._agreeing = 0
        self.last_difference = float("inf")

    def reset(self) -> None:
        self._previous = None
        self._agreeing = 0
        self.last_difference = float("inf")

    def feed(self, image: NDArray[np.uint8]) -> bool:
        current = thumbnail(image)
        if self._previous is not None:
            self.last_difference = thumbnail_difference(self._previous, current)
            self._agreeing = self._agreeing + 1 if self.last_difference < self.params.threshold else 0
        self._previous = current
        return self._agreeing >= self.params.stable_pairs

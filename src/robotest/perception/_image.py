"""Checks on images handed to perception: every public function validates its input here so a bad
frame becomes a :class:`PerceptionError` with a clear message, never a crash deep inside OpenCV.
"""

from __future__ import annotations

import cv2
import numpy as np
from numpy.typing import NDArray

from robotest.errors import PerceptionError

BgrImage = NDArray[np.uint8]
GreyImage = NDArray[np.uint8]

MIN_SIDE_PX = 32  # below this nothing on a screen is recognisable


def as_bgr(image: object, what: str = "image", min_side: int = MIN_SIDE_PX) -> BgrImage:
    """Return ``image`` as a contiguous HxWx3 uint8 BGR array; greyscale (HxW or HxWx1) is expanded.

    Raises :class:`PerceptionError` naming what was wrong for anything else.
    """
    if not isinstance(image, np.ndarray):
        raise PerceptionError(f"{what} must be a numpy array, got {type(image).__name__}")
    if image.size == 0:
        raise PerceptionError(f"{what} is empty (shape {image.shape}); pass a captured photo")
    if image.dtype != np.uint8:
        raise PerceptionError(
            f"{what} must have dtype uint8, got {image.dtype}; convert with "
            "np.clip(img, 0, 255).astype(np.uint8)"
        )
    if image.ndim == 3 and image.shape[2] == 1:
        image = image[:, :, 0]
    if image.ndim == 2:
        image = cv2.cvtColor(image, cv2.COLOR_GRAY2BGR)
    elif image.ndim == 3 and image.shape[2] == 4:
        image = cv2.cvtColor(image, cv2.COLOR_BGRA2BGR)
    elif not (image.ndim == 3 and image.shape[2] == 3):
        raise PerceptionError(f"{what} must be HxW, HxWx1, HxWx3 or HxWx4, got shape {image.shape}")
    height, width = image.shape[:2]
    if min(height, width) < min_side:
        raise PerceptionError(
            f"{what} is too small ({width}x{height} px); perception needs at least {min_side} px on each side"
        )
    return np.ascontiguousarray(image, dtype=np.uint8)


def to_grey(image: BgrImage) -> GreyImage:
    return np.asarray(cv2.cvtColor(image, cv2.COLOR_BGR2GRAY), dtype=np.uint8)


def value_channel(image: BgrImage) -> GreyImage:
    """HSV value (max of B, G, R): saturated app bars stay bright, unlike grey levels."""
    return np.asarray(image.max(axis=2), dtype=np.uint8)

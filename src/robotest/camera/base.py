"""The camera interface. Backends register by name; the recorder is handed a :class:`Camera`."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from robotest.errors import CameraError


@dataclass(frozen=True)
class Frame:
    """One photo: BGR uint8, HxWx3, with the session-clock time of its exposure, and the JPEG the
    camera delivered it as (a webcam's MJPEG, the simulator's), if any: logged as it came, it is the
    very photo perception saw, not a second generation of compression."""

    image: NDArray[np.uint8]
    stamp_ns: int
    encoded: bytes | None = None

    def __post_init__(self) -> None:
        if self.image.dtype != np.uint8 or self.image.ndim != 3 or self.image.shape[2] != 3:
            raise CameraError(
                f"a frame must be a HxWx3 uint8 BGR image, got dtype {self.image.dtype} "
                f"shape {self.image.shape}"
            )

    @property
    def width(self) -> int:
        return int(self.image.shape[1])

    @property
    def height(self) -> int:
        return int(self.image.shape[0])


class Camera(ABC):
    """A source of photos of the desk. Photos only: no backend may expose device internals."""

    name: str

    @abstractmethod
    def capture(self) -> Frame:
        """Take one photo; raise :class:`CameraError` if none arrives within the backend's timeout."""

    @property
    @abstractmethod
    def resolution(self) -> tuple[int, int]:
        """(width, height) of the photos in pixels."""

    def close(self) -> None:  # noqa: B027 - optional hook; most backends hold nothing to release
        """Release the device. Closing twice is harmless."""

    def __enter__(self) -> Camera:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

"""A real camera through OpenCV: a device index, a stream URL or a video file."""

from __future__ import annotations

import time
from pathlib import Path

import cv2
import numpy as np

from robotest.camera.base import Camera, Frame
from robotest.clock import Clock, WallClock
from robotest.errors import CameraError


class OpenCVCamera(Camera):
    """Photos from ``cv2.VideoCapture``.

    A webcam buffers frames, so each capture first discards what was queued (``flush_frames``) to get a
    photo of the screen as it is now, not as it was a few hundred milliseconds ago.
    """

    name = "opencv"

    def __init__(
        self,
        source: int | str,
        resolution: tuple[int, int] | None = (1280, 720),
        timeout_s: float = 2.0,
        flush_frames: int = 2,
        clock: Clock | None = None,
    ) -> None:
        if isinstance(source, str) and "://" not in source and not Path(source).exists():
            raise CameraError(
                f"camera source {source!r} is neither a device index, a URL nor an existing file"
            )
        self.source = source
        self.timeout_s = timeout_s
        self.flush_frames = flush_frames
        self.clock = clock or WallClock()
        self._capture = cv2.VideoCapture(source)
        if not self._capture.isOpened():
            raise CameraError(
                f"cannot open camera {source!r}: check the index, URL or file, and that no other "
                "program holds the device"
            )
        if resolution is not None and not isinstance(source, str):
            self._capture.set(cv2.CAP_PROP_FRAME_WIDTH, resolution[0])
            self._capture.set(cv2.CAP_PROP_FRAME_HEIGHT, resolution[1])
        self._is_file = isinstance(source, str) and "://" not in source
        self._closed = False
        self._size: tuple[int, int] | None = None

    @property
    def resolution(self) -> tuple[int, int]:
        if self._size is None:
            width = int(self._capture.get(cv2.CAP_PROP_FRAME_WIDTH))
            height = int(self._capture.get(cv2.CAP_PROP_FRAME_HEIGHT))
            self._size = (width, height)
        return self._size

    def capture(self) -> Frame:
        if self._closed:
            raise CameraError(f"camera {self.source!r} is closed")
        if not self._is_file:  # a file has no stale queue: every frame is the next one
            for _ in range(self.flush_frames):
                self._capture.grab()
        deadline = time.monotonic() + self.timeout_s
        while True:
            ok, image = self._capture.read()
            if ok and image is not None:
                break
            if self._is_file or time.monotonic() >= deadline:
                what = (
                    "reached its end" if self._is_file else f"delivered no frame for {self.timeout_s:.1f} s"
                )
                raise CameraError(f"camera {self.source!r} {what}; the session log keeps what was recorded")
            time.sleep(0.01)
        if image.ndim == 2:
            image = cv2.cvtColor(image, cv2.COLOR_GRAY2BGR)
        return Frame(np.ascontiguousarray(image, dtype=np.uint8), self.clock.now_ns())

    def close(self) -> None:
        if not self._closed:
            self._capture.release()
            self._closed = True

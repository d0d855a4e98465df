"""Images for reports and the viewer: logged photos decoded, rectified with the logged detection,
operation points marked, evidence laid side by side."""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np
from numpy.typing import NDArray

from robotest.errors import AnalyzerError
from robotest.perception.calibration import CameraCalibration, Undistorter
from robotest.perception.screen import warp
from robotest.schema import messages as msg

Image = NDArray[np.uint8]
MARK_COLOUR = (0, 0, 255)  # BGR red: where the stylus touched


def decode_jpeg(data: bytes, where: str) -> Image:
    image = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)
    if image is None:
        raise AnalyzerError(f"{where}: the logged photo is not a decodable JPEG ({len(data)} bytes)")
    return np.asarray(image, dtype=np.uint8)


def homography_of(detection: msg.ScreenDetection) -> NDArray[np.float64] | None:
    """The logged undistorted-px -> rectified-px homography, ``None`` when the screen was not found."""
    if not detection.found or detection.rectified_width <= 0 or detection.rectified_height <= 0:
        return None
    return np.asarray(detection.homography, np.float64).reshape(3, 3)


def rectified_screen(
    photo: Image, detection: msg.ScreenDetection, undistorter: Undistorter | None
) -> Image | None:
    """The screen as perception saw it: the photo undistorted, then warped by the logged homography."""
    homography = homography_of(detection)
    if homography is None:
        return None
    undistorted = undistorter.undistort(photo) if undistorter is not None else photo
    return warp(undistorted, homography, (detection.rectified_width, detection.rectified_height))


def undistorter_for(calibration: CameraCalibration | None) -> Undistorter | None:
    return Undistorter(calibration) if calibration is not None else None


def mark_point(image: Image, x: float, y: float, end: tuple[float, float] | None = None) -> Image:
    """A copy of a rectified screen with the operation's point (normalised coords) circled."""
    out = image.copy()
    h, w = out.shape[:2]
    radius = max(6, round(min(w, h) * 0.03))
    centre = (round(x * w), round(y * h))
    cv2.circle(out, centre, radius, MARK_COLOUR, max(2, radius // 4))
    cv2.drawMarker(out, centre, MARK_COLOUR, cv2.MARKER_CROSS, radius, 2)
    if end is not None and (abs(end[0] - x) + abs(end[1] - y)) > 1e-6:
        cv2.arrowedLine(out, centre, (round(end[0] * w), round(end[1] * h)), MARK_COLOUR, 2, tipLength=0.1)
    return out


def side_by_side(images: Sequence[Image | None], labels: Sequence[str], height: int = 480) -> Image:
    """Images scaled to one height, with a caption above each; a missing image is a grey panel."""
    panels = []
    for image, label in zip(images, labels, strict=True):
        if image is None:
            panel = np.full((height, height // 2, 3), 96, np.uint8)
            cv2.putText(
                panel, "no screen", (8, height // 2), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (255, 255, 255), 1
            )
        else:
            scale = height / image.shape[0]
            size = (max(1, round(image.shape[1] * scale)), height)
            panel = np.asarray(cv2.resize(image, size, interpolation=cv2.INTER_AREA), np.uint8)
        caption = np.full((28, panel.shape[1], 3), 255, np.uint8)
        cv2.putText(caption, label, (6, 20), cv2.FONT_HERSHEY_SIMPLEX, 0.55, (0, 0, 0), 1, cv2.LINE_AA)
        gap = np.full((height + 28, 8, 3), 255, np.uint8)
        panels += [np.vstack([caption, np.asarray(panel, np.uint8)]), gap]
    return np.asarray(np.hstack(panels[:-1]), dtype=np.uint8)


def encode_jpeg(image: Image, quality: int = 85) -> bytes:
    ok, data = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, quality])
    if not ok:
        raise AnalyzerError(f"JPEG encoding of a {image.shape} report image failed")
    return bytes(data.tobytes())

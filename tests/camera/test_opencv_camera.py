from pathlib import Path

import cv2
import numpy as np
import pytest

from robotest.camera.opencv import OpenCVCamera
from robotest.errors import CameraError


def write_video(path: Path, frames: int) -> None:
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter.fourcc(*"MJPG"), 10.0, (64, 48))
    assert writer.isOpened()
    for i in range(frames):
        image = np.full((48, 64, 3), 20 * i, np.uint8)
        writer.write(image)
    writer.release()


def test_a_video_file_delivers_its_frames_then_a_clear_error(tmp_path: Path) -> None:
    video = tmp_path / "desk.avi"
    write_video(video, 3)
    with OpenCVCamera(str(video), resolution=None) as camera:
        assert camera.resolution == (64, 48)
        means = [float(camera.capture().image.mean()) for _ in range(3)]
        assert means == sorted(means) and means[0] < means[-1]
        with pytest.raises(CameraError, match="reached its end"):
            camera.capture()


def test_a_missing_source_names_itself(tmp_path: Path) -> None:
    with pytest.raises(CameraError, match=r"nope\.avi"):
        OpenCVCamera(str(tmp_path / "nope.avi"))

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robotest.errors import CalibrationError, PerceptionError
from robotest.perception.calibration import CameraCalibration, Undistorter, calibrate_camera, load_images
from tests.perception.synth import chessboard_views, default_calibration


@pytest.fixture(scope="module")
def views() -> list[np.ndarray]:
    return chessboard_views(12, seed=3)


def test_zhang_calibration_recovers_the_lens(views: list[np.ndarray]) -> None:
    truth = default_calibration(True)
    cal = calibrate_camera(views, (9, 6), 27.0)
    assert cal.views_used >= 10
    assert cal.rms_px < 0.5
    assert cal.image_size == (1280, 720)
    assert abs(cal.k[0, 0] - truth.k[0, 0]) / truth.k[0, 0] < 0.02
    assert abs(cal.k[0, 2] - truth.k[0, 2]) < 10
    # the undistortion it implies agrees with the true lens over the field the views covered
    probe = np.array([[380.0, 210.0], [900.0, 510.0], [640.0, 360.0]])
    est = Undistorter(cal).undistort_points(probe)
    true = Undistorter(truth).undistort_points(probe)
    assert np.abs(est - true).max() < 1.0


def test_too_few_views_says_how_many(views: list[np.ndarray]) -> None:
    blank = [np.full((720, 1280, 3), 128, np.uint8)] * 3
    with pytest.raises(CalibrationError, match=r"in 2 of 5 images; at least 8 usable views"):
        calibrate_camera(views[:2] + blank, (9, 6))


def test_mixed_resolutions_are_refused(views: list[np.ndarray]) -> None:
    with pytest.raises(CalibrationError, match="640x360"):
        calibrate_camera([views[0], np.asarray(cv2.resize(views[1], (640, 360)), np.uint8)])


@pytest.mark.parametrize("suffix", [".yaml", ".json"])
def test_save_and_load_round_trip(tmp_path: Path, suffix: str) -> None:
    cal = default_calibration(True)
    path = tmp_path / f"calib{suffix}"
    cal.save(path)
    assert CameraCalibration.load(path) == cal


def test_load_reports_missing_field_and_file(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text("camera_matrix: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n")
    with pytest.raises(CalibrationError, match="image_size"):
        CameraCalibration.load(path)
    with pytest.raises(CalibrationError, match="cannot read"):
        CameraCalibration.load(tmp_path / "missing.yaml")


def test_calibration_for_another_resolution_is_refused() -> None:
    und = Undistorter(default_calibration(True))
    with pytest.raises(CalibrationError, match="1280x720 images but the frame is 1920x1080"):
        und.undistort(np.zeros((1080, 1920, 3), np.uint8))


@pytest.mark.parametrize(
    "image",
    [
        np.zeros((0, 0, 3), np.uint8),
        np.zeros((720, 1280, 3), np.float32),
        np.zeros((10, 10, 3), np.uint8),
        "x",
    ],
)
def test_bad_frames_raise_perception_error(image: object) -> None:
    with pytest.raises(PerceptionError):
        Undistorter(default_calibration(True)).undistort(image)  # type: ignore[arg-type]


def test_greyscale_frames_are_accepted() -> None:
    out = Undistorter(default_calibration(True)).undistort(np.full((720, 1280), 90, np.uint8))
    assert out.shape == (720, 1280, 3)


def test_invalid_calibration_values() -> None:
    with pytest.raises(CalibrationError, match="fx, fy > 0"):
        CameraCalibration(((0.0, 0, 0), (0, 1.0, 0), (0, 0, 1.0)), (), 0.0, (10, 10))
    with pytest.raises(CalibrationError, match="dist_coeffs"):
        CameraCalibration(((1.0, 0, 0), (0, 1.0, 0), (0, 0, 1.0)), (0.1, 0.2), 0.0, (10, 10))


def test_load_images_refuses_a_missing_directory(tmp_path: Path) -> None:
    with pytest.raises(CalibrationError, match="not a directory"):
        load_images(tmp_path / "nope")


@settings(max_examples=60, deadline=None)
@given(st.floats(0, 1279), st.floats(0, 719))
def test_point_undistortion_inverts_distortion(x: float, y: float) -> None:
    und = Undistorter(default_calibration(True))
    raw = und.distort_points(np.array([[x, y]]))
    back = und.undistort_points(raw)
    assert np.allclose(back, [[x, y]], atol=1e-3)

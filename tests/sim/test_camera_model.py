"""The camera model: lens maths, effect validation, and Zhang calibration recovering the true lens."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from robotest.errors import ConfigError
from robotest.geometry import DeskPoint
from robotest.sim.camera_model import (
    CameraMount,
    Chessboard,
    PhotoEffects,
    PhotoPipeline,
    board_pose,
    distort_pixels,
    distortion_map,
    project,
    render_chessboard_photo,
    undistort_pixels,
    webcam_intrinsics,
)


def test_distort_and_undistort_are_inverse_over_the_frame() -> None:
    intr = webcam_intrinsics((1280, 720), np.random.default_rng(3))
    grid = np.stack(np.meshgrid(np.linspace(0, 1279, 17), np.linspace(0, 719, 9)), axis=-1).reshape(-1, 2)
    back = distort_pixels(intr, undistort_pixels(intr, grid))
    assert np.abs(back - grid).max() < 1e-4


def test_distortion_agrees_with_opencv_projection() -> None:
    intr = webcam_intrinsics((1920, 1080), np.random.default_rng(5))
    pose = CameraMount(DeskPoint(200, 0, 8), 330.0, tilt_deg=8.0, tilt_azimuth_deg=40.0, roll_deg=3.0).pose()
    pts = np.array([[200.0 + dx, dy, 8.0] for dx in (-60, 0, 60) for dy in (-90, 0, 90)])
    undist, depth = project(intr, pose, pts)
    rvec, tvec = pose.rvec_tvec
    expected, _ = cv2.projectPoints(pts, rvec, tvec, intr.matrix(), intr.dist_coeffs())
    assert (depth > 0).all()
    assert np.abs(distort_pixels(intr, undist) - expected.reshape(-1, 2)).max() < 1e-6


def test_the_distortion_map_covers_the_whole_photo() -> None:
    intr = webcam_intrinsics((1280, 720), np.random.default_rng(9))
    dmap = distortion_map(intr)
    corners = np.array([[0, 0], [1279, 0], [1279, 719], [0, 719]], dtype=np.float64)
    src = undistort_pixels(intr, corners) + np.array(dmap.offset)
    cw, ch = dmap.canvas_size
    assert (src >= 0).all() and (src[:, 0] < cw - 1).all() and (src[:, 1] < ch - 1).all()


def test_camera_mount_without_tilt_looks_straight_down_with_desk_x_up() -> None:
    intr = webcam_intrinsics((1280, 720))
    pose = CameraMount(DeskPoint(200, 0, 0), 400.0, tilt_deg=0.0, roll_deg=0.0).pose()
    (centre, ahead, left), _ = project(intr, pose, np.array([[200, 0, 0], [250, 0, 0], [200, 50, 0]], float))
    assert np.allclose(centre, (intr.cx, intr.cy))
    assert ahead[1] < centre[1] and abs(ahead[0] - centre[0]) < 1e-9  # desk +x is photo up
    assert left[0] < centre[0] and abs(left[1] - centre[1]) < 1e-9  # desk +y is photo left


def test_unsupported_resolution_and_bad_effects_are_named() -> None:
    with pytest.raises(ConfigError, match="640x480"):
        webcam_intrinsics((640, 480))
    with pytest.raises(ConfigError, match=r"PhotoEffects\.noise_sigma"):
        PhotoEffects(noise_sigma=-1.0)
    with pytest.raises(ConfigError, match="severity"):
        PhotoEffects.sample(np.random.default_rng(0), severity=3.0)


def test_chessboard_photos_calibrate_back_to_the_true_intrinsics() -> None:
    rng = np.random.default_rng(11)
    intr = webcam_intrinsics((1280, 720), rng)
    mount = CameraMount(DeskPoint(200, 0, 0), 420.0, tilt_deg=5.0, tilt_azimuth_deg=200.0)
    pose = mount.pose()
    effects = PhotoEffects(defocus_sigma_px=0.6, noise_sigma=1.5, vignetting=0.1, jpeg_quality=90)
    pipeline = PhotoPipeline(intr, effects, np.random.default_rng(1))
    cw, ch = pipeline.distortion.canvas_size
    background = np.full((ch, cw, 3), 120, np.uint8)
    board = Chessboard((9, 6), 22.0)
    obj_points, img_points, errors = [], [], []
    views = [
        (0, 0, 0, 0, 0),
        (25, 0, 10, 20, -30),
        (-25, 5, -15, -20, 25),
        (0, 28, 0, 60, 40),
        (0, -28, 5, -50, -40),
        (18, 18, 30, 40, 60),
        (-18, -18, -30, -40, -60),
        (10, -20, 90, 0, 0),
    ]
    for tilt_x, tilt_y, spin, dx, dy in views:
        rotation, centre = board_pose(np.array([200.0 + dx, dy, 40.0]), tilt_x, tilt_y, spin)
        shot = render_chessboard_photo(
            intr,
            pose,
            board,
            board_rotation=rotation,
            board_centre=centre,
            background=background,
            pipeline=pipeline,
        )
        grey = cv2.cvtColor(shot.image, cv2.COLOR_BGR2GRAY)
        found, corners = cv2.findChessboardCorners(grey, board.inner_corners)
        assert found, f"board not found in view {(tilt_x, tilt_y, spin, dx, dy)}"
        corners = cv2.cornerSubPix(
            grey, corners, (5, 5), (-1, -1), (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 40, 1e-3)
        )
        found_pts = corners.reshape(-1, 2)
        if np.linalg.norm(found_pts[0] - shot.corners_px[0]) > np.linalg.norm(
            found_pts[0] - shot.corners_px[-1]
        ):
            found_pts = found_pts[::-1]  # OpenCV may start from the opposite corner of a symmetric board
        errors.append(np.linalg.norm(found_pts - shot.corners_px, axis=1).max())
        obj_points.append(board.object_points())
        img_points.append(found_pts.astype(np.float32).reshape(-1, 1, 2))
    assert max(errors) < 0.5, f"detected corners are off the truth by {max(errors):.2f} px"
    rms, k, dist, _, _ = cv2.calibrateCamera(
        obj_points, img_points, intr.resolution, None, None, flags=cv2.CALIB_FIX_K3
    )
    assert rms < 0.5
    assert abs(k[0, 0] - intr.fx) / intr.fx < 0.005 and abs(k[1, 1] - intr.fy) / intr.fy < 0.005
    assert abs(k[0, 2] - intr.cx) < 3 and abs(k[1, 2] - intr.cy) < 3
    assert abs(dist[0, 0] - intr.k1) < 0.02


def test_the_distortion_map_matches_exact_undistortion() -> None:
    intr = webcam_intrinsics((1280, 720), np.random.default_rng(21))
    dmap = distortion_map(intr)
    map_x, map_y = cv2.convertMaps(dmap.map1, dmap.map2, cv2.CV_32FC1)
    rng = np.random.default_rng(0)
    pts = np.stack([rng.integers(0, 1280, 200), rng.integers(0, 720, 200)], axis=1)
    exact = undistort_pixels(intr, pts.astype(np.float64)) + np.array(dmap.offset)
    mapped = np.stack([map_x[pts[:, 1], pts[:, 0]], map_y[pts[:, 1], pts[:, 0]]], axis=1)
    assert np.abs(mapped - exact).max() < 1 / 32 + 0.01  # the fixed-point map's resolution

"""Photos of the simulated world: determinism, corner truth, cutout pixels, arm occlusion, camera."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from numpy.typing import NDArray

from robotest.arm.kinematics import ArmGeometry, inverse, link_points
from robotest.errors import CameraError
from robotest.geometry import DeskPoint
from robotest.sim.camera_model import PhotoEffects, distort_pixels
from robotest.sim.sim_camera import SimCamera
from robotest.sim.world import StationTruth
from tests.sim.conftest import NOTCH_BOX, FakePanel, WorldFactory

CLEAN = PhotoEffects.clean()


def _photo_px(truth: StationTruth, panel_xy: tuple[float, float]) -> tuple[int, int]:
    h = truth.panel_to_undistorted
    p = h @ np.array([panel_xy[0], panel_xy[1], 1.0])
    x, y = distort_pixels(truth.intrinsics, (p[:2] / p[2]).reshape(1, 2))[0]
    return round(x), round(y)


def _edge_corners(grey: NDArray[np.uint8], quad: NDArray[np.float64]) -> NDArray[np.float64]:
    """Measure a bright quad's corners: sub-pixel 50 % crossings along each side, line fits, intersections."""
    img = grey.astype(np.float32)
    centre = quad.mean(axis=0)
    lines = []
    for i in range(4):
        a, b = quad[i], quad[(i + 1) % 4]
        along = (b - a) / np.linalg.norm(b - a)
        normal = np.array([along[1], -along[0]])
        if np.dot(normal, (a + b) / 2 - centre) < 0:
            normal = -normal
        points = []
        offsets = np.arange(-6.0, 6.01, 0.25)
        for t in np.linspace(0.15, 0.85, 40):
            p = a + t * (b - a)
            samples = p + offsets[:, None] * normal
            mx = samples[:, 0].astype(np.float32).reshape(1, -1)
            my = samples[:, 1].astype(np.float32).reshape(1, -1)
            profile = cv2.remap(img, mx, my, cv2.INTER_LINEAR).ravel()
            inside, outside = profile[:8].mean(), profile[-8:].mean()
            level = (inside + outside) / 2
            k = int(np.argmax(profile < level))
            frac = (profile[k - 1] - level) / (profile[k - 1] - profile[k])
            points.append(p + (offsets[k - 1] + frac * 0.25) * normal)
        vx, vy, x0, y0 = cv2.fitLine(np.array(points, np.float32), cv2.DIST_L2, 0, 0.01, 0.01).ravel()
        lines.append((np.array([x0, y0]), np.array([vx, vy])))
    corners = []
    for i in range(4):
        (p1, d1), (p2, d2) = lines[i - 1], lines[i]
        s = np.linalg.solve(np.stack([d1, -d2], axis=1), p2 - p1)
        corners.append(p1 + s[0] * d1)
    return np.array(corners)


def test_same_seed_gives_byte_identical_frames(make_world: WorldFactory) -> None:
    frames = []
    for _ in range(2):
        world = make_world(seed=7, panels={"dut": FakePanel(), "ref": FakePanel(notch=False)})
        cams = [SimCamera(world, "dut"), SimCamera(world, "ref")]
        frames.append([cam.capture() for cam in cams for _ in range(2)])
    for a, b in zip(*frames, strict=True):
        assert a.stamp_ns == b.stamp_ns
        assert a.image.tobytes() == b.image.tobytes()
    other = SimCamera(make_world(seed=8), "dut").capture()
    assert other.image.tobytes() != frames[0][0].image.tobytes()
    # Consecutive photos differ by their sensor noise, as a real webcam's do.
    assert frames[0][0].image.tobytes() != frames[0][1].image.tobytes()


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_screen_corner_truth_matches_the_photo_within_a_pixel(make_world: WorldFactory, seed: int) -> None:
    world = make_world(seed=seed, panels={"dut": FakePanel(fill=(255, 255, 255), notch=False)}, effects=CLEAN)
    photo = SimCamera(world, "dut").capture().image
    truth = world.truth("dut")
    k, dist = truth.intrinsics.matrix(), truth.intrinsics.dist_coeffs()
    undistorted = np.asarray(cv2.undistort(photo, k, dist), dtype=np.uint8)
    grey = np.asarray(cv2.cvtColor(undistorted, cv2.COLOR_BGR2GRAY), dtype=np.uint8)
    measured = _edge_corners(grey, truth.corners_undistorted_px)
    error = np.linalg.norm(measured - truth.corners_undistorted_px, axis=1)
    assert error.max() < 1.0, f"corner errors {error.round(2)} px"
    # And the distorted truth is the same corners through the lens.
    assert np.allclose(
        distort_pixels(truth.intrinsics, truth.corners_undistorted_px), truth.corners_distorted_px
    )
    assert np.abs(truth.corners_distorted_px - truth.corners_undistorted_px).max() > 1.0  # the lens matters


def test_the_cutout_is_black_in_the_photo(make_world: WorldFactory) -> None:
    world = make_world(seed=4, panels={"dut": FakePanel(fill=(230, 230, 230))}, effects=CLEAN)
    photo = cv2.cvtColor(SimCamera(world, "dut").capture().image, cv2.COLOR_BGR2GRAY)
    truth = world.truth("dut")
    x0, y0, x1, y1 = NOTCH_BOX
    notch_x, notch_y = _photo_px(truth, ((x0 + x1) / 2, (y0 + y1) / 2))
    lit_x, lit_y = _photo_px(truth, ((x0 + x1) / 2, y1 + 60))
    assert photo[notch_y, notch_x] < 40
    assert photo[lit_y, lit_x] > 200


def test_the_arm_occludes_the_screen_when_over_it(make_world: WorldFactory) -> None:
    world = make_world(seed=5, panels={"dut": FakePanel(fill=(240, 240, 240), notch=False)}, effects=CLEAN)
    geometry = ArmGeometry()
    frame = world.truth("dut").panel_frame
    centre = frame.panel_to_desk(360, 780)
    over_screen = link_points(geometry, inverse(geometry, centre.with_z(centre.z + 15.0)))
    parked = link_points(
        geometry, inverse(geometry, DeskPoint(130.0, -230.0 if centre.y > 0 else 230.0, 150.0))
    )
    cam = SimCamera(world, "dut")
    clear = cam.capture().image
    world.set_arm_pose_source(lambda: over_screen)
    occluded = cam.capture().image
    world.set_arm_pose_source(lambda: parked)
    parked_photo = cam.capture().image
    truth = world.truth("dut")
    mask = np.zeros(clear.shape[:2], np.uint8)
    cv2.fillConvexPoly(mask, np.round(truth.corners_distorted_px).astype(np.int32), 255)
    inside = mask > 0

    def changed(a: NDArray[np.uint8], b: NDArray[np.uint8]) -> float:
        diff = cv2.absdiff(cv2.cvtColor(a, cv2.COLOR_BGR2GRAY), cv2.cvtColor(b, cv2.COLOR_BGR2GRAY))
        return float(np.count_nonzero(diff[inside] > 60)) / float(np.count_nonzero(inside))

    assert changed(clear, occluded) > 0.02
    tip_x, tip_y = _photo_px(truth, (360, 780))
    assert cv2.cvtColor(occluded, cv2.COLOR_BGR2GRAY)[tip_y, tip_x] < 200  # the stylus is over the tip point
    assert changed(clear, parked_photo) < 0.001


def test_sim_camera_advances_the_clock_and_shows_only_photos(make_world: WorldFactory) -> None:
    world = make_world(seed=2)
    cam = SimCamera(world, "dut", exposure_ns=20_000_000)
    start = world.clock.now_ns()
    frame = cam.capture()
    assert frame.stamp_ns == start + 10_000_000
    assert world.clock.now_ns() == start + 20_000_000
    assert (frame.width, frame.height) == cam.resolution == (1280, 720)
    public = {k: v for k, v in vars(cam).items() if not k.startswith("_")}
    assert public == {"name": "sim-dut"}
    cam.close()
    with pytest.raises(CameraError, match="closed"):
        cam.capture()
    with pytest.raises(CameraError, match="'nope'"):
        SimCamera(world, "nope")


def test_full_hd_photos(make_world: WorldFactory) -> None:
    world = make_world(seed=3, resolution=(1920, 1080))
    frame = SimCamera(world, "dut").capture()
    assert (frame.width, frame.height) == (1920, 1080)
    corners = world.truth("dut").corners_distorted_px
    assert (corners > 0).all() and (corners[:, 0] < 1920).all() and (corners[:, 1] < 1080).all()

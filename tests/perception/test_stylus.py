"""The stylus tip finder: on drawn pens with a known tip, and on simulated photos with the arm in view."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest
from numpy.typing import NDArray

from robotest.errors import PerceptionError
from robotest.geometry import DeskPoint
from robotest.perception.stylus import TipHints, find_tip
from robotest.sim.camera_model import distort_pixels, project
from robotest.sim.rig import SimRig, SimRigConfig, build_sim_rig

Image = NDArray[np.uint8]


def _desk(seed: int = 7) -> Image:
    rng = np.random.default_rng(seed)
    base = np.full((360, 480, 3), (60, 110, 150), np.uint8)
    noise = rng.normal(0, 3, base.shape)
    return np.clip(base + noise, 0, 255).astype(np.uint8)


def _draw_pen(background: Image, tip: tuple[float, float], toward: tuple[float, float], width: int) -> Image:
    """A grey pen from ``toward`` to ``tip`` with a round end (OpenCV's thick line), sub-pixel placed,
    under a wider dark link that holds it, like the simulated arm."""
    image = background.copy()
    shift = 4
    s = 1 << shift

    def fixed(p: tuple[float, float]) -> tuple[int, int]:
        return (round(p[0] * s), round(p[1] * s))

    cv2.line(image, fixed(toward), fixed(tip), (150, 150, 155), width, cv2.LINE_AA, shift)
    # The holder comes in from beyond the picture's edge, as the arm does.
    beyond = (toward[0] + 3.0 * (toward[0] - tip[0]), toward[1] + 3.0 * (toward[1] - tip[1]))
    cv2.line(image, fixed(toward), fixed(beyond), (50, 48, 46), 3 * width, cv2.LINE_AA, shift)
    return np.asarray(cv2.GaussianBlur(image, (0, 0), 0.8), dtype=np.uint8)


@pytest.mark.parametrize(
    ("tip", "toward"),
    [((300.3, 180.6), (240.0, 150.0)), ((201.75, 120.25), (215.0, 210.0)), ((350.5, 250.5), (300.0, 300.0))],
)
def test_tip_of_a_drawn_pen_to_a_fraction_of_a_pixel(
    tip: tuple[float, float], toward: tuple[float, float]
) -> None:
    background = _desk()
    photo = _draw_pen(background, tip, toward, 20)
    found = find_tip(photo, background, TipHints(radius_px=(6.0, 16.0)))
    assert found is not None
    assert math.dist(found.tip_px, tip) < 0.3
    assert found.radius_px == pytest.approx(10.0, abs=2.0)  # the pen's half width: its width was removed


def _split_ground(tip: tuple[float, float], angle_rad: float) -> Image:
    """A background with a boundary through ``tip``: a white screen on one side, a blue UI bar on the
    other (the pen's cap straddles both)."""
    ys, xs = np.mgrid[0:360, 0:480]
    light = (xs - tip[0]) * math.cos(angle_rad) + (ys - tip[1]) * math.sin(angle_rad) > 0
    ground = np.empty((360, 480, 3), np.uint8)
    ground[light], ground[~light] = (235, 238, 240), (150, 90, 20)
    return ground


@pytest.mark.parametrize("turn", [1, 2, 3, 4, 5, 10])
def test_the_tip_does_not_move_with_the_ground_under_it(turn: int) -> None:
    """Where the pen is lighter than one side of the ground and darker than the other, the edge is
    where half of each pixel is pen, not where the difference from the ground is half its median."""
    tip = (240.3 + turn * 0.37 % 1, 180.6 - turn * 0.23 % 1)
    axis = math.radians(30 * turn)
    toward = (tip[0] - 70 * math.cos(axis), tip[1] - 70 * math.sin(axis))
    ground = _split_ground(tip, axis + math.radians(60 + 20 * (turn % 3)))
    photo = ground.copy()

    def fixed(p: tuple[float, float], dx: int = 0) -> tuple[int, int]:  # 1/16 px, OpenCV's shift 4
        return (round(p[0] * 16) + dx, round(p[1] * 16) + dx)

    beyond = (toward[0] + 3.0 * (toward[0] - tip[0]), toward[1] + 3.0 * (toward[1] - tip[1]))
    cv2.line(photo, fixed(toward), fixed(beyond), (50, 48, 46), 40, cv2.LINE_AA, 4)
    cv2.line(photo, fixed(toward), fixed(tip), (150, 150, 155), 22, cv2.LINE_AA, 4)
    # The highlight a round pen shows toward the light, as the simulated arm draws it.
    off = -round(22 * 0.2 * 16)
    cv2.line(photo, fixed(toward, off), fixed(tip, off), (205, 205, 210), 5, cv2.LINE_AA, 4)
    blurred = np.asarray(cv2.GaussianBlur(photo, (0, 0), 0.8), dtype=np.uint8)
    background = np.asarray(cv2.GaussianBlur(ground, (0, 0), 0.8), dtype=np.uint8)
    found = find_tip(blurred, background, TipHints(radius_px=(6.0, 16.0)))
    assert found is not None
    assert math.dist(found.tip_px, tip) < 0.15  # measured 0.02-0.05 px (0.3-0.5 px before unmixing)


def test_no_arm_in_view_is_none() -> None:
    background = _desk(1)
    assert find_tip(_desk(2), background) is None


def test_a_wide_link_hiding_the_pen_is_refused_by_the_radius_range() -> None:
    background = _desk()
    photo = background.copy()
    cv2.line(photo, (100, 100), (260, 180), (50, 48, 46), 60, cv2.LINE_AA)
    assert find_tip(photo, background, TipHints(radius_px=(6.0, 16.0))) is None


def test_the_tip_must_lie_in_the_hinted_window() -> None:
    background = _desk()
    photo = _draw_pen(background, (300.0, 180.0), (240.0, 150.0), 20)
    assert find_tip(photo, background, TipHints(near_px=(100.0, 300.0), search_radius_px=30.0)) is None
    assert find_tip(photo, background, TipHints(near_px=(290.0, 175.0), search_radius_px=30.0)) is not None


def test_bad_input_is_a_perception_error() -> None:
    background = _desk()
    with pytest.raises(PerceptionError, match="background"):
        find_tip(background, background[:100])
    with pytest.raises(PerceptionError, match="uint8"):
        find_tip(background.astype(np.float32), background)
    with pytest.raises(PerceptionError, match="search_radius_px"):
        TipHints(search_radius_px=0.0)


# ---------------------------------------------------------------------------- the simulated rig


def _arc_to(sim: SimRig, target: DeskPoint, via_z: float) -> None:
    """Move the simulated arm there over an arc at ``via_z`` (straight lines may cut the base's dead zone)."""
    start = sim.arm.position()
    sim.arm.move_to(start.with_z(via_z), 200.0)
    r0, r1 = math.hypot(start.x, start.y), math.hypot(target.x, target.y)
    a0, a1 = math.atan2(start.y, start.x), math.atan2(target.y, target.x)
    for i in range(1, 13):
        t = i / 12
        r, a = r0 + (r1 - r0) * t, a0 + (a1 - a0) * t
        sim.arm.move_to(DeskPoint(r * math.cos(a), r * math.sin(a), via_z), 200.0)
    sim.arm.move_to(target, 200.0)


@pytest.fixture(scope="module")
def rig_photos() -> list[tuple[Image, Image, NDArray[np.float64]]]:
    """Photos with the stylus 5 mm over a ring of points around the device, the background without the
    arm (median of three parked photos) and, for evaluation only, the true tip pixel."""
    with build_sim_rig(SimRigConfig(app="notes", dut="phone-regular", seed=6)) as sim:
        station = sim.truth.station("dut")
        glass = station.panel_frame.geometry.body_thickness_mm
        parked = []
        for yaw in (-75.0, 0.0, 75.0):
            a = math.radians(yaw)
            _arc_to(sim, DeskPoint(200 * math.cos(a), 200 * math.sin(a), 110.0), 110.0)
            parked.append(sim.cameras["dut"].capture().image)
        background = np.median(np.stack(parked), axis=0).astype(np.uint8)
        shots = []
        # Where the pen shows: on the arm's side of the camera's nadir, leaning out from under its holder.
        nadir = station.camera_pose.position[:2]
        back = math.atan2(-nadir[1], -nadir[0])
        for distance in (75.0, 95.0, 115.0):
            for turn in (-60.0, -30.0, 0.0, 30.0, 60.0):
                a = back + math.radians(turn)
                target = DeskPoint(
                    nadir[0] + distance * math.cos(a), nadir[1] + distance * math.sin(a), glass + 5.0
                )
                _arc_to(sim, target, glass + 30.0)
                px, _ = project(
                    station.intrinsics, station.camera_pose, np.array([[target.x, target.y, target.z]])
                )
                true_px = distort_pixels(station.intrinsics, px)[0]
                shots.append((sim.cameras["dut"].capture().image, background, true_px))
        return shots


def test_tip_in_simulated_photos_to_a_fraction_of_a_pixel(
    rig_photos: list[tuple[Image, Image, NDArray[np.float64]]],
) -> None:
    errors = []
    for photo, background, true_px in rig_photos:
        # As ``calibrate arm`` gives them: a prediction some pixels off, and the pen's size.
        near = (float(true_px[0]) + 12.0, float(true_px[1]) - 9.0)
        found = find_tip(
            photo, background, TipHints(near_px=near, search_radius_px=40.0, radius_px=(8.0, 16.0))
        )
        if found is not None:
            errors.append(math.dist(found.tip_px, true_px))
    assert len(errors) >= 0.5 * len(rig_photos)  # measured: 9 of 15 (the rest: refused, not wrong)
    assert float(np.median(errors)) < 0.5
    assert max(errors) < 1.5

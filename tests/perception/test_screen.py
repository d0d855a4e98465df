from __future__ import annotations

import math

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robotest.analyzer.metrics import visible_area
from robotest.errors import PerceptionError
from robotest.perception.calibration import CameraCalibration, Undistorter
from robotest.perception.screen import (
    ScreenConfig,
    ScreenTracker,
    _completed,
    _out_to_panel_edge,
    _outline_quads,
    _value_float,
    camera_cutout_at_top,
    camera_to_screen,
    detect_screen,
    fit_screen_in_body,
    follow_ring,
    homography_for,
    panel_edge_quad,
    past_occluded_ends,
    polygon_area,
    rectified_size_for,
    rectify,
    reduce_to_quad,
    ring_of,
    screen_to_camera,
    warp,
)
from robotest.sim.rig import SimRigConfig, Theme, build_sim_rig
from robotest.sim.scene import PlacementOptions
from tests.perception.synth import Gui, Photo, photograph, render_gui


def corner_errors(photo: Photo, corners: tuple[tuple[float, float], ...]) -> np.ndarray:
    return np.asarray(np.linalg.norm(np.asarray(corners) - photo.corners_px, axis=1), dtype=np.float64)


@pytest.mark.parametrize(
    ("theme", "kwargs"),
    [
        ("light", {}),
        ("dark", {}),
        ("light", {"arm": True}),
        ("dark", {"notch": True}),
        ("light", {"decoys": True, "yaw_deg": 90.0}),
    ],
)
def test_detects_the_screen_with_subpixel_corners(theme: str, kwargs: dict[str, object]) -> None:
    gui = render_gui(theme=theme, seed=4)
    photo = photograph(gui.image, seed=21, **kwargs)  # type: ignore[arg-type]
    undistorted = Undistorter(photo.calibration).undistort(photo.raw)
    # orientation from the previous frame's hint: a detection near the truth
    detection = detect_screen(undistorted)
    assert detection.found
    errors = min(
        (corner_errors(photo, tuple(np.roll(np.asarray(detection.corners_px), k, axis=0))) for k in range(4)),
        key=lambda e: float(e.mean()),
    )
    assert errors.max() < 2.0, errors


@pytest.mark.parametrize("seed", [5, 7])
def test_finds_a_dark_screen_with_the_arm_across_its_body(seed: int) -> None:
    # the arm is as dark as the housing: the dark region's hull takes it in (these two poses failed
    # before the body was read from its outline's straight runs)
    gui = render_gui(theme="dark", seed=seed)
    photo = photograph(gui.image, seed=100 + seed, arm=True)
    detection = detect_screen(Undistorter(photo.calibration).undistort(photo.raw))
    assert detection.found
    errors = min(
        (corner_errors(photo, tuple(np.roll(np.asarray(detection.corners_px), k, axis=0))) for k in range(4)),
        key=lambda e: float(e.mean()),
    )
    assert errors.max() < 2.0, errors


def _device_on_desk(
    *, unlit_right: float | None, arm: bool, side_face: bool
) -> tuple[np.ndarray, np.ndarray]:
    """A grey photo of a light screen in its body on a desk, and the corners of its lit area.
    ``unlit_right``: a housing covers the screen's right 30 px, which show unlit glass this much darker
    than the bezel; ``arm``: a bar crosses the right side; ``side_face``: a 6 px bezel, and past the
    outline's right and bottom the body's side (brighter than its face, darker than the desk)."""
    image = np.full((400, 640), 120.0, np.float32)
    if side_face:
        cv2.rectangle(image, (100, 80), (509, 329), 50.0, -1)
    cv2.rectangle(image, (100, 80), (499, 319), 31.0, -1)
    bezel = 6 if side_face else 30
    x0, y0, x1, y1 = 100 + bezel, 80 + bezel, 499 - bezel, 319 - bezel
    cv2.rectangle(image, (x0, y0), (x1, y1), 230.0, -1)
    for y in range(y0 + 20, y1 - 10, 24):  # rows of text
        cv2.line(image, (x0 + 20, y), (x0 + 150, y), 90.0, 2)
    lit_x1 = x1
    if unlit_right is not None:
        lit_x1 = x1 - 30
        cv2.rectangle(image, (lit_x1 + 1, y0), (x1, y1), 31.0 - unlit_right, -1)
    if arm:
        cv2.rectangle(image, (lit_x1 - 60, 150), (639, 185), 60.0, -1)
    noisy = cv2.GaussianBlur(image, (0, 0), 0.8) + np.random.default_rng(3).normal(0, 1.5, image.shape)
    grey = np.clip(noisy, 0, 255).astype(np.uint8)
    lit = np.array([[x0, y0], [lit_x1 + 1, y0], [lit_x1 + 1, y1 + 1], [x0, y1 + 1]], np.float64)
    return np.repeat(grey[:, :, None], 3, axis=2), lit


@pytest.mark.parametrize(
    ("unlit_right", "arm", "side_face"),
    [(10.0, True, False), (10.0, False, False), (None, False, True)],
    ids=["unlit-glass-under-the-arm", "unlit-glass", "thin-bezel-and-body-side"],
)
def test_the_screen_fitted_in_its_body_is_its_lit_area(
    unlit_right: float | None, arm: bool, side_face: bool
) -> None:
    # the arm crosses the unlit glass and the bezel alike, so the strip is judged where it is not; a
    # thin bezel's band ends at the outline even though the body's side beyond is uniform too
    image, lit = _device_on_desk(unlit_right=unlit_right, arm=arm, side_face=side_face)
    body = np.array([[100, 80], [500, 80], [500, 320], [100, 320]], np.float64)
    near = lit + np.array([[-3, -2], [4, -3], [3, 2], [-2, 3]])
    for rough in (body, near):
        fitted = fit_screen_in_body(_value_float(image), rough, 48)
        assert fitted is not None
        assert np.abs(fitted[0] - lit).max() < 1.5, fitted[0]


def _simulated_photo(config: SimRigConfig) -> tuple[np.ndarray, np.ndarray]:
    """A simulated photo (undistorted with the true lens) and, for evaluation only, the corners of the
    part of its panel the camera sees."""
    with build_sim_rig(config) as rig:
        rig.clock.advance_ns(2_000_000_000)
        photo = rig.cameras["dut"].capture().image
        truth = rig.truth.station("dut")
    area = visible_area(config.dut)
    assert area is not None
    panel = np.array(
        [[area.x0, area.y0, 1], [area.x1, area.y0, 1], [area.x1, area.y1, 1], [area.x0, area.y1, 1]]
    )
    pts = (truth.panel_to_undistorted @ panel.T).T
    k = truth.intrinsics.matrix()
    dist = truth.intrinsics.dist_coeffs().ravel()
    calibration = CameraCalibration(
        tuple((float(r[0]), float(r[1]), float(r[2])) for r in k),
        tuple(float(v) for v in dist),
        0.0,
        (int(photo.shape[1]), int(photo.shape[0])),
    )
    return Undistorter(calibration).undistort(photo), np.asarray(pts[:, :2] / pts[:, 2:], np.float64)


@pytest.mark.parametrize(
    ("app", "dut", "theme", "seed"),
    [
        ("banking", "phone-punch-hole", "light", 168),
        ("city", "phone-notch", "light", 137),
        ("city", "phone-punch-hole", "light", 100033),
        ("hmi", "phone-regular", "dark", 99),
        ("shopping", "phone-regular", "dark", 100039),
        ("hmi", "hmi-7in-framed", "dark", 100075),
        ("hmi", "hmi-7in-framed", "dark", 195),
        ("shopping", "phone-notch", "dark", 87),
        ("hmi", "phone-punch-hole", "dark", 123),
        ("diet", "hmi-7in", "dark", 186),
        ("diet", "phone-notch", "dark", 162),
        ("notes", "hmi-7in-framed", "light", 125),
        ("notes", "hmi-7in", "light", 100101),
        ("hmi", "phone-notch", "dark", 187),
        ("banking", "hmi-7in-framed", "light", 100080),
        ("hmi", "phone-punch-hole", "dark", 100083),
        ("banking", "hmi-7in-framed", "light", 100120),
        ("diet", "hmi-7in", "dark", 100066),
        ("diet", "hmi-7in", "dark", 100106),
        ("diet", "phone-notch", "dark", 100162),
        ("diet", "phone-regular", "dark", 100194),
        ("settings", "phone-punch-hole", "dark", 198),
        ("diet", "phone-punch-hole", "dark", 18),
        ("settings", "hmi-7in-framed", "dark", 100030),
        ("diet", "phone-punch-hole", "dark", 100098),
        ("diet", "phone-regular", "dark", 114),
        ("shopping", "hmi-7in-framed", "dark", 95),
        ("settings", "hmi-7in", "dark", 100006),
        ("shopping", "hmi-7in", "dark", 100111),
        ("diet", "hmi-7in", "dark", 100186),
        ("banking", "hmi-7in", "light", 100176),
    ],
)
def test_detects_simulated_screens_that_once_failed(app: str, dut: str, theme: Theme, seed: int) -> None:
    # bench poses (seed 0 #168, #137, #99, #195, #87, #123, #186, #162, #125; held-out seed 1 #33, #39,
    # #75, #101). Light: thin bezels whose body's side beyond the outline was taken for the bezel, a
    # corner 14-435 px off. Dark: glare lifting a side's bezel over the dark UI's light (a corner 15-60 px
    # off), and, once that was allowed, a framed HMI's unlit strip taken up to a faint line in the dark UI
    # inside it and a notched phone's bezel placed past its app bar (its other sides' bezels were lifted
    # by glare, so the bezel there, darker than theirs, did not look like one); a screen cut short at its
    # status bar, whose body's end lies under the arm (67 px); a dark UI's panel taken for the bezel along
    # a long side (7-27 px). Seed 0 #125: a light framed HMI's unlit strip only 3 levels under its bezel
    # taken for screen (30 px). Seed 1 #101: a screen found whole extended past the sheet of paper its
    # body lies on to a notebook beyond (528 px). Seed 0 #187, seed 1 #80: a blurred edge's flank, a line
    # tilted across it, taken for the screen's edge (20, 6 px); seed 1 #83: a line in the dark UI whose
    # outline is not parallel to it taken for the screen's edge (5 px); seed 1 #120: a light framed
    # HMI's unlit strip as dark as its bezel (within 2 levels) taken for screen (29 px). Seed 1 #66,
    # #106: a dark UI exactly as dark as its bezel, its own boundaries a margin further in taken for
    # the screen's on every side (21 px), where only the panel's unlit border shows the edge. Seed 1
    # #162, #194: dark phones on a dark slate desk, the desk's darker parts traced as part of the body,
    # so the screen fitted in it, right, did not lie evenly inside it and a UI's part or a quad out on
    # the desk was taken (248, 19 px). Seed 0 #198: a dark UI's edge, the true one (7.6 levels/px), ranked
    # fourth among its side's hypotheses under the UI's own lines (10.7-12.3) and was not combined
    # (3.6 px). Seed 0 #18: on one side of a dark UI, the desk beyond the body's outline taken for the
    # bezel, 52 levels brighter than the other sides' (11.6 px); seed 1 #30, #98: a wrong outline's
    # fit, whose bezels now agree better in level, no longer outscores the right one (18, 238 px). Seed
    # 0 #114: a dark UI's cards taken for the screen, its empty part below them as dark as the housing
    # and too wide for a chin (213 px). Seed 0 #95, seed 1 #6 #111 #186: a dark UI's own band along a
    # side, darker than the bezel but at most half as wide, taken for unlit glass (7-14 px). Seed 1
    # #176: a light UI's long side, its band widened by the body's side a tilt shows, moved a bezel's
    # width inside its outline as a dark UI's margin is (10.9 px). Each within the bench's 3 px p95
    placement = PlacementOptions(mode="free", camera_tilt_deg=(0.0, 12.0))
    config = SimRigConfig(app=app, dut=dut, theme=theme, seed=seed, placement=placement)
    image, visible = _simulated_photo(config)
    detection = detect_screen(image)
    assert detection.found
    corners = np.asarray(detection.corners_px)
    worst = min(float(np.linalg.norm(np.roll(corners, k, 0) - visible, axis=1).max()) for k in range(4))
    assert worst < 3.0, (corners, visible)


def _turned_rectangle(centre: tuple[float, float], size: tuple[float, float], deg: float) -> np.ndarray:
    t = math.radians(deg)
    w, h = size
    corners = np.array([[-w / 2, -h / 2], [w / 2, -h / 2], [w / 2, h / 2], [-w / 2, h / 2]])
    return np.asarray(corners @ np.array([[math.cos(t), math.sin(t)], [-math.sin(t), math.cos(t)]]) + centre)


def _dark_ui_in_its_body(turn_deg: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A photo of a dark UI as dark as its bezel (drawn at 4x and averaged down), and its body's
    outline, its panel's edge and the UI's own boundary: the panel's edge shows only as the faint line
    of its unlit border, 20 px inside the outline and turned ``turn_deg`` against it (the outline is
    at another depth, rounded at its corners); the UI's boundary lies 7 px further in, along it."""
    k = 4
    image = np.full((480 * k, 640 * k), 120.0, np.float32)
    body = _turned_rectangle((320, 240), (440, 270), 10.0)
    panel = _turned_rectangle((320, 240), (400, 230), 10.0 + turn_deg)
    ui = _turned_rectangle((320, 240), (386, 216), 10.0 + turn_deg)
    cv2.fillPoly(image, [np.round(body * k).astype(np.int32)], 32.0)
    cv2.polylines(image, [np.round(panel * k).astype(np.int32)], True, 26.0, k)
    cv2.fillPoly(image, [np.round(ui * k).astype(np.int32)], 60.0)
    small = cv2.resize(image, (640, 480), interpolation=cv2.INTER_AREA)
    noisy = cv2.GaussianBlur(small, (0, 0), 0.8) + np.random.default_rng(0).normal(0, 1.0, small.shape)
    grey = np.clip(noisy, 0, 255).astype(np.uint8)
    return np.repeat(grey[:, :, None], 3, axis=2), body, panel, ui


@pytest.mark.parametrize("turn_deg", [0.0, 0.8, -0.8])
def test_a_dark_ui_s_boundary_is_moved_out_to_its_panel_s_edge_turned_against_the_outline(
    turn_deg: float,
) -> None:
    image, body, panel, ui = _dark_ui_in_its_body(turn_deg)
    value = _value_float(image)
    moved = _out_to_panel_edge(value, ui, [body], 640.0 * 480.0, ScreenConfig())
    worst = min(float(np.linalg.norm(np.roll(moved, k, 0) - panel, axis=1).max()) for k in range(4))
    assert worst < 1.5
    if turn_deg:  # looked for along the outline only (no screen found yet), the turned line smears
        assert panel_edge_quad(value, body, None, ScreenConfig().side_samples) is None


@pytest.mark.parametrize(
    ("dut", "theme", "cutout"),
    [
        ("phone-notch", "light", True),
        ("phone-notch", "dark", True),
        ("phone-punch-hole", "light", True),
        ("phone-punch-hole", "dark", True),
        ("phone-regular", "light", False),  # its nav bar's home button, dark on light, is no cutout
    ],
)
def test_a_camera_cutout_shows_at_the_top_of_an_upright_phone_screen_only(
    dut: str, theme: Theme, cutout: bool
) -> None:
    image, visible = _simulated_photo(SimRigConfig(app="settings", dut=dut, theme=theme, seed=5))
    size = rectified_size_for(visible, ScreenConfig(rectified_long_side=480))
    upright = warp(image, homography_for(visible, size), size)
    assert camera_cutout_at_top(upright) is cutout
    assert not camera_cutout_at_top(np.ascontiguousarray(upright[::-1, ::-1]))


def _phone_beside_the_arm(*, wood_grain: bool) -> tuple[np.ndarray, np.ndarray]:
    """A grey photo of a light phone screen in its thin bezel, the arm (a dark bar with a light stripe)
    parked beside it on the desk, and the corners of the screen; ``wood_grain``: the desk is striped
    as wood is, edges everywhere, instead of bare."""
    rows, cols = np.mgrid[0:480, 0:720].astype(np.float32)
    image = np.full((480, 720), 110.0, np.float32)
    if wood_grain:
        image += 25.0 * np.sin((rows + 6.0 * np.sin(cols / 40.0)) * 2 * np.pi / 9.0)
    cv2.rectangle(image, (250, 90), (449, 449), 30.0, -1)
    x0, y0, x1, y1 = 258, 98, 441, 441
    cv2.rectangle(image, (x0, y0), (x1, y1), 225.0, -1)
    for y in range(y0 + 30, y1 - 20, 30):  # rows of text
        cv2.line(image, (x0 + 15, y), (x0 + 110, y), 80.0, 2)
    cv2.rectangle(image, (520, 0), (600, 479), 45.0, -1)
    cv2.rectangle(image, (545, 0), (565, 479), 110.0, -1)
    noisy = cv2.GaussianBlur(image, (0, 0), 1.0) + np.random.default_rng(3).normal(0, 1.5, image.shape)
    grey = np.clip(noisy, 0, 255).astype(np.uint8)
    screen = np.array([[x0, y0], [x1 + 1, y0], [x1 + 1, y1 + 1], [x0, y1 + 1]], np.float64)
    return np.repeat(grey[:, :, None], 3, axis=2), screen


@pytest.mark.parametrize("wood_grain", [False, True], ids=["bare-desk", "wood-grain"])
def test_the_screen_is_not_grown_across_the_desk_to_the_arm_beside_it(wood_grain: bool) -> None:
    # the quad from the screen's left edge to the arm's far edge holds the screen and looks as good;
    # on a bare desk the bare strip tells; on wood the grain hides it, but the arm is no bezel: the
    # grown quad's bezel evidence drops
    image, screen = _phone_beside_the_arm(wood_grain=wood_grain)
    detection = detect_screen(image)
    assert detection.found
    corners = np.asarray(detection.corners_px)
    worst = min(float(np.abs(np.roll(corners, k, 0) - screen).max()) for k in range(4))
    assert worst < 1.5, corners


def test_a_quad_with_a_corner_no_rectangle_has_is_completed_from_the_other_three() -> None:
    screen = np.array([[100.0, 50.0], [300.0, 60.0], [290.0, 400.0], [95.0, 390.0]])
    assert _completed(screen) == []  # a photographed rectangle's corners are all near 90 degrees
    cut = screen.copy()
    cut[2] = [200.0, 300.0]  # pulled in by the arm over it
    completions = _completed(cut)
    assert len(completions) == 4
    # the parallelogram through the three true corners puts the fourth 5 px from where it is
    assert min(float(np.abs(q - screen).max()) for q in completions) < 6.0


@pytest.mark.parametrize("angle_deg", [20.0, 45.0, 70.0])
@pytest.mark.parametrize("arm_width", [90.0, 130.0, 170.0])
def test_finds_the_screen_whose_corner_the_arm_hides(angle_deg: float, arm_width: float) -> None:
    # the arm's round end covers the screen's bottom right corner and the bezel around it: a
    # candidate has a corner where the arm's edge meets the screen's
    rows, cols = np.mgrid[0:480, 0:720].astype(np.float32)
    image = np.full((480, 720), 110.0, np.float32)
    cv2.rectangle(image, (250, 60), (449, 419), 30.0, -1)
    x0, y0, x1, y1 = 258, 68, 441, 411
    cv2.rectangle(image, (x0, y0), (x1, y1), 225.0, -1)
    for y in range(y0 + 30, y1 - 20, 30):  # rows of text
        cv2.line(image, (x0 + 15, y), (x0 + 110, y), 80.0, 2)
    tip_x, tip_y, angle = x1 - 30.0, y1 - 40.0, math.radians(angle_deg)
    along = (cols - tip_x) * math.cos(angle) + (rows - tip_y) * math.sin(angle)
    across = -(cols - tip_x) * math.sin(angle) + (rows - tip_y) * math.cos(angle)
    arm = ((along > 0) & (np.abs(across) < arm_width / 2)) | (
        np.hypot(cols - tip_x, rows - tip_y) < arm_width / 2
    )
    image[arm] = 45.0
    image[arm & (np.abs(across) < arm_width / 8)] = 110.0  # the light stripe along it
    noisy = cv2.GaussianBlur(image, (0, 0), 1.0) + np.random.default_rng(3).normal(0, 1.5, image.shape)
    grey = np.clip(noisy, 0, 255).astype(np.uint8)
    detection = detect_screen(np.repeat(grey[:, :, None], 3, axis=2))
    assert detection.found
    screen = np.array([[x0, y0], [x1 + 1, y0], [x1 + 1, y1 + 1], [x0, y1 + 1]], np.float64)
    corners = np.asarray(detection.corners_px)
    worst = min(float(np.abs(np.roll(corners, k, 0) - screen).max()) for k in range(4))
    assert worst < 1.5, corners


def _phone_whose_end_the_arm_covers(arm_x: float, angle_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """A light phone turned by ``angle_deg`` with a darker bar across its screen's end, and the arm's
    elbow over that end: its round edge hides the bar's middle, a corner and the bezel there, centred
    at ``arm_x`` px along the end (before the turn). The photo and the screen's true corners."""
    rows, cols = np.mgrid[0:480, 0:720].astype(np.float32)
    image: np.ndarray = np.full((480, 720), 110.0, np.float32)
    x0, y0, x1, y1 = 300, 60, 459, 409
    cv2.rectangle(image, (x0 - 9, y0 - 9), (x1 + 9, y1 + 9), 32.0, -1)
    cv2.rectangle(image, (x0, y0), (x1, y1), 225.0, -1)
    for y in range(y0 + 30, y1 - 80, 30):  # rows of text
        cv2.line(image, (x0 + 15, y), (x0 + 100, y), 80.0, 2)
    cv2.rectangle(image, (x0, y1 - 45), (x1, y1 - 15), 150.0, -1)
    turn = cv2.getRotationMatrix2D((380.0, 235.0), angle_deg, 1.0)
    image = cv2.warpAffine(image, turn, (720, 480), borderValue=110.0)
    cx, cy = turn @ np.array([arm_x, y1 + 60.0, 1.0])
    image[(np.hypot(cols - cx, rows - cy) < 90) | ((rows > cy) & (np.abs(cols - cx) < 90))] = 48.0
    noisy = cv2.GaussianBlur(image, (0, 0), 1.0) + np.random.default_rng(3).normal(0, 1.5, image.shape)
    grey = np.clip(noisy, 0, 255).astype(np.uint8)
    screen = np.array([[x0, y0, 1], [x1 + 1, y0, 1], [x1 + 1, y1 + 1, 1], [x0, y1 + 1, 1]], np.float64)
    return np.repeat(grey[:, :, None], 3, axis=2), screen @ turn.T


@pytest.mark.parametrize("angle_deg", [0.0, 8.0, -15.0])
@pytest.mark.parametrize("arm_x", [340.0, 420.0])
def test_finds_the_screen_whose_end_the_arm_covers(arm_x: float, angle_deg: float) -> None:
    # the screen's end shows only beside the arm, too little of it for an edge along that side: the
    # quad ended at the bar's top edge (35-46 px short). The long sides' edges run on past it
    image, screen = _phone_whose_end_the_arm_covers(arm_x, angle_deg)
    detection = detect_screen(image)
    assert detection.found
    corners = np.asarray(detection.corners_px)
    worst = min(float(np.abs(np.roll(corners, k, 0) - screen).max()) for k in range(4))
    assert worst < 2.0, corners


def _unit(vector: np.ndarray) -> np.ndarray:
    return np.asarray(vector / np.linalg.norm(vector))


@pytest.mark.parametrize("angle_deg", [0.0, 8.0, -15.0])
def test_a_side_set_past_the_screens_end_is_moved_back_to_it(angle_deg: float) -> None:
    # the side followed the arm's slanting edge: short of the screen's end under the arm at one
    # corner, 4 px past it where the end shows at the other
    image, screen = _phone_whose_end_the_arm_covers(arm_x=340.0, angle_deg=angle_deg)
    top_left, top_right, bottom_right, bottom_left = screen
    quad = np.array(
        [
            top_left,
            top_right,
            bottom_right + 4.0 * _unit(bottom_right - top_right),
            bottom_left - 30.0 * _unit(bottom_left - top_left),
        ]
    )
    assert np.abs(past_occluded_ends(_value_float(image), quad) - screen).max() < 1.5


def test_a_screen_found_whole_is_not_moved_past_its_ends() -> None:
    image, screen = _phone_whose_end_the_arm_covers(arm_x=1000.0, angle_deg=8.0)  # the arm out of view
    assert np.abs(past_occluded_ends(_value_float(image), screen) - screen).max() < 0.5


@pytest.mark.parametrize("lit_inside", [False, True])
def test_outline_quads_see_a_body_past_the_arm_lying_across_it(lit_inside: bool) -> None:
    image = np.full((360, 640), 150, np.uint8)
    body = np.array([[250.0, 80.0], [400.0, 110.0], [360.0, 310.0], [210.0, 280.0]])
    cv2.fillConvexPoly(image, np.round(body).astype(np.int32), 30)
    if lit_inside:  # a light screen in a bezel 3 px wide at this scale: a thin dark ring
        centre = body.mean(axis=0)
        screen = centre + (body - centre) * (1 - 2 * 3.0 / 150)
        cv2.fillConvexPoly(image, np.round(screen).astype(np.int32), 230)
    arm = np.array([[380, 180], [420, 200], [640, 20], [640, 0], [600, 0]], np.int32)
    cv2.fillConvexPoly(image, arm, 40)
    quads = _outline_quads(image, ScreenConfig())
    best = min(float(np.abs(np.roll(q, k, axis=0) - body).max()) for q in quads for k in range(4))
    assert best < 2.0, quads
    # the dark region's hull, as a candidate, takes the arm in
    dark = (image < 70).astype(np.uint8)
    contours, _ = cv2.findContours(dark, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    hull = cv2.convexHull(max(contours, key=cv2.contourArea)).reshape(-1, 2)
    assert hull[:, 0].max() > 600


def test_rectified_screen_matches_the_panel(light_photo: Photo) -> None:
    undistorted = Undistorter(light_photo.calibration).undistort(light_photo.raw)
    detection = detect_screen(undistorted)
    rect = rectify(undistorted, detection)
    assert rect.shape[:2] == (detection.rectified_size[1], detection.rectified_size[0])
    # portrait phone, long side as configured, aspect of the 68 x 147 mm screen within 3 %
    w, h = detection.rectified_size
    assert h == ScreenConfig().rectified_long_side
    assert abs(w / h - 68 / 147) < 0.03 * 68 / 147


def test_deflection_follows_the_yaw() -> None:
    gui = render_gui(seed=5)
    photo = photograph(gui.image, seed=3, yaw_deg=30.0, tilt_deg=0.0, decoys=False)
    undistorted = Undistorter(photo.calibration).undistort(photo.raw)
    detection = detect_screen(undistorted)
    top = photo.corners_px[1] - photo.corners_px[0]
    expected = math.degrees(math.atan2(top[1], top[0]))
    assert detection.found
    # up to the 90-degree ambiguity that orientation resolves
    diff = (detection.deflection_deg - expected + 180) % 90
    assert min(diff, 90 - diff) < 1.0


def test_decoys_alone_are_not_a_screen() -> None:
    photo = photograph(np.zeros((936, 432, 3), np.uint8), seed=8)  # the device is off: a black slab
    undistorted = Undistorter(photo.calibration).undistort(photo.raw)
    assert not detect_screen(undistorted).found


def test_a_sticky_note_beside_a_dark_notebook_is_not_a_screen() -> None:
    # bench seed 1 #166: with no bezel seen around any candidate (a dark tablet's, lifted by glare),
    # the one settled onto its own edges was a sticky note, whose look held up (bright, framed by the
    # desk): a screen shows a UI
    rng = np.random.default_rng(1)
    desk = np.full((720, 1280, 3), (80.0, 60.0, 40.0), np.float32)
    desk += cv2.GaussianBlur(rng.normal(0, 6, (720, 1280)).astype(np.float32), (0, 0), 6)[..., None]
    cv2.rectangle(desk, (300, 200), (420, 320), (60, 200, 220), -1)
    cv2.rectangle(desk, (800, 300), (1000, 420), (20, 20, 20), -1)
    photo = cv2.GaussianBlur(desk, (0, 0), 1.0) + rng.normal(0, 2, desk.shape)
    assert not detect_screen(np.clip(photo, 0, 255).astype(np.uint8)).found


def test_all_black_and_flat_images_are_not_found() -> None:
    assert detect_screen(np.zeros((720, 1280, 3), np.uint8)) == detect_screen(
        np.zeros((720, 1280, 3), np.uint8)
    )
    assert not detect_screen(np.zeros((720, 1280, 3), np.uint8)).found
    assert not detect_screen(np.full((720, 1280), 200, np.uint8)).found


@pytest.mark.parametrize(
    "bad", [np.zeros((0, 5, 3), np.uint8), np.zeros((8, 8, 3), np.uint8), np.ones((64, 64, 3))]
)
def test_bad_images_raise(bad: np.ndarray) -> None:
    with pytest.raises(PerceptionError):
        detect_screen(bad)


def test_rectify_refuses_a_missing_screen() -> None:
    nothing = detect_screen(np.zeros((720, 1280, 3), np.uint8))
    with pytest.raises(PerceptionError, match="not found"):
        rectify(np.zeros((720, 1280, 3), np.uint8), nothing)


def test_tracker_follows_a_moving_screen_and_keeps_up(light_photo: Photo) -> None:
    gui = render_gui(seed=1)
    tracker = ScreenTracker()
    first = photograph(gui.image, seed=11)
    detection = tracker.update(Undistorter(first.calibration).undistort(first.raw))
    assert detection.found
    order = np.argmin(
        [
            np.linalg.norm(np.roll(np.asarray(detection.corners_px), k, 0) - first.corners_px, axis=1).sum()
            for k in range(4)
        ]
    )
    # the same device photographed again (new noise, same pose): refined, same ordering and size
    second = photograph(gui.image, seed=11, arm=True)
    tracked = tracker.update(Undistorter(second.calibration).undistort(second.raw))
    assert tracked.found and tracked.rectified_size == detection.rectified_size
    errors = np.linalg.norm(np.roll(np.asarray(tracked.corners_px), order, 0) - second.corners_px, axis=1)
    assert errors.max() < 2.0
    lost = tracker.update(np.zeros((720, 1280, 3), np.uint8))
    assert not lost.found and tracker.lost_frames == 1


def _rephotographed(image: np.ndarray, seed: int, shift: tuple[float, float] = (0.0, 0.0)) -> np.ndarray:
    """The same scene again: fresh sensor noise, the device (and the desk) moved by ``shift`` px."""
    moved = cv2.warpAffine(
        image,
        np.array([[1, 0, shift[0]], [0, 1, shift[1]]], np.float64),
        image.shape[1::-1],
        flags=cv2.INTER_LINEAR,
        borderMode=cv2.BORDER_REPLICATE,
    )
    noise = np.random.default_rng(seed).normal(0, 3, image.shape)
    return np.asarray(np.clip(moved + noise, 0, 255), np.uint8)


def test_tracker_keeps_the_quad_of_a_still_device_even_if_its_edges_fail(light_photo: Photo) -> None:
    undistorted = Undistorter(light_photo.calibration).undistort(light_photo.raw)
    # an inlier fraction no refinement reaches: only the surroundings can keep the quad
    tracker = ScreenTracker(min_inlier_fraction=1.01)
    first = tracker.update(undistorted)
    assert first.found
    for seed in range(3):
        again = tracker.update(_rephotographed(undistorted, seed))
        assert again.found and again.rectified_size == first.rectified_size
        assert np.abs(np.asarray(again.corners_px) - np.asarray(first.corners_px)).max() < 0.3


def test_tracker_follows_a_small_move_by_the_surroundings(light_photo: Photo) -> None:
    undistorted = Undistorter(light_photo.calibration).undistort(light_photo.raw)
    tracker = ScreenTracker(min_inlier_fraction=1.01)
    first = np.asarray(tracker.update(undistorted).corners_px)
    shift = np.array([1.5, -1.0])
    moved = tracker.update(_rephotographed(undistorted, 5, (1.5, -1.0)))
    assert moved.found
    assert np.linalg.norm(np.asarray(moved.corners_px) - (first + shift), axis=1).max() < 0.5


def test_tracker_redetects_a_device_moved_far(light_photo: Photo) -> None:
    undistorted = Undistorter(light_photo.calibration).undistort(light_photo.raw)
    tracker = ScreenTracker()
    first = np.asarray(tracker.update(undistorted).corners_px)
    far = tracker.update(_rephotographed(undistorted, 6, (40.0, 25.0)))
    assert far.found
    assert np.linalg.norm(np.asarray(far.corners_px) - (first + np.array([40.0, 25.0])), axis=1).max() < 2.0


def test_follow_ring_refuses_changed_surroundings(light_photo: Photo, dark_gui: Gui) -> None:
    undistorted = Undistorter(light_photo.calibration).undistort(light_photo.raw)
    quad = np.asarray(detect_screen(undistorted).corners_px, np.float64)
    value = _value_float(undistorted)
    ring = ring_of(value, quad, 48)
    followed = follow_ring(_value_float(_rephotographed(undistorted, 1)), quad, ring, 48, 8.0)
    assert followed is not None and np.abs(followed - quad).max() < 0.3
    # another scene (another desk, pose and device) around the same quad
    other = photograph(dark_gui.image, seed=30)
    other_value = _value_float(Undistorter(other.calibration).undistort(other.raw))
    assert follow_ring(other_value, quad, ring, 48, 8.0) is None


def _paint_outside(image: np.ndarray, quad: np.ndarray, side: int) -> np.ndarray:
    """A bright bar along the outside of one side (light spilling over, an object laid against it)."""
    a, b = quad[side], quad[(side + 1) % 4]
    tangent = (b - a) / np.linalg.norm(b - a)
    normal = np.array([tangent[1], -tangent[0]])
    bar = np.array([a + 2 * normal, b + 2 * normal, b + 7 * normal, a + 7 * normal])
    out = image.copy()
    cv2.fillConvexPoly(out, np.round(bar).astype(np.int32), (255, 255, 255))
    return out


def test_follow_ring_keeps_a_rigid_device_when_one_side_changes(light_photo: Photo) -> None:
    undistorted = Undistorter(light_photo.calibration).undistort(light_photo.raw)
    quad = np.asarray(detect_screen(undistorted).corners_px, np.float64)
    ring = ring_of(_value_float(undistorted), quad, 48)
    one = _value_float(_paint_outside(_rephotographed(undistorted, 2), quad, 1))
    followed = follow_ring(one, quad, ring, 48, 8.0)
    assert followed is not None and np.abs(followed - quad).max() < 0.3
    two = _value_float(_paint_outside(_paint_outside(undistorted, quad, 1), quad, 2))
    assert follow_ring(two, quad, ring, 48, 8.0) is None


def test_reduce_to_quad_restores_a_cut_corner() -> None:
    rect = np.array([[0, 0], [100, 0], [100, 60], [0, 60]], float)
    cut = np.array([[0, 0], [80, 0], [100, 15], [100, 60], [0, 60]], float)
    quad = reduce_to_quad(cut)
    assert quad is not None
    assert min(np.abs(np.roll(quad, k, 0) - rect).max() for k in range(4)) < 1e-6


@settings(max_examples=50, deadline=None)
@given(
    st.floats(-40, 40),
    st.floats(-40, 40),
    st.floats(0.6, 1.6),
    st.floats(-math.pi, math.pi),
    st.floats(0.02, 0.98),
    st.floats(0.02, 0.98),
)
def test_screen_and_camera_maps_invert(
    dx: float, dy: float, s: float, angle: float, u: float, v: float
) -> None:
    from robotest.perception.screen import _build_detection

    base = np.array([[-100, -200], [100, -200], [100, 200], [-100, 200]], float) * s
    rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    quad = base @ rot.T + np.array([640 + dx, 360 + dy])
    assert polygon_area(quad) > 0
    detection = _build_detection(quad, ScreenConfig(), 1.0, None)
    corners = camera_to_screen(detection, quad)
    assert np.allclose(corners, [[0, 0], [1, 0], [1, 1], [0, 1]], atol=1e-6)
    back = camera_to_screen(detection, screen_to_camera(detection, np.array([[u, v]])))
    assert np.allclose(back, [[u, v]], atol=1e-6)


def test_tracker_refuses_a_non_positive_ring_tolerance() -> None:
    with pytest.raises(PerceptionError, match="ring_tolerance"):
        ScreenTracker(ring_tolerance=0.0)

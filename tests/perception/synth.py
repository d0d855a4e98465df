"""Synthetic ground truth for perception tests: a GUI-like screen rendered with OpenCV's TrueType
text, photographed through a known pose, lens distortion and desk decoys.

Only tests use this; the simulated rig (robotest.sim) is the benchmark's source of photos.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from robotest.perception.calibration import CameraCalibration

FONT = cv2.FontFace("sans")
WORDS = (
    "Settings",
    "Network",
    "Display",
    "Sound",
    "Battery",
    "Storage",
    "Privacy",
    "Location",
    "Accounts",
    "Security",
    "Apps",
    "Notifications",
    "Wallpaper",
    "Language",
    "Keyboard",
    "Backup",
    "Update",
    "About",
    "Search",
    "Profile",
    "Camera",
    "Photos",
    "Music",
    "Weather",
    "Calendar",
    "Contacts",
    "Messages",
    "Files",
    "Clock",
    "Maps",
    "Notes",
    "Mail",
    "Store",
    "Timer",
    "Alarm",
)


@dataclass(frozen=True)
class TruthBox:
    kind: str
    text: str
    box: tuple[int, int, int, int]  # x0, y0, x1, y1 panel px
    label_box: tuple[int, int, int, int] | None = None  # where the text itself is, if not the box


@dataclass(frozen=True)
class Gui:
    image: NDArray[np.uint8]
    boxes: tuple[TruthBox, ...]
    words: tuple[str, ...]


def _text(
    img: NDArray[np.uint8],
    text: str,
    x: int,
    baseline: int,
    size: int,
    colour: tuple[int, int, int],
    weight: int = 400,
) -> tuple[int, int, int, int]:
    cv2.putText(img, text, (x, baseline), colour, FONT, size, weight)
    rx, ry, rw, rh = cv2.getTextSize((img.shape[1], img.shape[0]), text, (x, baseline), FONT, size, weight)
    return int(rx), int(ry), int(rx + rw), int(ry + rh)


def render_gui(
    size: tuple[int, int] = (540, 1170),
    theme: str = "light",
    seed: int = 0,
    title: str | None = None,
    items: tuple[str, ...] | None = None,
    dialog: str | None = None,
) -> Gui:
    """A phone-like screen: status bar, saturated app bar with a title, a list of labelled rows with
    switches, an input field, two buttons, a slider, an image and a nav bar."""
    rng = np.random.default_rng(seed)
    w, h = size
    u = w / 540.0  # layout unit
    dark = theme == "dark"
    bg = (30, 30, 32) if dark else (250, 250, 250)
    fg = (235, 235, 235) if dark else (30, 30, 30)
    palette = [(200, 120, 20), (40, 90, 220), (60, 160, 40), (160, 40, 160)]
    accent = palette[int(rng.integers(0, len(palette)))]
    img = np.full((h, w, 3), bg, np.uint8)
    boxes: list[TruthBox] = []
    words: list[str] = []
    # status bar
    bar_h = int(40 * u)
    boxes.append(TruthBox("text", "12:30", _text(img, "12:30", int(20 * u), int(28 * u), int(20 * u), fg)))
    words.append("12:30")
    cv2.rectangle(img, (w - int(60 * u), int(12 * u)), (w - int(24 * u), int(28 * u)), fg, -1)
    boxes.append(TruthBox("image", "", (w - int(60 * u), int(12 * u), w - int(24 * u) + 1, int(28 * u) + 1)))
    # app bar
    app_h = int(100 * u)
    cv2.rectangle(img, (0, bar_h), (w, bar_h + app_h), accent, -1)
    title = title or str(rng.choice(WORDS))
    tb = _text(img, title, int(32 * u), bar_h + int(64 * u), int(38 * u), (255, 255, 255), 600)
    boxes.append(TruthBox("text", title, tb))
    words.append(title)
    y = bar_h + app_h + int(24 * u)
    labels = items or tuple(str(v) for v in rng.choice(WORDS, size=5, replace=False))
    row_h = int(96 * u)
    for i, label in enumerate(labels):
        lb = _text(img, label, int(32 * u), y + int(56 * u), int(30 * u), fg)
        words.append(label)
        if i % 2:
            boxes.append(TruthBox("text", label, lb))
        # a switch on the right of every other row
        if i % 2 == 0:
            x1, y0 = w - int(32 * u), y + int(28 * u)
            x0, y1 = x1 - int(72 * u), y0 + int(40 * u)
            on = bool(rng.integers(0, 2))
            cv2.rectangle(
                img, (x0 + int(20 * u), y0), (x1 - int(20 * u), y1), accent if on else (150, 150, 150), -1
            )
            cv2.circle(
                img, (x0 + int(20 * u), (y0 + y1) // 2), int(20 * u), accent if on else (150, 150, 150), -1
            )
            cv2.circle(
                img, (x1 - int(20 * u), (y0 + y1) // 2), int(20 * u), accent if on else (150, 150, 150), -1
            )
            knob = x1 - int(20 * u) if on else x0 + int(20 * u)
            cv2.circle(img, (knob, (y0 + y1) // 2), int(16 * u), (255, 255, 255), -1)
            # a settings row: the label and its switch are one widget (as the simulator reports it)
            row = (lb[0], min(lb[1], y0), x1, max(lb[3], y1))
            boxes.append(TruthBox("switch", label, row, lb))
        cv2.line(
            img,
            (int(24 * u), y + row_h - 1),
            (w - int(24 * u), y + row_h - 1),
            (60, 60, 60) if dark else (210, 210, 210),
            max(1, int(2 * u)),
        )
        y += row_h
    # input field
    y += int(24 * u)
    fx0, fy0, fx1, fy1 = int(32 * u), y, w - int(32 * u), y + int(72 * u)
    cv2.rectangle(img, (fx0, fy0), (fx1, fy1), (140, 140, 140), max(1, int(2 * u)))
    hint = "Search"
    hint_box = _text(img, hint, fx0 + int(16 * u), fy0 + int(48 * u), int(28 * u), (130, 130, 130))
    boxes.append(TruthBox("input", hint, (fx0, fy0, fx1, fy1), hint_box))
    words.append(hint)
    y = fy1 + int(40 * u)
    # two buttons
    for j, label in enumerate(("Cancel", "Done")):
        bx0 = int(32 * u) + j * int(252 * u)
        bx1, by1 = bx0 + int(220 * u), y + int(80 * u)
        cv2.rectangle(img, (bx0, y), (bx1, by1), accent, -1)
        label_box = _text(img, label, bx0 + int(60 * u), y + int(52 * u), int(30 * u), (255, 255, 255), 600)
        boxes.append(TruthBox("button", label, (bx0, y, bx1, by1), label_box))
        words.append(label)
    y += int(120 * u)
    # slider
    sx0, sx1, sy = int(40 * u), w - int(40 * u), y + int(20 * u)
    cv2.line(img, (sx0, sy), (sx1, sy), (150, 150, 150), max(2, int(6 * u)))
    knob_x = int(sx0 + (sx1 - sx0) * rng.uniform(0.2, 0.8))
    cv2.line(img, (sx0, sy), (knob_x, sy), accent, max(2, int(6 * u)))
    cv2.circle(img, (knob_x, sy), int(18 * u), accent, -1)
    boxes.append(TruthBox("slider", "", (sx0, sy - int(18 * u), sx1, sy + int(18 * u))))
    y += int(70 * u)
    # an image (textured thumbnail)
    ix0, iy0, ix1, iy1 = int(32 * u), y, int(32 * u) + int(200 * u), y + int(140 * u)
    if iy1 < h - int(80 * u):
        thumb = cv2.resize(
            rng.integers(0, 255, (8, 10, 3), dtype=np.uint8),
            (ix1 - ix0, iy1 - iy0),
            interpolation=cv2.INTER_CUBIC,
        )
        img[iy0:iy1, ix0:ix1] = thumb
        boxes.append(TruthBox("image", "", (ix0, iy0, ix1, iy1)))
    # nav bar
    ny = h - int(48 * u)
    for k, cx in enumerate((w // 4, w // 2, 3 * w // 4)):
        r = int(14 * u) if k == 1 else int(12 * u)
        t = max(1, int(3 * u))
        if k == 1:
            cv2.circle(img, (cx, ny), r, fg, t)
        else:
            cv2.rectangle(img, (cx - r, ny - r), (cx + r, ny + r), fg, t)
        boxes.append(
            TruthBox(
                "button", "", (cx - r - t // 2, ny - r - t // 2, cx + r + t // 2 + 1, ny + r + t // 2 + 1)
            )
        )
    if dialog is not None:
        dx0, dy0, dx1, dy1 = int(60 * u), int(h * 0.38), w - int(60 * u), int(h * 0.58)
        img[:] = (img * 0.45).astype(np.uint8)
        cv2.rectangle(img, (dx0, dy0), (dx1, dy1), (60, 60, 60) if dark else (255, 255, 255), -1)
        db = _text(img, dialog, dx0 + int(30 * u), dy0 + int(70 * u), int(30 * u), fg)
        cb = _text(img, "Close app", dx0 + int(30 * u), dy1 - int(50 * u), int(28 * u), accent)
        boxes = [TruthBox("text", dialog, db), TruthBox("button", "Close app", cb)]
        words = [*dialog.split(), "Close", "app"]
    return Gui(img, tuple(boxes), tuple(words))


@dataclass(frozen=True)
class Photo:
    raw: NDArray[np.uint8]  # what the camera delivers (distorted)
    undistorted: NDArray[np.uint8]  # the ideal pinhole image
    corners_px: NDArray[np.float64]  # TL, TR, BR, BL of the screen, undistorted px
    calibration: CameraCalibration
    homography: NDArray[np.float64]  # panel px -> undistorted camera px


CAMERA = (1280, 720)


def default_calibration(distorted: bool = True) -> CameraCalibration:
    w, h = CAMERA
    k = ((1000.0, 0.0, w / 2 + 7.0), (0.0, 1000.0, h / 2 - 5.0), (0.0, 0.0, 1.0))
    dist = (-0.22, 0.08, 0.0006, -0.0004, 0.0) if distorted else ()
    return CameraCalibration(k, dist, 0.2, CAMERA, 12)


def _pose_homography(
    k: NDArray[np.float64],
    yaw: float,
    tilt_x: float,
    tilt_y: float,
    distance: float,
    offset: tuple[float, float],
) -> NDArray[np.float64]:
    """Desk plane mm (X, Y, 0) -> pixel; camera above the desk looking down."""

    def rot(axis: int, a: float) -> NDArray[np.float64]:
        c, s = math.cos(a), math.sin(a)
        m = np.eye(3)
        i, j = [(1, 2), (0, 2), (0, 1)][axis]
        m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
        return m

    r = rot(0, tilt_x) @ rot(1, tilt_y) @ rot(2, yaw)
    t = np.array([offset[0], offset[1], distance])
    return np.asarray(k @ np.column_stack([r[:, 0], r[:, 1], t]), dtype=np.float64)


def _distortion_maps(cal: CameraCalibration) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    w, h = cal.image_size
    xs, ys = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
    pts = np.stack([xs.ravel(), ys.ravel()], axis=1).reshape(-1, 1, 2)
    und = cv2.undistortPoints(
        pts,
        cal.k,
        cal.dist,
        R=None,
        P=cal.k,
        criteria=(cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 20, 1e-6),
    )
    und = np.asarray(und, dtype=np.float32).reshape(h, w, 2)
    return np.ascontiguousarray(und[..., 0]), np.ascontiguousarray(und[..., 1])


_MAPS: dict[tuple[object, ...], tuple[NDArray[np.float32], NDArray[np.float32]]] = {}


def photograph(
    screen: NDArray[np.uint8],
    seed: int = 0,
    screen_mm: tuple[float, float] = (68.0, 147.0),
    yaw_deg: float | None = None,
    tilt_deg: float = 8.0,
    decoys: bool = True,
    arm: bool = False,
    distorted: bool = True,
    notch: bool = False,
    desk: str = "wood",
) -> Photo:
    rng = np.random.default_rng(seed)
    cal = default_calibration(distorted)
    w, h = CAMERA
    k = cal.k
    yaw = math.radians(yaw_deg if yaw_deg is not None else rng.uniform(-180, 180))
    tilt_x = math.radians(rng.uniform(-tilt_deg, tilt_deg))
    tilt_y = math.radians(rng.uniform(-tilt_deg, tilt_deg))
    plane_to_px = _pose_homography(
        k, yaw, tilt_x, tilt_y, 330.0, (rng.uniform(-15, 15), rng.uniform(-10, 10))
    )
    # desk
    if desk == "wood":
        base = rng.integers(90, 140)
        grain = cv2.resize(
            rng.normal(0, 1, (h // 8, 8)).astype(np.float32), (w, h), interpolation=cv2.INTER_CUBIC
        )
        scene = np.stack([base * 0.55 + 12 * grain, base * 0.8 + 14 * grain, base + 16 * grain], axis=2)
    else:
        scene = np.full((h, w, 3), float(rng.integers(40, 200)), np.float32)
    scene += rng.normal(0, 4, scene.shape)

    def draw_plane(
        img: NDArray[np.float32],
        content: NDArray[np.uint8],
        x0: float,
        y0: float,
        x1: float,
        y1: float,
        angle: float = 0.0,
    ) -> None:
        ch, cw = content.shape[:2]
        c, s = math.cos(angle), math.sin(angle)
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        # content px -> plane mm (rotated about the rectangle centre)
        sx, sy = (x1 - x0) / cw, (y1 - y0) / ch
        a = np.array([[sx * c, -sy * s, 0], [sx * s, sy * c, 0], [0, 0, 1]], np.float64)
        a[:2, 2] = np.array([cx, cy]) - a[:2, :2] @ np.array([cw / 2, ch / 2])
        m = plane_to_px @ a
        warped = cv2.warpPerspective(
            content.astype(np.float32), m, (w, h), flags=cv2.INTER_AREA if cw > 400 else cv2.INTER_LINEAR
        )
        mask = cv2.warpPerspective(np.ones((ch, cw), np.float32), m, (w, h), flags=cv2.INTER_LINEAR)[
            ..., None
        ]
        img[:] = img * (1 - mask) + warped * mask

    sw, sh = screen_mm
    if decoys:
        paper = np.full((297, 210, 3), 238, np.uint8)
        for yy in range(40, 297, 9):
            cv2.line(paper, (15, yy), (195, yy), (215, 205, 200), 1)
        ang = rng.uniform(-0.6, 0.6)
        draw_plane(scene, paper, sw / 2 + 30, -120, sw / 2 + 30 + 120, -120 + 170, ang)
        notebook = np.full((120, 90, 3), (40, 40, 150), np.uint8)
        cv2.rectangle(notebook, (8, 8), (82, 112), (30, 30, 110), 2)
        draw_plane(scene, notebook, -sw / 2 - 110, -40, -sw / 2 - 30, 70, rng.uniform(-0.5, 0.5))
        dark = np.full((60, 60, 3), 25, np.uint8)
        draw_plane(scene, dark, -sw / 2 - 70, 90, -sw / 2 - 20, 140)
    bezel = 4.0
    body = np.full((int(sh + 2 * bezel) * 4, int(sw + 2 * bezel) * 4, 3), 12, np.uint8)
    draw_plane(scene, body, -sw / 2 - bezel, -sh / 2 - bezel, sw / 2 + bezel, sh / 2 + bezel)
    content = screen.copy()
    if notch:
        ch, cw = content.shape[:2]
        cv2.ellipse(content, (cw // 2, 0), (cw // 8, ch // 40), 0, 0, 180, (0, 0, 0), -1)
    # emissive screen: a little bloom above ambient, and a faint reflection gradient
    draw_plane(scene, content, -sw / 2, -sh / 2, sw / 2, sh / 2)
    ch, cw = screen.shape[:2]
    panel_to_plane = np.array([[sw / cw, 0, -sw / 2], [0, sh / ch, -sh / 2], [0, 0, 1]], np.float64)
    panel_to_px = plane_to_px @ panel_to_plane
    corners_panel = np.array([[0, 0], [cw, 0], [cw, ch], [0, ch]], np.float64).reshape(-1, 1, 2)
    corners = cv2.perspectiveTransform(corners_panel, panel_to_px).reshape(-1, 2)
    if arm:
        centre = corners.mean(axis=0)
        tip = centre + (corners[1] - centre) * rng.uniform(0.2, 0.6)
        side = rng.choice([0, 1])
        start = np.array([tip[0] + rng.uniform(-200, 200), -50.0 if side == 0 else h + 50.0])
        d = tip - start
        nrm = np.array([-d[1], d[0]]) / (np.linalg.norm(d) + 1e-9)
        poly = np.array([start + nrm * 28, start - nrm * 28, tip - nrm * 10, tip + nrm * 10], np.int32)
        cv2.fillConvexPoly(scene, poly, (70.0, 70.0, 75.0))
    scene += rng.normal(0, 2.5, scene.shape)
    undistorted = np.clip(scene, 0, 255).astype(np.uint8)
    undistorted = np.asarray(cv2.GaussianBlur(undistorted, (3, 3), 0.6), dtype=np.uint8)
    if distorted:
        key = (cal.camera_matrix, cal.dist_coeffs)
        if key not in _MAPS:
            _MAPS[key] = _distortion_maps(cal)
        mx, my = _MAPS[key]
        raw = cv2.remap(undistorted, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    else:
        raw = undistorted
    return Photo(np.asarray(raw, np.uint8), undistorted, np.asarray(corners, np.float64), cal, panel_to_px)


def chessboard_views(count: int, pattern: tuple[int, int] = (9, 6), seed: int = 0) -> list[NDArray[np.uint8]]:
    """Distorted photos of a chessboard at varied poses (for calibration tests)."""
    rng = np.random.default_rng(seed)
    cal = default_calibration(True)
    square = 60
    cols, rows = pattern[0] + 1, pattern[1] + 1
    board = np.full(((rows + 2) * square, (cols + 2) * square), 255, np.uint8)
    for r in range(rows):
        for c in range(cols):
            if (r + c) % 2 == 0:
                board[(r + 1) * square : (r + 2) * square, (c + 1) * square : (c + 2) * square] = 0
    board_bgr = cv2.cvtColor(board, cv2.COLOR_GRAY2BGR)
    views = []
    key = (cal.camera_matrix, cal.dist_coeffs)
    if key not in _MAPS:
        _MAPS[key] = _distortion_maps(cal)
    mx, my = _MAPS[key]
    for _ in range(count):
        h_mm = _pose_homography(
            cal.k,
            rng.uniform(-0.4, 0.4),
            math.radians(rng.uniform(-25, 25)),
            math.radians(rng.uniform(-25, 25)),
            rng.uniform(380, 460),
            (rng.uniform(-30, 30), rng.uniform(-20, 20)),
        )
        bh, bw = board.shape
        mm_per_px = 0.45
        a = np.array([[mm_per_px, 0, -bw * mm_per_px / 2], [0, mm_per_px, -bh * mm_per_px / 2], [0, 0, 1]])
        und = cv2.warpPerspective(board_bgr, h_mm @ a, CAMERA, borderValue=(128, 128, 128))
        raw = cv2.remap(und, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        views.append(np.asarray(raw, np.uint8))
    return views

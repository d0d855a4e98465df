"""The simulated world: the clock, the devices on the desk, the arm over them, and the cameras' view.

:class:`SimWorld` turns stylus-tip samples into touches (the tip at or below a device's glass, inside
its active area, presses it: ``device.touch(t, x_px, y_px, down=True)``; leaving lifts it) and renders
what each station's camera sees. It is the simulator's side of the non-intrusive rule: cameras built
on it return photos only; the truth (:meth:`SimWorld.truth`) is a separate door for ``/sim`` logging
and evaluation.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from robotest.clock import SimClock
from robotest.errors import ConfigError, DeviceError
from robotest.geometry import DeskPoint
from robotest.sim.camera_model import (
    CameraPose,
    Chessboard,
    ChessboardPhoto,
    FloatArray,
    ImageU8,
    Intrinsics,
    PhotoEffects,
    PhotoPipeline,
    board_pose,
    distort_pixels,
    plane_homography,
    project,
    render_chessboard_photo,
)
from robotest.sim.panel import PanelTruth, SimPanel
from robotest.sim.scene import PanelFrame, SceneLayout, StaticView, render_static_view

ArmPoseSource = Callable[[], Sequence[DeskPoint]]

# Link widths (mm) of a uArm Swift Pro-sized arm, from the base column to the stylus.
_BASE_WIDTH_MM = 70.0
_LOWER_ARM_WIDTH_MM = 30.0
_UPPER_ARM_WIDTH_MM = 24.0
_TOOL_WIDTH_MM = 18.0
_STYLUS_WIDTH_MM = 7.0
_ARM_COLOUR = (50, 48, 46)
_ARM_HIGHLIGHT = (105, 102, 100)
_STYLUS_COLOUR = (150, 150, 155)


@dataclass(frozen=True)
class StationTruth:
    """What the simulator knows about one station's photos. Evaluation and ``/sim`` logging only.

    Photo pixels use OpenCV's convention (pixel centres at integers). Panel pixels are continuous with
    (0, 0) the active area's top-left corner (see :class:`~robotest.sim.scene.PanelFrame`).
    """

    role: str
    intrinsics: Intrinsics
    camera_pose: CameraPose
    corners_undistorted_px: FloatArray  # 4x2, TL TR BR BL of the active area, pinhole image
    corners_distorted_px: FloatArray  # 4x2, the same corners in the photo as delivered
    panel_to_undistorted: FloatArray  # 3x3 homography, panel px → undistorted photo px
    panel_frame: PanelFrame  # desk mm ↔ panel px
    panel: PanelTruth

    def screen_to_undistorted(self) -> FloatArray:
        """3x3 homography from normalised screen coordinates ([0,1]², DESIGN.md) to undistorted px."""
        w, h = self.panel_frame.geometry.resolution_px
        return np.asarray(self.panel_to_undistorted @ np.diag([w, h, 1.0]), dtype=np.float64)


class _Station:
    """Everything one camera needs to render a photo quickly: a static canvas and precomputed maps."""

    def __init__(
        self, layout: SceneLayout, role: str, effects: PhotoEffects, rng: np.random.Generator
    ) -> None:
        station = layout.stations[role]
        self.intrinsics = station.intrinsics
        self.pose = station.pose()
        self.frame = layout.frame(role)
        self.pipeline = PhotoPipeline(self.intrinsics, effects, rng)
        distortion = self.pipeline.distortion
        self.to_canvas = distortion.canvas_translation()
        self.canvas_size = distortion.canvas_size
        self.static: StaticView = render_static_view(
            layout, role, self.canvas_size, self.to_canvas, effects.ambient_gain
        )
        f = self.frame
        self.panel_to_undistorted = plane_homography(self.intrinsics, self.pose, f.origin, f.axis_u, f.axis_v)
        self.lut = effects.panel_lut()
        self.glare = _glare_image(self, effects, rng)
        self._panel_scale = self._panel_downscale()
        self._canvas = np.empty_like(self.static.canvas)  # reused: fresh 3 MB buffers cost page faults

    def _panel_downscale(self) -> float:
        """Panel → photo scale at its edges; the panel is pre-shrunk to 1.5x that to avoid aliasing."""
        corners = self._project_panel(
            np.array([[0, 0], [1, 0], [0, 1]], dtype=np.float64) * np.array(self.frame.geometry.resolution_px)
        )
        w, h = self.frame.geometry.resolution_px
        scale = max(
            float(np.linalg.norm(corners[1] - corners[0])) / w,
            float(np.linalg.norm(corners[2] - corners[0])) / h,
        )
        return float(min(1.0, 1.5 * scale))

    def _project_panel(self, panel_px: FloatArray) -> FloatArray:
        pts = np.hstack([panel_px, np.ones((len(panel_px), 1))]) @ self.panel_to_undistorted.T
        return np.asarray(pts[:, :2] / pts[:, 2:], dtype=np.float64)

    def corners_undistorted(self) -> FloatArray:
        w, h = self.frame.geometry.resolution_px
        return self._project_panel(np.array([[0, 0], [w, 0], [w, h], [0, h]], dtype=np.float64))

    def render(self, panel_image: ImageU8, arm_points: Sequence[DeskPoint]) -> bytes:
        """The station's webcam photo (JPEG) of the panel showing ``panel_image``, the arm posed so
        (no points: no arm)."""
        w, h = self.frame.geometry.resolution_px
        if panel_image.shape != (h, w, 3) or panel_image.dtype != np.uint8:
            raise DeviceError(
                f"the device's render() returned {panel_image.dtype} {panel_image.shape}; the panel is "
                f"{w}x{h}, so it must return a {h}x{w}x3 uint8 BGR image"
            )
        small = panel_image
        if self._panel_scale < 0.8:
            small = _shrink(
                panel_image, (max(2, round(w * self._panel_scale)), max(2, round(h * self._panel_scale)))
            )
        sx, sy = small.shape[1] / w, small.shape[0] / h
        # The emitted light, on the shrunk image (gamma after averaging: a small error, a large saving).
        light = cv2.LUT(small, self.lut)
        # A 1-px border of unlit glass, so the bilinear warp blends the panel's edge like a camera would
        # (the 50 % crossing lands on the true edge instead of half a pixel inside).
        black = tuple(int(v) for v in self.lut[0, 0])
        light = cv2.copyMakeBorder(light, 1, 1, 1, 1, cv2.BORDER_CONSTANT, value=black)
        # Padded small-image pixel centres → continuous panel px (cv2.resize's alignment), then → canvas.
        small_to_panel = np.array([[1 / sx, 0.0, -0.5 / sx], [0.0, 1 / sy, -0.5 / sy], [0.0, 0.0, 1.0]])
        warp = self.to_canvas @ self.panel_to_undistorted @ small_to_panel
        canvas = self._canvas
        np.copyto(canvas, self.static.canvas)
        cv2.warpPerspective(
            light,
            warp,
            self.canvas_size,
            dst=canvas,
            flags=cv2.INTER_LINEAR,
            borderMode=cv2.BORDER_TRANSPARENT,
        )
        if self.glare is not None:
            (x0, y0, x1, y1), blob = self.glare
            roi = canvas[y0:y1, x0:x1]
            cv2.add(roi, blob, dst=roi)
        if arm_points:
            _draw_arm(canvas, self.intrinsics, self.pose, self.to_canvas, arm_points)
        return self.pipeline.finish_encoded(canvas)


def _glare_image(
    station: _Station, effects: PhotoEffects, rng: np.random.Generator
) -> tuple[tuple[int, int, int, int], ImageU8] | None:
    """A soft specular blob of the room light on the glass (fixed for a session: lamp and camera fixed),
    as (x0, y0, x1, y1) of the glass's bounding box in the canvas and the blob over that box."""
    if effects.glare_strength <= 0:
        return None
    w, h = station.frame.geometry.resolution_px
    u, v = rng.uniform(0.1, 0.9, size=2)
    centre = station._project_panel(np.array([[u * w, v * h]]))[0] + station.to_canvas[:2, 2]
    corners = station.corners_undistorted()
    sigma = effects.glare_sigma_frac * float(np.linalg.norm(corners[2] - corners[0]))
    x0, y0, bw, bh = cv2.boundingRect(station.static.glass_mask)
    xs = (np.arange(x0, x0 + bw, dtype=np.float32) - centre[0]) / sigma
    ys = (np.arange(y0, y0 + bh, dtype=np.float32) - centre[1]) / sigma
    blob = effects.glare_strength * np.exp(-0.5 * (ys[:, None] ** 2 + xs[None, :] ** 2))
    blob *= station.static.glass_mask[y0 : y0 + bh, x0 : x0 + bw].astype(np.float32) / 255.0
    single = np.clip(blob, 0, 255).round().astype(np.uint8)
    return (x0, y0, x0 + bw, y0 + bh), np.ascontiguousarray(np.repeat(single[:, :, None], 3, axis=2))


def _shrink(image: ImageU8, size: tuple[int, int]) -> ImageU8:
    """Area-average ``image`` down to ``size``: exact halvings first (OpenCV's fast path), then the rest."""
    out = image
    while out.shape[1] >= 2 * size[0] and out.shape[0] >= 2 * size[1]:
        half = (out.shape[1] // 2, out.shape[0] // 2)
        out = np.asarray(cv2.resize(out, half, interpolation=cv2.INTER_AREA), dtype=np.uint8)
    if (out.shape[1], out.shape[0]) != size:
        out = np.asarray(cv2.resize(out, size, interpolation=cv2.INTER_AREA), dtype=np.uint8)
    return out


def _draw_arm(
    canvas: ImageU8, intr: Intrinsics, pose: CameraPose, to_canvas: FloatArray, points: Sequence[DeskPoint]
) -> None:
    """The arm as thick shaded links and the stylus as a thin cylinder, nearest the camera drawn last."""
    base, shoulder, elbow, wrist, tip = points[:5]
    tool_corner = DeskPoint(tip.x, tip.y, wrist.z)  # the stylus hangs vertically from the tool's end
    links = [
        (base, shoulder, _BASE_WIDTH_MM, _ARM_COLOUR),
        (shoulder, elbow, _LOWER_ARM_WIDTH_MM, _ARM_COLOUR),
        (elbow, wrist, _UPPER_ARM_WIDTH_MM, _ARM_COLOUR),
        (wrist, tool_corner, _TOOL_WIDTH_MM, _ARM_COLOUR),
        (tool_corner, tip, _STYLUS_WIDTH_MM, _STYLUS_COLOUR),
    ]
    cam_z = pose.position[2]
    links.sort(key=lambda link: -abs(cam_z - (link[0].z + link[1].z) / 2))  # farthest from the camera first
    shift = 4
    scale = 1 << shift
    for a, b, width_mm, colour in links:
        ends = np.array([[a.x, a.y, a.z], [b.x, b.y, b.z]])
        px, depth = project(intr, pose, ends)
        if depth.min() < 20.0:  # behind or touching the lens: not in view
            continue
        pts = np.hstack([px, np.ones((2, 1))]) @ to_canvas.T
        if np.abs(pts[:, :2]).max() > 1e5:
            continue
        thickness = max(1, round(width_mm * intr.fx / float(depth.mean())))
        p0, p1 = (np.round(pts[:, :2] * scale).astype(np.int64)).tolist()
        cv2.line(canvas, (p0[0], p0[1]), (p1[0], p1[1]), colour, thickness, cv2.LINE_AA, shift)
        # A highlight stripe toward the light: a round link looks round.
        if thickness >= 4:
            off = round(thickness * 0.2 * scale)
            highlight = _ARM_HIGHLIGHT if colour == _ARM_COLOUR else (205, 205, 210)
            cv2.line(
                canvas,
                (p0[0] - off, p0[1] - off),
                (p1[0] - off, p1[1] - off),
                highlight,
                max(1, thickness // 4),
                cv2.LINE_AA,
                shift,
            )


class SimWorld:
    """The clock, the devices (by role) and the arm's pose, with the desk layout they sit in."""

    def __init__(
        self,
        clock: SimClock,
        layout: SceneLayout,
        devices: Mapping[str, SimPanel],
        effects: Mapping[str, PhotoEffects],
        *,
        seed: int,
        contact_tolerance_mm: float = 0.2,
    ) -> None:
        if set(devices) != set(layout.placements):
            raise ConfigError(
                f"SimWorld: devices {sorted(devices)} do not match the desk layout's roles "
                f"{sorted(layout.placements)}"
            )
        if set(effects) != set(devices):
            raise ConfigError(
                f"SimWorld: photo effects given for {sorted(effects)}, devices are {sorted(devices)}"
            )
        for role, device in devices.items():
            if device.geometry != layout.geometries[role]:
                raise ConfigError(
                    f"SimWorld: device {role!r} has geometry {device.geometry}, the layout was drawn for "
                    f"{layout.geometries[role]}; build the layout from the devices' geometries"
                )
        if not 0.0 <= contact_tolerance_mm <= 2.0:
            raise ConfigError(f"SimWorld.contact_tolerance_mm must be in [0, 2], got {contact_tolerance_mm}")
        self.clock = clock
        self.layout = layout
        self._devices = dict(devices)
        self._effects = dict(effects)
        self._seed = seed
        self._tolerance = contact_tolerance_mm
        self._frames = {role: layout.frame(role) for role in devices}
        self._pressed: dict[str, tuple[float, float] | None] = dict.fromkeys(devices)
        self._device_now = dict.fromkeys(devices, clock.now_ns())
        self._arm_pose: ArmPoseSource | None = None
        self._stations: dict[str, _Station] = {}

    @property
    def roles(self) -> tuple[str, ...]:
        return tuple(self._devices)

    def set_arm_pose_source(self, source: ArmPoseSource | None) -> None:
        """Where to read the arm's link points (base … tip, desk mm) when a photo is taken."""
        self._arm_pose = source

    def on_tip(self, stamp_ns: int, tip: DeskPoint) -> None:
        """One stylus-tip sample from the arm: press, drag or lift on whichever device is under it."""
        for role, frame in self._frames.items():
            x_px, y_px = frame.desk_to_panel(tip.x, tip.y)
            on_glass = tip.z <= frame.glass_z_at_panel(x_px, y_px) + self._tolerance
            pressing = on_glass and frame.contains_px(x_px, y_px)
            last = self._pressed[role]
            if pressing:
                self._advance_device(role, stamp_ns)
                self._devices[role].touch(stamp_ns, x_px, y_px, True)
                self._pressed[role] = (x_px, y_px)
            elif last is not None:
                self._advance_device(role, stamp_ns)
                lift = (x_px, y_px) if frame.contains_px(x_px, y_px) else last
                self._devices[role].touch(stamp_ns, lift[0], lift[1], False)
                self._pressed[role] = None

    def advance_devices(self, now_ns: int) -> None:
        for role in self._devices:
            self._advance_device(role, now_ns)

    def _advance_device(self, role: str, now_ns: int) -> None:
        if now_ns > self._device_now[role]:
            self._devices[role].advance_to(now_ns)
            self._device_now[role] = now_ns

    def photograph(self, role: str, at_ns: int) -> bytes:
        """The photo (JPEG) ``role``'s camera takes of the scene as it is at ``at_ns`` (devices
        advanced to it)."""
        station = self._station(role)
        self.advance_devices(at_ns)
        return station.render(self._devices[role].render(), self._arm_points())

    def _arm_points(self) -> list[DeskPoint]:
        """The arm's link points (base … tip, desk mm) as posed now; none without a pose source."""
        return list(self._arm_pose()) if self._arm_pose is not None else []

    def truth(self, role: str) -> StationTruth:
        """Simulator truth for ``role``'s station. Evaluation and /sim logging only (non-intrusive rule)."""
        station = self._station(role)
        undist = station.corners_undistorted()
        return StationTruth(
            role=role,
            intrinsics=station.intrinsics,
            camera_pose=station.pose,
            corners_undistorted_px=undist,
            corners_distorted_px=distort_pixels(station.intrinsics, undist),
            panel_to_undistorted=station.panel_to_undistorted,
            panel_frame=station.frame,
            panel=self._devices[role].truth(),
        )

    def arm_mask(self, role: str) -> NDArray[np.bool_]:
        """Which undistorted photo pixels of ``role``'s camera the arm covers as it is posed now: an
        ``intrinsics.height`` x ``intrinsics.width`` boolean image, drawn by the same painter as the
        photos (anti-aliased edges count as covered). All False when no link is in view. Evaluation
        only (non-intrusive rule)."""
        station = self._station(role)
        cw, ch = station.canvas_size
        canvas = np.zeros((ch, cw, 3), np.uint8)
        arm = self._arm_points()
        if arm:
            _draw_arm(canvas, station.intrinsics, station.pose, station.to_canvas, arm)
        # the canvas is the undistorted image padded by an integer offset on every side
        ox, oy = station.pipeline.distortion.offset
        intr = station.intrinsics
        return np.asarray(canvas[oy : oy + intr.height, ox : ox + intr.width].max(axis=2) > 0, np.bool_)

    def chessboard_photos(self, role: str, board: Chessboard, count: int) -> list[ChessboardPhoto]:
        """Photos of ``board`` held at varied poses over ``role``'s device (Zhang's method), through the
        same lens and photo pipeline as the session's photos; each comes with its true corner pixels.

        Uses a pipeline of its own, so taking calibration photos does not change the session's photos.
        """
        if count < 1:
            raise ConfigError(f"chessboard_photos: count must be >= 1, got {count}")
        station = self._station(role)
        intr, pose = station.intrinsics, station.pose
        rng = np.random.default_rng([self._seed, 0xB0A2D, sorted(self._devices).index(role)])
        pipeline = PhotoPipeline(intr, self._effects[role], rng)
        target = self.layout.stations[role].mount.target
        view_mm = min(intr.width, intr.height) * self.layout.stations[role].mount.distance_mm / intr.fx
        photos: list[ChessboardPhoto] = []
        for _ in range(count * 50):
            if len(photos) == count:
                break
            offset = rng.uniform(-0.2, 0.2, size=2) * view_mm
            centre = np.array(
                [target.x + offset[0], target.y + offset[1], target.z + rng.uniform(30.0, 110.0)]
            )
            rotation, centre = board_pose(
                centre,
                float(rng.uniform(-30, 30)),
                float(rng.uniform(-30, 30)),
                float(rng.uniform(-180, 180)),
            )
            shot = render_chessboard_photo(
                intr,
                pose,
                board,
                board_rotation=rotation,
                board_centre=centre,
                background=station.static.canvas,
                pipeline=pipeline,
            )
            margin = 20.0
            inside = (
                (shot.corners_px[:, 0] > margin)
                & (shot.corners_px[:, 0] < intr.width - margin)
                & (shot.corners_px[:, 1] > margin)
                & (shot.corners_px[:, 1] < intr.height - margin)
            )
            if inside.all():
                photos.append(shot)
        if len(photos) < count:
            raise ConfigError(
                f"could not pose a {board.inner_corners} chessboard of {board.square_mm:g} mm squares "
                "fully in "
                f"view of the {role!r} camera; use a smaller board"
            )
        return photos

    def _station(self, role: str) -> _Station:
        if role not in self._devices:
            raise ConfigError(f"no camera station for role {role!r}; roles: {sorted(self._devices)}")
        if role not in self._stations:
            index = sorted(self._devices).index(role)
            rng = np.random.default_rng([self._seed, 0xCA3E7A, index])
            self._stations[role] = _Station(self.layout, role, self._effects[role], rng)
        return self._stations[role]

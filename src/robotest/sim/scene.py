"""The desk: where each device lies, where each camera hangs, and what else is on the desk.

Desk frame = the arm base frame (:class:`~robotest.geometry.DeskPoint`: x forward, y left, z up, the
arm's yaw axis at the origin, z = 0 on the desk surface). A device's pose is the desk point of its
screen centre (on the glass), its yaw (0 = the panel's top edge points away from the arm, +x; positive
turns counter-clockwise seen from above) and a small tilt. One camera station looks down at each
device role. Layouts are drawn from a seed: ``mode="reachable"`` keeps every device inside the arm's
reach (recording sessions), ``mode="free"`` lets a device lie at any yaw anywhere on the desk
(the perception benchmark).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

import cv2
import numpy as np
from numpy.typing import NDArray

from robotest.errors import ConfigError
from robotest.geometry import DeskPoint
from robotest.sim.camera_model import (
    CameraMount,
    CameraPose,
    FloatArray,
    ImageU8,
    Intrinsics,
    plane_homography,
    project,
    webcam_intrinsics,
)
from robotest.sim.panel import PanelGeometry

ROLES: tuple[str, ...] = ("dut", "ref")
PlacementMode = Literal["reachable", "free"]
DecoyKind = Literal["paper", "notebook", "dark_slab", "sticky_note"]
Surface = Literal["wood", "fabric"]


@dataclass(frozen=True, slots=True)
class DevicePlacement:
    """Pose of one device on the desk (see the module docstring for the conventions)."""

    centre: DeskPoint  # screen centre, on the glass
    yaw_deg: float
    tilt_deg: float = 0.0  # the body rests slightly askew (a cable, an uneven case)
    tilt_axis_deg: float = 0.0  # desk direction of the tilt axis

    def __post_init__(self) -> None:
        if not 0.0 <= self.tilt_deg <= 10.0:
            raise ConfigError(f"DevicePlacement.tilt_deg must be in [0, 10]°, got {self.tilt_deg}")
        if self.centre.z <= 0:
            raise ConfigError(f"DevicePlacement.centre.z (glass height) must be > 0 mm, got {self.centre.z}")


def _rot_z(deg: float) -> FloatArray:
    a = math.radians(deg)
    return np.array([[math.cos(a), -math.sin(a), 0.0], [math.sin(a), math.cos(a), 0.0], [0.0, 0.0, 1.0]])


def _rot_axis(axis: FloatArray, deg: float) -> FloatArray:
    rvec = np.asarray(axis, dtype=np.float64) / np.linalg.norm(axis) * math.radians(deg)
    matrix, _ = cv2.Rodrigues(rvec)
    return np.asarray(matrix, dtype=np.float64)


@dataclass(frozen=True)
class PanelFrame:
    """The placement transform of one device: panel pixels ↔ desk millimetres.

    Panel pixel coordinates are continuous, pixel (i, j) covering [i, i+1) x [j, j+1); (0, 0) is the
    top-left corner of the active area. ``origin`` is that corner in desk mm, ``axis_u``/``axis_v`` the
    desk displacement of one panel pixel along x/y, ``normal`` the glass's outward unit normal.
    """

    geometry: PanelGeometry
    placement: DevicePlacement
    origin: FloatArray
    axis_u: FloatArray
    axis_v: FloatArray
    normal: FloatArray

    @classmethod
    def of(cls, geometry: PanelGeometry, placement: DevicePlacement) -> PanelFrame:
        # Device-local unit vectors at yaw 0: panel right = desk -y, panel down = desk -x, out = +z.
        local = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]).T
        tilt_axis = _rot_z(placement.tilt_axis_deg) @ np.array([1.0, 0.0, 0.0])
        rotation = _rot_axis(tilt_axis, placement.tilt_deg) @ _rot_z(placement.yaw_deg) @ local
        (w_px, h_px), (w_mm, h_mm) = geometry.resolution_px, geometry.size_mm
        axis_u = rotation[:, 0] * (w_mm / w_px)
        axis_v = rotation[:, 1] * (h_mm / h_px)
        c = placement.centre
        centre = np.array([c.x, c.y, c.z])
        origin = centre - axis_u * (w_px / 2) - axis_v * (h_px / 2)
        return cls(geometry, placement, origin, axis_u, axis_v, rotation[:, 2])

    def panel_to_desk(self, x_px: float, y_px: float) -> DeskPoint:
        p = self.origin + x_px * self.axis_u + y_px * self.axis_v
        return DeskPoint(float(p[0]), float(p[1]), float(p[2]))

    def desk_to_panel(self, x_mm: float, y_mm: float) -> tuple[float, float]:
        """The panel pixel straight below/above the desk point (x, y) (a vertical stylus)."""
        # Cramer's rule on the 2x2 system: called for every stylus sample, where np.linalg.solve's
        # overhead dominated the simulated arm's time.
        ux, uy = float(self.axis_u[0]), float(self.axis_u[1])
        vx, vy = float(self.axis_v[0]), float(self.axis_v[1])
        dx, dy = x_mm - float(self.origin[0]), y_mm - float(self.origin[1])
        det = ux * vy - vx * uy
        return (dx * vy - vx * dy) / det, (ux * dy - dx * uy) / det

    def glass_z_at(self, x_mm: float, y_mm: float) -> float:
        return self.glass_z_at_panel(*self.desk_to_panel(x_mm, y_mm))

    def glass_z_at_panel(self, u: float, v: float) -> float:
        """The glass height over panel pixel (u, v) (off the panel: its plane extended)."""
        return float(self.origin[2]) + u * float(self.axis_u[2]) + v * float(self.axis_v[2])

    def contains_px(self, x_px: float, y_px: float) -> bool:
        w, h = self.geometry.resolution_px
        return 0.0 <= x_px < w and 0.0 <= y_px < h

    def screen_corners_desk(self) -> FloatArray:
        """4x3: the active area's corners TL, TR, BR, BL (panel pixel corners (0,0), (W,0), (W,H), (0,H))."""
        w, h = self.geometry.resolution_px
        return np.array(
            [self.origin + u * self.axis_u + v * self.axis_v for u, v in ((0, 0), (w, 0), (w, h), (0, h))]
        )

    def body_corner_radius_mm(self) -> float:
        """Thin-bezel phones have round bodies; thick-bezel panels are nearly square-cornered."""
        bw, bh = self.body_size_mm()
        return float(np.clip(0.12 * min(bw, bh), 2.0, 8.0)) if self.geometry.bezel_mm < 8.0 else 3.0

    def body_size_mm(self) -> tuple[float, float]:
        w_mm, h_mm = self.geometry.size_mm
        return (w_mm + 2 * self.geometry.bezel_mm, h_mm + 2 * self.geometry.bezel_mm)

    def body_outline_desk(self, depth_mm: float = 0.0, points_per_corner: int = 8) -> FloatArray:
        """Nx3 rounded-rectangle outline of the body, ``depth_mm`` below the glass along its normal."""
        bw, bh = self.body_size_mm()
        r = self.body_corner_radius_mm()
        pts_local: list[tuple[float, float]] = []
        for cx, cy, start in (
            (bw / 2 - r, -bh / 2 + r, -90),
            (bw / 2 - r, bh / 2 - r, 0),
            (-bw / 2 + r, bh / 2 - r, 90),
            (-bw / 2 + r, -bh / 2 + r, 180),
        ):
            for k in range(points_per_corner + 1):
                a = math.radians(start + 90 * k / points_per_corner)
                pts_local.append((cx + r * math.cos(a), cy + r * math.sin(a)))
        unit_u = self.axis_u / np.linalg.norm(self.axis_u)
        unit_v = self.axis_v / np.linalg.norm(self.axis_v)
        c = self.placement.centre
        centre = np.array([c.x, c.y, c.z]) - depth_mm * self.normal
        return np.array([centre + x * unit_u + y * unit_v for x, y in pts_local])

    def footprint_xy(self) -> FloatArray:
        """Nx2 desk outline of the body (for overlap tests and shadows)."""
        return self.body_outline_desk(self.geometry.body_thickness_mm, 4)[:, :2]


@dataclass(frozen=True, slots=True)
class CameraStation:
    """One camera above one device role."""

    intrinsics: Intrinsics
    mount: CameraMount

    def pose(self) -> CameraPose:
        return self.mount.pose()


@dataclass(frozen=True, slots=True)
class Decoy:
    """A flat object on the desk that a screen detector could mistake for a screen."""

    kind: DecoyKind
    centre_xy: tuple[float, float]
    size_mm: tuple[float, float]
    yaw_deg: float
    colour: tuple[int, int, int]  # BGR

    def outline_xy(self) -> FloatArray:
        w, h = self.size_mm
        rot = _rot_z(self.yaw_deg)[:2, :2]
        corners = np.array([[-w / 2, -h / 2], [w / 2, -h / 2], [w / 2, h / 2], [-w / 2, h / 2]])
        return np.asarray(corners @ rot.T + np.array(self.centre_xy), dtype=np.float64)


@dataclass(frozen=True, slots=True)
class DeskDecor:
    surface: Surface
    base_colour: tuple[int, int, int]  # BGR
    texture_seed: int
    decoys: tuple[Decoy, ...]


@dataclass(frozen=True)
class SceneLayout:
    """Everything static about the desk for one session."""

    geometries: Mapping[str, PanelGeometry]
    placements: Mapping[str, DevicePlacement]
    stations: Mapping[str, CameraStation]
    decor: DeskDecor

    def __post_init__(self) -> None:
        roles = set(self.geometries)
        if roles != set(self.placements) or roles != set(self.stations):
            raise ConfigError(
                f"SceneLayout: geometries {sorted(roles)}, placements {sorted(self.placements)} and stations "
                f"{sorted(self.stations)} must name the same device roles"
            )

    def frame(self, role: str) -> PanelFrame:
        if role not in self.placements:
            raise ConfigError(f"no device with role {role!r} on the desk; roles: {sorted(self.placements)}")
        return PanelFrame.of(self.geometries[role], self.placements[role])


@dataclass(frozen=True, slots=True)
class PlacementOptions:
    """Ranges the seeded layout draws from."""

    mode: PlacementMode = "reachable"
    reach_mm: tuple[float, float] = (120.0, 320.0)  # annulus around the arm's yaw axis
    reach_margin_mm: float = 6.0  # every body corner at least this far inside the annulus
    max_base_yaw_deg: float = 85.0  # devices stay within the arm's base rotation
    yaw_jitter_deg: float = 10.0  # reachable mode: yaw = the device's bearing from the arm ± this
    max_tilt_deg: float = 2.0
    gap_mm: float = 15.0  # minimum clearance between device bodies
    camera_tilt_deg: tuple[float, float] = (0.0, 10.0)
    camera_roll_deg: float = 5.0
    device_fill: tuple[float, float] = (0.6, 0.8)  # body diagonal / photo height, when the mount allows
    camera_min_height_mm: float = 350.0  # the lens stays above the arm's highest elbow (~250 mm)
    decoys: tuple[int, int] = (3, 5)
    vary_lens: bool = True  # each station's webcam has its own intrinsics

    def __post_init__(self) -> None:
        if self.mode not in ("reachable", "free"):
            raise ConfigError(f"PlacementOptions.mode must be 'reachable' or 'free', got {self.mode!r}")
        low, high = self.reach_mm
        if not 0 <= low < high:
            raise ConfigError(
                f"PlacementOptions.reach_mm must be (min, max) with 0 <= min < max, got {self.reach_mm}"
            )
        for name in ("camera_tilt_deg", "device_fill", "decoys"):
            lo, hi = getattr(self, name)
            if lo > hi or lo < 0:
                raise ConfigError(
                    f"PlacementOptions.{name} must be (low, high) with 0 <= low <= high, got {(lo, hi)}"
                )
        if self.device_fill[1] > 1.0 or self.device_fill[0] < 0.2:
            raise ConfigError(f"PlacementOptions.device_fill must lie in [0.2, 1], got {self.device_fill}")
        if self.camera_tilt_deg[1] > 30.0:
            raise ConfigError(
                f"PlacementOptions.camera_tilt_deg must stay <= 30°, got {self.camera_tilt_deg}"
            )


_PLACEMENT_TRIES = 4000


def layout_scene(
    geometries: Mapping[str, PanelGeometry],
    resolution: tuple[int, int],
    seed: int,
    options: PlacementOptions | None = None,
) -> SceneLayout:
    """Draw a desk layout for ``geometries`` (by role) from ``seed``."""
    opts = options or PlacementOptions()
    if not geometries:
        raise ConfigError("layout_scene needs at least one device (role -> panel geometry)")
    rng = np.random.default_rng([seed, 0x5CE7E])
    placements: dict[str, DevicePlacement] = {}
    footprints: list[FloatArray] = []
    for role, geometry in geometries.items():
        placement = _place_device(role, geometry, opts, rng, footprints)
        placements[role] = placement
        footprints.append(PanelFrame.of(geometry, placement).footprint_xy())
    stations = {
        role: _station(PanelFrame.of(geometries[role], placements[role]), resolution, opts, rng)
        for role in geometries
    }
    decor = _decor(geometries, placements, stations, opts, rng)
    return SceneLayout(dict(geometries), placements, stations, decor)


def _place_device(
    role: str,
    geometry: PanelGeometry,
    opts: PlacementOptions,
    rng: np.random.Generator,
    taken: list[FloatArray],
) -> DevicePlacement:
    glass_z = geometry.body_thickness_mm
    r_low, r_high = opts.reach_mm[0] + opts.reach_margin_mm, opts.reach_mm[1] - opts.reach_margin_mm
    for _ in range(_PLACEMENT_TRIES):
        bearing = float(rng.uniform(-opts.max_base_yaw_deg, opts.max_base_yaw_deg))
        radius = (
            float(rng.uniform(*opts.reach_mm)) if opts.mode == "reachable" else float(rng.uniform(60, 420))
        )
        if opts.mode == "reachable":
            yaw = bearing + float(rng.uniform(-opts.yaw_jitter_deg, opts.yaw_jitter_deg))
        else:
            yaw = float(rng.uniform(-180.0, 180.0))
        b = math.radians(bearing)
        placement = DevicePlacement(
            centre=DeskPoint(radius * math.cos(b), radius * math.sin(b), glass_z),
            yaw_deg=yaw,
            tilt_deg=float(rng.uniform(0.0, opts.max_tilt_deg)),
            tilt_axis_deg=float(rng.uniform(0.0, 360.0)),
        )
        outline = PanelFrame.of(geometry, placement).footprint_xy()
        if opts.mode == "reachable":
            radii = np.hypot(outline[:, 0], outline[:, 1])
            bearings = np.degrees(np.arctan2(outline[:, 1], outline[:, 0]))
            if radii.min() < r_low or radii.max() > r_high or np.abs(bearings).max() > opts.max_base_yaw_deg:
                continue
        elif outline[:, 0].min() < 0:  # the arm base occupies the desk behind the origin
            continue
        if any(_polygons_closer_than(outline, other, opts.gap_mm) for other in taken):
            continue
        return placement
    raise ConfigError(
        f"could not place device {role!r} ({geometry.size_mm[0]:g}x{geometry.size_mm[1]:g} mm screen) "
        f"within reach {opts.reach_mm} mm with {opts.gap_mm:g} mm gaps after {_PLACEMENT_TRIES} tries; "
        "use fewer or smaller devices, or widen PlacementOptions.reach_mm"
    )


def _polygons_closer_than(a: FloatArray, b: FloatArray, gap_mm: float) -> bool:
    """Whether convex outlines ``a`` and ``b`` overlap or come within ``gap_mm`` (sampled edges)."""
    pa, pb = a.astype(np.float32), b.astype(np.float32)
    area, _ = cv2.intersectConvexConvex(pa, pb)
    if area > 0:
        return True
    dists = [abs(cv2.pointPolygonTest(pb, (float(x), float(y)), True)) for x, y in pa]
    dists += [abs(cv2.pointPolygonTest(pa, (float(x), float(y)), True)) for x, y in pb]
    return min(dists) < gap_mm


def _station(
    frame: PanelFrame, resolution: tuple[int, int], opts: PlacementOptions, rng: np.random.Generator
) -> CameraStation:
    intrinsics = webcam_intrinsics(resolution, rng if opts.vary_lens else None)
    bw, bh = frame.body_size_mm()
    fill = float(rng.uniform(*opts.device_fill))
    c = frame.placement.centre
    distance = max(
        math.hypot(bw, bh) * intrinsics.fy / (fill * intrinsics.height), opts.camera_min_height_mm - c.z
    )
    jitter = rng.uniform(-0.06, 0.06, size=2) * min(bw, bh)
    mount = CameraMount(
        target=DeskPoint(c.x + float(jitter[0]), c.y + float(jitter[1]), c.z),
        distance_mm=float(np.clip(distance, 100.0, 2000.0)),
        tilt_deg=float(rng.uniform(*opts.camera_tilt_deg)),
        tilt_azimuth_deg=float(rng.uniform(0.0, 360.0)),
        roll_deg=float(rng.uniform(-opts.camera_roll_deg, opts.camera_roll_deg)),
    )
    return CameraStation(intrinsics, mount)


_DECOY_SIZES: dict[str, tuple[tuple[float, float], tuple[float, float]]] = {
    # kind: ((min w, max w), (min h, max h)) in mm
    "paper": ((148.0, 210.0), (210.0, 297.0)),
    "notebook": ((100.0, 150.0), (140.0, 210.0)),
    "dark_slab": ((45.0, 80.0), (90.0, 170.0)),  # a phone lying face down, a remote, a power bank
    "sticky_note": ((60.0, 76.0), (60.0, 76.0)),
}


def _decor(
    geometries: Mapping[str, PanelGeometry],
    placements: Mapping[str, DevicePlacement],
    stations: Mapping[str, CameraStation],
    opts: PlacementOptions,
    rng: np.random.Generator,
) -> DeskDecor:
    surface: Surface = "wood" if rng.random() < 0.6 else "fabric"
    if surface == "wood":
        base = (int(rng.integers(55, 90)), int(rng.integers(95, 135)), int(rng.integers(140, 185)))
    else:
        grey = int(rng.integers(60, 120))
        base = (
            grey + int(rng.integers(-10, 30)),
            grey + int(rng.integers(-10, 15)),
            grey - int(rng.integers(0, 25)),
        )
    footprints = [PanelFrame.of(geometries[r], placements[r]).footprint_xy() for r in placements]
    roles = list(stations)
    decoys: list[Decoy] = []
    count = int(rng.integers(opts.decoys[0], opts.decoys[1] + 1))
    kinds: tuple[DecoyKind, ...] = ("paper", "notebook", "dark_slab", "sticky_note")
    for _ in range(count * 20):
        if len(decoys) == count:
            break
        # Each layout gets a dark slab (the hardest decoy) first, then any mix.
        has_slab = any(d.kind == "dark_slab" for d in decoys)
        kind = kinds[int(rng.integers(0, len(kinds)))] if has_slab else "dark_slab"
        (w_lo, w_hi), (h_lo, h_hi) = _DECOY_SIZES[kind]
        station = stations[roles[int(rng.integers(0, len(roles)))]]
        view = _view_radius_mm(station)
        t = station.mount.target
        angle = float(rng.uniform(0, 2 * math.pi))
        dist = float(rng.uniform(0.35, 1.0)) * view
        decoy = Decoy(
            kind=kind,
            centre_xy=(t.x + dist * math.cos(angle), t.y + dist * math.sin(angle)),
            size_mm=(float(rng.uniform(w_lo, w_hi)), float(rng.uniform(h_lo, h_hi))),
            yaw_deg=float(rng.uniform(-180, 180)),
            colour=_decoy_colour(kind, rng),
        )
        # Paper may lie under a device (it is flat); solid objects may not.
        if kind != "paper" and any(_polygons_closer_than(decoy.outline_xy(), fp, 5.0) for fp in footprints):
            continue
        decoys.append(decoy)
    return DeskDecor(surface, base, int(rng.integers(0, 2**31 - 1)), tuple(decoys))


def _view_radius_mm(station: CameraStation) -> float:
    k = station.intrinsics
    return 0.5 * math.hypot(k.width, k.height) * station.mount.distance_mm / k.fx


def _decoy_colour(kind: DecoyKind, rng: np.random.Generator) -> tuple[int, int, int]:
    if kind == "paper":
        v = int(rng.integers(222, 246))
        return (v - int(rng.integers(0, 8)), v, v)
    if kind == "notebook":
        palette = ((70, 35, 25), (30, 30, 110), (35, 60, 30), (28, 28, 30))
        return palette[int(rng.integers(0, len(palette)))]
    if kind == "dark_slab":
        v = int(rng.integers(18, 40))
        return (v + 2, v, v)
    return (90, 225, 245)  # a yellow sticky note


# --- static rendering: the desk texture and the device bodies -------------------------------------
#
# Everything is drawn straight into a station's undistorted canvas: the texture is a function of desk
# millimetres (noise grids laid over the whole desk, sampled per canvas pixel), so two stations that
# see the same spot of the desk see the same grain.

_DESK_EXTENT_MM = (-300.0, 800.0, -700.0, 700.0)  # x_min, x_max, y_min, y_max covered by the noise grids


class _DeskNoise:
    """Smooth noise fields over the desk, each a coarse random grid sampled with bicubic interpolation."""

    def __init__(self, rng: np.random.Generator, cells_mm: tuple[float, ...]) -> None:
        x0, x1, y0, y1 = _DESK_EXTENT_MM
        self._grids = [
            (
                cell,
                rng.normal(0.0, 1.0, size=(int((x1 - x0) / cell) + 4, int((y1 - y0) / cell) + 4)).astype(
                    np.float32
                ),
            )
            for cell in cells_mm
        ]

    def sample(self, index: int, x_mm: NDArray[np.float32], y_mm: NDArray[np.float32]) -> NDArray[np.float32]:
        cell, grid = self._grids[index]
        x0, _, y0, _ = _DESK_EXTENT_MM
        # The grid's rows run along desk x, its columns along desk y.
        col = ((y_mm - y0) / cell).astype(np.float32)
        row = ((x_mm - x0) / cell).astype(np.float32)
        return np.asarray(cv2.remap(grid, col, row, cv2.INTER_CUBIC, borderMode=cv2.BORDER_REFLECT))


def _desk_coordinates(canvas_to_desk: FloatArray, size: tuple[int, int]) -> tuple[NDArray[np.float32], ...]:
    w, h = size
    xs = np.arange(w, dtype=np.float32)[None, :]
    ys = np.arange(h, dtype=np.float32)[:, None]
    m = canvas_to_desk.astype(np.float32)
    den = m[2, 0] * xs + m[2, 1] * ys + m[2, 2]
    dx = (m[0, 0] * xs + m[0, 1] * ys + m[0, 2]) / den
    dy = (m[1, 0] * xs + m[1, 1] * ys + m[1, 2]) / den
    return dx, dy


def _surface_texture(decor: DeskDecor, desk_to_canvas: FloatArray, size: tuple[int, int]) -> ImageU8:
    rng = np.random.default_rng(decor.texture_seed)
    x, y = _desk_coordinates(np.asarray(np.linalg.inv(desk_to_canvas), dtype=np.float64), size)
    base = np.array(decor.base_colour, np.float32)
    if decor.surface == "wood":
        noise = _DeskNoise(rng, (60.0, 12.0, 5.0, 80.0))
        # Grain: rings of a warped coordinate across the plank, fine grain lines on a second warp.
        angle = math.radians(float(rng.uniform(-180, 180)))
        period = float(rng.uniform(3.0, 7.0))
        across = x * math.cos(angle) + y * math.sin(angle)
        warp = 6.0 * noise.sample(0, x, y) + 0.3 * noise.sample(1, x, y)
        # Latewood: thin dark lines (a sharpened sine), their strength varying along the plank.
        rings = np.abs(np.sin((np.pi / period) * (across + warp))) ** 8
        strength = 0.6 + 0.4 * np.tanh(noise.sample(3, x, y))
        lines = np.sin((2 * np.pi / 0.8) * (across + 0.5 * noise.sample(2, x, y)))
        pattern = -0.16 * rings * strength + 0.02 * lines + 0.05 * noise.sample(1, x, y)
    else:
        noise = _DeskNoise(rng, (50.0, 0.6))
        # Fabric desk mat: a fine weave, fluff, slow dye variation.
        weave = np.sin((2 * np.pi / 1.2) * x) * np.sin((2 * np.pi / 1.2) * y)
        pattern = 0.04 * weave + 0.05 * noise.sample(1, x, y) + 0.06 * noise.sample(0, x, y)
    image = base[None, None, :] * (1.0 + pattern[:, :, None])
    return np.asarray(np.clip(image, 0, 255), dtype=np.uint8)


def _to_canvas(points_xy: FloatArray, desk_to_canvas: FloatArray, shift: int) -> NDArray[np.int32]:
    pts = np.hstack([points_xy, np.ones((len(points_xy), 1))]) @ desk_to_canvas.T
    return np.round(pts[:, :2] / pts[:, 2:] * (1 << shift)).astype(np.int32)


def _draw_decoy(
    canvas: ImageU8, shade: NDArray[np.float32], decoy: Decoy, desk_to_canvas: FloatArray, px_per_mm: float
) -> None:
    outline = decoy.outline_xy()
    shift = 4
    # Printed strokes, bands and rims come from a generator of their own: decoys look the same in
    # every station's photo.
    rng = np.random.default_rng([round(abs(v) * 1000) for v in (*decoy.centre_xy, *decoy.size_mm)])
    if decoy.kind != "paper":  # solid objects cast a shadow
        cv2.fillPoly(
            shade,
            [_to_canvas(outline + np.array([-2.0, 1.5]), desk_to_canvas, shift)],
            0.6,
            cv2.LINE_AA,
            shift,
        )
    colour = tuple(int(c) for c in decoy.colour)
    cv2.fillPoly(canvas, [_to_canvas(outline, desk_to_canvas, shift)], colour, cv2.LINE_AA, shift)
    w, h = decoy.size_mm
    rot = _rot_z(decoy.yaw_deg)[:2, :2]

    def stroke(local: FloatArray, ink: tuple[int, ...], width_mm: float) -> None:
        pts = _to_canvas(np.asarray(local @ rot.T + np.array(decoy.centre_xy)), desk_to_canvas, shift)
        cv2.line(
            canvas,
            (int(pts[0, 0]), int(pts[0, 1])),
            (int(pts[1, 0]), int(pts[1, 1])),
            ink,
            max(1, round(width_mm * px_per_mm)),
            cv2.LINE_AA,
            shift,
        )

    if decoy.kind == "paper":
        # Printed text: rows of thin grey word strokes.
        y = -h / 2 + 20.0
        while y < h / 2 - 20.0:
            x = -w / 2 + 20.0
            x_end = -w / 2 + 20.0 + float(rng.uniform(0.5, 1.0)) * (w - 40.0)
            while x < x_end:
                word = float(rng.uniform(3.0, 14.0))
                stroke(np.array([[x, y], [min(x + word, x_end), y]]), (85, 85, 88), 0.4)
                x += word + 2.5
            y += float(rng.uniform(5.0, 8.0))
    elif decoy.kind == "notebook":
        stroke(
            np.array([[w / 2 - 18.0, -h / 2], [w / 2 - 18.0, h / 2]]),
            tuple(max(0, c - 20) for c in colour),
            3.0,
        )
    elif decoy.kind == "dark_slab":
        # A slightly lighter rim, like a glossy phone back's chamfer.
        rim = tuple(min(255, c + 25) for c in colour)
        cv2.polylines(
            canvas,
            [_to_canvas(outline, desk_to_canvas, shift)],
            True,
            rim,
            max(1, round(0.6 * px_per_mm)),
            cv2.LINE_AA,
            shift,
        )


@dataclass(frozen=True)
class StaticView:
    """One station's undistorted canvas of everything that does not change during a session."""

    canvas: ImageU8
    glass_mask: NDArray[np.uint8]  # 255 on the own device's top face (where glare can appear)
    desk_to_canvas: FloatArray  # 3x3, desk plane z=0 (x, y) mm → canvas px


def render_static_view(
    layout: SceneLayout,
    role: str,
    canvas_size: tuple[int, int],
    undistorted_to_canvas: FloatArray,
    ambient_gain: float,
) -> StaticView:
    """The desk seen by ``role``'s camera — texture, decoys, shadows — with every device body drawn
    (screens left dark: the own panel is drawn over its screen in each photo)."""
    station = layout.stations[role]
    intr, pose = station.intrinsics, station.pose()
    desk_h = plane_homography(intr, pose, np.zeros(3), np.array([1.0, 0, 0]), np.array([0, 1.0, 0]))
    desk_to_canvas = undistorted_to_canvas @ desk_h
    px_per_mm = intr.fx / station.mount.distance_mm
    cw, ch = canvas_size
    canvas = _surface_texture(layout.decor, desk_to_canvas, canvas_size)
    shade = np.ones((ch, cw), np.float32)
    # Flat sheets lie under solid objects: draw them first, so solids and their shadows cover them.
    for decoy in sorted(layout.decor.decoys, key=lambda d: d.kind not in ("paper", "sticky_note")):
        _draw_decoy(canvas, shade, decoy, desk_to_canvas, px_per_mm)
    for other in layout.placements:
        outline = layout.frame(other).footprint_xy() + np.array([-2.5, 2.0])  # light from behind-left
        cv2.fillPoly(shade, [_to_canvas(outline, desk_to_canvas, 4)], 0.55, cv2.LINE_AA, 4)
    blurred = np.asarray(cv2.GaussianBlur(shade, (0, 0), 2.5 * px_per_mm), dtype=np.float32)
    lit = canvas.astype(np.float32) * (ambient_gain * blurred)[:, :, None]
    canvas = np.asarray(np.clip(lit, 0, 255), dtype=np.uint8)
    glass_mask = np.zeros((ch, cw), np.uint8)
    shift = 4
    scale = 1 << shift
    for other in layout.placements:
        frame = layout.frame(other)
        top = _canvas_points(intr, pose, undistorted_to_canvas, frame.body_outline_desk(0.0))
        bottom = _canvas_points(
            intr, pose, undistorted_to_canvas, frame.body_outline_desk(frame.geometry.body_thickness_mm)
        )
        hull = cv2.convexHull(np.vstack([top, bottom]).astype(np.float32))
        cv2.fillPoly(
            canvas, [np.round(hull.reshape(-1, 2) * scale).astype(np.int32)], (48, 46, 44), cv2.LINE_AA, shift
        )
        top_i = np.round(top * scale).astype(np.int32)
        cv2.fillPoly(canvas, [top_i], (24, 23, 22), cv2.LINE_AA, shift)
        cv2.polylines(canvas, [top_i], True, (70, 68, 66), 1, cv2.LINE_AA, shift)
        screen = _canvas_points(intr, pose, undistorted_to_canvas, frame.screen_corners_desk())
        cv2.fillPoly(canvas, [np.round(screen * scale).astype(np.int32)], (16, 14, 13), cv2.LINE_AA, shift)
        if other == role:
            cv2.fillPoly(glass_mask, [top_i], 255, cv2.LINE_AA, shift)
    return StaticView(np.asarray(canvas, dtype=np.uint8), glass_mask, desk_to_canvas)


def _canvas_points(
    intr: Intrinsics, pose: CameraPose, undistorted_to_canvas: FloatArray, points_desk: FloatArray
) -> FloatArray:
    px, _ = project(intr, pose, points_desk)
    pts = np.hstack([px, np.ones((len(px), 1))]) @ undistorted_to_canvas.T
    return np.asarray(pts[:, :2], dtype=np.float64)

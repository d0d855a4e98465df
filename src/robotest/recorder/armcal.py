"""``calibrate arm``: the map from screen coordinates to the arm's desk millimetres, measured with
the camera and the arm alone (no simulator truth: on hardware there is none).

1. The arm parks at a few poses far apart; the per-pixel median of those photos is the scene
   without the arm (each pixel shows the arm in at most one of them). The screen quad is found in
   it.
2. A coarse pass moves the stylus over the reachable region in front of the arm, well above the
   glass, until the tip shows up in the photos; a small pattern around the first sighting fits an
   affine map desk XY -> camera px, which places the screen quad on the desk roughly.
3. Points of a grid over and around the screen (the glass plane extends beyond it) are visited at
   two hover heights above the glass, the most promising first (the pen hides under its holder
   beyond the camera's nadir), until the fit is certain enough; the tip
   (:func:`robotest.perception.stylus.find_tip`) is mapped to screen coordinates (undistortion,
   then the screen homography): where the camera's ray through the tip meets the glass.
4. One model explains every sighting: an affine map screen -> desk XY (a flat screen seen through
   the screen homography is an affine image of the desk plane, and an affine map extrapolates
   safely), the camera's optical centre, and the glass plane's slope (it passes ``glass_z_mm`` at
   the screen's centre; a device rarely lies quite level, and a degree of tilt moves the ray's
   meeting point by a millimetre where the pen hovers far out). It is solved by least squares from
   a level-glass start, outliers are dropped by a robust rule, and the fit is refused when its
   residual, its tilt or the miss it predicts for a tap (a multiple of its standard error at the
   worst screen corner) is too large.
5. The pen shows only on the arm's side of the camera's nadir, which lies over the screen: the far
   part of the screen is reached by extrapolation, which alone misses there by up to 0.6 mm. Given
   the device's published screen size, the map is held to a rectangle of that size, which pins the
   far side; a screen quad (from the photo) of another size was not the screen's outline and is
   refused.

Every move is checked against the safety envelope before the arm moves, and the stylus never comes
lower than the low hover height above the glass.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import partial
from itertools import combinations
from pathlib import Path

import numpy as np
import yaml
from numpy.typing import NDArray

from robotest.arm.base import Arm
from robotest.arm.kinematics import inverse, reach_interval
from robotest.arm.motion import Motion, Waypoint
from robotest.arm.safety import SafetyEnvelope, check, execute
from robotest.arm.screen_map import ScreenToDesk
from robotest.camera.base import Camera
from robotest.errors import ArmError, CalibrationError, ConfigError, SafetyError
from robotest.geometry import DeskPoint
from robotest.perception.calibration import CameraCalibration, Undistorter
from robotest.perception.screen import UpScorer, camera_to_screen, detect_screen
from robotest.perception.stylus import TipHints, TipObservation, find_tip
from robotest.perception.types import ScreenDetection

FloatArray = NDArray[np.float64]
_FORMAT = "robotest-arm-calibration"
_SIGHTING_NOISE_MM = 0.1  # a tip sighting's typical error on the glass (measured: ~0.3 px at ~0.37 mm/px)
_VERSION = 1


@dataclass(frozen=True, slots=True)
class ArmCalibrationParams:
    """How ``calibrate arm`` moves and when it accepts the fit."""

    hover_low_mm: float = 5.0  # the lower measuring height above the glass (never touching)
    hover_high_mm: float = 25.0  # the upper one; the two extrapolate the parallax to the glass
    travel_height_mm: float = 45.0  # above the glass between measuring points and in the coarse pass
    speed_mm_s: float = 200.0
    stylus_diameter_mm: float = 7.0  # the pen's width (its round end is fitted as a circle this wide)
    coarse_spacing_mm: float = 45.0
    probe_mm: float = 25.0  # half-size of the pattern around the first sighting
    fine_spacing_mm: float = 20.0
    fine_margin_mm: float = 90.0  # the fine grid reaches this far beyond the screen's edges
    image_margin_px: float = 30.0  # fine points whose tip would land nearer the photo's edge are skipped
    park_yaws_deg: tuple[float, ...] = (-75.0, 0.0, 75.0)
    park_height_mm: float = 110.0  # above the desk
    min_points: int = 8
    max_points: int = 30  # enough for a well-determined fit; more only costs time
    max_rms_mm: float = 0.25  # refuse the fit above this RMS residual
    max_rejected_fraction: float = 0.25
    # A tap's predicted worst miss: this many standard errors of the map at the worst screen corner
    # (measured on the simulated rig: the worst of 49 taps over the screen misses by up to 2.5 of them).
    error_sigmas: float = 3.0
    max_predicted_error_mm: float = 0.5  # refuse a fit that predicts taps this far from their targets
    target_predicted_error_mm: float = 0.35  # stop measuring once the prediction is this good
    screen_size_sigma_mm: float = 0.2  # how well the device's published screen size is known
    screen_size_tolerance_mm: float = 2.0  # refuse a screen quad whose size on the desk is off by more
    tilt_prior_deg: float = 1.0  # how far from level a device lying on a desk typically is (1 sigma)
    max_tilt_deg: float = 8.0  # refuse a glass plane steeper than this (the device is not lying flat)

    def __post_init__(self) -> None:
        for name in (
            "hover_low_mm",
            "speed_mm_s",
            "stylus_diameter_mm",
            "coarse_spacing_mm",
            "probe_mm",
            "fine_spacing_mm",
            "max_rms_mm",
            "park_height_mm",
            "error_sigmas",
            "max_predicted_error_mm",
            "target_predicted_error_mm",
            "screen_size_sigma_mm",
            "screen_size_tolerance_mm",
            "tilt_prior_deg",
            "max_tilt_deg",
        ):
            if not getattr(self, name) > 0:
                raise ConfigError(f"ArmCalibrationParams.{name} must be > 0, got {getattr(self, name)}")
        if not self.hover_low_mm < self.hover_high_mm <= self.travel_height_mm:
            raise ConfigError(
                "ArmCalibrationParams needs 0 < hover_low_mm < hover_high_mm <= travel_height_mm, got "
                f"{self.hover_low_mm}, {self.hover_high_mm}, {self.travel_height_mm}"
            )
        if self.fine_margin_mm < 0 or self.image_margin_px < 0:
            raise ConfigError("ArmCalibrationParams.fine_margin_mm and image_margin_px must be >= 0")
        if len(self.park_yaws_deg) < 3:
            raise ConfigError(
                "ArmCalibrationParams.park_yaws_deg needs >= 3 parking yaws (the median of their photos "
                f"removes the arm), got {self.park_yaws_deg}"
            )
        if not 4 <= self.min_points <= self.max_points:
            raise ConfigError(
                f"ArmCalibrationParams needs 4 <= min_points <= max_points, got {self.min_points}, "
                f"{self.max_points}"
            )
        if not 0 <= self.max_rejected_fraction < 1:
            raise ConfigError(
                "ArmCalibrationParams.max_rejected_fraction must be in [0, 1), got "
                f"{self.max_rejected_fraction}"
            )


@dataclass(frozen=True, slots=True)
class CalibrationPoint:
    """One measuring point: the commanded desk XY and the screen points (through the screen
    homography, i.e. where the camera's ray through the tip meets the glass) at two hover heights."""

    desk_xy: tuple[float, float]
    screen_low: tuple[float, float]
    screen_high: tuple[float, float]
    height_low_mm: float  # above the glass
    height_high_mm: float
    residual_mm: float = 0.0  # RMS miss of the fitted model over both heights (0 before fitting)


@dataclass(frozen=True, slots=True)
class ArmCalibration:
    """The result of ``calibrate arm``: the map, how well it fits, and what it was solved from."""

    screen_map: ScreenToDesk
    residual_mm: float  # RMS over the points used
    max_residual_mm: float
    corner_sigma_mm: float  # the map's standard error at the worst screen corner
    points: tuple[CalibrationPoint, ...]
    rejected: int  # measured points dropped as outliers
    camera_position_mm: tuple[float, float, float]  # the camera's optical centre, desk frame (estimated)
    screen_corners_px: tuple[tuple[float, float], ...]  # the screen quad used (undistorted px)

    def to_dict(self) -> dict[str, object]:
        return {
            "format": _FORMAT,
            "version": _VERSION,
            "homography": [list(row) for row in self.screen_map.homography],
            "glass_z_mm": self.screen_map.glass_z_mm,
            "glass_slope_mm": list(self.screen_map.glass_slope_mm),
            "residual_mm": self.residual_mm,
            "max_residual_mm": self.max_residual_mm,
            "corner_sigma_mm": self.corner_sigma_mm,
            "rejected": self.rejected,
            "camera_position_mm": list(self.camera_position_mm),
            "screen_corners_px": [list(c) for c in self.screen_corners_px],
            "points": [
                {
                    "desk_xy": list(p.desk_xy),
                    "screen_low": list(p.screen_low),
                    "screen_high": list(p.screen_high),
                    "height_low_mm": p.height_low_mm,
                    "height_high_mm": p.height_high_mm,
                    "residual_mm": p.residual_mm,
                }
                for p in self.points
            ],
        }

    @staticmethod
    def from_dict(data: object, source: str = "arm calibration") -> ArmCalibration:
        if not isinstance(data, dict) or data.get("format") != _FORMAT:
            raise CalibrationError(f"{source}: not an arm calibration (expected format: {_FORMAT})")
        if data.get("version") != _VERSION:
            raise CalibrationError(
                f"{source}: unsupported version {data.get('version')!r}; expected {_VERSION}"
            )
        try:
            rows = [tuple(float(v) for v in row) for row in data["homography"]]
            if len(rows) != 3 or any(len(r) != 3 for r in rows):
                raise ValueError("homography must be 3x3")
            homography = (
                (rows[0][0], rows[0][1], rows[0][2]),
                (rows[1][0], rows[1][1], rows[1][2]),
                (rows[2][0], rows[2][1], rows[2][2]),
            )
            points = tuple(
                CalibrationPoint(
                    _two(p["desk_xy"]),
                    _two(p["screen_low"]),
                    _two(p["screen_high"]),
                    float(p["height_low_mm"]),
                    float(p["height_high_mm"]),
                    float(p["residual_mm"]),
                )
                for p in data["points"]
            )
            camera = [float(v) for v in data["camera_position_mm"]]
            if len(camera) != 3:
                raise ValueError("camera_position_mm must have 3 values")
            return ArmCalibration(
                ScreenToDesk(homography, float(data["glass_z_mm"]), _two(data["glass_slope_mm"])),
                float(data["residual_mm"]),
                float(data["max_residual_mm"]),
                float(data["corner_sigma_mm"]),
                points,
                int(data["rejected"]),
                (camera[0], camera[1], camera[2]),
                tuple(_two(c) for c in data["screen_corners_px"]),
            )
        except (KeyError, TypeError, ValueError, IndexError, ConfigError) as err:
            raise CalibrationError(
                f"{source}: malformed arm calibration ({err}); re-run `robotest calibrate arm`"
            ) from err

    def save(self, path: Path) -> None:
        try:
            path.write_text(yaml.safe_dump(self.to_dict(), sort_keys=False))
        except OSError as err:
            raise CalibrationError(f"cannot write the arm calibration to {path}: {err}") from err

    @staticmethod
    def load(path: Path) -> ArmCalibration:
        try:
            text = path.read_text()
        except OSError as err:
            raise CalibrationError(f"cannot read the arm calibration {path}: {err}") from err
        try:
            data = yaml.safe_load(text)
        except yaml.YAMLError as err:
            raise CalibrationError(f"{path} is not valid YAML: {err}") from err
        return ArmCalibration.from_dict(data, str(path))


@dataclass
class _Session:
    """The arm, the camera and the limits one calibration works with."""

    arm: Arm
    camera: Camera
    undistorter: Undistorter
    glass_z_mm: float
    envelope: SafetyEnvelope
    params: ArmCalibrationParams
    screen_size_mm: tuple[float, float] | None = None
    background: NDArray[np.uint8] = field(default_factory=lambda: np.zeros((0, 0, 3), np.uint8))

    def travel_z(self) -> float:
        return self.glass_z_mm + self.params.travel_height_mm

    def go(self, target: DeskPoint, via_z: float | None = None) -> None:
        """Up to ``via_z`` (default: the travel height), across (in steps along an arc around the base,
        so the path never cuts through the unreachable middle), down to ``target``; checked as a whole
        before the arm moves."""
        start = self.arm.position()
        high = max(self.travel_z() if via_z is None else via_z, start.z, target.z)
        legs: list[DeskPoint] = []
        r0, r1 = math.hypot(start.x, start.y), math.hypot(target.x, target.y)
        reach = reach_interval(self.envelope.geometry, high)
        if reach is not None and 1e-6 < r0 < reach[0] + 2.0:  # too close to the base to rise here: out first
            out = (reach[0] + 2.0) / r0
            legs.append(DeskPoint(start.x * out, start.y * out, start.z))
            r0 *= out
        legs.append(DeskPoint(legs[-1].x if legs else start.x, legs[-1].y if legs else start.y, high))
        a0, a1 = math.atan2(start.y, start.x), math.atan2(target.y, target.x)
        steps = max(1, math.ceil(abs(a1 - a0) / math.radians(5.0)))
        for i in range(1, steps + 1):
            t = i / steps
            r, a = r0 + (r1 - r0) * t, a0 + (a1 - a0) * t
            legs.append(DeskPoint(r * math.cos(a), r * math.sin(a), high))
        legs.append(target)
        waypoints = tuple(
            Waypoint(p, self.params.speed_mm_s, contact=False) for p in legs if p.distance_to(start) > 1e-9
        )
        if waypoints:
            execute(self.arm, Motion("calibrate-arm", waypoints), self.envelope)

    def allowed(self, target: DeskPoint) -> bool:
        """Whether the envelope lets the stylus go to ``target`` the way :meth:`go` would."""
        try:
            inverse(self.envelope.geometry, target)
            inverse(self.envelope.geometry, target.with_z(self.travel_z()))
            check(
                self.envelope,
                Motion("calibrate-arm", (Waypoint(target, self.params.speed_mm_s, False),)),
                target.with_z(self.travel_z()),
            )
        except (ArmError, SafetyError):
            return False
        return True

    def photo(self) -> NDArray[np.uint8]:
        return self.camera.capture().image

    def tip_at(
        self, target: DeskPoint, hints: TipHints, via_z: float | None = None
    ) -> tuple[TipObservation, tuple[float, float]] | None:
        """Move there, photograph, find the tip: the observation and its undistorted px, or None (also
        when the envelope refuses the way there: the point is skipped, nothing moved)."""
        try:
            self.go(target, via_z)
        except SafetyError:
            return None
        found = find_tip(self.photo(), self.background, hints)
        if found is None:
            return None
        return found, _pair(self.undistorter.undistort_points([found.tip_px])[0])


def _pair(values: FloatArray) -> tuple[float, float]:
    return (float(values[0]), float(values[1]))


def _check_size(screen_size_mm: tuple[float, float] | None) -> None:
    if screen_size_mm is not None and not (
        len(screen_size_mm) == 2 and all(math.isfinite(v) and v > 0 for v in screen_size_mm)
    ):
        raise ConfigError(
            f"calibrate arm: screen_size_mm must be the screen's (width, height) in mm, both > 0, got "
            f"{screen_size_mm}; take it from the device's profile (size_mm)"
        )


def _two(values: object) -> tuple[float, float]:
    """Two floats from a saved list, or ValueError."""
    if not isinstance(values, (list, tuple)) or len(values) != 2:
        raise ValueError(f"expected a pair of numbers, got {values!r}")
    return (float(values[0]), float(values[1]))


def calibrate_arm(
    arm: Arm,
    camera: Camera,
    camera_calibration: CameraCalibration,
    glass_z_mm: float,
    envelope: SafetyEnvelope | None = None,
    params: ArmCalibrationParams | None = None,
    screen_size_mm: tuple[float, float] | None = None,
    up_scorer: UpScorer | None = None,
) -> ArmCalibration:
    """Measure the screen-to-desk map of the device under ``camera`` with ``arm`` (see the module
    docstring). ``glass_z_mm`` is the glass height above the desk (the device's body thickness);
    ``screen_size_mm``, the active area's (width, height) from the device's specification, if known:
    it pins the far side of the screen, where the stylus cannot be seen (see :func:`fit_screen_map`).
    ``up_scorer`` decides which way up the screen is, as the recorder's perception decides it (an
    OCR up-scorer there): the map's screen coordinates must be the ones perception reports, or every
    tap lands turned about the screen's centre.
    Raises CalibrationError when the screen or the stylus cannot be found or the fit is poor."""
    params = params or ArmCalibrationParams()
    envelope = envelope or SafetyEnvelope()
    if not (math.isfinite(glass_z_mm) and glass_z_mm >= 0):
        raise ConfigError(f"calibrate_arm: glass_z_mm must be a finite height >= 0 mm, got {glass_z_mm}")
    _check_size(screen_size_mm)
    camera_calibration.check_size(camera.resolution, f"camera {camera.name!r}")
    session = _Session(
        arm, camera, Undistorter(camera_calibration), glass_z_mm, envelope, params, screen_size_mm
    )
    session.background = _background(session)
    detection = detect_screen(session.undistorter.undistort(session.background), up_scorer=up_scorer)
    if not detection.found:
        raise CalibrationError(
            f"calibrate arm: no screen found in camera {camera.name!r}'s photo with the arm parked; "
            "switch the device's screen on, check that it is in view and that the arm parks out of view"
        )
    coarse = _coarse_fit(session)
    pairs = _measure(session, coarse, detection)
    _park_out_of_view(session)
    result = fit_screen_map(pairs, params, glass_z_mm, screen_size_mm)
    return ArmCalibration(
        result.screen_map,
        result.rms_mm,
        result.max_mm,
        result.corner_sigma_mm,
        result.points,
        result.rejected,
        result.camera_position_mm,
        detection.corners_px,
    )


# ------------------------------------------------------------------------------------ the passes


def _park_pose(session: _Session, yaw_deg: float) -> DeskPoint:
    z = max(session.params.park_height_mm, session.travel_z())
    reach = reach_interval(session.envelope.geometry, z)
    low, high = session.envelope.radius_range_mm
    if reach is None or max(reach[0], low) >= min(reach[1], high):
        raise CalibrationError(
            f"calibrate arm: the arm cannot park {z:g} mm above the desk inside the envelope; lower "
            "ArmCalibrationParams.park_height_mm"
        )
    radius = 0.5 * (max(reach[0], low) + min(reach[1], high))
    a = math.radians(yaw_deg)
    return DeskPoint(radius * math.cos(a), radius * math.sin(a), z)


def _park_out_of_view(session: _Session) -> None:
    """End parked (the middle parking pose, else any other the envelope allows from here)."""
    yaws = session.params.park_yaws_deg
    middle = len(yaws) // 2
    for yaw in (yaws[middle], *yaws[:middle], *yaws[middle + 1 :]):
        try:
            session.go(_park_pose(session, yaw))
            return
        except SafetyError:
            continue
    raise CalibrationError(
        f"calibrate arm: the arm cannot park from {session.arm.position()} at any of the parking yaws "
        f"{yaws}; move it clear of the device by hand"
    )


def _background(session: _Session) -> NDArray[np.uint8]:
    """The view without the arm: the per-pixel median of photos with the arm parked far apart."""
    photos = []
    for yaw in session.params.park_yaws_deg:
        session.go(_park_pose(session, yaw))
        photos.append(session.photo())
    return np.asarray(np.median(np.stack(photos), axis=0), dtype=np.uint8)


@dataclass(frozen=True)
class _Affine:
    """Desk XY (at one height) -> undistorted camera px, fitted by least squares."""

    matrix: FloatArray  # 2x3

    def apply(self, xy: tuple[float, float]) -> tuple[float, float]:
        return _pair(self.matrix @ np.array([xy[0], xy[1], 1.0]))

    def inverse(self, px: FloatArray) -> FloatArray:
        a, t = self.matrix[:, :2], self.matrix[:, 2]
        return np.asarray((np.asarray(px, np.float64) - t) @ np.linalg.inv(a).T, dtype=np.float64)

    @property
    def px_per_mm(self) -> float:
        return math.sqrt(abs(float(np.linalg.det(self.matrix[:, :2]))))


def _fit_affine(src: FloatArray, dst: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Least-squares 2x3 affine ``src -> dst`` and each point's residual."""
    a = np.hstack([src, np.ones((len(src), 1))])
    sol, *_ = np.linalg.lstsq(a, dst, rcond=None)
    matrix = np.asarray(sol.T, dtype=np.float64)
    residual = np.hypot(*(a @ sol - dst).T)
    return matrix, np.asarray(residual, dtype=np.float64)


def _coarse_fit(session: _Session) -> _Affine:
    """Scan the reachable region at travel height until the tip is seen, probe around the sighting,
    and fit desk XY -> px there (outliers, e.g. a wider link taken for the pen, dropped)."""
    params, z = session.params, session.travel_z()
    for centre in _coarse_grid(session):
        first = session.tip_at(centre, TipHints())
        if first is None:
            continue
        desk, px = [(centre.x, centre.y)], [first[1]]
        d = params.probe_mm
        for dx, dy in ((d, 0.0), (d, d), (0.0, d), (-d, d), (-d, 0.0), (-d, -d), (0.0, -d), (d, -d)):
            probe = DeskPoint(centre.x + dx, centre.y + dy, z)
            if not session.allowed(probe):
                continue
            found = session.tip_at(probe, TipHints(near_px=first[0].tip_px, search_radius_px=400.0))
            if found is not None:
                desk.append((probe.x, probe.y))
                px.append(found[1])
        if len(desk) < 4:
            continue
        inliers = _consistent_subset(np.array(desk), np.array(px))
        if inliers is not None:
            affine = _Affine(_fit_affine(np.array(desk)[inliers], np.array(px)[inliers])[0])
            if 0.2 < affine.px_per_mm < 50.0:
                return affine
    raise CalibrationError(
        f"calibrate arm: the stylus tip was not seen by camera {session.camera.name!r} anywhere in the "
        "arm's reach; check that the camera sees the device and the arm can reach over it, and that the "
        "stylus stands out from the desk"
    )


def _wrong_size(
    found: tuple[float, float],
    screen_size_mm: tuple[float, float],
    points: list[CalibrationPoint],
    camera_above_glass_mm: float,
) -> CalibrationError:
    """The refusal of a screen the sightings measure at the wrong size: the quad or the sightings are
    wrong. Sightings all beside the screen extrapolate to it (their noise grows with the distance),
    and a look-alike taken for the tip puts the camera at the wrong height."""
    over = sum(0.0 <= p.screen_low[0] <= 1.0 and 0.0 <= p.screen_low[1] <= 1.0 for p in points)
    return CalibrationError(
        f"calibrate arm: the screen found in the photo measures {found[0]:.1f} x {found[1]:.1f} mm on the "
        f"desk, but the device's screen is {screen_size_mm[0]:g} x {screen_size_mm[1]:g} mm. Either the "
        "screen's outline was mistaken (an edge inside the picture, or the body's outline) or turned a "
        f"quarter, or the stylus sightings are: {over} of {len(points)} were over the screen (the others "
        f"extrapolate to it), and they put the camera {camera_above_glass_mm:.0f} mm above the glass. Show "
        "a plain bright page on the device, check the device profile (size_mm) and the camera's height, "
        "and re-run"
    )


def _consistent_subset(
    desk: FloatArray, px: FloatArray, tolerance_px: float = 8.0
) -> NDArray[np.bool_] | None:
    """The largest set of sightings one affine map explains (every triple tried, as in RANSAC): a
    wider link taken for the pen is off by its width, and a spot that changed on the screen stays
    put while the arm moves. None unless at least four agree."""
    best: NDArray[np.bool_] | None = None
    for triple in combinations(range(len(desk)), 3):
        index = list(triple)
        a = np.hstack([desk[index], np.ones((3, 1))])
        if abs(float(np.linalg.det(a))) < 1e-6:  # collinear desk points fix no affine map
            continue
        solution = np.linalg.solve(a, px[index])
        residual = np.hypot(*(np.hstack([desk, np.ones((len(desk), 1))]) @ solution - px).T)
        agree = residual <= tolerance_px
        if best is None or agree.sum() > best.sum():
            best = agree
    return best if best is not None and best.sum() >= 4 else None


def _coarse_grid(session: _Session) -> list[DeskPoint]:
    """Points over the reachable annulus at travel height, ring by ring, each ring swept alternately."""
    params, z = session.params, session.travel_z()
    reach = reach_interval(session.envelope.geometry, z)
    if reach is None:
        raise CalibrationError(
            f"calibrate arm: the arm cannot reach {z:g} mm above the desk; lower travel_height_mm"
        )
    low = max(reach[0], session.envelope.radius_range_mm[0]) + 5.0
    high = min(reach[1], session.envelope.radius_range_mm[1]) - 5.0
    yaw_low, yaw_high = session.envelope.yaw_range_deg
    points: list[DeskPoint] = []
    rings = max(1, math.floor((high - low) / params.coarse_spacing_mm) + 1)
    for i in range(rings):
        radius = low + (high - low) * (i + 0.5) / rings
        span = math.radians(yaw_high - yaw_low - 4.0)
        count = max(1, math.floor(radius * span / params.coarse_spacing_mm) + 1)
        yaws = [math.radians(yaw_low + 2.0) + span * (j + 0.5) / count for j in range(count)]
        for a in yaws if i % 2 == 0 else reversed(yaws):
            point = DeskPoint(radius * math.cos(a), radius * math.sin(a), z)
            if session.allowed(point):
                points.append(point)
    return points


def _measure(session: _Session, coarse: _Affine, detection: ScreenDetection) -> list[CalibrationPoint]:
    """Visit fine-grid points, most promising first, until ``max_points`` pairs are measured.

    The pen is hidden under the links that hold it where it hangs on the far side of the camera's
    nadir (seen from the arm) and near the nadir; it shows where the nadir lies ahead of it or to
    its side. The nadir is guessed from the principal point first, then measured: lowering the tip
    moves its image toward the nadir's, in proportion to the distance."""
    params = session.params
    corners_desk = coarse.inverse(np.asarray(detection.corners_px, np.float64))
    width, height = session.camera.resolution
    margin = params.image_margin_px
    low_z, high_z = session.glass_z_mm + params.hover_low_mm, session.glass_z_mm + params.hover_high_mm
    candidates: list[tuple[tuple[float, float], tuple[float, float]]] = []
    for xy in _fine_grid(corners_desk, params):
        predicted = _pair(session.undistorter.distort_points(np.array([coarse.apply(xy)]))[0])
        if not (margin <= predicted[0] <= width - margin and margin <= predicted[1] <= height - margin):
            continue
        if session.allowed(DeskPoint(xy[0], xy[1], low_z)) and session.allowed(
            DeskPoint(xy[0], xy[1], high_z)
        ):
            candidates.append((xy, predicted))
    k = session.undistorter.calibration.k
    nadir = _pair(coarse.inverse(np.array([[k[0, 2], k[1, 2]]]))[0])
    radius_guess = 0.5 * params.stylus_diameter_mm * coarse.px_per_mm
    radii: list[float] = []
    shifts: list[tuple[tuple[float, float], tuple[float, float]]] = []  # desk XY, image shift low - high
    pairs: list[CalibrationPoint] = []
    sightings: list[tuple[tuple[float, float], tuple[float, float]]] = []  # desk XY, undistorted px up high
    tries = 0
    while candidates and len(pairs) < params.max_points and tries < 4 * params.max_points:
        best = max(range(len(candidates)), key=lambda i: _visibility(candidates[i][0], nadir))
        xy, predicted = candidates.pop(best)
        tries += 1
        if len(radii) >= 3:  # the pen's own size, once seen, rejects look-alikes
            typical = float(np.median(radii))
            radius_range = (0.8 * typical, 1.25 * typical)
        else:
            radius_range = (0.5 * radius_guess, 1.7 * radius_guess)
        if len(sightings) >= 4:  # a map fitted at this height nearby predicts better than the coarse one
            local = _Affine(
                _fit_affine(np.array([d for d, _ in sightings]), np.array([p for _, p in sightings]))[0]
            )
            near, search = _pair(session.undistorter.distort_points(np.array([local.apply(xy)]))[0]), 4.0
        else:  # the coarse map was fitted at travel height elsewhere in the view: allow for its error
            near, search = predicted, 12.0
        hints = TipHints(near_px=near, search_radius_px=search * radius_guess, radius_px=radius_range)
        seen_high = session.tip_at(DeskPoint(xy[0], xy[1], high_z), hints, via_z=high_z)
        if seen_high is None:
            continue
        sightings.append((xy, seen_high[1]))
        seen_low = session.tip_at(
            DeskPoint(xy[0], xy[1], low_z),
            TipHints(
                near_px=seen_high[0].tip_px, search_radius_px=4.0 * radius_guess, radius_px=radius_range
            ),
            via_z=high_z,
        )
        if seen_low is None:
            continue
        radii += [seen_high[0].radius_px, seen_low[0].radius_px]
        screen = camera_to_screen(detection, np.array([seen_low[1], seen_high[1]]))
        pairs.append(
            CalibrationPoint(
                xy, _pair(screen[0]), _pair(screen[1]), params.hover_low_mm, params.hover_high_mm
            )
        )
        image_shift = np.array(seen_low[1]) - np.array(seen_high[1])
        shifts.append((xy, _pair(np.linalg.solve(coarse.matrix[:, :2], image_shift))))
        nadir = _nadir_estimate(shifts) or nadir
        if len(pairs) >= params.min_points + 4 and len(pairs) % 2 == 0 and _certain_enough(pairs, session):
            break
    return pairs


def _certain_enough(points: list[CalibrationPoint], session: _Session) -> bool:
    """Whether the points so far already give a fit as certain as asked (then measuring stops)."""
    try:
        fit = fit_screen_map(points, session.params, session.glass_z_mm, session.screen_size_mm)
    except CalibrationError:
        return False
    return session.params.error_sigmas * fit.corner_sigma_mm <= session.params.target_predicted_error_mm


def _visibility(xy: tuple[float, float], nadir: tuple[float, float]) -> float:
    """How far the pen leans out from under its links there: the distance to the nadir, counted in
    full when the nadir lies straight ahead (away from the arm's base), not at all when behind."""
    dx, dy = nadir[0] - xy[0], nadir[1] - xy[1]
    distance = math.hypot(dx, dy)
    radial = math.hypot(xy[0], xy[1])
    if distance < 1e-9 or radial < 1e-9:
        return 0.0
    ahead = (dx * xy[0] + dy * xy[1]) / (distance * radial)
    return distance * 0.5 * (1.0 + ahead)


def _nadir_estimate(
    shifts: list[tuple[tuple[float, float], tuple[float, float]]],
) -> tuple[float, float] | None:
    """The camera's nadir C from shifts = g (C - T) (least squares over g and g C), once 4 are known."""
    if len(shifts) < 4:
        return None
    rows, values = [], []
    for (x, y), (sx, sy) in shifts:
        rows += [[-x, 1.0, 0.0], [-y, 0.0, 1.0]]
        values += [sx, sy]
    sol, *_ = np.linalg.lstsq(np.array(rows), np.array(values), rcond=None)
    gain = float(sol[0])
    if not gain > 1e-6:
        return None
    return (float(sol[1]) / gain, float(sol[2]) / gain)


def _fine_grid(corners_desk: FloatArray, params: ArmCalibrationParams) -> list[tuple[float, float]]:
    """Candidate points on a grid in the screen's own axes, over the screen and ``fine_margin_mm``
    around it (the glass plane extends beyond the screen; so does the screen homography)."""
    origin, right, down = (
        corners_desk[0],
        corners_desk[1] - corners_desk[0],
        corners_desk[3] - corners_desk[0],
    )
    width, height = float(np.linalg.norm(right)), float(np.linalg.norm(down))
    if width < 1.0 or height < 1.0:
        raise CalibrationError(
            f"calibrate arm: the screen maps to a {width:.1f} x {height:.1f} mm area of the desk, too small; "
            "the coarse pass went wrong, re-run with the device well in view"
        )
    u_hat, v_hat = right / width, down / height
    m, step = params.fine_margin_mm, params.fine_spacing_mm
    us = np.linspace(-m, width + m, max(2, round((width + 2 * m) / step) + 1))
    vs = np.linspace(-m, height + m, max(2, round((height + 2 * m) / step) + 1))
    return [_pair(origin + u * u_hat + v * v_hat) for v in vs for u in us]


# ------------------------------------------------------------------------------------ the fit


@dataclass(frozen=True)
class ScreenMapFit:
    """The solved model: the map, the camera and the glass plane, and how well they fit."""

    screen_map: ScreenToDesk
    rms_mm: float
    max_mm: float
    points: tuple[CalibrationPoint, ...]  # the points used, with their residuals
    rejected: int
    camera_position_mm: tuple[float, float, float]
    corner_sigma_mm: float


def _parallax_k(height_mm: float, camera_height_mm: float) -> float:
    return height_mm / (camera_height_mm - height_mm)


def _solve_camera_height(gain: float, low_mm: float, high_mm: float) -> float:
    """The camera height D above the glass with k(high) - k(low) == gain (monotonic in D: bisection)."""
    lo, hi = high_mm * 1.001, 1e6
    if not gain > _parallax_k(high_mm, hi) - _parallax_k(low_mm, hi):
        return hi
    for _ in range(200):
        mid = math.sqrt(lo * hi)
        if _parallax_k(high_mm, mid) - _parallax_k(low_mm, mid) > gain:
            lo = mid
        else:
            hi = mid
    return math.sqrt(lo * hi)


@dataclass(frozen=True)
class _Observations:
    """Both heights' sightings of every point, stacked: desk XY and tip height, screen point."""

    desk: FloatArray  # M x 2
    tip_z: FloatArray  # M
    screen: FloatArray  # M x 2
    point: NDArray[np.int64]  # M: which CalibrationPoint each row came from

    @staticmethod
    def of(points: list[CalibrationPoint], glass_z_mm: float) -> _Observations:
        desk = np.array([p.desk_xy for p in points] * 2, dtype=np.float64)
        tip_z = glass_z_mm + np.array([p.height_low_mm for p in points] + [p.height_high_mm for p in points])
        screen = np.array([p.screen_low for p in points] + [p.screen_high for p in points], dtype=np.float64)
        return _Observations(desk, tip_z, screen, np.tile(np.arange(len(points)), 2))

    def subset(self, keep: NDArray[np.bool_]) -> _Observations:
        rows = keep[self.point]
        return _Observations(self.desk[rows], self.tip_z[rows], self.screen[rows], self.point[rows])


def _misses(theta: FloatArray, obs: _Observations, glass_z_mm: float) -> FloatArray:
    """M x 2: where the map puts each sighting's screen point minus where the camera ray through the
    tip meets the glass plane (the plane passes ``glass_z_mm`` at the screen's centre)."""
    m = theta[:6].reshape(2, 3)
    cam, a, b = theta[6:9], theta[9], theta[10]
    on_plane = obs.screen @ m[:, :2].T + m[:, 2]
    centre = m @ np.array([0.5, 0.5, 1.0])
    num = glass_z_mm + a * (cam[0] - centre[0]) + b * (cam[1] - centre[1]) - cam[2]
    den = (obs.tip_z - cam[2]) - a * (obs.desk[:, 0] - cam[0]) - b * (obs.desk[:, 1] - cam[1])
    hit = cam[:2] + (num / den)[:, None] * (obs.desk - cam[:2])
    return np.asarray(on_plane - hit, dtype=np.float64)


def _screen_edges(theta: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The screen's top and left edges as 3D desk vectors (mm): the map's columns, risen with the
    glass plane's slope."""
    m, a, b = theta[:6], theta[9], theta[10]
    right = np.array([m[0], m[3], a * m[0] + b * m[3]])
    down = np.array([m[1], m[4], a * m[1] + b * m[4]])
    return right, down


def _size_misses(theta: FloatArray, screen_size_mm: tuple[float, float]) -> FloatArray:
    """How far the map's screen is from the device's published one (mm): its width, its height, and
    how far its left edge leans along its top edge (a screen is a rectangle)."""
    right, down = _screen_edges(theta)
    width = float(np.linalg.norm(right))
    height = float(np.linalg.norm(down))
    return np.array([width - screen_size_mm[0], height - screen_size_mm[1], float(right @ down) / width])


def _stacked_misses(
    theta: FloatArray,
    obs: _Observations,
    glass_z_mm: float,
    tilt_weight: float,
    screen_size_mm: tuple[float, float] | None,
    size_weight: float,
) -> FloatArray:
    """The misses, the glass slope as a prior residual (devices lie nearly flat, which decides the
    slope where the points alone hardly do; where they do, the points outweigh it) and, if known,
    the screen's published size as one more (it fixes the far side of the screen, where the pen
    hides under its holder and no point can be measured)."""
    parts = [_misses(theta, obs, glass_z_mm).reshape(-1), tilt_weight * theta[9:11]]
    if screen_size_mm is not None:
        parts.append(size_weight * _size_misses(theta, screen_size_mm))
    return np.concatenate(parts)


def _jacobian(f: Callable[[FloatArray], FloatArray], theta: FloatArray) -> FloatArray:
    base = f(theta)
    jac = np.empty((len(base), len(theta)))
    for i in range(len(theta)):
        step = 1e-6 * max(1.0, abs(float(theta[i])))
        shifted = theta.copy()
        shifted[i] += step
        jac[:, i] = (f(shifted) - base) / step
    return jac


def _least_squares(f: Callable[[FloatArray], FloatArray], theta: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Levenberg-Marquardt (Marquardt's diagonal scaling): the parameters and the final Jacobian."""
    residual = f(theta)
    cost = float(residual @ residual)
    damping = 1e-3
    for _ in range(100):
        jac = _jacobian(f, theta)
        normal, gradient = jac.T @ jac, jac.T @ residual
        improved = False
        while damping < 1e12:
            step = np.linalg.lstsq(
                normal + damping * np.diag(np.diag(normal) + 1e-12), -gradient, rcond=None
            )[0]
            trial = theta + step
            trial_residual = f(trial)
            trial_cost = float(trial_residual @ trial_residual)
            if np.isfinite(trial_cost) and trial_cost < cost:
                converged = cost - trial_cost < 1e-12 * max(cost, 1e-12)
                theta, residual, cost = trial, trial_residual, trial_cost
                damping = max(damping / 10.0, 1e-12)
                improved = True
                break
            damping *= 10.0
        if not improved or converged:
            break
    return theta, _jacobian(f, theta)


def _linear_start(points: list[CalibrationPoint], glass_z_mm: float) -> FloatArray:
    """A first solution with a level glass: extrapolate both heights to the glass linearly in the
    parallax factor, fit the affine map, and read the camera's nadir and height off the displacements
    (they are ``(k_high - k_low) (T - C)``); repeated as the camera height settles."""
    desk = np.array([p.desk_xy for p in points], dtype=np.float64)
    s_low = np.array([p.screen_low for p in points], dtype=np.float64)
    s_high = np.array([p.screen_high for p in points], dtype=np.float64)
    h_low = float(np.mean([p.height_low_mm for p in points]))
    h_high = float(np.mean([p.height_high_mm for p in points]))
    camera_height, nadir = 1e6, np.zeros(2)
    matrix = np.zeros((2, 3))
    for _ in range(4):
        k_low, k_high = _parallax_k(h_low, camera_height), _parallax_k(h_high, camera_height)
        at_glass = s_low - k_low / (k_high - k_low) * (s_high - s_low)
        matrix, _ = _fit_affine(at_glass, desk)
        shift = (s_high - s_low) @ matrix[:, :2].T
        rows = np.zeros((2 * len(points), 3))
        rows[0::2, 0], rows[0::2, 1] = desk[:, 0], 1.0
        rows[1::2, 0], rows[1::2, 2] = desk[:, 1], 1.0
        sol, *_ = np.linalg.lstsq(rows, shift.reshape(-1), rcond=None)
        gain = float(sol[0])
        if not gain > 0:
            raise CalibrationError(
                "calibrate arm: the tip did not move toward the camera's nadir as it rose; the camera must "
                "look down at the device from above, and the arm's heights must be right (check glass_z_mm)"
            )
        camera_height = _solve_camera_height(gain, h_low, h_high)
        nadir = np.asarray(-sol[1:] / gain, dtype=np.float64)
    return np.concatenate([matrix.reshape(-1), [nadir[0], nadir[1], glass_z_mm + camera_height, 0.0, 0.0]])


def _corner_sigma_mm(theta: FloatArray, jac: FloatArray, rms_mm: float, observations: int) -> float:
    """The map's standard error at the worst screen corner, from the least-squares covariance."""
    dof = max(1, 2 * observations - len(theta))
    variance_per_axis = rms_mm**2 / 2.0 * (2 * observations) / dof
    covariance = variance_per_axis * np.linalg.pinv(jac.T @ jac)
    worst = 0.0
    for u, v in ((0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)):
        gx, gy = np.zeros(len(theta)), np.zeros(len(theta))
        gx[0:3], gy[3:6] = (u, v, 1.0), (u, v, 1.0)
        worst = max(worst, float(gx @ covariance @ gx + gy @ covariance @ gy))
    return math.sqrt(worst)


@dataclass(frozen=True)
class _RobustFit:
    theta: FloatArray
    jac: FloatArray
    keep: NDArray[np.bool_]  # per CalibrationPoint: used (not an outlier)
    per_point: FloatArray  # per CalibrationPoint: RMS miss over its two heights (mm)


def _robust_fit(
    points: list[CalibrationPoint],
    theta: FloatArray,
    glass_z_mm: float,
    residuals: Callable[..., FloatArray],  # (theta, obs=...) -> the stacked residuals
) -> _RobustFit:
    """Least squares, then drop the points that miss by far more than the typical one, and again
    until the set of points used settles."""
    everything = _Observations.of(points, glass_z_mm)
    keep = np.ones(len(points), dtype=bool)
    per_point = np.zeros(len(points))
    jac = np.zeros((1, len(theta)))
    for _ in range(4):
        used = everything.subset(keep)
        theta, jac = _least_squares(partial(residuals, obs=used), theta)
        miss = np.hypot(*_misses(theta, everything, glass_z_mm).T)
        per_point = np.sqrt(np.bincount(everything.point, weights=miss**2, minlength=len(points)) / 2.0)
        spread = 1.4826 * float(np.median(per_point[keep])) + 1e-6
        new_keep = per_point <= max(4.0 * spread, 0.05)
        if (new_keep == keep).all():
            break
        keep = new_keep
    return _RobustFit(theta, jac, keep, per_point)


def fit_screen_map(
    points: list[CalibrationPoint],
    params: ArmCalibrationParams,
    glass_z_mm: float,
    screen_size_mm: tuple[float, float] | None = None,
) -> ScreenMapFit:
    """Solve the map, the camera position and the glass plane's slope from the sightings, drop
    outliers, refuse a poor or uncertain fit. Pure: the numerical half of :func:`calibrate_arm`,
    usable on saved measurements.

    The glass may not lie quite level (a cable, a case): where the pen hovers far from the screen's
    centre, a tilt of a degree or two shifts the ray's meeting point with the glass by a millimetre.
    The slope is identifiable because that shift grows with the product of the distances from the
    screen's centre and from the nadir, which no affine map can imitate.

    The pen shows only where it leans out from under its holder: on the arm's side of the camera's
    nadir, which is over the screen. The far part of the screen is then reached by extrapolation,
    and its error grows with the distance (up to 0.6 mm at the far corners, measured). The screen's
    published size (``screen_size_mm``), where known, fixes that part: the screen is a rectangle of
    that size on the glass plane. A screen quad that disagrees with it by more than
    ``params.screen_size_tolerance_mm`` was not the screen's outline, and the fit is refused."""
    _check_size(screen_size_mm)
    if len(points) < params.min_points:
        raise CalibrationError(
            f"calibrate arm: the stylus tip was measured at {len(points)} points, {params.min_points} are "
            "needed; make sure the camera sees the desk around the device and the stylus stands out "
            "from it (lighting), or lower ArmCalibrationParams.fine_spacing_mm for more points"
        )
    # One sighting's typical miss (mm) against a slope of one prior standard deviation.
    tilt_weight = _SIGHTING_NOISE_MM / math.tan(math.radians(params.tilt_prior_deg))
    size_weight = _SIGHTING_NOISE_MM / params.screen_size_sigma_mm
    base = partial(
        _stacked_misses, glass_z_mm=glass_z_mm, tilt_weight=tilt_weight, screen_size_mm=None, size_weight=0.0
    )
    fit = _robust_fit(points, _linear_start(points, glass_z_mm), glass_z_mm, base)
    _check_rejected(fit, params)
    _check_residual(fit, params)  # sightings that disagree say nothing about the screen's size
    if screen_size_mm is not None:
        # Judged on the sightings alone first: a wrong quad shows as a wrong size.
        right, down = _screen_edges(fit.theta)
        found = (float(np.linalg.norm(right)), float(np.linalg.norm(down)))
        if max(abs(found[0] - screen_size_mm[0]), abs(found[1] - screen_size_mm[1])) > (
            params.screen_size_tolerance_mm
        ):
            raise _wrong_size(found, screen_size_mm, points, float(fit.theta[8]) - glass_z_mm)
        sized = partial(base, screen_size_mm=screen_size_mm, size_weight=size_weight)
        fit = _robust_fit(points, fit.theta, glass_z_mm, sized)
        _check_rejected(fit, params)
    rms, worst = _check_residual(fit, params)
    theta, jac, keep, per_point = fit.theta, fit.jac, fit.keep, fit.per_point
    slope = (float(theta[9]), float(theta[10]))
    tilt_deg = math.degrees(math.atan(math.hypot(*slope)))
    if tilt_deg > params.max_tilt_deg:
        raise CalibrationError(
            f"calibrate arm: the glass appears tilted by {tilt_deg:.1f}° (limit {params.max_tilt_deg:g}°); "
            "lay "
            "the device flat on the desk (or check glass_z_mm) and re-run"
        )
    if not theta[8] > glass_z_mm + 2 * params.hover_high_mm:
        raise CalibrationError(
            f"calibrate arm: the fit puts the camera {theta[8] - glass_z_mm:.0f} mm above the glass, "
            "which cannot "
            "be; the sightings are inconsistent: check the camera calibration and re-run"
        )
    sigma = _corner_sigma_mm(theta, jac, rms, 2 * int(keep.sum()))
    predicted = params.error_sigmas * sigma
    if predicted > params.max_predicted_error_mm:
        raise CalibrationError(
            f"calibrate arm: the {int(keep.sum())} points where the stylus was seen (RMS residual "
            f"{rms:.3f} mm) leave the map uncertain by {sigma:.3f} mm at the screen's corners: taps "
            f"may miss their targets by up to {predicted:.2f} mm (limit {params.max_predicted_error_mm:g} "
            "mm). Measure more points: raise ArmCalibrationParams.max_points, then lower fine_spacing_mm; "
            "make sure the desk around the device is in view and reachable"
            + ("" if screen_size_mm is not None else ", and give the screen's size (screen_size_mm)")
        )
    m = theta[:6]
    right, down = _screen_edges(theta)
    screen_map = ScreenToDesk(
        ((float(m[0]), float(m[1]), float(m[2])), (float(m[3]), float(m[4]), float(m[5])), (0.0, 0.0, 1.0)),
        glass_z_mm,
        (float(right[2]), float(down[2])),  # the plane's rise over the screen's full width and height
    )
    used_points = tuple(replace(p, residual_mm=float(per_point[i])) for i, p in enumerate(points) if keep[i])
    camera = (float(theta[6]), float(theta[7]), float(theta[8]))
    return ScreenMapFit(screen_map, rms, worst, used_points, int((~keep).sum()), camera, sigma)


def _check_residual(fit: _RobustFit, params: ArmCalibrationParams) -> tuple[float, float]:
    """The RMS and worst residual (mm) over the points used, or a refusal when the RMS is too large."""
    used = fit.per_point[fit.keep]
    rms, worst = float(np.sqrt(np.mean(used**2))), float(used.max())
    if rms > params.max_rms_mm:
        raise CalibrationError(
            f"calibrate arm: the screen-to-desk fit has an RMS residual of {rms:.3f} mm "
            f"(worst {worst:.3f} mm) "
            f"over {len(used)} points, above the {params.max_rms_mm:g} mm limit; check that the camera "
            "and the device did not move, that the camera calibration is for this camera, and re-run"
        )
    return rms, worst


def _check_rejected(fit: _RobustFit, params: ArmCalibrationParams) -> None:
    count = len(fit.keep)
    rejected = int((~fit.keep).sum())
    if rejected > params.max_rejected_fraction * count or fit.keep.sum() < params.min_points:
        raise CalibrationError(
            f"calibrate arm: {rejected} of {count} measured points disagree with the rest (median "
            f"residual {float(np.median(fit.per_point)):.2f} mm); the arm or the camera moved "
            "during calibration, "
            "or the device is not lying still: fix the rig and re-run"
        )

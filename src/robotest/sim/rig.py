"""The simulated rig: devices, desk, cameras and arm assembled behind the hardware interfaces.

:func:`build_sim_rig` gives a :class:`SimRig` holding exactly what a recorder gets on real hardware —
one :class:`~robotest.camera.base.Camera` per device role, an :class:`~robotest.arm.base.Arm`, the
clock — plus, kept apart, a :class:`SimTruth` for evaluation and ``/sim`` logging, and
:meth:`SimRig.monkey_injector`, the one intrusive door (for the Monkey baseline only).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from robotest.arm.base import Arm
from robotest.arm.drivers.sim import GantryArm, SimArm
from robotest.arm.kinematics import ArmGeometry, JointAngles, link_points
from robotest.camera.base import Camera, Frame
from robotest.clock import SimClock, seconds_to_ns
from robotest.errors import ConfigError
from robotest.geometry import DeskPoint
from robotest.sim.apps import AppState, Coverage
from robotest.sim.apps.spec import Gesture
from robotest.sim.backends import RigDevice, make_device, resolve_backend
from robotest.sim.camera_model import SUPPORTED_RESOLUTIONS, Chessboard, ImageU8, PhotoEffects
from robotest.sim.device import SimDevice
from robotest.sim.panel import PanelTruth
from robotest.sim.profiles import load_profile
from robotest.sim.scene import PlacementOptions, SceneLayout, layout_scene
from robotest.sim.sim_camera import SimCamera
from robotest.sim.world import SimWorld, StationTruth

Theme = Literal["light", "dark"]
GANTRY_RAIL_Z_MM = 260.0


@dataclass(frozen=True, slots=True)
class SimRigConfig:
    """Everything that defines a simulated rig; the same config and seed give the same session."""

    app: str  # bundled app name, path to an app spec, or a web app as url:http://host:port/page
    dut: str = "phone-notch"  # device profile (bundled name or path) of the device under test
    ref: str | None = None  # profile of the reference device, for replay/mirroring on a second device
    theme: Theme = "light"
    seed: int = 0
    resolution: tuple[int, int] = (1280, 720)
    noise: float = 1.0  # photo degradation severity: 0 clean, 1 a typical webcam, 2 a bad day
    exposure_ms: float = 33.3
    placement: PlacementOptions = field(default_factory=PlacementOptions)
    arm: ArmGeometry = field(default_factory=ArmGeometry)
    arm_kind: Literal["4dof", "gantry"] = "4dof"  # the gantry is the VTest/RoScript baseline's XY-plane arm
    device_backend: str | None = None  # robotest.sim.backends name or module:Factory; None: from ``app``

    def __post_init__(self) -> None:
        if not self.app:
            raise ConfigError("SimRigConfig.app must name a bundled app or an app spec file")
        if self.theme not in ("light", "dark"):
            raise ConfigError(f"SimRigConfig.theme must be 'light' or 'dark', got {self.theme!r}")
        if tuple(self.resolution) not in SUPPORTED_RESOLUTIONS:
            raise ConfigError(
                f"SimRigConfig.resolution {self.resolution} is not supported; "
                f"use one of {SUPPORTED_RESOLUTIONS}"
            )
        if not 0.0 <= self.noise <= 2.0:
            raise ConfigError(f"SimRigConfig.noise must be in [0, 2], got {self.noise}")
        if not 1.0 <= self.exposure_ms <= 500.0:
            raise ConfigError(f"SimRigConfig.exposure_ms must be in [1, 500] ms, got {self.exposure_ms}")
        if self.seed < 0:
            raise ConfigError(f"SimRigConfig.seed must be >= 0, got {self.seed}")
        if self.arm_kind not in ("4dof", "gantry"):
            raise ConfigError(f"SimRigConfig.arm_kind must be '4dof' or 'gantry', got {self.arm_kind!r}")
        if self.device_backend is not None and not self.device_backend:
            raise ConfigError("SimRigConfig.device_backend must name a backend or module:Factory, got ''")

    @property
    def profiles(self) -> dict[str, str]:
        """Device profile per role."""
        return {"dut": self.dut} | ({"ref": self.ref} if self.ref is not None else {})


class MonkeyInjector:
    """INTRUSIVE: gestures delivered straight to a device's OS, like ``adb shell input``. Only the
    Monkey baseline may use this; robotest's own strategies act through the arm."""

    def __init__(self, device: RigDevice, clock: SimClock) -> None:
        self._device = device
        self._clock = clock

    @property
    def resolution_px(self) -> tuple[int, int]:
        return self._device.geometry.resolution_px

    def gesture(self, kind: Gesture, x_px: float, y_px: float) -> None:
        self._device.inject_touch_event(kind, x_px, y_px, at_ns=self._clock.now_ns())

    def swipe(self, x0: float, y0: float, x1: float, y1: float, duration_ns: int = 300_000_000) -> None:
        self._device.inject_swipe((x0, y0), (x1, y1), duration_ns=duration_ns, at_ns=self._clock.now_ns())
        self._clock.advance_ns(duration_ns)


class SimTruth:
    """Simulator truth, for evaluation and ``/sim`` logging only (non-intrusive rule): nothing that
    perceives, explores or detects bugs may be handed this object."""

    def __init__(self, world: SimWorld, devices: dict[str, RigDevice]) -> None:
        self._world = world
        self._devices = devices

    @property
    def layout(self) -> SceneLayout:
        return self._world.layout

    def station(self, role: str) -> StationTruth:
        """Screen corners in the photo, the homography, desk mm ↔ panel px, the panel's widgets."""
        return self._world.truth(role)

    def panel(self, role: str) -> PanelTruth:
        return self._device(role).truth()

    def panel_image(self, role: str) -> ImageU8:
        """What ``role``'s panel emits right now (its own render, before any camera)."""
        return self._device(role).render().copy()

    def arm_mask(self, role: str) -> NDArray[np.bool_]:
        """Pixels of ``role``'s undistorted photo (the photo's height x width) that the arm covers as
        posed now, drawn by the simulator's own arm painter: where a widget is hidden from the camera."""
        return self._world.arm_mask(role)

    def coverage(self, role: str) -> Coverage:
        return self._device(role).coverage()

    def crash_log(self, role: str) -> list[str]:
        return self._device(role).crash_log()

    def _device(self, role: str) -> RigDevice:
        if role not in self._devices:
            raise ConfigError(f"no device with role {role!r}; the rig has {sorted(self._devices)}")
        return self._devices[role]


@dataclass
class SimRig:
    """What the recorder is handed (cameras, arm, clock) and, apart, the truth for evaluation."""

    cameras: dict[str, Camera]
    arm: Arm
    clock: SimClock
    truth: SimTruth
    config: SimRigConfig
    _world: SimWorld = field(repr=False)
    _devices: dict[str, RigDevice] = field(repr=False)

    def monkey_injector(self, role: str = "dut") -> MonkeyInjector:
        """The one intrusive door: direct gestures into ``role``'s device (Monkey baseline only)."""
        if role not in self._devices:
            raise ConfigError(f"no device with role {role!r}; the rig has {sorted(self._devices)}")
        return MonkeyInjector(self._devices[role], self.clock)

    def app_state(self, role: str) -> AppState | None:
        """EVALUATION/TOOLING ONLY: the app state on ``role``'s device (None when it is not running)."""
        return self._sim_device(role).app_state

    def show_state(self, role: str, state: AppState) -> None:
        """EVALUATION/TOOLING ONLY: put ``role``'s app in ``state`` at once (e.g. to stage benchmark
        photos: a dialog over a screen, a value changed). Exploration must never call this."""
        self._sim_device(role).show_state(state)

    def settled(self, role: str) -> bool:
        """EVALUATION/TOOLING ONLY: ``role``'s app has finished reacting by the clock's time (no
        reaction pending, no animation running), so a photo now shows the one screen its truth
        describes, not a cross-fade of two."""
        device = self._sim_device(role)
        device.advance_to(self.clock.now_ns())
        return device.settled

    def _sim_device(self, role: str) -> SimDevice:
        device = self._devices.get(role)
        if not isinstance(device, SimDevice):
            kind = "no device" if device is None else type(device).__name__
            raise ConfigError(f"app states are kept by simulated devices only; {role!r} has {kind}")
        return device

    def calibration_photos(self, role: str, count: int = 12, board: Chessboard | None = None) -> list[Frame]:
        """Photos of a chessboard held over ``role``'s device at varied poses, for camera calibration."""
        shots = self._world.chessboard_photos(role, board or Chessboard(), count)
        stamp = self.clock.now_ns()
        return [Frame(shot.image, stamp) for shot in shots]

    def close(self) -> None:
        for camera in self.cameras.values():
            camera.close()
        self.arm.close()
        for device in self._devices.values():
            close = getattr(device, "close", None)  # e.g. a web device's browser context
            if callable(close):
                close()

    def __enter__(self) -> SimRig:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def build_sim_rig(config: SimRigConfig) -> SimRig:
    """Assemble the simulated rig for ``config`` (deterministic for its seed)."""
    clock = SimClock()
    factory = resolve_backend(config.app, config.device_backend)
    devices = {
        role: make_device(
            factory,
            load_profile(profile),
            config.app,
            config.theme,
            _role_seed(config.seed, role),
            clock.now_ns(),
        )
        for role, profile in config.profiles.items()
    }
    layout = layout_scene(
        {r: d.geometry for r, d in devices.items()}, config.resolution, config.seed, config.placement
    )
    effects = {
        role: PhotoEffects.sample(np.random.default_rng([config.seed, 0xEFFEC7, i]), config.noise)
        for i, role in enumerate(devices)
    }
    world = SimWorld(clock, layout, dict(devices), effects, seed=config.seed)
    arm: Arm
    if config.arm_kind == "gantry":
        arm = GantryArm(clock, tip_listener=world.on_tip, home=_home_beside(layout))

        def arm_pose() -> list[DeskPoint]:
            # A gantry's carriage rides on rails above the desk; the stylus hangs straight down from it.
            tip = arm.position()
            return [
                DeskPoint(tip.x, tip.y, z)
                for z in (GANTRY_RAIL_Z_MM, GANTRY_RAIL_Z_MM - 10.0, tip.z + 120.0, tip.z + 74.0)
            ] + [tip]
    else:
        arm = SimArm(clock, config.arm, tip_listener=world.on_tip, home=_home_beside(layout))
        geometry = config.arm

        def arm_pose() -> list[DeskPoint]:
            return link_points(geometry, JointAngles.from_tuple(arm.joint_sample().positions))

    world.set_arm_pose_source(arm_pose)
    exposure_ns = seconds_to_ns(config.exposure_ms / 1000.0)
    cameras: dict[str, Camera] = {role: SimCamera(world, role, exposure_ns) for role in devices}
    return SimRig(cameras, arm, clock, SimTruth(world, devices), config, world, devices)


def _role_seed(seed: int, role: str) -> int:
    return seed * 16 + ("dut", "ref").index(role) + 1


def _home_beside(layout: SceneLayout) -> DeskPoint:
    """Park the stylus 60 mm above the tallest glass, between the devices (beside a lone one), so
    the parked arm does not hide a screen."""
    top = max(p.centre.z for p in layout.placements.values())
    bearings = [math.atan2(p.centre.y, p.centre.x) for p in layout.placements.values()]
    radii = [math.hypot(p.centre.x, p.centre.y) for p in layout.placements.values()]
    if len(bearings) > 1:
        bearing, radius = sum(bearings) / len(bearings), sum(radii) / len(radii)
    else:
        side = math.radians(40.0)
        bearing = bearings[0] - side if bearings[0] > 0 else bearings[0] + side
        radius = 170.0
    return DeskPoint(radius * math.cos(bearing), radius * math.sin(bearing), top + 60.0)

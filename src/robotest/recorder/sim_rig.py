"""``--rig sim``: the simulated rig behind the recorder's :class:`~robotest.recorder.rig.Rig`.

The recorder gets cameras, an arm and a clock, as on hardware. The camera is calibrated the way a
user would calibrate a real one, from chessboard photos (Zhang's method). The simulator's truth is
wrapped into a :class:`~robotest.recorder.rig.TruthSource` that only the ``/sim`` topics read.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Literal

import yaml

from robotest.arm.safety import SafetyEnvelope
from robotest.arm.screen_map import ScreenToDesk
from robotest.errors import CalibrationError
from robotest.perception.calibration import CameraCalibration, calibrate_camera
from robotest.perception.ocr import RapidOcrBackend, ocr_up_scorer
from robotest.perception.screen import UpScorer
from robotest.recorder.armcal import ArmCalibration, ArmCalibrationParams, calibrate_arm
from robotest.recorder.rig import MonkeyDoor, Rig, Station, four_dof_links, gantry_links
from robotest.schema import messages as msg
from robotest.schema import topics
from robotest.schema.session import Attachment
from robotest.sim.apps.spec import Gesture
from robotest.sim.camera_model import Chessboard
from robotest.sim.profiles import load_profile
from robotest.sim.rig import GANTRY_RAIL_Z_MM, MonkeyInjector, SimRig, SimRigConfig, SimTruth, build_sim_rig

ArmKind = Literal["4dof", "gantry", "none"]


@dataclass(frozen=True)
class SimRigRequest:
    app: str
    device: str
    reference: str | None
    theme: Literal["light", "dark"]
    seed: int
    arm_kind: ArmKind = "4dof"
    device_backend: str | None = None  # a registered backend (app, web) or module.path:Factory


class _TruthRecords:
    """Simulator truth as /sim records: what the panel shows and the coverage so far."""

    def __init__(self, truth: SimTruth) -> None:
        self._truth = truth
        self._covered: dict[str, frozenset[str]] = {}

    def records(self, role: str, stamp_ns: int) -> list[tuple[str, msg.Record]]:
        panel = self._truth.panel(role)
        coverage = self._truth.coverage(role)
        previous = self._covered.get(role, frozenset())
        self._covered[role] = coverage.covered_ids
        widgets = tuple(
            msg.TruthWidget(
                w.widget_id,
                _schema_kind(w.kind),
                w.text,
                (float(w.box_px[0]), float(w.box_px[1]), float(w.box_px[2]), float(w.box_px[3])),
                w.visible,
                w.operable,
            )
            for w in panel.widgets
        )
        record = msg.SimTruth(
            stamp_ns,
            panel.screen_id,
            panel.crashed,
            panel.frozen,
            widgets,
            coverage.lines_covered,
            coverage.lines_total,
            coverage.branches_covered,
            coverage.branches_total,
            tuple(sorted(coverage.covered_ids - previous)),
        )
        return [(topics.sim_truth(role), record)]


def _schema_kind(kind: str) -> str:
    # The app spec has a few more widget kinds than perception distinguishes.
    return {"icon": "image", "checkbox": "switch", "tab": "button", "dialog": "text", "tabbar": "button"}.get(
        kind, kind if kind in msg.WIDGET_KINDS else "text"
    )


class _MonkeyDoor:
    """INTRUSIVE door for the Monkey baseline: normalised screen coordinates -> panel pixels."""

    def __init__(self, injector: MonkeyInjector) -> None:
        self._injector = injector

    def _px(self, x: float, y: float) -> tuple[float, float]:
        w, h = self._injector.resolution_px
        return x * w, y * h

    def tap(self, x: float, y: float, kind: str) -> None:
        gestures: dict[str, Gesture] = {"click": "tap", "long_click": "long", "double_click": "double"}
        self._injector.gesture(gestures.get(kind, "tap"), *self._px(x, y))

    def swipe(self, x0: float, y0: float, x1: float, y1: float) -> None:
        self._injector.swipe(*self._px(x0, y0), *self._px(x1, y1))

    def key(self, name: Literal["back", "home"]) -> None:
        w, h = self._injector.resolution_px
        self._injector.gesture("tap", w * (0.25 if name == "back" else 0.5), h * 0.97)


def calibrate_sim_camera(sim: SimRig, role: str) -> CameraCalibration:
    """Zhang's method on chessboard photos of the simulated camera, as a user would do it."""
    board = Chessboard()
    photos = sim.calibration_photos(role, count=12, board=board)
    return calibrate_camera([p.image for p in photos], board.inner_corners, board.square_mm)


def placement_screen_map(sim: SimRig, role: str) -> ScreenToDesk:
    """The screen's desk position from the simulated placement. Only for the gantry baseline, which
    ``calibrate arm`` does not drive (its stylus hangs under its carriage, hidden from the camera)."""
    frame = sim.truth.station(role).panel_frame
    corners = frame.screen_corners_desk()  # TL, TR, BR, BL
    z = corners[:, 2]
    plain = ScreenToDesk.from_corners(tuple((float(c[0]), float(c[1])) for c in corners), float(z.mean()))
    slope = (float((z[1] + z[2] - z[0] - z[3]) / 2), float((z[2] + z[3] - z[0] - z[1]) / 2))
    return ScreenToDesk(plain.homography, plain.glass_z_mm, slope)


def calibrate_sim_arm(
    sim: SimRig,
    role: str,
    camera_calibration: CameraCalibration,
    envelope: SafetyEnvelope,
    up_scorer: UpScorer | None = None,
) -> ArmCalibration:
    """``calibrate arm`` on the simulated rig, as a user would run it: the camera and the arm only.
    The glass height and the screen's size are the device profile's body thickness and active area
    (public specs of the chosen device). The screen's up is decided by OCR, as the recorder's
    perception decides it (``up_scorer``; by default one on a fresh OCR engine)."""
    up_scorer = up_scorer or ocr_up_scorer(RapidOcrBackend())
    profile = load_profile(sim.config.profiles[role])
    glass_z_mm = profile.body_thickness_mm
    size_mm = (float(profile.size_mm[0]), float(profile.size_mm[1]))
    default = ArmCalibrationParams()
    # What a refusal's message advises a user, in turn: more points, then a finer grid (slower, but the
    # session can start). Each attempt also photographs the scene anew, which is what a screen quad
    # refused for its size needs (the detector may settle on the true outline this time). The last
    # refusal stands.
    attempts = (
        default,
        replace(default, max_points=2 * default.max_points),
        replace(default, max_points=3 * default.max_points, fine_spacing_mm=default.fine_spacing_mm / 2),
        # the stylus may show in a small part of the view only (the arm's side of the camera)
        replace(default, max_points=4 * default.max_points, fine_spacing_mm=default.fine_spacing_mm / 4),
    )

    def attempt(params: ArmCalibrationParams) -> ArmCalibration:
        return calibrate_arm(
            sim.arm, sim.cameras[role], camera_calibration, glass_z_mm, envelope, params, size_mm, up_scorer
        )

    for params in attempts[:-1]:
        try:
            return attempt(params)
        except CalibrationError:
            continue
    return attempt(attempts[-1])


def open_sim_rig(request: SimRigRequest) -> Rig:
    sim = build_sim_rig(
        SimRigConfig(
            app=request.app,
            dut=request.device,
            ref=request.reference,
            theme=request.theme,
            seed=request.seed,
            arm_kind="gantry" if request.arm_kind == "gantry" else "4dof",
            device_backend=request.device_backend,
        )
    )
    stations: dict[str, Station] = {}
    attachments: list[Attachment] = []
    calibrated: list[Station] = []  # devices already placed: the next calibration keeps clear of them
    up_scorer = ocr_up_scorer(RapidOcrBackend())  # one OCR engine for every station's calibration
    for role, camera in sim.cameras.items():
        profile = sim.config.profiles[role]
        calibration = calibrate_sim_camera(sim, role)
        if request.arm_kind == "gantry":
            screen_map, source = placement_screen_map(sim, role), "sim-placement"
        else:
            limits = SafetyEnvelope(devices=tuple(st.surface for st in calibrated))
            arm_calibration = calibrate_sim_arm(sim, role, calibration, limits, up_scorer)
            screen_map, source = arm_calibration.screen_map, "calibrate-arm"
            attachments.append(
                Attachment(
                    f"calibration/{role}_arm.yaml",
                    yaml.safe_dump(arm_calibration.to_dict(), sort_keys=False).encode(),
                    "application/yaml",
                )
            )
        stations[role] = Station(
            role,
            profile,
            camera,
            calibration,
            screen_map,
            source,
            body_margin_mm=load_profile(profile).bezel_mm,
        )
        calibrated.append(stations[role])
        attachments.append(
            Attachment(
                f"calibration/{role}_camera.yaml",
                yaml.safe_dump(calibration.to_dict()).encode(),
                "application/yaml",
            )
        )
    # The calibration's moves happened before the session: they are not part of its log.
    sim.arm.telemetry.drain_exchanges()
    sim.arm.telemetry.drain_joint_samples()
    # The gantry enforces its own axis limits; the envelope describes the 4-DOF arm's workspace.
    envelope = (
        None
        if request.arm_kind == "gantry"
        else SafetyEnvelope(devices=tuple(st.surface for st in stations.values()))
    )
    doors: dict[str, MonkeyDoor] = {role: _MonkeyDoor(sim.monkey_injector(role)) for role in stations}
    links = gantry_links(GANTRY_RAIL_Z_MM) if request.arm_kind == "gantry" else four_dof_links(sim.config.arm)
    rig = Rig(
        "sim",
        sim.clock,
        sim.arm,
        stations,
        envelope,
        "sim",
        links,
        _TruthRecords(sim.truth),
        doors,
        attachments,
    )
    rig._closers.append(sim.close)
    return rig

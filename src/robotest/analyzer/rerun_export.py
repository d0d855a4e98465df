"""``robotest view``: a session in the Rerun viewer, or saved headless as an ``.rrd``.

Everything is logged on one timeline, ``log_time``, from the log's own timestamps. Per device:
every camera photo (as the JPEG it was logged as), the screen quad and the widget boxes projected
back into the photo (through the logged homography and the camera's distortion), the rectified
screen (the photo undistorted and warped as perception saw it) with widget boxes and the operation
point; the arm in 3D from its joint states (forward kinematics); operations, events and bugs as text
logs; travel and similarity as scalars. The layout is a pure function of the devices present.
"""

from __future__ import annotations

import bisect
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb
from numpy.typing import NDArray

from robotest.analyzer import frames as imaging
from robotest.analyzer.bugs import find_compat_bugs, find_crash_bugs
from robotest.analyzer.session import SessionLog, load_session, operation_role
from robotest.arm.kinematics import JOINT_NAMES, ArmGeometry, JointAngles, link_points
from robotest.errors import AnalyzerError
from robotest.geometry import ScreenBox
from robotest.perception.calibration import Undistorter
from robotest.schema import messages as msg
from robotest.schema import topics
from robotest.schema.reader import SessionReader

TIMELINE = "log_time"
APPLICATION_ID = "robotest"
WIDGET_KINDS = ("button", "text", "input", "switch", "slider", "list", "image", "key")
_EVENT_LEVELS = {
    "crash": "ERROR",
    "anr": "ERROR",
    "session_aborted": "ERROR",
    "compat_candidate": "WARN",
    "frozen": "WARN",
    "screen_lost": "WARN",
    "perception_error": "WARN",
    "operation_refused": "WARN",
}


@dataclass(frozen=True)
class ExportStats:
    """What went into the recording."""

    photos: int
    rectified: int
    widget_sets: int
    joint_states: int
    operations: int
    events: int
    bugs: int


def triage_blueprint(roles: Sequence[str]) -> rrb.Blueprint:
    """Photos and rectified screens per device on the left, the arm, the curves and the timeline of
    operations, events and bugs on the right."""
    devices = [
        rrb.Vertical(
            rrb.Spatial2DView(origin=f"/{role}/camera", name=f"{role} camera"),
            rrb.Spatial2DView(origin=f"/{role}/screen", name=f"{role} rectified screen"),
        )
        for role in roles
    ]
    side = rrb.Vertical(
        rrb.Spatial3DView(origin="/arm", name="arm"),
        rrb.TimeSeriesView(origin="/scalars", name="travel and similarity"),
        rrb.TextLogView(origin="/log", name="operations, events, bugs"),
    )
    return rrb.Blueprint(rrb.Horizontal(*devices, side), collapse_panels=False)


def _at(stream: rr.RecordingStream, stamp_ns: int) -> None:
    stream.set_time(TIMELINE, timestamp=np.datetime64(stamp_ns, "ns"))


def _widget_label(w: msg.Widget) -> str:
    return w.text or w.kind


def _class_id(kind: str) -> int:
    return WIDGET_KINDS.index(kind) if kind in WIDGET_KINDS else len(WIDGET_KINDS)


class _Projector:
    """Normalised screen coordinates -> raw camera px for one detection (inverse homography, then the
    lens distortion back in)."""

    def __init__(self, detection: msg.ScreenDetection, undistorter: Undistorter | None) -> None:
        homography = imaging.homography_of(detection)
        if homography is None:
            raise AnalyzerError("no screen in this detection")
        self.inverse = np.linalg.inv(homography)
        self.size = np.array([detection.rectified_width, detection.rectified_height], np.float64)
        self.undistorter = undistorter

    def __call__(self, points: NDArray[np.float64]) -> NDArray[np.float64]:
        pts = np.hstack([points.reshape(-1, 2) * self.size, np.ones((len(points.reshape(-1, 2)), 1))])
        mapped = pts @ self.inverse.T
        undistorted = mapped[:, :2] / mapped[:, 2:3]
        if self.undistorter is None:
            return np.asarray(undistorted, np.float64)
        return np.asarray(self.undistorter.distort_points(undistorted), np.float64)


def _box_quad(box: ScreenBox) -> NDArray[np.float64]:
    return np.array(
        [[box.x0, box.y0], [box.x1, box.y0], [box.x1, box.y1], [box.x0, box.y1], [box.x0, box.y0]]
    )


def _log_device(
    stream: rr.RecordingStream, log: SessionLog, reader: SessionReader, role: str
) -> tuple[int, int, int]:
    """Photos, projected detections and rectified screens of one device."""
    detections = {d.stamp_ns: d for d in log.screens.get(role, ())}
    widgets = {w.stamp_ns: w for w in log.widgets.get(role, ())}
    undistorter = imaging.undistorter_for(log.calibrations.get(role))
    photos = rectified = widget_sets = 0
    for entry in reader.messages(topics.camera_image(role)):
        photo = entry.record
        if not isinstance(photo, msg.CompressedImage):
            continue
        _at(stream, photo.stamp_ns)
        stream.log(f"/{role}/camera", rr.EncodedImage(contents=photo.data, media_type="image/jpeg"))
        photos += 1
        detection = detections.get(photo.stamp_ns)
        if detection is None:
            continue  # a photo taken while the screen was still moving: nothing was perceived on it
        found = widgets.get(photo.stamp_ns)
        if imaging.homography_of(detection) is None:
            stream.log(f"/{role}/camera/screen", rr.Clear(recursive=False))
            continue
        project = _Projector(detection, undistorter)
        quad = project(np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]], np.float64))
        stream.log(f"/{role}/camera/screen", rr.LineStrips2D([quad], colors=[(0, 200, 0)], labels=["screen"]))
        image = imaging.rectified_screen(
            imaging.decode_jpeg(photo.data, f"{log.path} {role}"), detection, undistorter
        )
        if image is not None:
            stream.log(
                f"/{role}/screen",
                rr.EncodedImage(contents=imaging.encode_jpeg(image), media_type="image/jpeg"),
            )
            rectified += 1
        if found is None:
            continue
        widget_sets += 1
        size = np.array([detection.rectified_width, detection.rectified_height], np.float64)
        labels = [_widget_label(w) for w in found.widgets]
        class_ids = [_class_id(w.kind) for w in found.widgets]
        stream.log(
            f"/{role}/camera/widgets",
            rr.LineStrips2D(
                [project(_box_quad(w.box)) for w in found.widgets], labels=labels, class_ids=class_ids
            ),
        )
        mins = np.array([[w.box.x0, w.box.y0] for w in found.widgets], np.float64).reshape(-1, 2) * size
        sizes = (
            np.array([[w.box.width, w.box.height] for w in found.widgets], np.float64).reshape(-1, 2) * size
        )
        stream.log(
            f"/{role}/screen/widgets", rr.Boxes2D(mins=mins, sizes=sizes, labels=labels, class_ids=class_ids)
        )
    return photos, rectified, widget_sets


def _log_operations(stream: rr.RecordingStream, log: SessionLog) -> int:
    """Each operation as text, and its point on the rectified screen and in the photo of the device it
    was performed on (as seen on that device's last perceived screen)."""
    undistorters = {role: imaging.undistorter_for(log.calibrations.get(role)) for role in log.roles}
    found = {role: [d for d in log.screens.get(role, ()) if d.found] for role in log.roles}
    stamps = {role: [d.stamp_ns for d in found[role]] for role in log.roles}
    for op in log.operations:
        _at(stream, op.stamp_ns)
        role = operation_role(op) or "both"
        target = f" on {op.target.text!r}" if op.target is not None and op.target.text else ""
        text = f"step {op.step}: {op.kind} at ({op.x:.3f}, {op.y:.3f}){target} [{op.strategy}, {role}]"
        stream.log("/log/operations", rr.TextLog(text, level="INFO"))
        for device in log.roles if role == "both" else (role,):
            index = bisect.bisect_right(stamps.get(device, []), op.stamp_ns)
            if not index:
                continue  # no screen seen on this device yet
            last = found[device][index - 1]
            size = np.array([last.rectified_width, last.rectified_height], np.float64)
            points = np.array([[op.x, op.y], [op.x2, op.y2]], np.float64) * size
            stream.log(
                f"/{device}/screen/tap",
                rr.Points2D(points[:1], radii=[12.0], colors=[(255, 0, 0)], labels=[op.kind]),
            )
            in_photo = _Projector(last, undistorters[device])(np.array([[op.x, op.y], [op.x2, op.y2]]))
            stream.log(
                f"/{device}/camera/tap",
                rr.Points2D(in_photo[:1], radii=[6.0], colors=[(255, 0, 0)], labels=[op.kind]),
            )
            if op.kind in ("slide", "scroll"):
                stream.log(f"/{device}/screen/tap/path", rr.LineStrips2D([points], colors=[(255, 0, 0)]))
    return len(log.operations)


def _log_events(stream: rr.RecordingStream, log: SessionLog) -> int:
    for event in log.events:
        _at(stream, event.stamp_ns)
        stream.log(
            "/log/events",
            rr.TextLog(
                f"step {event.step}: {event.kind}: {event.message}",
                level=_EVENT_LEVELS.get(event.kind, "INFO"),
            ),
        )
    return len(log.events)


def _log_bugs(stream: rr.RecordingStream, log: SessionLog) -> int:
    count = 0
    for crash in find_crash_bugs(log):
        _at(stream, crash.after_frame_ns)
        stream.log(
            "/log/bugs", rr.TextLog(f"crash bug {crash.key} on {crash.role}: {crash.message}", level="ERROR")
        )
        count += 1
    for compat in find_compat_bugs(log):
        _at(stream, compat.dut_after_ns)
        op = compat.operation
        stream.log(
            "/log/bugs",
            rr.TextLog(
                f"compatibility bug {compat.key}: {op.kind} at ({op.x:.3f}, {op.y:.3f}) "
                "changed only the reference",
                level="WARN",
            ),
        )
        size = next(
            (
                np.array([d.rectified_width, d.rectified_height], np.float64)
                for d in log.screens.get(topics.ROLE_DUT, ())
                if d.stamp_ns == compat.dut_after_ns and d.found
            ),
            None,
        )
        if size is not None:
            stream.log(
                f"/{topics.ROLE_DUT}/screen/bug",
                rr.Points2D(
                    np.array([[op.x, op.y]]) * size,
                    radii=[20.0],
                    colors=[(255, 160, 0)],
                    labels=[f"compat {compat.key}"],
                ),
            )
        count += 1
    return count


def _arm_points(
    state: msg.JointState, geometry: ArmGeometry
) -> tuple[list[str], list[tuple[float, float, float]]]:
    """Joint names and their positions (mm, arm base frame) for one joint state; ([], []) if unknown."""
    positions = dict(zip(state.name, state.position, strict=True))
    if all(name in positions for name in JOINT_NAMES):
        joints = JointAngles.from_tuple([positions[name] for name in JOINT_NAMES])
        return [*JOINT_NAMES, "tip"], [(p.x, p.y, p.z) for p in link_points(geometry, joints)]
    if all(axis in positions for axis in ("x", "y", "z")):  # a gantry: metres -> mm
        tip = (positions["x"] * 1000.0, positions["y"] * 1000.0, positions["z"] * 1000.0)
        return ["carriage", "tip"], [(tip[0], tip[1], tip[2] + 100.0), tip]
    return [], []


def _log_arm(stream: rr.RecordingStream, reader: SessionReader, available: set[str]) -> int:
    """The arm's links and joint positions over time, sent as columns (thousands of samples)."""
    if topics.ARM_JOINT_STATES not in available:
        return 0
    geometry = ArmGeometry()
    stamps: list[int] = []
    poses: list[list[tuple[float, float, float]]] = []
    names: list[str] = []
    for entry in reader.messages(topics.ARM_JOINT_STATES):
        if not isinstance(entry.record, msg.JointState):
            continue
        these, points = _arm_points(entry.record, geometry)
        if not points or (names and these != names):
            continue  # an arm this viewer does not know, or a change of arm mid-session
        names = these
        stamps.append(entry.record.stamp_ns)
        poses.append(points)
    if not poses:
        return 0
    times = [rr.TimeColumn(TIMELINE, timestamp=np.array(stamps, dtype="datetime64[ns]"))]
    array = np.asarray(poses, np.float64)  # samples x joints x 3
    strips = rr.LineStrips3D.columns(strips=list(array), colors=[(80, 120, 255)] * len(poses))
    stream.send_columns("/arm/links", indexes=times, columns=strips.partition([1] * len(poses)))
    for index, name in enumerate(names):
        stream.send_columns(
            f"/arm/joints/{name}",
            indexes=times,
            columns=rr.Transform3D.columns(translation=array[:, index, :]),
        )
    return len(poses)


def _log_scalars(stream: rr.RecordingStream, log: SessionLog) -> None:
    for role in log.roles:
        for step in log.steps.get(role, ()):
            _at(stream, step.stamp_ns)
            stream.log(f"/scalars/{role}/travel_mm", rr.Scalars([step.travel_mm]))
            stream.log(f"/scalars/{role}/similarity", rr.Scalars([step.similarity]))


def export(log: SessionLog, stream: rr.RecordingStream) -> ExportStats:
    """Log everything of ``log`` to ``stream`` (which decides where it goes: a file or a viewer)."""
    photos = rectified = widget_sets = 0
    with SessionReader(log.path) as reader:
        for role in log.roles:
            p, r, w = _log_device(stream, log, reader, role)
            photos, rectified, widget_sets = photos + p, rectified + r, widget_sets + w
        joint_states = _log_arm(stream, reader, set(reader.topics()))
    operations = _log_operations(stream, log)
    events = _log_events(stream, log)
    bugs = _log_bugs(stream, log)
    _log_scalars(stream, log)
    return ExportStats(photos, rectified, widget_sets, joint_states, operations, events, bugs)


def save_rrd(session: Path, output: Path) -> ExportStats:
    """Write ``session`` as a Rerun recording to ``output`` (headless)."""
    log = load_session(session)
    stream = rr.RecordingStream(APPLICATION_ID, recording_id=log.path.stem)
    try:
        stream.save(output, default_blueprint=triage_blueprint(log.roles))
    except Exception as err:  # rerun raises plain exceptions for an unwritable path
        raise AnalyzerError(f"cannot write the Rerun recording {output}: {err}") from err
    stats = export(log, stream)
    stream.flush()
    stream.disconnect()
    return stats


def has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def open_viewer(session: Path) -> ExportStats:
    """Open the Rerun viewer on ``session``; without a display, say how to save a recording instead."""
    if not has_display():
        raise AnalyzerError(
            f"no display to open the Rerun viewer on (DISPLAY and WAYLAND_DISPLAY are unset): save a "
            f"recording with `robotest view {session} --save {session.stem}.rrd` and open it with "
            f"`rerun {session.stem}.rrd` on a machine with a display"
        )
    log = load_session(session)
    stream = rr.RecordingStream(APPLICATION_ID, recording_id=log.path.stem)
    try:
        stream.spawn(default_blueprint=triage_blueprint(log.roles))
    except Exception as err:  # the viewer binary could not start
        raise AnalyzerError(f"cannot start the Rerun viewer ({err}); use --save OUT.rrd instead") from err
    stats = export(log, stream)
    stream.flush()
    return stats

"""Typed, frozen records of every message a session log holds, and their CDR encoding.

Application code builds and reads these records; only this module knows the ROS 2 message
layout. Each record names its ROS 2 type (``ros_type``) and converts to and from rosbags' message
objects; :func:`encode` / :func:`decode` go through rosbags' CDR serializer with a typestore that
holds the standard ROS 2 types plus the project's ``robotest_msgs`` definitions (the ``.msg`` files
beside this module). Timestamps are int nanoseconds; ``std_msgs/Header`` stamps are split into
seconds and nanoseconds only here.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from importlib.resources import files
from struct import error as struct_error
from typing import Any, ClassVar, Self

import numpy as np
from rosbags.serde import SerdeError
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from robotest.errors import SchemaError
from robotest.geometry import ScreenBox

NS_PER_S = 1_000_000_000
_MAX_STAMP_NS = (2**31) * NS_PER_S  # builtin_interfaces/Time holds int32 seconds

OWN_PACKAGE = "robotest_msgs"
WIDGET_KINDS = frozenset({"button", "text", "input", "switch", "slider", "list", "image", "key"})
OPERATION_KINDS = frozenset(
    {"click", "double_click", "long_click", "slide", "scroll", "input", "back", "home"}
)
ARM_DIRECTIONS = frozenset({"tx", "rx"})
# Operation.strategy of the recorder's own recovery taps (closing a crash dialog, relaunching the app):
# any number of them may share a step with that step's one exploring operation.
RECOVERY_STRATEGY = "recovery"
# StepResult outcomes for which the photos cannot tell whether the screen responded: a photo before or
# after the operation shows no screen; the screen was found elsewhere after it than before (a device
# lies still, so one of the two detections is wrong)
OUTCOME_SCREEN_LOST = "screen_lost"
OUTCOME_SCREEN_MOVED = "screen_moved"
# Operation.strategy of a step the recorder spends probing, on both devices, a widget that only the
# reference device shows (live mirroring): the step's one exploring operation, instead of the strategy's.
PROBE_STRATEGY = "compat-probe"

RosTypes = Mapping[str, Any]  # type name -> rosbags message class


def _check_stamp(where: str, stamp_ns: int) -> None:
    if not 0 <= stamp_ns < _MAX_STAMP_NS:
        raise SchemaError(f"{where}.stamp_ns = {stamp_ns}: must be ns since the epoch, 0 <= t < 2**31 s")


def _check_len(where: str, name: str, values: tuple[Any, ...], allowed: tuple[int, ...]) -> None:
    if len(values) not in allowed:
        expected = " or ".join(map(str, allowed))
        raise SchemaError(f"{where}.{name} has {len(values)} values, expected {expected}")


def _check_in(where: str, name: str, value: str, allowed: frozenset[str]) -> None:
    if value not in allowed:
        raise SchemaError(f"{where}.{name} = {value!r}: expected one of {sorted(allowed)}")


def _check_json(where: str, name: str, value: str) -> None:
    try:
        json.loads(value)
    except ValueError as err:
        raise SchemaError(f"{where}.{name} is not a JSON document ({err}): {value[:80]!r}") from err


def _check_unit(where: str, name: str, value: float) -> None:
    if not 0.0 <= value <= 1.0:
        raise SchemaError(f"{where}.{name} = {value}: expected a value in [0, 1]")


def _header(types: RosTypes, stamp_ns: int, frame_id: str = "") -> Any:
    sec, nanosec = divmod(stamp_ns, NS_PER_S)
    stamp = types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec)
    return types["std_msgs/msg/Header"](stamp=stamp, frame_id=frame_id)


def _stamp_ns(header: Any) -> int:
    return int(header.stamp.sec) * NS_PER_S + int(header.stamp.nanosec)


def _floats(values: Any) -> tuple[float, ...]:
    return tuple(float(v) for v in values)


def _array(values: tuple[float, ...]) -> np.ndarray[Any, np.dtype[np.float64]]:
    return np.asarray(values, dtype=np.float64)


def _bytes_array(data: bytes) -> np.ndarray[Any, np.dtype[np.uint8]]:
    return np.frombuffer(data, dtype=np.uint8)


# ---- standard ROS 2 types --------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class CompressedImage:
    """A camera photo (``sensor_msgs/msg/CompressedImage``); robotest logs JPEG only."""

    ros_type: ClassVar[str] = "sensor_msgs/msg/CompressedImage"
    stamp_ns: int
    frame_id: str  # the camera, e.g. "dut_camera"
    data: bytes
    format: str = "jpeg"

    def __post_init__(self) -> None:
        _check_stamp("CompressedImage", self.stamp_ns)

    def to_ros(self, types: RosTypes) -> Any:
        return types[self.ros_type](
            header=_header(types, self.stamp_ns, self.frame_id),
            format=self.format,
            data=_bytes_array(self.data),
        )

    @classmethod
    def from_ros(cls, msg: Any) -> Self:
        return cls(_stamp_ns(msg.header), msg.header.frame_id, msg.data.tobytes(), msg.format)


@dataclass(frozen=True, slots=True)
class CameraInfo:
    """Camera intrinsics (``sensor_msgs/msg/CameraInfo``), full-resolution, no binning or ROI."""

    ros_type: ClassVar[str] = "sensor_msgs/msg/CameraInfo"
    stamp_ns: int
    frame_id: str
    width: int
    height: int
    distortion_model: str  # "plumb_bob" (5 coefficients) or "rational_polynomial" (8)
    d: tuple[float, ...]
    k: tuple[float, ...]  # 3x3 row-major camera matrix
    r: tuple[float, ...] = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)  # rectification rotation
    p: tuple[float, ...] = (0.0,) * 12  # 3x4 projection matrix

    def __post_init__(self) -> None:
        _check_stamp("CameraInfo", self.stamp_ns)
        _check_len("CameraInfo", "k", self.k, (9,))
        _check_len("CameraInfo", "r", self.r, (9,))
        _check_len("CameraInfo", "p", self.p, (12,))
        if self.width <= 0 or self.height <= 0:
            raise SchemaError(f"CameraInfo size {self.width}x{self.height}: must be positive")

    def to_ros(self, types: RosTypes) -> Any:
        roi = types["sensor_msgs/msg/RegionOfInterest"](
            x_offset=0, y_offset=0, height=0, width=0, do_rectify=False
        )
        return types[self.ros_type](
            header=_header(types, self.stamp_ns, self.frame_id),
            height=self.height,
            width=self.width,
            distortion_model=self.distortion_model,
            d=_array(self.d),
            k=_array(self.k),
            r=_array(self.r),
            p=_array(self.p),
            binning_x=0,
            binning_y=0,
            roi=roi,
        )

    @classmethod
    def from_ros(cls, msg: Any) -> Self:
        return cls(
            _stamp_ns(msg.header),
            msg.header.frame_id,
            int(msg.width),
            int(msg.height),
            msg.distortion_model,
            _floats(msg.d),
            _floats(msg.k),
            _floats(msg.r),
            _floats(msg.p),
        )


@dataclass(frozen=True, slots=True)
class JointState:
    """Arm joint angles (``sensor_msgs/msg/JointState``), radians; velocity/effort may be empty."""

    ros_type: ClassVar[str] = "sensor_msgs/msg/JointState"
    stamp_ns: int
    name: tuple[str, ...]
    position: tuple[float, ...]
    velocity: tuple[float, ...] = ()
    effort: tuple[float, ...] = ()
    frame_id: str = ""

    def __post_init__(self) -> None:
        _check_stamp("JointState", self.stamp_ns)
        n = len(self.name)
        _check_len("JointState", "position", self.position, (n,))
        _check_len("JointState", "velocity", self.velocity, (0, n))
        _check_len("JointState", "effort", self.effort, (0, n))

    def to_ros(self, types: RosTypes) -> Any:
        return types[self.ros_type](
            header=_header(types, self.stamp_ns, self.frame_id),
            name=list(self.name),
            position=_array(self.position),
            velocity=_array(self.velocity),
            effort=_array(self.effort),
        )

    @classmethod
    def from_ros(cls, msg: Any) -> Self:
        return cls(
            _stamp_ns(msg.header),
            tuple(msg.name),
            _floats(msg.position),
            _floats(msg.velocity),
            _floats(msg.effort),
            msg.header.frame_id,
        )


@dataclass(frozen=True, slots=True)
class LogRecord:
    """A log line (``rcl_interfaces/msg/Log`` on ``/rosout``); level 10/20/30/40/50 = DEBUG..FATAL."""

    ros_type: ClassVar[str] = "rcl_interfaces/msg/Log"
    LEVELS: ClassVar[frozenset[int]] = frozenset({10, 20, 30, 40, 50})
    stamp_ns: int
    level: int
    name: str  # the logger, e.g. "robotest.recorder"
    msg: str
    file: str = ""
    function: str = ""
    line: int = 0

    def __post_init__(self) -> None:
        _check_stamp("LogRecord", self.stamp_ns)
        if self.level not in self.LEVELS:
            raise SchemaError(f"LogRecord.level = {self.level}: expected one of {sorted(self.LEVELS)}")

    def to_ros(self, types: RosTypes) -> Any:
        sec, nanosec = divmod(self.stamp_ns, NS_PER_S)
        return types[self.ros_type](
            stamp=types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec),
            level=self.level,
            name=self.name,
            msg=self.msg,
            file=self.file,
            function=self.function,
            line=self.line,
        )

    @classmethod
    def from_ros(cls, msg: Any) -> Self:
        stamp_ns = int(msg.stamp.sec) * NS_PER_S + int(msg.stamp.nanosec)
        return cls(stamp_ns, int(msg.level), msg.name, msg.msg, msg.file, msg.function, int(msg.line))


# ---- robotest_msgs ---------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Widget:
    """A widget found by perception (``robotest_msgs/msg/Widget``), box in normalised screen coords."""

    ros_type: ClassVar[str] = "robotest_msgs/msg/Widget"
    id: str
    kind: str
    text: str
    box: ScreenBox
    confidence: float

    def __post_init__(self) -> None:
        if not self.id:
            raise SchemaError("Widget.id is empty: every widget needs an id (use None for 'no widget')")
        _check_in("Widget", "kind", self.kind, WIDGET_KINDS)
        _check_unit("Widget", "confidence", self.confidence)

    def to_ros(self, types: RosTypes) -> Any:
        b = self.box
        return types[self.ros_type](
            id=self.id,
            kind=self.kind,
            text=self.text,
            x0=b.x0,
            y0=b.y0,
            x1=b.x1,
            y1=b.y1,
            confidence=self.confidence,
        )

    @classmethod
    def from_ros(cls, msg: Any) -> Self:
        try:
            box = ScreenBox(float(msg.x0), float(msg.y0), float(msg.x1), float(msg.y1))
        except ValueError as err:
            raise SchemaError(f"Widget {msg.id!r}: {err}") from err
        return cls(msg.id, msg.kind, msg.text, box, float(msg.confidence))

    @staticmethod
    def empty_ros(types: RosTypes) -> Any:
        """The all-empty Widget message that stands for 'no widget'."""
        return types[Widget.ros_type](id="", kind="", text="", x0=0.0, y0=0.0, x1=0.0, y1=0.0, confidence=0.0)


@dataclass(frozen=True, slots=True)
class WidgetArray:
    """Every widget found on one rectified screen (``robotest_msgs/msg/WidgetArray``)."""

    ros_type: ClassVar[str] = "robotest_msgs/msg/WidgetArray"
    stamp_ns: int
    widgets: tuple[Widget, ...]
    screen_fingerprint: str

    def __post_init__(self) -> None:
        _check_stamp("WidgetArray", self.stamp_ns)

    def to_ros(self, types: RosTypes) -> Any:
        return types[self.ros_type](
            header=_header(types, self.stamp_ns),
            widgets=[w.to_ros(types) for w in self.widgets],
            screen_fingerprint=self.screen_fingerprint,
        )

    @classmethod
    def from_ros(cls, msg: Any) -> Self:
        widgets = tuple(Widget.from_ros(w) for w in msg.widgets)
        return cls(_stamp_ns(msg.header), widgets, msg.screen_fingerprint)


@dataclass(frozen=True, slots=True)
class ScreenDetection:
    """Where the screen is in a photo (``robotest_msgs/msg/ScreenDetection``).

    ``corners`` are 8 undistorted camera px (TL, TR, BR, BL as x, y pairs), ``homography`` 9 values
    (row-major 3x3, camera px -> rectified px); both all zero when ``found`` is false.
    """

    ros_type: ClassVar[str] = "robotest_msgs/msg/ScreenDetection"
    stamp_ns: int
    found: bool
    corners: tuple[float, ...]
    homography: tuple[float, ...]
    rectified_width: int
    rectified_height: int
    deflection_deg: float
    px_per_mm: float
    score: float

    def __post_init__(self) -> None:
        _check_stamp("ScreenDetection", self.stamp_ns)
        _check_len("ScreenDetection", "corners", self.corners, (8,))
        _check_len("ScreenDetection", "homography", self.homography, (9,))
        _check_unit("ScreenDetection", "score", self.score)

    @classmethod
    def not_found(cls, stamp_ns: int, score: float = 0.0) -> Self:
        return cls(stamp_ns, False, (0.0,) * 8, (0.0,) * 9, 0, 0, 0.0, 0.0, score)

    def to_ros(self, types: RosTypes) -> Any:
        return types[self.ros_type](
            header=_header(types, self.stamp_ns),
            found=self.found,
            corners=_array(self.corners),
            homography=_array(self.homography),
            rectified_width=self.rectified_width,
            rectified_height=self.rectified_height,
            deflection_deg=self.deflection_deg,
            px_per_mm=self.px_per_mm,
            score=self.score,
        )

    @classmethod
    def from_ros(cls, msg: Any) -> Self:
        return cls(
            _stamp_ns(msg.header),
            bool(msg.found),
            _floats(msg.corners),
            _floats(msg.homography),
            int(msg.rectified_width),
            int(msg.rectified_height),
            float(msg.deflection_deg),
            float(msg.px_per_mm),
            float(msg.score),
        )


@dataclass(frozen=True, slots=True)
class Operation:
    """One decision (``robotest_msgs/msg/Operation``); points in normalised screen coordinates.

    ``x2, y2`` end a slide or scroll and equal ``x, y`` otherwise; ``target`` is ``None`` when the
    operation has no widget (scroll, back, home); ``strategy_state`` is a JSON document.
    """

    ros_type: ClassVar[str] = "robotest_msgs/msg/Operation"
    stamp_ns: int
    step: int
    kind: str
    x: float
    y: float
    x2: float
    y2: float
    strategy: str
    text: str = ""
    target: Widget | None = None
    target_appearance: bytes = b""  # JPEG crop of the target widget
    strategy_state: str = "{}"

    def __post_init__(self) -> None:
        _check_stamp("Operation", self.stamp_ns)
        _check_in("Operation", "kind", self.kind, OPERATION_KINDS)
        if self.step < 0:
            raise SchemaError(f"Operation.step = {self.step}: steps count from 0")
        for name in ("x", "y", "x2", "y2"):
            if not math.isfinite(getattr(self, name)):
                raise SchemaError(f"Operation.{name} = {getattr(self, name)}: must be finite")
        _check_json("Operation", "strategy_state", self.strategy_state)

    def to_ros(self, types: RosTypes) -> Any:
        target = self.target.to_ros(types) if self.target is not None else Widget.empty_ros(types)
        return types[self.ros_type](
            header=_header(types, self.stamp_ns),
            step=self.step,
            kind=self.kind,
            x=self.x,
            y=self.y,
            x2=self.x2,
            y2=self.y2,
            text=self.text,
            target=target,
            target_appearance=_bytes_array(self.target_appearance),
            strategy=self.strategy,
            strategy_state=self.strategy_state,
        )

    @classmethod
    def from_ros(cls, msg: Any) -> Self:
        target = Widget.from_ros(msg.target) if msg.target.id else None
        return cls(
            _stamp_ns(msg.header),
            int(msg.step),
            msg.kind,
            float(msg.x),
            float(msg.y),
            float(msg.x2),
            float(msg.y2),
            msg.strategy,
            msg.text,
            target,
            msg.target_appearance.tobytes(),
            msg.strategy_state,
        )


@dataclass(frozen=True, slots=True)
class StepResult:
    """What one operation did on one device (``robotest_msgs/msg/StepResult``); durations in ns."""

    ros_type: ClassVar[str] = "robotest_msgs/msg/StepResult"
    stamp_ns: int
    step: int
    operation_kind: str
    changed: bool
    similarity: float
    fingerprint_before: str
    fingerprint_after: str
    travel_mm: float  # cumulative since the session started
    photo_ns: int
    perception_ns: int
    guidance_ns: int
    arm_ns: int
    response_ns: int
    outcome: str  # changed, no_change, a refusal, screen_lost, screen_moved, ...

    def __post_init__(self) -> None:
        _check_stamp("StepResult", self.stamp_ns)
        _check_in("StepResult", "operation_kind", self.operation_kind, OPERATION_KINDS)
        _check_unit("StepResult", "similarity", self.similarity)
        phases = (self.photo_ns, self.perception_ns, self.guidance_ns, self.arm_ns, self.response_ns)
        if min(phases) < 0:
            raise SchemaError(f"StepResult {self.step}: a phase duration is negative: {phases}")

    def to_ros(self, types: RosTypes) -> Any:
        return types[self.ros_type](
            header=_header(types, self.stamp_ns),
            step=self.step,
            operation_kind=self.operation_kind,
            changed=self.changed,
            similarity=self.similarity,
            fingerprint_before=self.fingerprint_before,
            fingerprint_after=self.fingerprint_after,
            travel_mm=self.travel_mm,
            photo_ns=self.photo_ns,
            perception_ns=self.perception_ns,
            guidance_ns=self.guidance_ns,
            arm_ns=self.arm_ns,
            response_ns=self.response_ns,
            outcome=self.outcome,
        )

    @classmethod
    def from_ros(cls, msg: Any) -> Self:
        return cls(
            _stamp_ns(msg.header),
            int(msg.step),
            msg.operation_kind,
            bool(msg.changed),
            float(msg.similarity),
            msg.fingerprint_before,
            msg.fingerprint_after,
            float(msg.travel_mm),
            int(msg.photo_ns),
            int(msg.perception_ns),
            int(msg.guidance_ns),
            int(msg.arm_ns),
            int(msg.response_ns),
            msg.outcome,
        )


@dataclass(frozen=True, slots=True)
class Event:
    """Something noteworthy (``robotest_msgs/msg/Event``): crash, anr, screen_lost, ..."""

    ros_type: ClassVar[str] = "robotest_msgs/msg/Event"
    stamp_ns: int
    step: int
    kind: str
    message: str
    data: str = "{}"  # JSON document with the details

    def __post_init__(self) -> None:
        _check_stamp("Event", self.stamp_ns)
        if not self.kind:
            raise SchemaError("Event.kind is empty: name the event (crash, anr, screen_lost, ...)")
        _check_json("Event", "data", self.data)

    def to_ros(self, types: RosTypes) -> Any:
        return types[self.ros_type](
            header=_header(types, self.stamp_ns),
            step=self.step,
            kind=self.kind,
            message=self.message,
            data=self.data,
        )

    @classmethod
    def from_ros(cls, msg: Any) -> Self:
        return cls(_stamp_ns(msg.header), int(msg.step), msg.kind, msg.message, msg.data)


@dataclass(frozen=True, slots=True)
class ArmCommand:
    """One exchange with the arm controller, raw bytes (``robotest_msgs/msg/ArmCommand``)."""

    ros_type: ClassVar[str] = "robotest_msgs/msg/ArmCommand"
    stamp_ns: int
    driver: str
    direction: str  # "tx" (sent) or "rx" (received)
    data: bytes
    text: str = ""  # the decoded line for textual protocols

    def __post_init__(self) -> None:
        _check_stamp("ArmCommand", self.stamp_ns)
        _check_in("ArmCommand", "direction", self.direction, ARM_DIRECTIONS)

    def to_ros(self, types: RosTypes) -> Any:
        return types[self.ros_type](
            header=_header(types, self.stamp_ns),
            driver=self.driver,
            direction=self.direction,
            data=_bytes_array(self.data),
            text=self.text,
        )

    @classmethod
    def from_ros(cls, msg: Any) -> Self:
        return cls(_stamp_ns(msg.header), msg.driver, msg.direction, msg.data.tobytes(), msg.text)


@dataclass(frozen=True, slots=True)
class TruthWidget:
    """A widget as the simulator knows it (``robotest_msgs/msg/TruthWidget``), box in device px."""

    ros_type: ClassVar[str] = "robotest_msgs/msg/TruthWidget"
    id: str
    kind: str
    text: str
    box_px: tuple[float, float, float, float]  # x0, y0, x1, y1
    visible: bool
    operable: bool

    def __post_init__(self) -> None:
        _check_in("TruthWidget", "kind", self.kind, WIDGET_KINDS)
        _check_len("TruthWidget", "box_px", self.box_px, (4,))

    def to_ros(self, types: RosTypes) -> Any:
        x0, y0, x1, y1 = self.box_px
        return types[self.ros_type](
            id=self.id,
            kind=self.kind,
            text=self.text,
            x0=x0,
            y0=y0,
            x1=x1,
            y1=y1,
            visible=self.visible,
            operable=self.operable,
        )

    @classmethod
    def from_ros(cls, msg: Any) -> Self:
        box = (float(msg.x0), float(msg.y0), float(msg.x1), float(msg.y1))
        return cls(msg.id, msg.kind, msg.text, box, bool(msg.visible), bool(msg.operable))


@dataclass(frozen=True, slots=True)
class SimTruth:
    """Simulator truth after a step (``robotest_msgs/msg/SimTruth``); evaluation only."""

    ros_type: ClassVar[str] = "robotest_msgs/msg/SimTruth"
    stamp_ns: int
    screen_id: str
    crashed: bool
    frozen: bool
    widgets: tuple[TruthWidget, ...]
    lines_covered: int
    lines_total: int
    branches_covered: int
    branches_total: int
    covered_ids: tuple[str, ...] = ()  # units first covered since the previous SimTruth

    def __post_init__(self) -> None:
        _check_stamp("SimTruth", self.stamp_ns)
        if self.lines_covered > self.lines_total or self.branches_covered > self.branches_total:
            raise SchemaError(
                f"SimTruth coverage exceeds its total: lines {self.lines_covered}/{self.lines_total}, "
                f"branches {self.branches_covered}/{self.branches_total}"
            )

    def to_ros(self, types: RosTypes) -> Any:
        return types[self.ros_type](
            header=_header(types, self.stamp_ns),
            screen_id=self.screen_id,
            crashed=self.crashed,
            frozen=self.frozen,
            widgets=[w.to_ros(types) for w in self.widgets],
            lines_covered=self.lines_covered,
            lines_total=self.lines_total,
            branches_covered=self.branches_covered,
            branches_total=self.branches_total,
            covered_ids=list(self.covered_ids),
        )

    @classmethod
    def from_ros(cls, msg: Any) -> Self:
        return cls(
            _stamp_ns(msg.header),
            msg.screen_id,
            bool(msg.crashed),
            bool(msg.frozen),
            tuple(TruthWidget.from_ros(w) for w in msg.widgets),
            int(msg.lines_covered),
            int(msg.lines_total),
            int(msg.branches_covered),
            int(msg.branches_total),
            tuple(msg.covered_ids),
        )


@dataclass(frozen=True, slots=True)
class TouchSample:
    """A stylus contact sample of the simulated panel (``robotest_msgs/msg/TouchSample``), device px."""

    ros_type: ClassVar[str] = "robotest_msgs/msg/TouchSample"
    stamp_ns: int
    x: float
    y: float
    down: bool

    def __post_init__(self) -> None:
        _check_stamp("TouchSample", self.stamp_ns)

    def to_ros(self, types: RosTypes) -> Any:
        return types[self.ros_type](header=_header(types, self.stamp_ns), x=self.x, y=self.y, down=self.down)

    @classmethod
    def from_ros(cls, msg: Any) -> Self:
        return cls(_stamp_ns(msg.header), float(msg.x), float(msg.y), bool(msg.down))


# ---- the typestore and the CDR codec --------------------------------------------------------

Record = (
    CompressedImage
    | CameraInfo
    | JointState
    | LogRecord
    | WidgetArray
    | ScreenDetection
    | Operation
    | StepResult
    | Event
    | ArmCommand
    | SimTruth
    | TouchSample
)
"""A record that is logged on a topic of its own (Widget and TruthWidget only appear nested)."""

RECORD_TYPES: dict[str, type[Record]] = {
    cls.ros_type: cls
    for cls in (
        CompressedImage,
        CameraInfo,
        JointState,
        LogRecord,
        WidgetArray,
        ScreenDetection,
        Operation,
        StepResult,
        Event,
        ArmCommand,
        SimTruth,
        TouchSample,
    )
}


def own_msg_texts() -> dict[str, str]:
    """The ``robotest_msgs`` definitions shipped with the package: type name -> ``.msg`` text."""
    folder = files("robotest.schema").joinpath("msg", OWN_PACKAGE, "msg")
    return {
        f"{OWN_PACKAGE}/msg/{entry.name.removesuffix('.msg')}": entry.read_text(encoding="utf-8")
        for entry in sorted(folder.iterdir(), key=lambda e: e.name)
        if entry.name.endswith(".msg")
    }


def build_typestore() -> Typestore:
    """Standard ROS 2 (Jazzy) types plus the ``robotest_msgs`` definitions."""
    store = get_typestore(Stores.ROS2_JAZZY)
    for name, text in own_msg_texts().items():
        store.register(get_types_from_msg(text, name))
    return store


TYPESTORE = build_typestore()


def schema_text(type_name: str) -> str:
    """The ``ros2msg`` schema of a type: its definition followed by every dependency's, each under a
    ``====`` line and ``MSG: pkg/Type`` (the form rosbag2, rosbags, mcap and Rerun read)."""
    text, _digest = TYPESTORE.generate_msgdef(type_name, ros_version=2)
    return text


def encode(record: Record) -> bytes:
    """CDR bytes of a record."""
    try:
        return bytes(TYPESTORE.serialize_cdr(record.to_ros(TYPESTORE.types), record.ros_type))
    except (SerdeError, ValueError, TypeError, OverflowError, struct_error) as err:
        raise SchemaError(f"{record.ros_type} does not serialize ({err}): {record!r:.200}") from err


def decode(type_name: str, data: bytes, typestore: Typestore = TYPESTORE) -> Record:
    """The record of ``type_name`` encoded in ``data``, deserialized with ``typestore``'s definitions
    (a reader passes the definitions embedded in its file)."""
    cls = RECORD_TYPES.get(type_name)
    if cls is None:
        raise SchemaError(f"type {type_name!r} has no robotest record; known: {sorted(RECORD_TYPES)}")
    try:
        msg = typestore.deserialize_cdr(data, type_name)
        return cls.from_ros(msg)
    except SchemaError:
        raise
    except Exception as err:  # rosbags raises assorted errors (struct, index, unicode) on bad bytes
        raise SchemaError(f"{type_name} message of {len(data)} bytes does not deserialize: {err!r}") from err

"""Turns what the recorder sees and does into records on the session log's topics."""

from __future__ import annotations

import json
from typing import Any

import cv2
import numpy as np

from robotest.arm.base import ArmExchange, JointSample
from robotest.camera.base import Frame
from robotest.errors import RecorderError
from robotest.explore.operations import Decision
from robotest.perception.calibration import CameraCalibration
from robotest.perception.types import ScreenDetection, Widget
from robotest.schema import messages as msg
from robotest.schema import topics
from robotest.schema.writer import SessionWriter

JPEG_QUALITY = 90


def widget_record(widget: Widget) -> msg.Widget:
    return msg.Widget(widget.widget_id, str(widget.kind), widget.text, widget.box, widget.confidence)


def encode_jpeg(image: np.ndarray[Any, np.dtype[np.uint8]], quality: int = JPEG_QUALITY) -> bytes:
    ok, data = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, quality])
    if not ok:
        raise RecorderError(f"JPEG encoding of a {image.shape} frame failed")
    return bytes(data.tobytes())


def decode_jpeg(data: bytes) -> np.ndarray[Any, np.dtype[np.uint8]]:
    image = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)
    if image is None:
        raise RecorderError(f"a JPEG of {len(data)} bytes did not decode")
    return np.asarray(image, dtype=np.uint8)


class SessionSink:
    """Writes the recorder's observations, decisions and actions; one method per kind of record."""

    def __init__(self, writer: SessionWriter, arm_driver: str) -> None:
        self.writer = writer
        self.arm_driver = arm_driver
        self._camera_info_logged: set[str] = set()

    def frame(self, role: str, frame: Frame, calibration: CameraCalibration) -> bytes:
        """Log a photo (as the camera's own JPEG if it delivered one); returns the JPEG bytes written,
        so what is perceived is what the log holds."""
        if role not in self._camera_info_logged:
            self.camera_info(role, frame.stamp_ns, calibration)
        data = frame.encoded if frame.encoded is not None else encode_jpeg(frame.image)
        record = msg.CompressedImage(frame.stamp_ns, f"{role}_camera", data)
        self.writer.write(topics.camera_image(role), record, frame.stamp_ns)
        return data

    def camera_info(self, role: str, stamp_ns: int, calibration: CameraCalibration) -> None:
        k = tuple(float(v) for row in calibration.camera_matrix for v in row)
        d = tuple(float(v) for v in calibration.dist_coeffs) or (0.0,) * 5
        width, height = calibration.image_size
        p = (k[0], k[1], k[2], 0.0, k[3], k[4], k[5], 0.0, k[6], k[7], k[8], 0.0)
        model = "plumb_bob" if len(d) <= 5 else "rational_polynomial"
        record = msg.CameraInfo(stamp_ns, f"{role}_camera", width, height, model, d, k, p=p)
        self.writer.write(topics.camera_info(role), record, stamp_ns)
        self._camera_info_logged.add(role)

    def detection(self, role: str, stamp_ns: int, detection: ScreenDetection) -> None:
        if detection.found and detection.homography is not None:
            corners = tuple(float(v) for corner in detection.corners_px for v in corner)
            homography = tuple(float(v) for v in detection.homography.reshape(-1))
            width, height = detection.rectified_size
        else:
            corners, homography, width, height = (0.0,) * 8, (0.0,) * 9, 0, 0
        record = msg.ScreenDetection(
            stamp_ns,
            detection.found,
            corners,
            homography,
            width,
            height,
            detection.deflection_deg,
            detection.px_per_mm,
            min(1.0, max(0.0, detection.score)),
        )
        self.writer.write(topics.screen(role), record, stamp_ns)

    def widgets(self, role: str, stamp_ns: int, widgets: tuple[Widget, ...], fingerprint: str) -> None:
        record = msg.WidgetArray(stamp_ns, tuple(widget_record(w) for w in widgets), fingerprint)
        self.writer.write(topics.widgets(role), record, stamp_ns)

    def operation(
        self, stamp_ns: int, step: int, decision: Decision, strategy: str, appearance: bytes = b""
    ) -> None:
        end = decision.end or decision.point
        record = msg.Operation(
            stamp_ns,
            step,
            str(decision.kind),
            decision.point.x,
            decision.point.y,
            end.x,
            end.y,
            strategy,
            decision.text,
            widget_record(decision.target) if decision.target is not None else None,
            appearance,
            json.dumps(decision.strategy_state, sort_keys=True, default=str),
        )
        self.writer.write(topics.OPERATION, record, stamp_ns)

    def step(self, role: str, record: msg.StepResult) -> None:
        self.writer.write(topics.step(role), record, record.stamp_ns)

    def event(self, stamp_ns: int, step: int, kind: str, message: str, **data: object) -> None:
        record = msg.Event(stamp_ns, step, kind, message, json.dumps(data, sort_keys=True, default=str))
        self.writer.write(topics.EVENTS, record, stamp_ns)

    def arm(self, exchanges: list[ArmExchange], samples: list[JointSample]) -> None:
        for exchange in exchanges:
            text = exchange.data.decode("ascii", errors="replace").strip() if _textual(exchange.data) else ""
            record = msg.ArmCommand(
                exchange.stamp_ns, self.arm_driver, exchange.direction, exchange.data, text
            )
            self.writer.write(topics.ARM_COMMAND, record, exchange.stamp_ns)
        for sample in samples:
            joint = msg.JointState(sample.stamp_ns, sample.names, sample.positions, sample.velocities)
            self.writer.write(topics.ARM_JOINT_STATES, joint, sample.stamp_ns)

    def raw(self, topic: str, record: msg.Record, stamp_ns: int) -> None:
        self.writer.write(topic, record, stamp_ns)


def _textual(data: bytes) -> bool:
    return all(32 <= b < 127 or b in (9, 10, 13) for b in data)

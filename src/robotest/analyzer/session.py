"""A session log read into memory for analysis: every record except photos and joint samples.

Photos stay in the file: :func:`read_frames` fetches the few a report shows by timestamp through
the index, and re-perception streams them. Which photo was perceived is known exactly: the
recorder logs each settled photo's detection and widgets with the photo's own timestamp.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

import yaml

from robotest.errors import AnalyzerError, CalibrationError, LogFormatError
from robotest.perception.calibration import CameraCalibration
from robotest.schema import messages as msg
from robotest.schema import topics
from robotest.schema.reader import SessionReader
from robotest.schema.session import SessionMetadata

RECOVERY_STRATEGY = msg.RECOVERY_STRATEGY


@dataclass(frozen=True)
class SessionLog:
    """What one session recorded, by role (``dut``, ``ref``) where per device."""

    path: Path
    metadata: SessionMetadata
    roles: tuple[str, ...]
    start_ns: int
    end_ns: int
    operations: tuple[msg.Operation, ...]
    events: tuple[msg.Event, ...]
    steps: Mapping[str, tuple[msg.StepResult, ...]]
    widgets: Mapping[str, tuple[msg.WidgetArray, ...]]  # one per settled photo
    screens: Mapping[str, tuple[msg.ScreenDetection, ...]]  # one per settled photo
    truth: Mapping[str, tuple[msg.SimTruth, ...]]  # simulator truth: evaluation only
    frame_counts: Mapping[str, int]
    joint_state_count: int
    calibrations: Mapping[str, CameraCalibration]

    @property
    def main_operations(self) -> tuple[msg.Operation, ...]:
        """The strategy's operations, without the recorder's recovery taps."""
        return tuple(op for op in self.operations if op.strategy != RECOVERY_STRATEGY)

    @property
    def has_truth(self) -> bool:
        return any(self.truth.values())

    def seconds(self, stamp_ns: int) -> float:
        """Session time of ``stamp_ns`` in seconds since the first message."""
        return (stamp_ns - self.start_ns) / 1e9

    def settled_stamps(self, role: str) -> tuple[int, ...]:
        return tuple(w.stamp_ns for w in self.widgets.get(role, ()))


def event_data(event: msg.Event) -> dict[str, object]:
    """The JSON details of an event (the schema guarantees a JSON document)."""
    data = json.loads(event.data)
    return data if isinstance(data, dict) else {}


def operation_role(op: msg.Operation) -> str | None:
    """The device a recovery operation was performed on; ``None`` for the strategy's operations."""
    if op.strategy != RECOVERY_STRATEGY:
        return None
    state = json.loads(op.strategy_state)
    role = state.get("role") if isinstance(state, dict) else None
    return str(role) if role else topics.ROLE_DUT


def load_session(path: Path) -> SessionLog:
    """Read ``path`` (a session MCAP) into a :class:`SessionLog`; photos stay in the file."""
    with SessionReader(path) as reader:
        available = reader.topics()
        roles = tuple(role for role in topics.ROLES if topics.camera_image(role) in available)
        if topics.ROLE_DUT not in roles:
            raise LogFormatError(
                f"{path}: no {topics.camera_image(topics.ROLE_DUT)} topic: the session has no photos of "
                "the device under test, so there is nothing to analyze"
            )
        wanted = [topics.OPERATION, topics.EVENTS]
        for role in roles:
            wanted += [topics.step(role), topics.widgets(role), topics.screen(role), topics.sim_truth(role)]
        buckets: dict[str, list[msg.Record]] = {t: [] for t in wanted if t in available}
        for entry in reader.messages(list(buckets)):
            buckets[entry.topic].append(entry.record)
        calibrations = _calibrations(path, reader, roles)

        def of(topic: str, kind: type[msg.Record]) -> tuple[msg.Record, ...]:
            return tuple(r for r in buckets.get(topic, ()) if isinstance(r, kind))

        def per_role(
            factory: Callable[[str], str], kind: type[msg.Record]
        ) -> dict[str, tuple[msg.Record, ...]]:
            return {role: of(factory(role), kind) for role in roles}

        return SessionLog(
            path=path,
            metadata=reader.metadata,
            roles=roles,
            start_ns=reader.start_ns,
            end_ns=reader.end_ns,
            operations=of(topics.OPERATION, msg.Operation),  # type: ignore[arg-type]
            events=of(topics.EVENTS, msg.Event),  # type: ignore[arg-type]
            steps=per_role(topics.step, msg.StepResult),  # type: ignore[arg-type]
            widgets=per_role(topics.widgets, msg.WidgetArray),  # type: ignore[arg-type]
            screens=per_role(topics.screen, msg.ScreenDetection),  # type: ignore[arg-type]
            truth=per_role(topics.sim_truth, msg.SimTruth),  # type: ignore[arg-type]
            frame_counts={role: available[topics.camera_image(role)].message_count for role in roles},
            joint_state_count=(
                available[topics.ARM_JOINT_STATES].message_count
                if topics.ARM_JOINT_STATES in available
                else 0
            ),
            calibrations=calibrations,
        )


def calibration_name(role: str) -> str:
    return f"calibration/{role}_camera.yaml"


def _calibrations(path: Path, reader: SessionReader, roles: Iterable[str]) -> dict[str, CameraCalibration]:
    attached = {a.name: a.data for a in reader.attachments()}
    out: dict[str, CameraCalibration] = {}
    for role in roles:
        name = calibration_name(role)
        if name not in attached:
            continue  # only re-perception needs it; it says so when it is missing
        try:
            out[role] = CameraCalibration.from_dict(yaml.safe_load(attached[name]), f"{path}:{name}")
        except (CalibrationError, yaml.YAMLError) as err:
            raise LogFormatError(f"{path}: the attachment {name} is not a camera calibration: {err}") from err
    return out


def read_frames(path: Path, role: str, stamps: Iterable[int]) -> dict[int, bytes]:
    """The JPEG photos of ``role`` taken at ``stamps`` (stamp -> bytes), each found through the index."""
    topic = topics.camera_image(role)
    out: dict[int, bytes] = {}
    with SessionReader(path) as reader:
        if topic not in reader.topics():
            raise AnalyzerError(f"{path}: no photos of {role!r} ({topic})")
        for stamp in sorted(set(stamps)):
            for entry in reader.messages(topic, start_ns=stamp, end_ns=stamp + 1):
                if isinstance(entry.record, msg.CompressedImage):
                    out[stamp] = entry.record.data
    return out

"""Sample records of every logged type, and sessions written with them into tmp_path."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest
from mcap.well_known import MessageEncoding, Profile, SchemaEncoding
from mcap.writer import Writer

from robotest.geometry import ScreenBox
from robotest.schema import Attachment, SessionMetadata, SessionWriter, topics
from robotest.schema.messages import (
    ArmCommand,
    CameraInfo,
    CompressedImage,
    Event,
    JointState,
    LogRecord,
    Operation,
    Record,
    ScreenDetection,
    SimTruth,
    StepResult,
    TouchSample,
    TruthWidget,
    Widget,
    WidgetArray,
    encode,
    schema_text,
)
from robotest.schema.session import METADATA_NAME
from robotest.schema.writer import OFFERED_QOS_PROFILES

T0 = 1_700_000_000_000_000_000
MS = 1_000_000


def small_jpeg(seed: int) -> bytes:
    rng = np.random.default_rng(seed)
    image = cv2.GaussianBlur(rng.integers(0, 255, (48, 64, 3), dtype=np.uint8), (5, 5), 0)
    ok, buf = cv2.imencode(".jpg", image)
    assert ok
    return buf.tobytes()


def metadata(**changes: object) -> SessionMetadata:
    fields: dict[str, object] = {
        "rig": "sim",
        "devices": {topics.ROLE_DUT: "phone_notch", topics.ROLE_REF: "phone_regular"},
        "app": "notes",
        "strategy": "pop_center",
        "seed": 7,
        "clock": "sim",
        "started_ns": T0,
        "extra": {"source_session_id": "abc123"},
    }
    fields.update(changes)
    return SessionMetadata(**fields)  # type: ignore[arg-type]


def step_entries(step: int, t: int, role: str = topics.ROLE_DUT) -> list[tuple[str, Record]]:
    """One step's worth of messages on every topic, stamped from ``t``."""
    button = Widget("w_ok", "button", "OK", ScreenBox(0.1, 0.8, 0.4, 0.9), 0.93)
    field = Widget("w_name", "input", "Name", ScreenBox(0.1, 0.2, 0.9, 0.3), 0.88)
    return [
        (
            topics.camera_info(role),
            CameraInfo(
                t,
                f"{role}_camera",
                1280,
                720,
                "plumb_bob",
                (0.1, -0.2, 0.0, 0.0, 0.01),
                (900.0, 0.0, 640.0, 0.0, 900.0, 360.0, 0.0, 0.0, 1.0),
            ),
        ),
        (topics.camera_image(role), CompressedImage(t, f"{role}_camera", small_jpeg(step))),
        (
            topics.screen(role),
            ScreenDetection(
                t + 1 * MS,
                True,
                (100.0, 50.0, 1100.0, 60.0, 1090.0, 680.0, 110.0, 670.0),
                (1.0, 0.01, -100.0, 0.0, 1.0, -50.0, 0.0, 0.0, 1.0),
                720,
                1560,
                0.6,
                11.5,
                0.97,
            ),
        ),
        (topics.widgets(role), WidgetArray(t + 2 * MS, (button, field), f"fp{step}")),
        (
            topics.OPERATION,
            Operation(
                t + 3 * MS,
                step,
                "input",
                0.5,
                0.25,
                0.5,
                0.25,
                "pop_center",
                text="Ada",
                target=field,
                target_appearance=small_jpeg(100 + step),
                strategy_state=json.dumps({"visited": step}),
            ),
        ),
        (
            topics.ARM_COMMAND,
            ArmCommand(
                t + 4 * MS, "uarm_swift", "tx", b"#1 G0 X200 Y0 Z50 F2000\n", "#1 G0 X200 Y0 Z50 F2000"
            ),
        ),
        (topics.ARM_COMMAND, ArmCommand(t + 5 * MS, "uarm_swift", "rx", b"$1 ok\n", "$1 ok")),
        (
            topics.ARM_JOINT_STATES,
            JointState(
                t + 6 * MS,
                ("base", "shoulder", "elbow", "wrist"),
                (0.1, 0.5, -0.3, 0.0),
                (0.0, 0.1, 0.0, 0.0),
            ),
        ),
        (
            topics.step(role),
            StepResult(
                t + 7 * MS,
                step,
                "input",
                True,
                0.42,
                f"fp{step}",
                f"fp{step + 1}",
                12.5 * (step + 1),
                30 * MS,
                40 * MS,
                5 * MS,
                300 * MS,
                250 * MS,
                "ok",
            ),
        ),
        (
            topics.EVENTS,
            Event(t + 8 * MS, step, "compat_candidate", "OK button differs", json.dumps({"w": "w_ok"})),
        ),
        (
            topics.ROSOUT,
            LogRecord(t + 9 * MS, 20, "robotest.recorder", f"step {step} done", "loop.py", "run", 42),
        ),
        (
            topics.sim_truth(role),
            SimTruth(
                t + 10 * MS,
                "main",
                False,
                False,
                (TruthWidget("ok", "button", "OK", (72.0, 1248.0, 288.0, 1404.0), True, True),),
                10 + step,
                100,
                3,
                40,
                (f"line:{step}",),
            ),
        ),
        (topics.sim_touch(role), TouchSample(t + 11 * MS, 360.0, 390.0, True)),
    ]


def session_entries(steps: int) -> list[tuple[str, int, Record]]:
    """(topic, log time, record) for ``steps`` steps, 100 ms apart, log time = stamp."""
    return [
        (topic, record.stamp_ns, record)
        for step in range(steps)
        for topic, record in step_entries(step, T0 + step * 100 * MS)
    ]


ATTACHMENTS = (Attachment("rig.toml", b"[camera]\nkind = 'sim'\n", "application/toml"),)


def write_session(path: Path, entries: list[tuple[str, int, Record]], **writer_args: object) -> Path:
    with SessionWriter(path, metadata(), ATTACHMENTS, **writer_args) as writer:  # type: ignore[arg-type]
        for topic, log_time, record in entries:
            writer.write(topic, record, log_time)
    return path


def raw_session(
    path: Path,
    *,
    profile: str = Profile.ROS2,
    encoding: str = MessageEncoding.CDR,
    session: dict[str, str] | None = None,
    data: bytes | None = None,
    definition: str | None = None,
    qos: str = OFFERED_QOS_PROFILES,
) -> Path:
    """A file written with mcap's own writer, to fake what robotest's writer never produces."""
    with path.open("wb") as stream:
        writer = Writer(stream)
        writer.start(profile=profile)
        writer.add_metadata(METADATA_NAME, metadata().to_map() if session is None else session)
        schema = writer.register_schema(
            "robotest_msgs/msg/Event",
            SchemaEncoding.ROS2,
            (definition or schema_text("robotest_msgs/msg/Event")).encode(),
        )
        channel = writer.register_channel(topics.EVENTS, encoding, schema, {"offered_qos_profiles": qos})
        event = encode(Event(T0, 0, "start", ""))
        writer.add_message(channel, T0, event if data is None else data, T0)
        writer.finish()  # type: ignore[no-untyped-call]
    return path


@pytest.fixture
def entries() -> list[tuple[str, int, Record]]:
    return session_entries(5)


@pytest.fixture
def session(tmp_path: Path, entries: list[tuple[str, int, Record]]) -> Path:
    return write_session(tmp_path / "session.mcap", entries)

"""Every record type through CDR and back, and the records' validation."""

from __future__ import annotations

import pytest

from robotest.errors import SchemaError
from robotest.geometry import ScreenBox
from robotest.schema.messages import (
    RECORD_TYPES,
    TYPESTORE,
    CameraInfo,
    Event,
    JointState,
    Operation,
    Record,
    ScreenDetection,
    Widget,
    decode,
    encode,
    schema_text,
)

from .conftest import T0, step_entries

SAMPLES = [record for _topic, record in step_entries(3, T0)]


def test_the_samples_cover_every_record_type() -> None:
    assert {type(r) for r in SAMPLES} == set(RECORD_TYPES.values())


@pytest.mark.parametrize("record", SAMPLES, ids=lambda r: type(r).__name__)
def test_record_round_trips_through_cdr(record: Record) -> None:
    assert decode(record.ros_type, encode(record)) == record


def test_operation_without_target_round_trips_as_none() -> None:
    op = Operation(T0, 0, "scroll", 0.5, 0.8, 0.5, 0.2, "random")
    assert decode(op.ros_type, encode(op)) == op


def test_own_types_are_registered_from_the_msg_files() -> None:
    for name in (
        "Operation",
        "Widget",
        "WidgetArray",
        "ScreenDetection",
        "StepResult",
        "Event",
        "ArmCommand",
        "SimTruth",
        "TruthWidget",
        "TouchSample",
    ):
        assert f"robotest_msgs/msg/{name}" in TYPESTORE.types


def test_schema_text_embeds_every_dependency() -> None:
    text = schema_text("robotest_msgs/msg/WidgetArray")
    assert text.startswith("std_msgs/Header header\n")
    for dependency in ("std_msgs/Header", "builtin_interfaces/Time", "robotest_msgs/Widget"):
        assert f"\n{'=' * 80}\nMSG: {dependency}\n" in text


@pytest.mark.parametrize(
    ("build", "complaint"),
    [
        (lambda: Widget("w", "blob", "", ScreenBox(0, 0, 1, 1), 0.5), "kind"),
        (lambda: Widget("", "button", "", ScreenBox(0, 0, 1, 1), 0.5), "id is empty"),
        (lambda: Widget("w", "button", "", ScreenBox(0, 0, 1, 1), 1.5), "confidence"),
        (lambda: Operation(T0, 0, "poke", 0, 0, 0, 0, "s"), "kind"),
        (lambda: Operation(T0, 0, "click", 0, 0, 0, 0, "s", strategy_state="{oops"), "JSON"),
        (lambda: Operation(T0, -1, "click", 0, 0, 0, 0, "s"), "step"),
        (lambda: Operation(-5, 0, "click", 0, 0, 0, 0, "s"), "stamp_ns"),
        (lambda: ScreenDetection(T0, True, (0.0,) * 7, (0.0,) * 9, 1, 1, 0, 0, 0.5), "corners"),
        (lambda: CameraInfo(T0, "c", 640, 480, "plumb_bob", (), (1.0,) * 8), "k"),
        (lambda: JointState(T0, ("a", "b"), (1.0,)), "position"),
        (lambda: Event(T0, 0, "", "m"), "kind"),
    ],
)
def test_invalid_records_are_refused_naming_the_field(build: object, complaint: str) -> None:
    with pytest.raises(SchemaError, match=complaint):
        build()  # type: ignore[operator]


def test_undecodable_bytes_raise_schema_error() -> None:
    with pytest.raises(SchemaError, match="does not deserialize"):
        decode("robotest_msgs/msg/Operation", b"\x00\x01\x00\x00garbage")
    with pytest.raises(SchemaError, match="no robotest record"):
        decode("geometry_msgs/msg/Twist", b"")

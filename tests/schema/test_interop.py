"""Other tools read robotest sessions as they are: rosbags, mcap's ROS 2 decoder, Rerun."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import rerun as rr
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader

from robotest.schema.messages import Record

from .conftest import step_entries


def _topic_counts(entries: list[tuple[str, int, Record]]) -> Counter[str]:
    return Counter(topic for topic, _, _ in entries)


def test_rosbags_reads_every_message_from_the_embedded_definitions(
    session: Path, entries: list[tuple[str, int, Record]]
) -> None:
    decoded: Counter[str] = Counter()
    with AnyReader([session]) as reader:  # no default_typestore: only the file's own definitions
        for connection, _t, raw in reader.messages():
            msg = reader.deserialize(raw, connection.msgtype)
            assert msg.__msgtype__ == connection.msgtype  # type: ignore[attr-defined]
            decoded[connection.topic] += 1
        qos = {c.topic: c.ext.offered_qos_profiles for c in reader.connections}  # type: ignore[union-attr]
    assert decoded == _topic_counts(entries)
    assert all(len(profiles) == 1 for profiles in qos.values())


def test_rosbags_sees_the_same_field_values(session: Path) -> None:
    with AnyReader([session]) as reader:
        connection = next(c for c in reader.connections if c.topic == "/explore/operation")
        _conn, _t, raw = next(reader.messages(connections=[connection]))
        op = reader.deserialize(raw, connection.msgtype)
    expected = next(r for topic, r in step_entries(0, 0) if topic == "/explore/operation")
    assert op.kind == "input" and op.text == "Ada"  # type: ignore[attr-defined]
    assert op.target.id == "w_name"  # type: ignore[attr-defined]
    assert bytes(op.target_appearance) == expected.target_appearance  # type: ignore[attr-defined,union-attr]


def test_mcap_ros2_decodes_every_message(session: Path, entries: list[tuple[str, int, Record]]) -> None:
    decoded: Counter[str] = Counter()
    with session.open("rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for _schema, channel, _message, ros_msg in reader.iter_decoded_messages():
            assert ros_msg is not None
            decoded[channel.topic] += 1
    assert decoded == _topic_counts(entries)


def test_rerun_reads_every_message_through_its_ros2_reflection_decoder(
    session: Path, entries: list[tuple[str, int, Record]]
) -> None:
    reader = rr.chunk.McapReader(session, decoders=["ros2_reflection"])
    assert reader.info().profile == "ros2"
    rows: Counter[str] = Counter()
    for chunk in reader.stream():
        rows[str(chunk.entity_path)] += chunk.num_rows
    assert rows == _topic_counts(entries)


def test_rerun_default_decoders_read_the_file_with_metadata_and_attachments(session: Path) -> None:
    entity_paths = {str(chunk.entity_path) for chunk in rr.chunk.McapReader(session).stream()}
    assert {
        "/dut/camera/image/compressed",
        "/explore/operation",
        "/__mcap_metadata",
        "/__mcap_attachments",
    } <= entity_paths

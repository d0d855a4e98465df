"""SessionWriter and SessionReader through files in tmp_path."""

from __future__ import annotations

from pathlib import Path

import pytest
from mcap.reader import make_reader

from robotest.errors import LogFormatError, SchemaError
from robotest.schema import SCHEMA_VERSION, SessionReader, SessionWriter, topics
from robotest.schema.messages import Event, Record
from robotest.schema.session import METADATA_NAME, SessionMetadata

from .conftest import ATTACHMENTS, MS, T0, metadata, raw_session, write_session


def test_every_message_round_trips_with_topic_and_log_time(
    session: Path, entries: list[tuple[str, int, Record]]
) -> None:
    with SessionReader(session) as reader:
        got = list(reader.messages())
    assert sorted(got, key=repr) == sorted(entries, key=repr)
    assert [e.log_time_ns for e in got] == sorted(e.log_time_ns for e in got)


def test_metadata_attachments_and_summary(session: Path, entries: list[tuple[str, int, Record]]) -> None:
    with SessionReader(session) as reader:
        assert reader.metadata == metadata()
        assert reader.metadata.schema_version == SCHEMA_VERSION
        assert reader.metadata.extra["source_session_id"] == "abc123"
        assert reader.attachments() == list(ATTACHMENTS)
        assert reader.message_count == len(entries)
        assert reader.start_ns == min(t for _, t, _ in entries)
        assert reader.end_ns == max(t for _, t, _ in entries)
        assert reader.duration_ns == reader.end_ns - reader.start_ns
        infos = reader.topics()
        assert infos[topics.ARM_COMMAND].message_count == 10
        assert infos[topics.camera_image("dut")].type_name == "sensor_msgs/msg/CompressedImage"


def test_messages_by_topic_and_time_window(session: Path, entries: list[tuple[str, int, Record]]) -> None:
    start, end = T0 + 100 * MS, T0 + 300 * MS
    wanted = {topics.OPERATION, topics.step("dut")}
    with SessionReader(session) as reader:
        got = list(reader.messages(wanted, start_ns=start, end_ns=end))
        single = list(reader.messages(topics.OPERATION))
    assert got == sorted([e for e in entries if e[0] in wanted and start <= e[1] < end], key=lambda e: e[1])
    assert len(got) == 4
    assert [e.topic for e in single] == [topics.OPERATION] * 5


def test_seek_finds_the_first_message_at_or_after_a_time(tmp_path: Path) -> None:
    times = [T0 + i * 10 * MS for i in range(200)]
    path = tmp_path / "events.mcap"
    # Small chunks so the seek has an index of many chunks to search.
    write_session(
        path, [(topics.EVENTS, t, Event(t, i, "tick", "")) for i, t in enumerate(times)], chunk_size=512
    )
    with SessionReader(path) as reader:
        assert reader.chunk_count > 10
        hit = reader.seek(times[120] - 1)
        assert hit is not None and hit.log_time_ns == times[120]
        hit = reader.seek(times[120])
        assert hit is not None and hit.log_time_ns == times[120]
        assert reader.seek(times[-1] + 1) is None


def test_unknown_topic_is_refused_naming_the_topics_there(session: Path) -> None:
    with SessionReader(session) as reader, pytest.raises(LogFormatError, match="no topic /dut/stepp"):
        list(reader.messages("/dut/stepp"))


def test_close_twice_is_harmless_and_writes_after_close_are_refused(tmp_path: Path) -> None:
    writer = SessionWriter(tmp_path / "s.mcap", metadata())
    writer.write(topics.EVENTS, Event(T0, 0, "start", ""), T0)
    writer.close()
    writer.close()
    with pytest.raises(LogFormatError, match="closed"):
        writer.write(topics.EVENTS, Event(T0, 0, "late", ""), T0)
    with SessionReader(tmp_path / "s.mcap") as reader:
        assert reader.message_count == 1


def test_an_exception_inside_the_with_block_still_leaves_a_valid_log(tmp_path: Path) -> None:
    path = tmp_path / "s.mcap"
    with pytest.raises(RuntimeError), SessionWriter(path, metadata()) as writer:
        writer.write(topics.EVENTS, Event(T0, 0, "start", ""), T0)
        raise RuntimeError("recorder failed")
    with SessionReader(path) as reader:
        assert reader.message_count == 1


def test_writer_refuses_an_existing_file_unless_told(session: Path) -> None:
    with pytest.raises(LogFormatError, match="exists"):
        SessionWriter(session, metadata())
    SessionWriter(session, metadata(), overwrite=True).close()
    with SessionReader(session) as reader:
        assert reader.message_count == 0


def test_writer_refuses_records_that_do_not_fit_the_topic(tmp_path: Path) -> None:
    with SessionWriter(tmp_path / "s.mcap", metadata()) as writer:
        event = Event(T0, 0, "start", "")
        with pytest.raises(SchemaError, match="carries robotest_msgs/msg/Operation"):
            writer.write(topics.OPERATION, event, T0)
        with pytest.raises(SchemaError, match="not a ROS 2 topic name"):
            writer.write("no-slash", event, T0)
        writer.write("/custom/events", event, T0)
        with pytest.raises(SchemaError, match="-1"):
            writer.write("/custom/events", event, -1)


def test_metadata_survives_its_flat_form_and_refuses_bad_values() -> None:
    meta = metadata()
    assert SessionMetadata.from_map(meta.to_map(), "x.mcap") == meta
    assert meta.to_map()["device.dut"] == "phone_notch"
    with pytest.raises(SchemaError, match="clock"):
        metadata(clock="sundial")
    with pytest.raises(SchemaError, match="devices"):
        metadata(devices={})
    flat = meta.to_map()
    del flat["seed"]
    with pytest.raises(LogFormatError, match=r"x\.mcap.*'seed'"):
        SessionMetadata.from_map(flat, "x.mcap")


def test_a_newer_schema_version_is_refused_naming_both_versions(tmp_path: Path) -> None:
    newer = {**metadata().to_map(), "schema_version": str(SCHEMA_VERSION + 1)}
    with pytest.raises(LogFormatError, match=f"version {SCHEMA_VERSION + 1}.*version {SCHEMA_VERSION}"):
        SessionReader(raw_session(tmp_path / "new.mcap", session=newer))


def test_every_version_up_to_the_current_one_is_read(tmp_path: Path) -> None:
    for version in range(1, SCHEMA_VERSION + 1):
        flat = {**metadata().to_map(), "schema_version": str(version)}
        with SessionReader(raw_session(tmp_path / f"v{version}.mcap", session=flat)) as reader:
            assert reader.metadata.schema_version == version
            assert len(list(reader.messages())) == 1


@pytest.mark.parametrize(
    ("kwargs", "complaint"),
    [
        ({"profile": "x-custom"}, "profile is 'x-custom'"),
        ({"encoding": "json"}, "message encoding 'json'"),
        ({"session": {}}, "lacks the key"),
    ],
)
def test_foreign_files_are_refused_saying_why(
    tmp_path: Path, kwargs: dict[str, object], complaint: str
) -> None:
    path = raw_session(tmp_path / "foreign.mcap", **kwargs)  # type: ignore[arg-type]
    with pytest.raises(LogFormatError, match=complaint) as err:
        SessionReader(path)
    assert str(path) in str(err.value)


def test_a_message_that_does_not_deserialize_is_a_log_format_error(tmp_path: Path) -> None:
    path = raw_session(tmp_path / "bad.mcap", data=b"\x00\x01\x00\x00\xff")
    with SessionReader(path) as reader, pytest.raises(LogFormatError, match=f"{path}: message on /events"):
        list(reader.messages())


@pytest.mark.parametrize(
    ("content", "complaint"),
    [(b"", "empty"), (b"hello, this is not an mcap file at all", "not an MCAP"), (None, "cannot open")],
)
def test_non_logs_are_refused_with_the_path(tmp_path: Path, content: bytes | None, complaint: str) -> None:
    path = tmp_path / "x.mcap"
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(LogFormatError, match=complaint):
        SessionReader(path)


def test_a_truncated_file_points_at_recover(session: Path) -> None:
    data = session.read_bytes()
    session.write_bytes(data[: len(data) // 2])
    with pytest.raises(LogFormatError, match="robotest log recover"):
        SessionReader(session)


def test_the_log_uses_the_documented_mcap_layout(session: Path) -> None:
    with session.open("rb") as stream:
        reader = make_reader(stream)
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
        assert summary is not None
        assert {c.message_encoding for c in summary.channels.values()} == {"cdr"}
        assert {s.encoding for s in summary.schemas.values()} == {"ros2msg"}
        assert all("offered_qos_profiles" in c.metadata for c in summary.channels.values())
        assert {c.compression for c in summary.chunk_indexes} == {"zstd"}
        assert [m.name for m in reader.iter_metadata()] == [METADATA_NAME]

"""``check``, ``recover`` and ``info``, including a file cut at 60 % and a writer killed with SIGKILL."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections import Counter
from dataclasses import replace
from pathlib import Path

import pytest
from mcap.reader import make_reader
from mcap.records import Channel, Chunk, Message
from mcap.stream_reader import StreamReader, breakup_chunk
from rosbags.highlevel import AnyReader

from robotest.errors import LogFormatError
from robotest.schema import SessionReader, check, info, recover, topics
from robotest.schema.messages import Event, Operation, Record, StepResult, schema_text

from .conftest import MS, T0, metadata, raw_session, session_entries, write_session

RawMessage = tuple[str, int, bytes]


def _raw_messages(path: Path) -> Counter[RawMessage]:
    with path.open("rb") as stream:
        return Counter((c.topic, m.log_time, m.data) for _s, c, m in make_reader(stream).iter_messages())


def _messages_of_complete_chunks(path: Path, cut: int) -> Counter[RawMessage]:
    """Messages of the chunks that end within the first ``cut`` bytes of the intact file at ``path``."""
    found: Counter[RawMessage] = Counter()
    topic_of: dict[int, str] = {}
    with path.open("rb") as stream:
        for record in StreamReader(stream, emit_chunks=True).records:
            if not isinstance(record, Chunk):
                continue
            inner = breakup_chunk(record)
            topic_of.update({r.id: r.topic for r in inner if isinstance(r, Channel)})
            if stream.tell() <= cut:
                found.update(
                    (topic_of[m.channel_id], m.log_time, m.data) for m in inner if isinstance(m, Message)
                )
    return found


def test_a_valid_session_has_no_problems_and_info_describes_it(
    session: Path, entries: list[tuple[str, int, Record]]
) -> None:
    assert check(session) == []
    summary = info(session)
    assert summary.message_count == len(entries)
    assert summary.size_bytes == session.stat().st_size
    assert summary.topics[topics.OPERATION].message_count == 5
    assert summary.attachments == ("rig.toml",)
    assert summary.duration_ns == max(t for _, t, _ in entries) - T0


def test_check_reports_backward_times_and_broken_steps(tmp_path: Path) -> None:
    base = [e for e in session_entries(3) if e[0] in {topics.OPERATION, topics.step("dut"), topics.EVENTS}]
    op = next(r for _, _, r in base if isinstance(r, Operation))
    result = next(r for _, _, r in base if isinstance(r, StepResult))
    late = T0 + 900 * MS
    broken = [
        *base,
        (topics.EVENTS, T0, Event(T0, 0, "late", "")),  # goes back in time on /events
        (topics.step("dut"), late, replace(result, stamp_ns=late, step=7)),  # no operation
        (topics.OPERATION, late, replace(op, stamp_ns=late, step=1, kind="click")),  # step goes back
        (topics.step("ref"), T0 + 200 * MS, replace(result, stamp_ns=T0 + 200 * MS, step=2)),  # before its op
        (topics.step("ref"), late + 1, replace(result, stamp_ns=late + 1, step=2, operation_kind="click")),
    ]
    problems = [str(p) for p in check(write_session(tmp_path / "broken.mcap", broken))]
    assert problems == [
        "/explore/operation: operation step 1 at 1700000000900000000 ns does not follow step 2",
        "/events: 1 log time(s) go backwards, first: 1700000000000000000 ns after 1700000000208000000 ns",
        "/dut/step: step result 7 at 1700000000900000000 ns has no operation",
        "/ref/step: step result 2 at 1700000000200000000 ns precedes its operation at 1700000000203000000 ns",
        "/ref/step: step result 2 has operation_kind click, operation 2 has kind input",
    ]


def test_check_reports_a_truncated_file_as_one_problem(session: Path) -> None:
    data = session.read_bytes()
    session.write_bytes(data[: len(data) * 6 // 10])
    problems = check(session)
    assert len(problems) == 1
    assert "recover" in str(problems[0])


def test_a_file_cut_at_60_percent_recovers_every_message_of_its_complete_chunks(tmp_path: Path) -> None:
    intact = write_session(tmp_path / "intact.mcap", session_entries(30), chunk_size=8 * 1024)
    data = intact.read_bytes()
    cut = len(data) * 6 // 10
    damaged = tmp_path / "cut.mcap"
    damaged.write_bytes(data[:cut])
    expected = _messages_of_complete_chunks(intact, cut)
    assert 0 < sum(expected.values()) < sum(_raw_messages(intact).values())

    report = recover(damaged, tmp_path / "recovered.mcap")
    recovered = tmp_path / "recovered.mcap"
    assert report.messages == sum(expected.values())
    assert report.session_metadata and report.attachments == 1
    assert report.bytes_read <= cut < report.input_size + 1
    assert "damaged or incomplete" in report.stopped_because
    assert _raw_messages(recovered) == expected
    assert check(recovered) == []
    with AnyReader([recovered]) as reader:
        assert (
            sum(1 for c, _t, raw in reader.messages() if reader.deserialize(raw, c.msgtype))
            == report.messages
        )
    with SessionReader(recovered) as session:
        assert session.attachments()[0].name == "rig.toml"


def test_recovering_an_intact_file_keeps_everything(session: Path, tmp_path: Path) -> None:
    report = recover(session, tmp_path / "copy.mcap")
    assert report.stopped_because == "end of file"
    assert _raw_messages(tmp_path / "copy.mcap") == _raw_messages(session)


def test_recover_refuses_non_mcap_input_and_its_own_output(tmp_path: Path, session: Path) -> None:
    junk = tmp_path / "junk.bin"
    junk.write_bytes(b"definitely not mcap")
    with pytest.raises(LogFormatError, match="no complete MCAP header"):
        recover(junk, tmp_path / "out.mcap")
    with pytest.raises(LogFormatError, match="different output"):
        recover(session, session)


_KILLED_WRITER = """
import sys, time
from robotest.schema import SessionWriter, topics
from robotest.schema.messages import CompressedImage
from tests.schema.conftest import metadata, small_jpeg
frame = small_jpeg(0)
with SessionWriter(sys.argv[1], metadata(clock="wall")) as writer:
    for i in range(100_000):
        t = time.time_ns()
        writer.write(topics.camera_image("dut"), CompressedImage(t, "dut_camera", frame), t)
        print(i, t, flush=True)
        time.sleep(0.01)
"""


def test_sigkill_loses_at_most_the_last_second(tmp_path: Path) -> None:
    path = tmp_path / "killed.mcap"
    root = Path(__file__).parents[2]
    env = {**os.environ, "PYTHONPATH": str(root)}
    child = subprocess.Popen(
        [sys.executable, "-c", _KILLED_WRITER, str(path)],
        stdout=subprocess.PIPE,
        text=True,
        cwd=root,
        env=env,
    )
    assert child.stdout is not None
    child.stdout.readline()  # the writer is running
    time.sleep(2.5)
    killed_ns = time.time_ns()
    child.send_signal(signal.SIGKILL)
    written = [tuple(map(int, line.split())) for line in child.stdout.read().splitlines()]
    child.wait()
    old_enough = {t for _i, t in written if t <= killed_ns - 1_000_000_000}
    assert len(old_enough) > 50

    report = recover(path, tmp_path / "recovered.mcap")
    with SessionReader(tmp_path / "recovered.mcap") as reader:
        saved = {entry.log_time_ns for entry in reader.messages()}
    assert old_enough <= saved
    assert report.messages == len(saved)


def test_check_lists_every_problem_of_a_foreign_file_one_per_line(tmp_path: Path) -> None:
    flat = {**metadata().to_map(), "schema_version": "99"}
    path = raw_session(
        tmp_path / "foreign.mcap", profile="x-custom", encoding="json", session=flat, qos="- nope"
    )
    problems = [str(p) for p in check(path)]
    assert problems[0] == "file: MCAP profile is 'x-custom', expected 'ros2' (not a ROS 2 session log)"
    assert "/events: message encoding 'json', expected 'cdr'" in problems
    assert any(p.startswith("/events: offered_qos_profiles is not a list") for p in problems)
    assert any(p.startswith("metadata: written with schema version 99, newer than") for p in problems)
    assert len(problems) == 4


def test_check_reports_embedded_definitions_that_differ_from_robotests(tmp_path: Path) -> None:
    drifted = schema_text("robotest_msgs/msg/Event").replace("string data\n", "string data\nuint8 extra\n", 1)
    path = raw_session(tmp_path / "drift.mcap", definition=drifted)
    assert [str(p) for p in check(path)] == [
        "/events: embedded definitions differ from robotest's: robotest_msgs/msg/Event"
    ]


def test_check_reports_messages_that_do_not_deserialize(tmp_path: Path) -> None:
    path = raw_session(tmp_path / "bad.mcap", data=b"\x00\x01\x00\x00\xff")
    problems = [str(p) for p in check(path)]
    assert len(problems) == 1
    assert problems[0].startswith(f"/events: 1 message(s) do not deserialize, first at {T0} ns: ")

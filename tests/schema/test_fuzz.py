"""Damaged input gives either a clean read or LogFormatError, nothing else."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from mcap.writer import MCAP0_MAGIC

from robotest.errors import LogFormatError
from robotest.schema import SessionReader, check, recover, topics
from robotest.schema.messages import Event, Record, TouchSample

from .conftest import MS, T0, write_session


def read_everything(path: Path) -> int:
    """Open, list and decode everything a reader offers; the number of messages read."""
    with SessionReader(path) as reader:
        reader.topics()
        reader.attachments()
        return sum(1 for _ in reader.messages())


def outcome(path: Path) -> int | None:
    """Messages read, or None for a LogFormatError; any other exception fails the test."""
    try:
        return read_everything(path)
    except LogFormatError:
        return None


@pytest.fixture(scope="module")
def small_log(tmp_path_factory: pytest.TempPathFactory) -> bytes:
    entries: list[tuple[str, int, Record]] = [
        (topics.EVENTS, T0, Event(T0, 0, "start", "m")),
        (topics.sim_touch("dut"), T0 + MS, TouchSample(T0 + MS, 0.5, 0.9, True)),
        (topics.EVENTS, T0 + 2 * MS, Event(T0 + 2 * MS, 0, "crash", "gone")),
    ]
    path = write_session(tmp_path_factory.mktemp("fuzz") / "small.mcap", entries, chunk_size=64)
    return path.read_bytes()


def test_every_truncation_point_reads_cleanly_or_raises_log_format_error(
    small_log: bytes, tmp_path: Path
) -> None:
    path = tmp_path / "cut.mcap"
    header_end = len(MCAP0_MAGIC) + 9 + int.from_bytes(small_log[9:17], "little")  # opcode, length, body
    results = []
    for size in range(len(small_log) + 1):
        path.write_bytes(small_log[:size])
        results.append(outcome(path))
        problems = check(path)  # never raises; a cut file always has problems
        assert (problems == []) == (size == len(small_log))
        try:
            recover(path, tmp_path / "recovered.mcap")
        except LogFormatError:
            assert size < header_end  # only when not even the header survived
    assert results[-1] == 3
    assert results[:-1] == [None] * len(small_log)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.binary(max_size=2048))
def test_random_bytes_raise_log_format_error(tmp_path: Path, data: bytes) -> None:
    path = tmp_path / "random.mcap"
    for content in (data, MCAP0_MAGIC + data, MCAP0_MAGIC + data + MCAP0_MAGIC):
        path.write_bytes(content)
        outcome(path)
        check(path)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.data())
def test_corrupted_bytes_in_a_valid_log_read_cleanly_or_raise_log_format_error(
    small_log: bytes, tmp_path: Path, data: st.DataObject
) -> None:
    damaged = bytearray(small_log)
    for _ in range(data.draw(st.integers(1, 8))):
        damaged[data.draw(st.integers(0, len(damaged) - 1))] = data.draw(st.integers(0, 255))
    path = tmp_path / "damaged.mcap"
    path.write_bytes(bytes(damaged))
    outcome(path)
    check(path)

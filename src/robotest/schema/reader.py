"""Reading a session log: typed records by topic and time window, seeking through the index.

Every failure — not an MCAP, truncated, unfinished, foreign encodings, a newer schema version, a
message that does not deserialize — is a :class:`~robotest.errors.LogFormatError` naming the file
and what is wrong. Messages are deserialized with the definitions embedded in the file itself, as
rosbags and mcap's decoders do.

Schema version history (``robotest.schema.SCHEMA_VERSION``; the reader reads every version up to
the current one and refuses newer files, naming both versions):

1. robotest 0.1: MCAP profile ``ros2``, CDR channels with ``ros2msg`` schemas, topics of
   :mod:`robotest.schema.topics`, ``robotest_msgs`` Operation, Widget, WidgetArray,
   ScreenDetection, StepResult, Event, ArmCommand, SimTruth, TruthWidget, TouchSample, and the
   ``robotest.session`` metadata record (:class:`~robotest.schema.session.SessionMetadata`).
"""

from __future__ import annotations

import functools
import os
from collections.abc import Iterable, Iterator
from pathlib import Path
from types import TracebackType
from typing import IO, Any, NamedTuple, Self, TypeVar

import yaml
from mcap.reader import SeekingReader
from mcap.records import Channel, Header, Schema
from mcap.summary import Summary
from mcap.well_known import MessageEncoding, Profile, SchemaEncoding
from mcap.writer import MCAP0_MAGIC
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from robotest.errors import LogFormatError, SchemaError
from robotest.schema import topics as topic_names
from robotest.schema.messages import RECORD_TYPES, Record, decode
from robotest.schema.session import METADATA_NAME, SCHEMA_VERSION, Attachment, SessionMetadata

R = TypeVar("R")

_QOS_KEYS = frozenset({"history", "depth", "reliability", "durability", "deadline", "lifespan", "liveliness"})


class TopicInfo(NamedTuple):
    type_name: str  # ROS 2 type, e.g. "sensor_msgs/msg/CompressedImage"
    message_count: int


class LogEntry(NamedTuple):
    topic: str
    log_time_ns: int
    record: Record


# ---- building blocks shared with robotest.schema.integrity ----------------------------------


def open_indexed(path: Path) -> tuple[IO[bytes], SeekingReader, Header, Summary]:
    """Open an MCAP file through its index; the caller closes the returned file."""
    try:
        size = path.stat().st_size
        stream = path.open("rb")
    except OSError as err:
        raise LogFormatError(f"{path}: cannot open the session log: {err.strerror}") from err
    try:
        if size == 0:
            raise LogFormatError(f"{path}: the file is empty (0 bytes), not a session log")
        if stream.read(len(MCAP0_MAGIC)) != MCAP0_MAGIC:
            raise LogFormatError(f"{path}: not an MCAP file (it does not start with the MCAP magic)")
        stream.seek(-min(size, len(MCAP0_MAGIC)), os.SEEK_END)
        if size < 2 * len(MCAP0_MAGIC) or stream.read() != MCAP0_MAGIC:
            raise LogFormatError(
                f"{path}: the file does not end with the MCAP magic: the recording was cut short "
                f"(truncated or unfinished); run `robotest log recover {path} OUT.mcap`"
            )
        try:
            stream.seek(0)
            # No record can be longer than the file, which keeps corrupt lengths from allocating.
            reader = SeekingReader(stream, record_size_limit=size)
            header = reader.get_header()
            summary = reader.get_summary()
        except Exception as err:  # mcap raises assorted errors (struct, EOF, value) on damaged bytes
            raise LogFormatError(
                f"{path}: the MCAP header or index is unreadable ({err!r}); the file is damaged: "
                f"run `robotest log recover {path} OUT.mcap` to salvage its complete chunks"
            ) from err
        if summary is None or summary.statistics is None:
            raise LogFormatError(
                f"{path}: the MCAP file has no summary (index and statistics); "
                f"run `robotest log recover {path} OUT.mcap`"
            )
    except BaseException:
        stream.close()
        raise
    return stream, reader, header, summary


def header_problems(header: Header) -> list[str]:
    if header.profile != Profile.ROS2:
        return [f"MCAP profile is {header.profile!r}, expected {Profile.ROS2!r} (not a ROS 2 session log)"]
    return []


def channel_problems(channel: Channel, schema: Schema | None) -> list[str]:
    """What is wrong with one channel's encodings, type and QoS metadata, one line each."""
    topic = channel.topic
    problems = []
    if channel.message_encoding != MessageEncoding.CDR:
        problems.append(
            f"{topic}: message encoding {channel.message_encoding!r}, expected {MessageEncoding.CDR!r}"
        )
    if schema is None:
        return [*problems, f"{topic}: no schema; every robotest channel embeds its ros2msg definition"]
    if schema.encoding != SchemaEncoding.ROS2:
        problems.append(f"{topic}: schema encoding {schema.encoding!r}, expected {SchemaEncoding.ROS2!r}")
    if schema.name not in RECORD_TYPES:
        problems.append(f"{topic}: type {schema.name!r} is not a robotest log type")
    expected = topic_names.expected_type(topic)
    if expected is not None and expected != schema.name:
        problems.append(f"{topic}: carries {schema.name}, but this topic is defined as {expected}")
    problems.extend(_qos_problems(channel))
    return problems


def _qos_problems(channel: Channel) -> list[str]:
    text = channel.metadata.get("offered_qos_profiles")
    if text is None:
        return [f"{channel.topic}: channel metadata lacks 'offered_qos_profiles'"]
    complaint = _qos_complaint(text)
    return [] if complaint is None else [f"{channel.topic}: {complaint}"]


@functools.lru_cache(maxsize=64)
def _qos_complaint(text: str) -> str | None:
    """What is wrong with an offered_qos_profiles text (cached: every channel of a file has the same)."""
    try:
        profiles = yaml.safe_load(text)
    except yaml.YAMLError as err:
        return f"offered_qos_profiles is not YAML ({err})"
    if not isinstance(profiles, list) or not all(
        isinstance(p, dict) and p.keys() >= _QOS_KEYS for p in profiles
    ):
        return f"offered_qos_profiles is not a list of QoS profiles with {sorted(_QOS_KEYS)}"
    return None


def read_metadata(reader: SeekingReader, path: Path) -> SessionMetadata:
    """The session metadata record, refusing schema versions newer than this reader's."""
    try:
        records = [m for m in reader.iter_metadata() if m.name == METADATA_NAME]
    except Exception as err:  # a damaged metadata record or index
        raise LogFormatError(f"{path}: the metadata records are unreadable ({err!r})") from err
    if not records:
        raise LogFormatError(f"{path}: no {METADATA_NAME!r} metadata record; not a robotest session log")
    flat = records[0].metadata
    if "schema_version" not in flat:
        raise LogFormatError(f"{path}: metadata {METADATA_NAME!r} lacks the key 'schema_version'")
    try:
        version = int(flat.get("schema_version", ""))
    except ValueError:
        raise LogFormatError(
            f"{path}: metadata schema_version = {flat.get('schema_version')!r} is not an integer"
        ) from None
    if version > SCHEMA_VERSION:
        raise LogFormatError(
            f"{path}: written with schema version {version}, newer than this robotest's version "
            f"{SCHEMA_VERSION}; upgrade robotest to read it"
        )
    if version < 1:
        raise LogFormatError(f"{path}: schema version {version} does not exist (versions start at 1)")
    return SessionMetadata.from_map(flat, str(path))


def embedded_definitions(schemas: Iterable[Schema]) -> dict[str, Any]:
    """Type name -> rosbags field definitions parsed from the ``ros2msg`` schemas of a file."""
    definitions: dict[str, Any] = {}
    for schema in schemas:
        definitions.update(get_types_from_msg(schema.data.decode(), schema.name))
    return definitions


def embedded_typestore(schemas: Iterable[Schema], path: Path) -> Typestore:
    """A typestore holding exactly the definitions embedded in the file."""
    try:
        return _typestore_for(tuple(sorted((s.name, s.data.decode()) for s in schemas)))
    except Exception as err:  # rosbags' parser and code generator raise several error types on odd text
        raise LogFormatError(f"{path}: an embedded message definition does not parse: {err!r}") from err


@functools.lru_cache(maxsize=16)
def _typestore_for(definitions: tuple[tuple[str, str], ...]) -> Typestore:
    # Cached: building one costs ~10 ms and the sessions of one robotest version all embed the same.
    store = get_typestore(Stores.EMPTY)
    for name, text in definitions:
        store.register(get_types_from_msg(text, name))
    return store


# ---- the reader -------------------------------------------------------------------------------


class SessionReader:
    """Reads one session log; use as a context manager."""

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self._file, self._mcap, header, self._summary = open_indexed(self.path)
        try:
            problems = header_problems(header)
            for channel in self._summary.channels.values():
                problems += channel_problems(channel, self._summary.schemas.get(channel.schema_id))
            if problems:
                raise LogFormatError(f"{self.path}: " + "; ".join(problems))
            self.metadata = read_metadata(self._mcap, self.path)
            self._typestore = embedded_typestore(self._summary.schemas.values(), self.path)
        except BaseException:
            self._file.close()
            raise
        self._types = {
            channel.id: self._summary.schemas[channel.schema_id].name
            for channel in self._summary.channels.values()
        }

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()

    def close(self) -> None:
        self._file.close()

    def topics(self) -> dict[str, TopicInfo]:
        """Topic name -> its type and message count, sorted by topic."""
        counts = self._statistics.channel_message_counts
        return {
            channel.topic: TopicInfo(self._types[channel.id], counts.get(channel.id, 0))
            for channel in sorted(self._summary.channels.values(), key=lambda c: c.topic)
        }

    @property
    def message_count(self) -> int:
        return int(self._statistics.message_count)

    @property
    def chunk_count(self) -> int:
        return len(self._summary.chunk_indexes)

    @property
    def start_ns(self) -> int:
        """Log time of the first message (0 for an empty session)."""
        return int(self._statistics.message_start_time)

    @property
    def end_ns(self) -> int:
        """Log time of the last message (0 for an empty session)."""
        return int(self._statistics.message_end_time)

    @property
    def duration_ns(self) -> int:
        return self.end_ns - self.start_ns

    def messages(
        self,
        topics: str | Iterable[str] | None = None,
        start_ns: int | None = None,
        end_ns: int | None = None,
    ) -> Iterator[LogEntry]:
        """Records in log-time order, from ``start_ns`` (inclusive) to ``end_ns`` (exclusive).

        Only the chunks that overlap the window are read (the index says which), so starting late
        in a long session costs nothing for the part skipped.
        """
        wanted = self._wanted_topics(topics)
        try:
            for _schema, channel, message in self._mcap.iter_messages(
                topics=wanted, starting_at=start_ns, ending_before=end_ns
            ):
                yield LogEntry(
                    channel.topic, message.log_time, self._decode(channel, message.data, message.log_time)
                )
        except LogFormatError:
            raise
        except Exception as err:  # a chunk the index points at is damaged
            raise LogFormatError(f"{self.path}: a chunk of the data section is unreadable ({err!r})") from err

    def records(
        self, topic: str, kind: type[R], start_ns: int | None = None, end_ns: int | None = None
    ) -> Iterator[R]:
        """The records of one topic, typed: ``reader.records(topics.step("dut"), StepResult)``. A topic
        the session lacks yields nothing; one that holds another type is a LogFormatError."""
        if topic not in self.topics():
            return
        for entry in self.messages([topic], start_ns, end_ns):
            if not isinstance(entry.record, kind):
                found = type(entry.record).__name__
                raise LogFormatError(f"{self.path}: topic {topic} holds {found}, expected {kind.__name__}")
            yield entry.record

    def seek(self, time_ns: int, topics: str | Iterable[str] | None = None) -> LogEntry | None:
        """The first message at or after ``time_ns`` (of ``topics``), or ``None`` if there is none."""
        return next(self.messages(topics, start_ns=time_ns), None)

    def attachments(self) -> list[Attachment]:
        """Every attached file, in the order written."""
        try:
            return [Attachment(a.name, a.data, a.media_type) for a in self._mcap.iter_attachments()]
        except Exception as err:  # a damaged attachment record
            raise LogFormatError(f"{self.path}: an attachment is unreadable ({err!r})") from err

    @property
    def _statistics(self) -> Any:
        return self._summary.statistics

    def _wanted_topics(self, topics: str | Iterable[str] | None) -> list[str] | None:
        if topics is None:
            return None
        wanted = [topics] if isinstance(topics, str) else list(topics)
        known = {channel.topic for channel in self._summary.channels.values()}
        if missing := sorted(set(wanted) - known):
            raise LogFormatError(
                f"{self.path}: no topic {', '.join(missing)} in this session (has {sorted(known)})"
            )
        return wanted

    def _decode(self, channel: Channel, data: bytes, log_time_ns: int) -> Record:
        try:
            return decode(self._types[channel.id], data, self._typestore)
        except SchemaError as err:
            raise LogFormatError(
                f"{self.path}: message on {channel.topic} at {log_time_ns} ns: {err}"
            ) from err

"""``robotest log info|check|recover``: describe, validate and salvage session logs."""

from __future__ import annotations

import os
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mcap.records import Attachment as McapAttachment
from mcap.records import Channel, Chunk, Header, Message, Metadata, Schema
from mcap.stream_reader import StreamReader, breakup_chunk
from mcap.writer import CompressionType, Writer
from rosbags.typesys.store import Typestore

from robotest import __version__
from robotest.errors import LogFormatError, SchemaError
from robotest.schema.messages import RECOVERY_STRATEGY, TYPESTORE, Operation, StepResult, decode
from robotest.schema.reader import (
    SessionReader,
    TopicInfo,
    channel_problems,
    embedded_definitions,
    embedded_typestore,
    header_problems,
    open_indexed,
    read_metadata,
)
from robotest.schema.session import METADATA_NAME, SessionMetadata


@dataclass(frozen=True)
class SessionInfo:
    path: Path
    size_bytes: int
    metadata: SessionMetadata
    topics: dict[str, TopicInfo]
    message_count: int
    chunk_count: int
    start_ns: int
    end_ns: int
    attachments: tuple[str, ...]

    @property
    def duration_ns(self) -> int:
        return self.end_ns - self.start_ns


def info(path: str | os.PathLike[str]) -> SessionInfo:
    """Topics, counts, time span, metadata and size of a session log."""
    with SessionReader(path) as reader:
        return SessionInfo(
            path=reader.path,
            size_bytes=reader.path.stat().st_size,
            metadata=reader.metadata,
            topics=reader.topics(),
            message_count=reader.message_count,
            chunk_count=reader.chunk_count,
            start_ns=reader.start_ns,
            end_ns=reader.end_ns,
            attachments=tuple(a.name for a in reader.attachments()),
        )


# ---- check ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a session log; ``where`` is a topic, ``file`` or ``metadata``."""

    where: str
    what: str

    def __str__(self) -> str:
        return f"{self.where}: {self.what}"


def check(path: str | os.PathLike[str]) -> list[Problem]:
    """Every problem found in a session log (empty when it is valid): profile, encodings, schemas,
    schema version, decodability, monotonic log times per topic, and step integrity (every
    StepResult follows the Operation of its step, steps increase)."""
    path = Path(path)
    try:
        stream, reader, header, summary = open_indexed(path)
    except LogFormatError as err:
        return [Problem("file", str(err).removeprefix(f"{path}: "))]
    with stream:
        problems = [Problem("file", p) for p in header_problems(header)]
        for channel in summary.channels.values():
            schema = summary.schemas.get(channel.schema_id)
            problems += [
                Problem(channel.topic, p.removeprefix(f"{channel.topic}: "))
                for p in channel_problems(channel, schema)
            ]
        try:
            read_metadata(reader, path)
        except LogFormatError as err:
            problems.append(Problem("metadata", str(err).removeprefix(f"{path}: ")))
        problems += _definition_problems(summary.schemas.values(), summary.channels.values())
        if problems:  # messages of a malformed file would only repeat the same complaints
            return problems
        audit = _MessageAudit(summary.schemas, embedded_typestore(summary.schemas.values(), path))
        try:
            for _schema, channel, message in reader.iter_messages(log_time_order=False):
                audit.see(channel, message)
        except Exception as err:  # a damaged chunk the index points at
            return [*audit.problems(), Problem("file", f"the data section is unreadable ({err!r})")]
        return audit.problems()


def _definition_problems(schemas: Iterable[Schema], channels: Iterable[Channel]) -> list[Problem]:
    """Embedded definitions that differ from robotest's own for the same type."""
    problems = []
    topic_of = {c.schema_id: c.topic for c in channels}
    for schema in schemas:
        where = topic_of.get(schema.id, f"schema {schema.name}")
        try:
            embedded = embedded_definitions([schema])
        except Exception as err:  # rosbags' parser raises several error types
            problems.append(Problem(where, f"embedded definition of {schema.name} does not parse ({err})"))
            continue
        differing = sorted(
            name
            for name, fields in embedded.items()
            if name in TYPESTORE.fielddefs and TYPESTORE.fielddefs[name] != fields
        )
        if differing:
            problems.append(
                Problem(where, f"embedded definitions differ from robotest's: {', '.join(differing)}")
            )
    return problems


class _MessageAudit:
    """Checks messages one at a time, in file order, keeping only what step integrity needs."""

    def __init__(self, schemas: dict[int, Schema], typestore: Typestore) -> None:
        self._schemas = schemas
        self._typestore = typestore
        self._last_time: dict[str, int] = {}
        # Repeated faults of one kind on one topic become one line: (count, first occurrence).
        self._backwards: dict[str, tuple[int, str]] = {}
        self._undecodable: dict[str, tuple[int, str]] = {}
        self._operations: dict[int, tuple[int, str]] = {}  # step -> (log time, kind) of its first operation
        self._results: list[tuple[str, int, int, str]] = []  # topic, log time, step, operation kind
        self._step_problems: list[Problem] = []
        self._last_step = -1

    def see(self, channel: Channel, message: Message) -> None:
        topic, t = channel.topic, message.log_time
        last = self._last_time.get(topic, t)
        if t < last:
            _count(self._backwards, topic, f"{t} ns after {last} ns")
        self._last_time[topic] = max(t, last)
        try:
            record = decode(self._schemas[channel.schema_id].name, message.data, self._typestore)
        except SchemaError as err:
            _count(self._undecodable, topic, f"at {t} ns: {err}")
            return
        if isinstance(record, Operation) and record.strategy != RECOVERY_STRATEGY:
            if record.step <= self._last_step:
                self._step_problems.append(
                    Problem(
                        topic,
                        f"operation step {record.step} at {t} ns does not follow step {self._last_step}",
                    )
                )
            self._last_step = max(self._last_step, record.step)
            self._operations.setdefault(record.step, (t, record.kind))
        elif isinstance(record, StepResult):
            self._results.append((topic, t, record.step, record.operation_kind))

    def problems(self) -> list[Problem]:
        undecodable = [
            Problem(topic, f"{n} message(s) do not deserialize, first {first}")
            for topic, (n, first) in self._undecodable.items()
        ]
        backwards = [
            Problem(topic, f"{n} log time(s) go backwards, first: {first}")
            for topic, (n, first) in self._backwards.items()
        ]
        problems = [*undecodable, *self._step_problems, *backwards]
        for topic, t, step, kind in self._results:
            found = self._operations.get(step)
            if found is None:
                problems.append(Problem(topic, f"step result {step} at {t} ns has no operation"))
            elif found[1] != kind:
                problems.append(
                    Problem(
                        topic,
                        f"step result {step} has operation_kind {kind}, operation {step} has kind {found[1]}",
                    )
                )
            elif found[0] > t:
                problems.append(
                    Problem(topic, f"step result {step} at {t} ns precedes its operation at {found[0]} ns")
                )
        return problems


def _count(faults: dict[str, tuple[int, str]], topic: str, description: str) -> None:
    count, first = faults.get(topic, (0, description))
    faults[topic] = (count + 1, first)


# ---- recover ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class RecoverReport:
    """What :func:`recover` salvaged, and why reading the damaged file stopped."""

    messages: int
    chunks: int
    attachments: int
    metadata_records: int
    session_metadata: bool  # whether the robotest.session record was among them
    bytes_read: int  # of the input, up to the end of the last complete record
    input_size: int
    stopped_because: str  # "end of file" for an intact input

    def __str__(self) -> str:
        return (
            f"saved {self.messages} messages in {self.chunks} chunks, {self.attachments} attachments, "
            f"{self.metadata_records} metadata records; read {self.bytes_read} of {self.input_size} bytes "
            f"({self.stopped_because})"
        )


def recover(in_path: str | os.PathLike[str], out_path: str | os.PathLike[str]) -> RecoverReport:
    """Rebuild an indexed session log from a truncated or unfinished one: every schema, channel,
    metadata record, attachment and message of every complete chunk, byte for byte."""
    src, dst = Path(in_path), Path(out_path)
    if src.resolve() == dst.resolve():
        raise LogFormatError(f"{src}: recover needs a different output path")
    try:
        size = src.stat().st_size
        stream = src.open("rb")
    except OSError as err:
        raise LogFormatError(f"{src}: cannot open: {err.strerror}") from err
    with stream:
        # No record can be longer than the file, which keeps corrupt lengths from allocating.
        records = StreamReader(stream, emit_chunks=True, validate_crcs=True, record_size_limit=size).records
        try:
            first = next(records)
        except Exception as err:
            raise LogFormatError(f"{src}: no complete MCAP header, nothing to recover ({err!r})") from err
        if not isinstance(first, Header):
            raise LogFormatError(f"{src}: the MCAP file does not start with a header record")
        try:
            out = dst.open("wb")
        except OSError as err:
            raise LogFormatError(f"{dst}: cannot create: {err.strerror}") from err
        with out:
            writer = Writer(out, compression=CompressionType.ZSTD)
            writer.start(profile=first.profile, library=f"robotest/{__version__} recover")
            salvage = _Salvage(writer)
            bytes_read, stopped = stream.tell(), "end of file"
            try:
                for record in records:
                    salvage.add(record)
                    bytes_read = stream.tell()
            except Exception as err:  # mcap raises EOF, struct, CRC, zstd errors on a cut or torn record
                stopped = f"stopped at a damaged or incomplete record: {err!r}"
            writer.finish()  # type: ignore[no-untyped-call]
    return RecoverReport(
        messages=salvage.messages,
        chunks=salvage.chunks,
        attachments=salvage.attachments,
        metadata_records=salvage.metadata_records,
        session_metadata=salvage.session_metadata,
        bytes_read=bytes_read,
        input_size=size,
        stopped_because=stopped,
    )


class _Salvage:
    """Copies records into a fresh writer, renumbering schemas and channels as the writer assigns."""

    def __init__(self, writer: Writer) -> None:
        self._writer = writer
        self._schemas: dict[int, int] = {0: 0}
        self._channels: dict[int, int] = {}
        self.messages = self.chunks = self.attachments = self.metadata_records = 0
        self.session_metadata = False

    def add(self, record: Any) -> None:
        if isinstance(record, Chunk):
            # Expand the whole chunk first: a chunk that fails its CRC contributes nothing.
            inner = breakup_chunk(record, validate_crc=True)
            for item in inner:
                self._add_plain(item)
            self.chunks += 1
        else:
            self._add_plain(record)

    def _add_plain(self, record: Any) -> None:
        writer = self._writer
        if isinstance(record, Schema) and record.id not in self._schemas:
            self._schemas[record.id] = writer.register_schema(record.name, record.encoding, record.data)
        elif isinstance(record, Channel) and record.id not in self._channels:
            self._channels[record.id] = writer.register_channel(
                record.topic, record.message_encoding, self._schemas[record.schema_id], record.metadata
            )
        elif isinstance(record, Message):
            writer.add_message(
                self._channels[record.channel_id],
                record.log_time,
                record.data,
                record.publish_time,
                record.sequence,
            )
            self.messages += 1
        elif isinstance(record, McapAttachment):
            writer.add_attachment(
                record.create_time, record.log_time, record.name, record.media_type, record.data
            )
            self.attachments += 1
        elif isinstance(record, Metadata):
            writer.add_metadata(record.name, record.metadata)
            self.metadata_records += 1
            self.session_metadata |= record.name == METADATA_NAME

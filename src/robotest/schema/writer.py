"""Writing a session log: one MCAP file, ROS 2 profile, CDR messages, zstd chunks.

Each topic becomes a channel on its first write, with the ``ros2msg`` schema of its record type
and the ``offered_qos_profiles`` that rosbag2 and rosbags expect. A background thread closes the
open chunk every ``flush_interval_s`` (the mcap writer alone only closes chunks by size), so a
recorder killed with SIGKILL loses at most the last ``flush_interval_s`` of messages; the rest is
salvaged by :func:`robotest.schema.integrity.recover`.
"""

from __future__ import annotations

import os
import re
import threading
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from types import TracebackType
from typing import Self

import yaml
from mcap.well_known import MessageEncoding, Profile, SchemaEncoding
from mcap.writer import CompressionType, Writer

from robotest import __version__
from robotest.errors import LogFormatError, SchemaError
from robotest.schema import topics
from robotest.schema.messages import RECORD_TYPES, Record, encode, schema_text
from robotest.schema.session import METADATA_NAME, Attachment, SessionMetadata

# One QoS profile for every channel, in the YAML form rosbag2 stores per topic (names as in its
# metadata version 9; zero durations mean "unspecified", i.e. infinite).
OFFERED_QOS_PROFILES = yaml.safe_dump(
    [
        {
            "history": "keep_last",
            "depth": 10,
            "reliability": "reliable",
            "durability": "volatile",
            "deadline": {"sec": 0, "nsec": 0},
            "lifespan": {"sec": 0, "nsec": 0},
            "liveliness": "automatic",
            "liveliness_lease_duration": {"sec": 0, "nsec": 0},
            "avoid_ros_namespace_conventions": False,
        }
    ],
    sort_keys=False,
)

_TOPIC_NAME = re.compile(r"(/[A-Za-z_][A-Za-z0-9_]*)+")

DEFAULT_CHUNK_SIZE = 1 << 20
DEFAULT_FLUSH_INTERVAL_S = 0.5


class SessionWriter:
    """Writes one session log; use as a context manager. ``close()`` may be called any number of times.

    ``write`` may be called from several threads; ``close`` must not race with other calls.

    The periodic flush hands chunks to the OS, which keeps them through a crash of the process. With
    ``fsync`` each periodic flush also waits for the disk, in the background thread, so that a power
    loss costs no more than a SIGKILL does: the messages older than one flush interval are on the
    disk and ``recover`` rebuilds the index (so ``close()`` does not wait for the disk). It is off by
    default, as in rosbag2: on this machine it costs a quarter to a third of the burst write
    throughput (``bench/log_throughput.py`` measures both). The file is refused if it exists, unless
    ``overwrite``.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        metadata: SessionMetadata,
        attachments: Iterable[Attachment] = (),
        *,
        overwrite: bool = False,
        chunk_size: int = DEFAULT_CHUNK_SIZE,
        flush_interval_s: float = DEFAULT_FLUSH_INTERVAL_S,
        fsync: bool = False,
    ) -> None:
        if not 0 < flush_interval_s <= 1.0:
            raise SchemaError(f"flush_interval_s = {flush_interval_s}: must be in (0, 1] s")
        self.path = Path(path)
        self.metadata = metadata
        try:
            self._file = self.path.open("wb" if overwrite else "xb")
        except FileExistsError:
            raise LogFormatError(f"{self.path}: exists; choose another path or pass overwrite=True") from None
        except OSError as err:
            raise LogFormatError(f"{self.path}: cannot create the session log: {err.strerror}") from err
        self._mcap = Writer(self._file, chunk_size=chunk_size, compression=CompressionType.ZSTD)
        self._lock = threading.Lock()
        self._channels: dict[str, tuple[int, str]] = {}  # topic -> (channel id, ros type)
        self._schemas: dict[str, int] = {}  # ros type -> schema id
        self._sequences: dict[int, int] = {}
        self._dirty = False
        self._closed = False
        self._fsync = fsync
        self._flush_interval_s = flush_interval_s
        self._flush_error: OSError | LogFormatError | None = None
        try:
            with self._writing():
                self._mcap.start(profile=Profile.ROS2, library=f"robotest/{__version__}")
                self._mcap.add_metadata(METADATA_NAME, metadata.to_map())
                for attachment in attachments:
                    self._add_attachment(attachment)
        except BaseException:
            self._file.close()
            raise
        self._stop = threading.Event()
        self._flusher = threading.Thread(target=self._flush_periodically, name="session-flush", daemon=True)
        self._flusher.start()

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()

    def write(self, topic: str, record: Record, log_time_ns: int) -> None:
        """Log ``record`` on ``topic`` at ``log_time_ns``; the channel is created on the topic's first
        write. A known topic (see :mod:`robotest.schema.topics`) only takes its own record type."""
        ros_type = record.ros_type
        if RECORD_TYPES.get(ros_type) is not type(record):
            raise SchemaError(f"{type(record).__name__} is not logged on a topic of its own (topic {topic})")
        if log_time_ns < 0:
            raise SchemaError(f"log_time_ns = {log_time_ns} for topic {topic}: must be >= 0")
        data = encode(record)
        with self._lock, self._writing():
            channel = self._channels.get(topic)
            if channel is None:
                channel = self._register(topic, ros_type)
            channel_id, channel_type = channel
            if channel_type != ros_type:
                raise SchemaError(f"topic {topic} carries {channel_type}, not {ros_type}")
            sequence = self._sequences[channel_id] = self._sequences[channel_id] + 1
            self._mcap.add_message(channel_id, log_time_ns, data, log_time_ns, sequence)
            self._dirty = True

    def add_attachment(self, name: str, data: bytes, media_type: str = "application/octet-stream") -> None:
        """Store a file (a calibration, the rig file) in the log."""
        with self._lock, self._writing():
            self._add_attachment(Attachment(name, data, media_type))

    def flush(self) -> None:
        """Close the open chunk and hand everything to the OS (and the disk, with ``fsync``)."""
        with self._lock:
            if self._closed or not self._dirty:
                return
            with self._writing():
                self._mcap.flush()  # type: ignore[no-untyped-call]
            self._dirty = False
        if self._fsync:
            os.fsync(self._file.fileno())

    def close(self) -> None:
        """Write the index and summary and close the file; later calls do nothing."""
        if self._closed:
            return
        self._stop.set()
        self._flusher.join()
        with self._lock:
            try:
                with self._writing():
                    self._mcap.finish()  # type: ignore[no-untyped-call]
                    self._file.flush()
            finally:
                self._closed = True
                self._file.close()

    @property
    def closed(self) -> bool:
        return self._closed

    def _register(self, topic: str, ros_type: str) -> tuple[int, str]:
        if not _TOPIC_NAME.fullmatch(topic):
            raise SchemaError(f"topic {topic!r} is not a ROS 2 topic name (e.g. {topics.EVENTS!r})")
        expected = topics.expected_type(topic)
        if expected is not None and expected != ros_type:
            raise SchemaError(f"topic {topic} carries {expected}, not {ros_type}")
        schema_id = self._schemas.get(ros_type)
        if schema_id is None:
            text = schema_text(ros_type).encode()
            schema_id = self._schemas[ros_type] = self._mcap.register_schema(
                ros_type, SchemaEncoding.ROS2, text
            )
        channel_id = self._mcap.register_channel(
            topic, MessageEncoding.CDR, schema_id, {"offered_qos_profiles": OFFERED_QOS_PROFILES}
        )
        self._sequences[channel_id] = 0
        self._channels[topic] = (channel_id, ros_type)
        return self._channels[topic]

    def _add_attachment(self, attachment: Attachment) -> None:
        # Attachments carry the session start as their time so simulated sessions stay reproducible.
        started = self.metadata.started_ns
        self._mcap.add_attachment(started, started, attachment.name, attachment.media_type, attachment.data)

    @contextmanager
    def _writing(self) -> Iterator[None]:
        """Refuse to write to a closed or failed log; I/O failures become LogFormatError naming the file."""
        if self._closed:
            raise LogFormatError(f"{self.path}: the session writer is closed")
        if self._flush_error is not None:
            raise LogFormatError(f"{self.path}: a periodic flush failed: {self._flush_error}")
        try:
            yield
        except OSError as err:
            raise LogFormatError(f"{self.path}: cannot write the session log: {err}") from err

    def _flush_periodically(self) -> None:
        while not self._stop.wait(self._flush_interval_s):
            try:
                self.flush()
            except (OSError, LogFormatError) as err:  # reported by the next write or close
                self._flush_error = err
                return

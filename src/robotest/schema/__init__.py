"""Session log schema: ROS 2 message definitions, topic names, the MCAP writer and reader.

A session is one MCAP file (profile ``ros2``, CDR, embedded ``ros2msg`` definitions, zstd chunks)
that rosbags, mcap's ROS 2 decoder and Rerun read as they are. Application code writes and reads
the typed records of :mod:`robotest.schema.messages` on the topics of :mod:`robotest.schema.topics`.
"""

from robotest.schema.integrity import Problem, RecoverReport, SessionInfo, check, info, recover
from robotest.schema.reader import LogEntry, SessionReader, TopicInfo
from robotest.schema.session import SCHEMA_VERSION, Attachment, SessionMetadata
from robotest.schema.writer import SessionWriter

__all__ = [
    "SCHEMA_VERSION",
    "Attachment",
    "LogEntry",
    "Problem",
    "RecoverReport",
    "SessionInfo",
    "SessionMetadata",
    "SessionReader",
    "SessionWriter",
    "TopicInfo",
    "check",
    "info",
    "recover",
]

"""The session description stored in every log: schema version, metadata record, attachments."""

from __future__ import annotations

import types
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import cast, get_args

from robotest import __version__
from robotest.clock import ClockKind
from robotest.errors import LogFormatError, SchemaError

SCHEMA_VERSION = 1
"""Version of the session log layout (topics, message definitions, metadata keys).

Bump it when a change makes older readers misread a file; the version history lives in
:mod:`robotest.schema.reader`, which reads every older version and refuses newer ones.
"""

METADATA_NAME = "robotest.session"
"""Name of the MCAP metadata record holding :class:`SessionMetadata`."""

_CLOCK_KINDS: tuple[str, ...] = get_args(ClockKind)
_DEVICE_PREFIX = "device."
_EXTRA_PREFIX = "extra."


@dataclass(frozen=True)
class SessionMetadata:
    """What a session was: the rig, devices (role -> device profile), app, strategy, seed, clock.

    ``extra`` holds further facts as strings (e.g. ``source_session_id`` of a replay). The record is
    stored as a flat str -> str map: ``device.<role>`` and ``extra.<key>`` for the two mappings.
    """

    rig: str
    devices: Mapping[str, str]
    app: str
    strategy: str
    seed: int
    clock: ClockKind
    started_ns: int
    tool_version: str = __version__
    schema_version: int = SCHEMA_VERSION
    extra: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.clock not in _CLOCK_KINDS:
            raise SchemaError(f"SessionMetadata.clock = {self.clock!r}: expected one of {_CLOCK_KINDS}")
        if not self.devices:
            raise SchemaError("SessionMetadata.devices is empty: name at least the device under test")
        if self.started_ns < 0:
            raise SchemaError(f"SessionMetadata.started_ns = {self.started_ns}: must be >= 0")
        for name, mapping in (("devices", self.devices), ("extra", self.extra)):
            bad = [k for k, v in mapping.items() if not (isinstance(k, str) and isinstance(v, str) and k)]
            if bad:
                raise SchemaError(f"SessionMetadata.{name} needs non-empty str keys and str values: {bad}")
        # Frozen means frozen: the mappings become read-only copies.
        object.__setattr__(self, "devices", types.MappingProxyType(dict(self.devices)))
        object.__setattr__(self, "extra", types.MappingProxyType(dict(self.extra)))

    def to_map(self) -> dict[str, str]:
        """The flat str -> str form stored in the MCAP metadata record."""
        flat = {
            "schema_version": str(self.schema_version),
            "tool_version": self.tool_version,
            "rig": self.rig,
            "app": self.app,
            "strategy": self.strategy,
            "seed": str(self.seed),
            "clock": self.clock,
            "started_ns": str(self.started_ns),
        }
        flat.update({_DEVICE_PREFIX + role: profile for role, profile in self.devices.items()})
        flat.update({_EXTRA_PREFIX + key: value for key, value in self.extra.items()})
        return flat

    @classmethod
    def from_map(cls, flat: Mapping[str, str], where: str) -> SessionMetadata:
        """Parse the stored form; ``where`` (the file) goes into every error message."""

        def get(key: str) -> str:
            try:
                return flat[key]
            except KeyError:
                raise LogFormatError(f"{where}: metadata {METADATA_NAME!r} lacks the key {key!r}") from None

        def get_int(key: str) -> int:
            try:
                return int(get(key))
            except ValueError:
                raise LogFormatError(
                    f"{where}: metadata {METADATA_NAME!r} key {key!r} = {flat[key]!r} is not an integer"
                ) from None

        clock = get("clock")
        if clock not in _CLOCK_KINDS:
            raise LogFormatError(f"{where}: metadata clock = {clock!r}, expected one of {_CLOCK_KINDS}")
        try:
            return cls(
                rig=get("rig"),
                devices=_with_prefix(flat, _DEVICE_PREFIX),
                app=get("app"),
                strategy=get("strategy"),
                seed=get_int("seed"),
                clock=cast(ClockKind, clock),
                started_ns=get_int("started_ns"),
                tool_version=get("tool_version"),
                schema_version=get_int("schema_version"),
                extra=_with_prefix(flat, _EXTRA_PREFIX),
            )
        except SchemaError as err:
            raise LogFormatError(f"{where}: metadata {METADATA_NAME!r} is invalid: {err}") from err


def _with_prefix(flat: Mapping[str, str], prefix: str) -> dict[str, str]:
    return {key.removeprefix(prefix): value for key, value in flat.items() if key.startswith(prefix)}


@dataclass(frozen=True)
class Attachment:
    """A file stored inside the session log (calibrations, the rig file)."""

    name: str  # e.g. "calibration/dut_camera.yaml"
    data: bytes
    media_type: str = "application/octet-stream"

    def __post_init__(self) -> None:
        if not self.name:
            raise SchemaError("Attachment.name is empty: name the attached file")

"""A dataset's spec and manifest: what was asked for, and what each session turned out to be.

A dataset is a directory ``ROOT/NAME/`` holding ``manifest.json`` and ``sessions/*.mcap``. The
manifest is rewritten atomically (a temporary file, then ``os.replace``) after every finished
session, so a ``make`` killed at any moment leaves a manifest that names exactly the sessions whose
logs are complete; a log on disk without a ``done`` entry is partial and is recorded again.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path
from typing import Any, Literal

from robotest.errors import DatasetError

MANIFEST_NAME = "manifest.json"
SESSIONS_DIR = "sessions"
MANIFEST_FORMAT = 1
SessionStatus = Literal["done", "failed", "interrupted"]
STATUSES: tuple[str, ...] = ("done", "failed", "interrupted")


def session_seed(app: str, strategy: str, repeat: int) -> int:
    """The seed of one session: a stable hash of (app, strategy, repeat), so a dataset re-made
    anywhere records the same sessions, and repeats differ from each other."""
    digest = hashlib.blake2b(f"{app}\n{strategy}\n{repeat}".encode(), digest_size=4).digest()
    return int.from_bytes(digest, "big") & 0x7FFF_FFFF


@dataclass(frozen=True)
class DatasetSpec:
    """What a dataset holds: every app x device (of the app's class) x strategy x repeat.

    ``references`` pairs each device under test with the reference of the same device class (empty:
    no mirroring). Exactly one budget: ``steps`` or ``duration_s`` of session clock."""

    name: str
    apps: tuple[str, ...]
    devices: tuple[str, ...]
    strategies: tuple[str, ...]
    repeats: int
    references: tuple[str, ...] = ()
    steps: int | None = None
    duration_s: float | None = None

    def __post_init__(self) -> None:
        if not self.name or "/" in self.name or self.name.startswith("."):
            raise DatasetError(f"dataset name {self.name!r}: give a plain directory name (no '/')")
        for label, values in (
            ("apps", self.apps),
            ("devices", self.devices),
            ("strategies", self.strategies),
        ):
            if not values:
                raise DatasetError(f"dataset {self.name!r}: --{label} needs at least one name")
            if len(set(values)) != len(values):
                raise DatasetError(f"dataset {self.name!r}: --{label} names one entry twice: {values}")
        if self.repeats < 1:
            raise DatasetError(f"dataset {self.name!r}: --repeats must be >= 1, got {self.repeats}")
        if (self.steps is None) == (self.duration_s is None):
            raise DatasetError(f"dataset {self.name!r}: give exactly one budget, --steps N or --duration S")
        if self.steps is not None and self.steps < 1:
            raise DatasetError(f"dataset {self.name!r}: --steps must be >= 1, got {self.steps}")
        if self.duration_s is not None and self.duration_s <= 0:
            raise DatasetError(f"dataset {self.name!r}: --duration must be > 0 s, got {self.duration_s}")

    @property
    def budget_label(self) -> str:
        return f"{self.steps} steps" if self.steps is not None else f"{self.duration_s:g} s"

    def to_dict(self) -> dict[str, Any]:
        data = asdict(self)
        for key in ("apps", "devices", "strategies", "references"):
            data[key] = list(data[key])
        return data

    @staticmethod
    def from_dict(raw: Mapping[str, Any], source: str) -> DatasetSpec:
        try:
            return DatasetSpec(
                name=str(raw["name"]),
                apps=tuple(str(v) for v in raw["apps"]),
                devices=tuple(str(v) for v in raw["devices"]),
                strategies=tuple(str(v) for v in raw["strategies"]),
                repeats=int(raw["repeats"]),
                references=tuple(str(v) for v in raw.get("references", ())),
                steps=None if raw.get("steps") is None else int(raw["steps"]),
                duration_s=None if raw.get("duration_s") is None else float(raw["duration_s"]),
            )
        except (KeyError, TypeError, ValueError) as err:
            raise DatasetError(f"{source}: field 'spec' is malformed ({err!r}); re-make the dataset") from err

    def differences(self, other: DatasetSpec) -> list[str]:
        """``field: old -> new`` for every field that differs."""
        return [
            f"{f.name}: {getattr(self, f.name)!r} -> {getattr(other, f.name)!r}"
            for f in fields(self)
            if getattr(self, f.name) != getattr(other, f.name)
        ]


@dataclass(frozen=True)
class PlannedSession:
    """One session a spec asks for."""

    session_id: str
    app: str
    device: str
    reference: str | None
    strategy: str
    repeat: int
    seed: int

    @property
    def relative_path(self) -> str:
        return f"{SESSIONS_DIR}/{self.session_id}.mcap"


@dataclass(frozen=True)
class SessionEntry:
    """One manifest line: a planned session and how it went."""

    session_id: str
    app: str
    device: str
    reference: str | None
    strategy: str
    repeat: int
    seed: int
    budget: str
    path: str  # relative to the dataset directory
    status: SessionStatus
    steps: int = 0
    screens: int = 0
    crashes: int = 0  # crash dialogs the recorder saw (not deduplicated: `robotest analyze` does that)
    compat_candidates: int = 0
    travel_mm: float = 0.0
    duration_sim_s: float = 0.0
    duration_wall_s: float = 0.0
    first_step_wall_s: float = 0.0  # rig set-up (calibrations) plus the first step: the rest is per step
    cpu_s: float = 0.0  # CPU seconds of the session's process (all threads): robust to a busy machine
    first_step_cpu_s: float = 0.0
    error: str = ""

    def per_step_s(self, cpu: bool = False) -> float | None:
        """Wall (or CPU) seconds per step after the first; ``None`` below two steps."""
        if self.status != "done" or self.steps < 2:
            return None
        total, first = (
            (self.cpu_s, self.first_step_cpu_s) if cpu else (self.duration_wall_s, self.first_step_wall_s)
        )
        return (total - first) / (self.steps - 1)

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise DatasetError(f"session {self.session_id}: status {self.status!r} is not one of {STATUSES}")

    @staticmethod
    def from_dict(raw: Mapping[str, Any], source: str) -> SessionEntry:
        names = {f.name for f in fields(SessionEntry)}
        try:
            unknown = sorted(set(raw) - names)
            if unknown:
                raise ValueError(f"unknown fields {unknown}")
            return SessionEntry(**dict(raw))
        except (TypeError, ValueError) as err:
            where = raw.get("session_id", "?") if isinstance(raw, Mapping) else "?"
            raise DatasetError(f"{source}: session entry {where!r} is malformed: {err}") from err


@dataclass(frozen=True)
class Manifest:
    spec: DatasetSpec
    sessions: tuple[SessionEntry, ...] = field(default=())

    def entry(self, session_id: str) -> SessionEntry | None:
        for e in self.sessions:
            if e.session_id == session_id:
                return e
        return None

    def with_entry(self, entry: SessionEntry) -> Manifest:
        """This manifest with ``entry`` added or replacing the one of the same session."""
        kept = [e for e in self.sessions if e.session_id != entry.session_id]
        return replace(self, sessions=tuple(sorted([*kept, entry], key=lambda e: e.session_id)))

    def done(self) -> tuple[SessionEntry, ...]:
        return tuple(e for e in self.sessions if e.status == "done")

    def to_dict(self) -> dict[str, Any]:
        return {
            "format": MANIFEST_FORMAT,
            "spec": self.spec.to_dict(),
            "sessions": [asdict(e) for e in self.sessions],
        }


def plan_sessions(spec: DatasetSpec, device_classes: Mapping[str, str]) -> list[PlannedSession]:
    """Every session of ``spec``; an app runs on the devices (and reference) of its device class.

    ``device_classes`` maps each app, device and reference name to its device class."""
    planned = []
    for app in spec.apps:
        cls = device_classes[app]
        devices = [d for d in spec.devices if device_classes[d] == cls]
        if not devices:
            raise DatasetError(
                f"dataset {spec.name!r}: app {app!r} is a {cls} app but no --devices entry is a {cls} "
                f"device (given: {', '.join(spec.devices)})"
            )
        references = [r for r in spec.references if device_classes[r] == cls]
        if spec.references and len(references) != 1:
            raise DatasetError(
                f"dataset {spec.name!r}: app {app!r} needs exactly one --reference of class {cls}, "
                f"got {references or 'none'}"
            )
        reference = references[0] if references else None
        for device in devices:
            for strategy in spec.strategies:
                for repeat in range(spec.repeats):
                    planned.append(
                        PlannedSession(
                            f"{app}__{device}__{strategy}__r{repeat:02d}",
                            app,
                            device,
                            reference,
                            strategy,
                            repeat,
                            session_seed(app, strategy, repeat),
                        )
                    )
    return planned


def manifest_path(dataset_dir: Path) -> Path:
    return dataset_dir / MANIFEST_NAME


def read_manifest(dataset_dir: Path) -> Manifest:
    """The manifest of ``dataset_dir``; a missing or corrupt one is a :class:`DatasetError`."""
    path = manifest_path(dataset_dir)
    if not path.is_file():
        raise DatasetError(
            f"{dataset_dir}: no {MANIFEST_NAME}: not a dataset (make one with `robotest datasets make`)"
        )
    try:
        raw = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise DatasetError(
            f"{path}: unreadable manifest ({err}); delete it and re-run `robotest datasets make` "
            "to re-record the sessions"
        ) from err
    if not isinstance(raw, dict) or not isinstance(raw.get("sessions"), list) or "spec" not in raw:
        raise DatasetError(f"{path}: a manifest is a JSON object with 'format', 'spec' and 'sessions'")
    if raw.get("format") != MANIFEST_FORMAT:
        raise DatasetError(
            f"{path}: manifest format {raw.get('format')!r}; this robotest reads format {MANIFEST_FORMAT}"
        )
    spec_raw = raw["spec"]
    if not isinstance(spec_raw, dict):
        raise DatasetError(f"{path}: field 'spec' must be an object")
    spec = DatasetSpec.from_dict(spec_raw, str(path))
    entries = []
    for item in raw["sessions"]:
        if not isinstance(item, dict):
            raise DatasetError(f"{path}: every item of 'sessions' must be an object, got {item!r}")
        entries.append(SessionEntry.from_dict(item, str(path)))
    return Manifest(spec, tuple(sorted(entries, key=lambda e: e.session_id)))


def write_manifest(dataset_dir: Path, manifest: Manifest) -> None:
    """Write atomically: readers see the old manifest or the new one, never half of one."""
    path = manifest_path(dataset_dir)
    tmp = path.with_name(f".{MANIFEST_NAME}.{os.getpid()}.tmp")
    try:
        tmp.write_text(json.dumps(manifest.to_dict(), indent=1) + "\n", encoding="utf-8")
        tmp.replace(path)
    except OSError as err:
        raise DatasetError(f"cannot write {path}: {err.strerror}") from err


def find_datasets(root: Path) -> list[Path]:
    """Dataset directories directly under ``root`` (or ``root`` itself), sorted."""
    if not root.is_dir():
        raise DatasetError(f"{root}: no such directory")
    if manifest_path(root).is_file():
        return [root]
    return sorted(p for p in root.iterdir() if p.is_dir() and manifest_path(p).is_file())


def totals(entries: Sequence[SessionEntry]) -> dict[str, float]:
    """Sums over the finished sessions (for ``datasets info`` and ``ls``)."""
    done = [e for e in entries if e.status == "done"]
    return {
        "sessions": float(len(done)),
        "steps": float(sum(e.steps for e in done)),
        "crashes": float(sum(e.crashes for e in done)),
        "compat_candidates": float(sum(e.compat_candidates for e in done)),
        "travel_mm": sum(e.travel_mm for e in done),
        "duration_sim_s": sum(e.duration_sim_s for e in done),
        "duration_wall_s": sum(e.duration_wall_s for e in done),
    }

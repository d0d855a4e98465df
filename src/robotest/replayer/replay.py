"""``robotest replay``: re-issue a recorded session's operations on another device.

The replay is a new session recorded by the recorder's own loop, driven by
:class:`~robotest.explore.replay.ReplayStrategy`; its metadata links it to the source session, and
each operation's strategy state names the source step it re-issues.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from robotest.errors import ReplayError
from robotest.explore.operations import OperationKind
from robotest.explore.replay import RecordedOperation, ReplayStrategy
from robotest.geometry import ScreenPoint
from robotest.perception.types import Widget, WidgetKind
from robotest.recorder.loop import Budget, RecordSummary
from robotest.recorder.record import RecordConfig, record
from robotest.schema import SessionReader, topics
from robotest.schema import messages as msg


@dataclass(frozen=True)
class ReplayConfig:
    source: Path
    device: str
    output: Path
    rig: str = "sim"
    seed: int | None = None  # of the simulated rig; the source's seed by default
    overwrite: bool = False


def recorded_operations(path: Path) -> list[RecordedOperation]:
    """The exploring operations of a session log, in order (recovery taps left out)."""
    with SessionReader(path) as reader:
        operations = [
            op
            for op in reader.records(topics.OPERATION, msg.Operation)
            if op.strategy != msg.RECOVERY_STRATEGY
        ]
    return [_recorded(op) for op in operations]


def _recorded(op: msg.Operation) -> RecordedOperation:
    end = ScreenPoint(op.x2, op.y2) if (op.x2, op.y2) != (op.x, op.y) else None
    target = None
    if op.target is not None:
        target = Widget(
            op.target.id, WidgetKind(op.target.kind), op.target.box, op.target.text, op.target.confidence
        )
    return RecordedOperation(op.step, OperationKind(op.kind), ScreenPoint(op.x, op.y), end, op.text, target)


def replay(config: ReplayConfig) -> RecordSummary:
    """Record a new session that re-issues ``config.source``'s operations on ``config.device``."""
    with SessionReader(config.source) as reader:
        metadata = reader.metadata
    operations = recorded_operations(config.source)
    if not operations:
        raise ReplayError(f"{config.source}: the session holds no operations to replay")
    theme: Literal["light", "dark"] = "dark" if metadata.extra.get("theme") == "dark" else "light"
    seed = metadata.seed if config.seed is None else config.seed
    record_config = RecordConfig(
        app=metadata.app,
        device=config.device,
        output=config.output,
        budget=Budget(steps=len(operations)),
        strategy=ReplayStrategy.name,
        seed=seed,
        rig=config.rig,
        theme=theme,
        app_label=metadata.extra.get("app_label"),
        overwrite=config.overwrite,
    )
    source = {
        "source_session": str(config.source),
        "source_started_ns": str(metadata.started_ns),
        "source_device": metadata.devices.get(topics.ROLE_DUT, ""),
        "source_strategy": metadata.strategy,
    }
    return record(record_config, strategy=ReplayStrategy(operations, seed), extra_metadata=source)

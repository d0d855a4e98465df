"""The replay strategy: the operations of a recorded session, re-anchored on the screen in front of it.

The replayer is the recorder's loop with this strategy instead of an exploring one. Each recorded
operation names its target widget (kind, text, box); on the new screen the target is found again by
its text, else by its place and kind, and the operation moves with it. When nothing matches, the
operation is performed at its recorded coordinates and the decision says the target was missing,
which the recorder logs as an event: a replayed step is never silently skipped.
"""

from __future__ import annotations

import difflib
from collections.abc import Sequence
from dataclasses import dataclass

from robotest.errors import ExploreError
from robotest.explore.base import Observation, Strategy
from robotest.explore.operations import Decision, OperationKind
from robotest.geometry import ScreenPoint
from robotest.perception.types import Widget

TEXT_MATCH = 0.8  # difflib ratio for two OCR readings of the same label
PLACE_MATCH_IOU = 0.3


@dataclass(frozen=True)
class RecordedOperation:
    """One operation of a recorded session, as the log stores it."""

    source_step: int
    kind: OperationKind
    point: ScreenPoint
    end: ScreenPoint | None
    text: str
    target: Widget | None


class ReplayStrategy(Strategy):
    """Re-issues recorded operations in order (not registered by name: it needs the operations)."""

    name = "replay"

    def __init__(self, operations: Sequence[RecordedOperation], seed: int = 0) -> None:
        super().__init__(seed)
        if not operations:
            raise ExploreError("nothing to replay: the session holds no operations")
        self.operations = tuple(operations)
        self.index = 0

    @property
    def remaining(self) -> int:
        return len(self.operations) - self.index

    def decide(self, observation: Observation) -> Decision:
        if self.index >= len(self.operations):
            raise ExploreError(f"all {len(self.operations)} recorded operations were replayed already")
        op = self.operations[self.index]
        self.index += 1
        state: dict[str, object] = {"source_step": op.source_step}
        if op.target is None:
            state["anchor"] = "none"
            return Decision(op.kind, op.point, op.end, None, op.text, state)
        found, how = anchor(op.target, observation.widgets)
        state["anchor"] = how
        if found is None:
            state["target_missing"] = True
            return Decision(op.kind, op.point, op.end, op.target, op.text, state)
        dx = found.box.center.x - op.target.box.center.x
        dy = found.box.center.y - op.target.box.center.y
        point = ScreenPoint(op.point.x + dx, op.point.y + dy).clamped()
        end = ScreenPoint(op.end.x + dx, op.end.y + dy).clamped() if op.end is not None else None
        return Decision(op.kind, point, end, found, op.text, state)


def anchor(target: Widget, widgets: Sequence[Widget]) -> tuple[Widget | None, str]:
    """The widget on the current screen that is the recorded ``target``, and how it was found."""
    if target.text:
        scored = [
            (difflib.SequenceMatcher(None, target.text.lower(), w.text.lower()).ratio(), w)
            for w in widgets
            if w.text
        ]
        good = [(r, w) for r, w in scored if r >= TEXT_MATCH]
        if good:
            best_ratio = max(r for r, _ in good)
            ties = [w for r, w in good if r == best_ratio]
            return min(ties, key=lambda w: _distance(w, target)), "text"
    same_kind = [w for w in widgets if w.kind == target.kind and w.box.iou(target.box) >= PLACE_MATCH_IOU]
    if same_kind:
        return max(same_kind, key=lambda w: w.box.iou(target.box)), "place"
    return None, "missing"


def _distance(a: Widget, b: Widget) -> float:
    return abs(a.box.center.x - b.box.center.x) + abs(a.box.center.y - b.box.center.y)

"""Operations as the strategies decide them and the log stores them: in screen coordinates, with the
target widget's appearance and text so a replay can re-anchor on a slightly different screen."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

from robotest.geometry import ScreenPoint
from robotest.perception.types import Widget, WidgetKind


class OperationKind(StrEnum):
    CLICK = "click"
    DOUBLE_CLICK = "double_click"
    LONG_CLICK = "long_click"
    SLIDE = "slide"
    SCROLL = "scroll"
    INPUT = "input"
    BACK = "back"
    HOME = "home"


CLICKS = (OperationKind.CLICK, OperationKind.DOUBLE_CLICK, OperationKind.LONG_CLICK)


def applicable_operations(kind: WidgetKind) -> tuple[OperationKind, ...]:
    """Operations that make sense on a widget of this kind (the paper, section 3.4): input only on text
    fields, slide on sliders and switches, clicks on the rest. Scroll targets the screen, not a widget."""
    if kind is WidgetKind.INPUT:
        return (OperationKind.INPUT,)
    if kind is WidgetKind.SLIDER:
        return (OperationKind.SLIDE,)
    if kind is WidgetKind.SWITCH:
        return (OperationKind.CLICK, OperationKind.SLIDE)
    if kind is WidgetKind.KEY:
        return ()  # keys are typed by `input`, never explored on their own
    return CLICKS


@dataclass(frozen=True)
class Decision:
    """One operation a strategy chose, with what it knew when it chose it."""

    kind: OperationKind
    point: ScreenPoint  # where the operation starts (the target's centre for widget operations)
    end: ScreenPoint | None = None  # where a slide or scroll ends
    target: Widget | None = None
    text: str = ""  # what `input` types
    strategy_state: dict[str, Any] = field(default_factory=dict)  # JSON-able, logged with the decision


def slide_endpoints(widget: Widget, forward: bool) -> tuple[ScreenPoint, ScreenPoint]:
    """Drag a widget from one edge to the other along its long side."""
    box = widget.box
    inset_x = box.width * 0.1
    inset_y = box.height * 0.1
    if box.width >= box.height:
        y = box.center.y
        left, right = ScreenPoint(box.x0 + inset_x, y), ScreenPoint(box.x1 - inset_x, y)
        return (left, right) if forward else (right, left)
    x = box.center.x
    top, bottom = ScreenPoint(x, box.y0 + inset_y), ScreenPoint(x, box.y1 - inset_y)
    return (top, bottom) if forward else (bottom, top)


def scroll_endpoints(up: bool) -> tuple[ScreenPoint, ScreenPoint]:
    """Scroll the whole screen: a drag from the lower to the upper part, or back (content follows)."""
    low, high = ScreenPoint(0.5, 0.72), ScreenPoint(0.5, 0.32)
    return (low, high) if up else (high, low)

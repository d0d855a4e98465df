"""What the simulated world needs of a simulated device: the contract between the device/app
engine (which owns what the panel shows and how it reacts) and the scene (which owns where the
device lies on the desk, what the camera sees and where the stylus touches).

Panel pixels: origin top-left of the active area, x right, y down, in the device's native
resolution. Touches arrive in panel pixels; the device decides what they mean (cutouts and rounded
corners swallow them, gestures are recognised from the traces).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True, slots=True)
class PanelGeometry:
    """Physical facts of a panel that the scene needs to place and draw it."""

    resolution_px: tuple[int, int]  # (width, height) of the active area
    size_mm: tuple[float, float]  # (width, height) of the active area
    bezel_mm: float  # body margin around the active area on every side
    body_thickness_mm: float  # height of the glass above the desk


@dataclass(frozen=True, slots=True)
class TruthWidget:
    """Simulator truth about one widget, in panel pixels. For evaluation only (non-intrusive rule)."""

    widget_id: str
    kind: str
    text: str
    box_px: tuple[int, int, int, int]  # x0, y0, x1, y1
    visible: bool  # False where a cutout or rounded corner hides it entirely
    operable: bool  # False for texts, images and machine data that do not react
    touchable: bool = True  # False where its centre lies in a cutout, corner or frame (no touch sensed)


@dataclass(frozen=True, slots=True)
class PanelTruth:
    """Everything the simulator knows about the panel right now. Logged on /sim topics only."""

    screen_id: str  # which app screen (or "launcher", "crash_dialog", "anr_dialog", "keyboard")
    widgets: tuple[TruthWidget, ...]
    crashed: bool
    frozen: bool


class SimPanel(Protocol):
    """A simulated device as the scene sees it."""

    @property
    def geometry(self) -> PanelGeometry: ...

    def advance_to(self, now_ns: int) -> None:
        """Let device time run up to ``now_ns`` (latency, animations, pending transitions)."""
        ...

    def render(self) -> NDArray[np.uint8]:
        """The light the panel emits now: HxWx3 BGR uint8 at ``resolution_px``; cutout pixels black."""
        ...

    def touch(self, stamp_ns: int, x_px: float, y_px: float, down: bool) -> None:
        """One sample of the stylus contact: ``down`` while the tip presses the glass."""
        ...

    def truth(self) -> PanelTruth: ...

"""GUI state, recognised visually: a fingerprint of a screen (layout + texts, robust to camera noise)
to count distinct screens, and recognisers for the launcher, the system's crash and not-responding
dialogs and a frozen app.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from robotest.errors import PerceptionError
from robotest.perception.types import Comparison, Widget, WidgetKind

_WORD = re.compile(r"[A-Za-z0-9]{2,}")


@dataclass(frozen=True, slots=True)
class ScreenFingerprint:
    """Texts (normalised words) and a coarse layout occupancy grid of one screen."""

    words: frozenset[str]
    layout: tuple[int, ...]  # bit per cell of an 8 x 16 grid: some widget covers the cell
    kinds: tuple[tuple[str, int], ...]  # widget count per kind

    def similarity(self, other: ScreenFingerprint) -> float:
        """0..1: Jaccard of the words blended with the layout grids' agreement."""
        if self.words or other.words:
            union = len(self.words | other.words)
            text = len(self.words & other.words) / union if union else 1.0
        else:
            text = 1.0
        a, b = np.array(self.layout, bool), np.array(other.layout, bool)
        union_cells = int((a | b).sum())
        layout = float((a & b).sum()) / union_cells if union_cells else 1.0
        return 0.65 * text + 0.35 * layout


def _words(text: str) -> set[str]:
    return {w.lower() for w in _WORD.findall(text) if not w.isdigit()}


def fingerprint(widgets: Sequence[Widget], grid: tuple[int, int] = (8, 16)) -> ScreenFingerprint:
    """Fingerprint from extracted widgets. Digits are ignored (clocks, counters change on one screen)."""
    cols, rows = grid
    occupancy = np.zeros((rows, cols), bool)
    words: set[str] = set()
    counts: dict[str, int] = {}
    for w in widgets:
        words |= _words(w.text)
        counts[w.kind.value] = counts.get(w.kind.value, 0) + 1
        x0, x1 = int(w.box.x0 * cols), min(cols - 1, int(w.box.x1 * cols))
        y0, y1 = int(w.box.y0 * rows), min(rows - 1, int(w.box.y1 * rows))
        occupancy[y0 : y1 + 1, x0 : x1 + 1] = True
    return ScreenFingerprint(
        frozenset(words), tuple(int(v) for v in occupancy.ravel()), tuple(sorted(counts.items()))
    )


@dataclass
class ScreenRegistry:
    """Distinct screens seen so far: a new fingerprint joins the most similar known screen if it is
    at least ``threshold`` similar, else it is a new screen."""

    threshold: float = 0.7
    screens: list[ScreenFingerprint] = field(default_factory=list)

    def __post_init__(self) -> None:
        if not 0 < self.threshold <= 1:
            raise PerceptionError(f"ScreenRegistry.threshold must be in (0, 1], got {self.threshold}")

    def observe(self, fp: ScreenFingerprint) -> int:
        """Index of the screen ``fp`` belongs to (a new index for a new screen)."""
        best, best_sim = -1, self.threshold
        for i, known in enumerate(self.screens):
            sim = known.similarity(fp)
            if sim >= best_sim:
                best, best_sim = i, sim
        if best >= 0:
            return best
        self.screens.append(fp)
        return len(self.screens) - 1

    @property
    def count(self) -> int:
        return len(self.screens)


# OCR may cut a small dialog title short ("ShopNow has stopp") or read an o as a zero.
_CRASH = re.compile(r"(has\s*st[o0]pp|keeps\s*st[o0]pp|unfortunately)", re.IGNORECASE)
_ANR = re.compile(r"(isn.?t responding|not responding)", re.IGNORECASE)


class DialogKind(StrEnum):
    CRASH = "crash"  # "<App> has stopped", "<App> keeps stopping", "Unfortunately, <App> has stopped"
    ANR = "anr"  # application not responding: "<App> isn't responding"


@dataclass(frozen=True, slots=True)
class SystemDialog:
    kind: DialogKind
    title: Widget  # the widget whose text gave the dialog away (its buttons are below it)


def find_system_dialog(widgets: Sequence[Widget]) -> SystemDialog | None:
    """The system's crash or app-not-responding dialog, recognised by its title's text, tolerant of
    OCR cutting it short or reading an o as a zero. A crash title anywhere wins over an ANR one."""
    for kind, pattern in ((DialogKind.CRASH, _CRASH), (DialogKind.ANR, _ANR)):
        title = next((w for w in widgets if pattern.search(w.text)), None)
        if title is not None:
            return SystemDialog(kind, title)
    return None


def is_launcher(widgets: Sequence[Widget]) -> bool:
    """A home screen: a grid of app icons (square images/buttons) each with a short label under it,
    in at least two rows and two columns."""
    icons = [
        w
        for w in widgets
        if w.kind in (WidgetKind.IMAGE, WidgetKind.BUTTON)
        and not w.text
        and w.box.width < 0.3
        and w.box.height < 0.15
    ]
    labels = [
        w for w in widgets if w.text and len(w.text) <= 16 and w.kind in (WidgetKind.TEXT, WidgetKind.BUTTON)
    ]
    labelled = []
    for icon in icons:
        c = icon.box.center
        for label in labels:
            lc = label.box.center
            if abs(lc.x - c.x) < max(icon.box.width, 0.05) and 0 < label.box.y0 - icon.box.y1 + 0.01 < 0.06:
                labelled.append(icon)
                break
    if len(labelled) < 4:
        return False
    columns = {round(i.box.center.x * 10) for i in labelled}
    rows = {round(i.box.center.y * 20) for i in labelled}
    return len(columns) >= 2 and len(rows) >= 2


@dataclass
class FreezeDetector:
    """A frozen app: the screen stays unchanged after ``patience`` consecutive operations that should
    have had an effect (on operable widgets), over at least ``min_duration_ns``."""

    patience: int = 4
    min_duration_ns: int = 5_000_000_000
    _unchanged: int = 0
    _since_ns: int | None = None

    def __post_init__(self) -> None:
        if self.patience < 1 or self.min_duration_ns < 0:
            raise PerceptionError("FreezeDetector: patience >= 1 and min_duration_ns >= 0")

    def observe(self, comparison: Comparison, expected_effect: bool, stamp_ns: int) -> bool:
        """Feed the comparison of the screen before/after one operation; True once the app looks frozen."""
        if comparison.changed:
            self._unchanged, self._since_ns = 0, None
            return False
        if not expected_effect:
            return self.frozen(stamp_ns)
        if self._since_ns is None:
            self._since_ns = stamp_ns
        self._unchanged += 1
        return self.frozen(stamp_ns)

    def frozen(self, stamp_ns: int) -> bool:
        return (
            self._since_ns is not None
            and self._unchanged >= self.patience
            and stamp_ns - self._since_ns >= self.min_duration_ns
        )

    def reset(self) -> None:
        self._unchanged, self._since_ns = 0, None

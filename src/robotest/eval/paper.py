"""The numbers the paper reports (RoboTest, ICSE 2024): Table 1 (``tab:exp``), the relative differences
its text quotes, and the per-phase timing of its XiUOS case study. Copied from the paper's source."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

Metric = Literal["line", "branch", "crash", "compat", "travel"]
BUDGET_TIME = "3600s"
BUDGET_STEPS = "200step"
BUDGETS: tuple[str, ...] = (BUDGET_TIME, BUDGET_STEPS)


@dataclass(frozen=True)
class Approach:
    """One row group of Table 1: a strategy and whether it mirrors every operation on a reference."""

    label: str
    strategy: str
    mirrored: bool  # has a reference device, hence can find compatibility bugs
    intrusive: bool = False


APPROACHES: tuple[Approach, ...] = (
    Approach("Monkey", "monkey", mirrored=False, intrusive=True),
    Approach("VTest", "vtest", mirrored=False),
    Approach("RoboTest-Random", "random", mirrored=True),
    Approach("RoboTest-Edge", "pop-edge", mirrored=True),
    Approach("RoboTest-Center", "pop-center", mirrored=True),
    Approach("Ours", "pop-novelty", mirrored=True),
)


def approach_of(strategy: str) -> Approach:
    for a in APPROACHES:
        if a.strategy == strategy:
            return a
    raise KeyError(strategy)


@dataclass(frozen=True)
class PaperRow:
    line_pct: float
    branch_pct: float
    crash: int
    compat: int | None  # None: "-" (the approach cannot find them)
    travel_mm: float | None  # None: "N/A" (no arm)


PAPER_TABLE: dict[tuple[str, str], PaperRow] = {
    ("Monkey", BUDGET_TIME): PaperRow(32.23, 20.15, 151, None, None),
    ("Monkey", BUDGET_STEPS): PaperRow(24.47, 13.28, 118, None, None),
    ("VTest", BUDGET_TIME): PaperRow(26.55, 15.20, 105, None, 1486.30),
    ("VTest", BUDGET_STEPS): PaperRow(26.71, 15.32, 78, None, 1470.37),
    ("RoboTest-Random", BUDGET_TIME): PaperRow(29.04, 18.48, 120, 6, 1439.00),
    ("RoboTest-Random", BUDGET_STEPS): PaperRow(29.50, 18.77, 102, 7, 1517.55),
    ("RoboTest-Edge", BUDGET_TIME): PaperRow(29.62, 19.41, 126, 9, 1173.65),
    ("RoboTest-Edge", BUDGET_STEPS): PaperRow(30.44, 19.86, 107, 8, 1201.95),
    ("RoboTest-Center", BUDGET_TIME): PaperRow(30.23, 20.16, 128, 13, 1062.70),
    ("RoboTest-Center", BUDGET_STEPS): PaperRow(31.13, 20.38, 108, 12, 1096.55),
}


@dataclass(frozen=True)
class PaperRelative:
    """A relative difference the paper's text quotes: ``(subject - baseline) / baseline`` in percent."""

    subject: str
    baseline: str
    metric: Metric
    budget: str
    percent: float


PAPER_RELATIVES: tuple[PaperRelative, ...] = (
    PaperRelative("RoboTest-Center", "VTest", "travel", BUDGET_TIME, -28.5),
    PaperRelative("RoboTest-Center", "VTest", "travel", BUDGET_STEPS, -25.4),
    PaperRelative("RoboTest-Edge", "VTest", "travel", BUDGET_TIME, -21.0),
    PaperRelative("RoboTest-Edge", "VTest", "travel", BUDGET_STEPS, -18.3),
    PaperRelative("RoboTest-Center", "RoboTest-Random", "travel", BUDGET_TIME, -26.2),
    PaperRelative("RoboTest-Center", "RoboTest-Random", "travel", BUDGET_STEPS, -27.7),
    PaperRelative("RoboTest-Center", "RoboTest-Edge", "travel", BUDGET_TIME, -9.5),
    PaperRelative("RoboTest-Center", "RoboTest-Edge", "travel", BUDGET_STEPS, -8.8),
    PaperRelative("RoboTest-Center", "VTest", "line", BUDGET_TIME, 13.9),
    PaperRelative("RoboTest-Center", "VTest", "branch", BUDGET_TIME, 32.7),
    PaperRelative("RoboTest-Center", "VTest", "line", BUDGET_STEPS, 16.6),
    PaperRelative("RoboTest-Center", "VTest", "branch", BUDGET_STEPS, 33.0),
)

# The XiUOS case study: average seconds per test operation, 100 operations.
PAPER_PHASES_S: dict[str, float] = {
    "photo": 1.16,
    "perception": 2.05,  # "GUI understanding and GUI widget extraction"
    "guidance": 0.69,
    "arm": 2.47,
    "response": 3.54,
}

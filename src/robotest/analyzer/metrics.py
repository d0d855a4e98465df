"""Numbers of a session: screens discovered, travel, time per phase, and — from simulator truth,
for evaluation only — code coverage and perception accuracy."""

from __future__ import annotations

import statistics
from collections.abc import Sequence
from dataclasses import dataclass

from robotest.analyzer.session import SessionLog
from robotest.errors import ConfigError
from robotest.geometry import ScreenBox
from robotest.schema import messages as msg
from robotest.schema.topics import ROLE_DUT

PHASES = ("photo", "perception", "guidance", "arm", "response")


@dataclass(frozen=True)
class Series:
    """A curve over session time: seconds since the first message, and a value per point."""

    seconds: tuple[float, ...]
    values: tuple[float, ...]

    @property
    def last(self) -> float:
        return self.values[-1] if self.values else 0.0


@dataclass(frozen=True)
class Coverage:
    lines: Series  # fraction 0..1
    branches: Series
    lines_total: int
    branches_total: int


@dataclass(frozen=True)
class PerceptionAccuracy:
    """Widget recall and precision of the logged perception against the simulator's boxes: a truth
    widget is found when a perceived widget's centre lies inside it, a perceived widget is right
    when its centre lies inside a truth widget."""

    frames: int
    truth_widgets: int
    found: int  # truth widgets matched by a perceived box
    perceived: int
    matched_perceived: int  # perceived boxes that match a truth widget

    @property
    def recall(self) -> float:
        return self.found / self.truth_widgets if self.truth_widgets else 0.0

    @property
    def precision(self) -> float:
        return self.matched_perceived / self.perceived if self.perceived else 0.0


def screens_over_time(log: SessionLog, role: str = ROLE_DUT) -> Series:
    """How many distinct visual states (fingerprints) had been seen by each settled photo."""
    seen: set[str] = set()
    times, counts = [], []
    for widgets in log.widgets.get(role, ()):
        if widgets.screen_fingerprint:
            seen.add(widgets.screen_fingerprint)
        times.append(log.seconds(widgets.stamp_ns))
        counts.append(float(len(seen)))
    return Series(tuple(times), tuple(counts))


def travel_over_time(log: SessionLog, role: str = ROLE_DUT) -> Series:
    steps = log.steps.get(role, ())
    return Series(tuple(log.seconds(s.stamp_ns) for s in steps), tuple(s.travel_mm for s in steps))


def phase_medians_ms(steps: Sequence[msg.StepResult]) -> dict[str, float]:
    """Median milliseconds of each phase of a step (0 for a session without steps)."""
    if not steps:
        return dict.fromkeys(PHASES, 0.0)
    return {phase: statistics.median(getattr(s, f"{phase}_ns") for s in steps) / 1e6 for phase in PHASES}


def coverage_over_time(log: SessionLog, role: str = ROLE_DUT) -> Coverage | None:
    """Line and branch coverage after each step, from simulator truth; ``None`` without truth."""
    truth = log.truth.get(role, ())
    if not truth:
        return None
    times = tuple(log.seconds(t.stamp_ns) for t in truth)
    lines = tuple(t.lines_covered / t.lines_total if t.lines_total else 0.0 for t in truth)
    branches = tuple(t.branches_covered / t.branches_total if t.branches_total else 0.0 for t in truth)
    return Coverage(
        Series(times, lines), Series(times, branches), truth[-1].lines_total, truth[-1].branches_total
    )


@dataclass(frozen=True)
class VisibleArea:
    """The part of a device's panel the camera sees, in device px: the screen coordinates' unit square."""

    x0: float
    y0: float
    x1: float
    y1: float

    def normalise(self, box_px: tuple[float, float, float, float]) -> ScreenBox | None:
        w, h = self.x1 - self.x0, self.y1 - self.y0
        x0, y0, x1, y1 = box_px
        nx0, ny0 = max(0.0, (x0 - self.x0) / w), max(0.0, (y0 - self.y0) / h)
        nx1, ny1 = min(1.0, (x1 - self.x0) / w), min(1.0, (y1 - self.y0) / h)
        return ScreenBox(nx0, ny0, nx1, ny1) if nx1 > nx0 and ny1 > ny0 else None


def visible_area(profile_name: str) -> VisibleArea | None:
    """The visible panel of a simulated device profile, ``None`` if the profile is not a bundled one."""
    from robotest.sim.profiles import load_profile  # evaluation only: the simulator's own facts

    try:
        profile = load_profile(profile_name)
    except ConfigError:
        return None
    width, height = profile.resolution_px
    left, top, right, bottom = profile.frame_overlap_px
    return VisibleArea(float(left), float(top), float(width - right), float(height - bottom))


def perception_accuracy(log: SessionLog, role: str = ROLE_DUT) -> PerceptionAccuracy | None:
    """Recall and precision of the logged widgets against the truth logged for the same photo."""
    truth = {t.stamp_ns: t for t in log.truth.get(role, ())}
    area = visible_area(log.metadata.devices.get(role, "")) if truth else None
    if area is None:
        return None
    frames = truth_count = found = perceived = matched = 0
    for widgets in log.widgets.get(role, ()):
        record = truth.get(widgets.stamp_ns)
        if record is None:
            continue
        boxes = [b for w in record.widgets if w.visible and (b := area.normalise(w.box_px)) is not None]
        mine = [w.box for w in widgets.widgets]
        frames += 1
        truth_count += len(boxes)
        perceived += len(mine)
        found += sum(1 for t in boxes if any(_matches(m, t) for m in mine))
        matched += sum(1 for m in mine if any(_matches(m, t) for t in boxes))
    return PerceptionAccuracy(frames, truth_count, found, perceived, matched)


def _matches(perceived: ScreenBox, truth: ScreenBox) -> bool:
    """Found the way exploration uses a widget: a tap at the perceived box's centre lands on it (a list
    row is found by its label, a button by its icon)."""
    return truth.contains(perceived.center)

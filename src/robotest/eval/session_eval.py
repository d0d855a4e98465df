"""One session's numbers for Table 1: the analyzer's results plus, from the simulator's truth
(evaluation only), coverage curves and the ground truth of compatibility bugs.

A **seeded compatibility bug** is an operable widget that the device under test draws where its
panel senses no touch (under the notch, the housing's frame, a rounded corner) while the reference
senses it: the bundled apps place such widgets on purpose (docs/app-spec.md). An operation
**reaches** one when, on the screens both devices showed before it (their ``/sim`` truth), it lands
on that widget on the reference, where the touch is sensed, and on an unsensing spot of the device
under test that shows the same widget. A compatibility bug the analyzer reports is **right** when one
of its steps is such an operation, a **false positive** otherwise.
"""

from __future__ import annotations

import bisect
import functools
import statistics
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Protocol, TypeVar

import numpy as np
from numpy.typing import NDArray

from robotest.analyzer.analysis import AnalyzeConfig, analyze_log
from robotest.analyzer.metrics import PHASES, VisibleArea, visible_area
from robotest.analyzer.session import SessionLog, load_session, operation_role
from robotest.errors import AnalyzerError
from robotest.schema import messages as msg
from robotest.schema.topics import ROLE_DUT, ROLE_REF


class _HasStamp(Protocol):
    @property
    def stamp_ns(self) -> int: ...


_Stamped = TypeVar("_Stamped", bound=_HasStamp)
POINTED = frozenset({"click", "double_click", "long_click", "input", "slide"})  # land on one widget
NOT_COMPARED = frozenset({"mirror_out_of_sync", "mirror_not_compared"})


@dataclass(frozen=True)
class CompatTruth:
    """Seeded compatibility bugs of one session, each ``screen_id/widget_id``."""

    reached: tuple[str, ...]  # an operation reached it (see the module docstring)
    reached_uncompared: tuple[str, ...]  # reached only at steps whose responses were not compared
    found: tuple[str, ...]  # reached, and a reported compatibility bug includes a reaching step
    reported: int  # compatibility bugs the analyzer reported
    false_positives: int  # reported ones with no reaching step
    touched_hidden: tuple[str, ...]  # seeded widgets an operation landed on, unsensed, on the DUT


@dataclass(frozen=True)
class SessionEval:
    """What Table 1 needs of one session (picklable: computed in worker processes)."""

    session_id: str
    app: str
    strategy: str
    budget: str
    repeat: int
    steps: int
    clock_s: float
    line: float  # final coverage, 0..1
    branch: float
    line_by_step: tuple[float, ...]  # coverage after each step of the device under test
    branch_by_step: tuple[float, ...]
    travel_by_step: tuple[float, ...]  # cumulative touch travel after each step (mm, see touch_travel)
    crash_keys: tuple[str, ...]
    compat_keys: tuple[str, ...]
    crash_truth: tuple[str, ...]  # injected crash bugs hit, from the simulator's truth
    travel_mm: float  # touch travel: the paper's movement distance (see touch_travel)
    arm_travel_mm: float  # the arm's whole stylus path on the device under test (lifts, retreats)
    compat: CompatTruth
    phases_mean_ms: dict[str, float]
    phases_median_ms: dict[str, float]

    def travel_to_reach(self, line: float) -> float | None:
        """Travel when line coverage first reached ``line``; ``None`` if it never did."""
        for covered, travel in zip(self.line_by_step, self.travel_by_step, strict=True):
            if covered >= line:
                return travel
        return None


@functools.lru_cache(maxsize=16)
def _sensing(profile: str) -> tuple[NDArray[np.bool_], VisibleArea] | None:
    """Where a bundled profile's panel senses touch, and the part of it the screen coordinates span."""
    from robotest.sim.profiles import load_profile  # evaluation only: the simulator's own facts

    area = visible_area(profile)
    if area is None:
        return None
    return load_profile(profile).emitting_mask(), area


def _to_px(area: VisibleArea, x: float, y: float) -> tuple[float, float]:
    return area.x0 + x * (area.x1 - area.x0), area.y0 + y * (area.y1 - area.y0)


def _senses(mask: NDArray[np.bool_], px: tuple[float, float]) -> bool:
    xi, yi = int(px[0]), int(px[1])
    h, w = mask.shape
    return 0 <= xi < w and 0 <= yi < h and bool(mask[yi, xi])


def _inside(widget: msg.TruthWidget, px: tuple[float, float]) -> bool:
    x0, y0, x1, y1 = widget.box_px
    return x0 <= px[0] < x1 and y0 <= px[1] < y1


def _top_operable(truth: msg.SimTruth, px: tuple[float, float]) -> msg.TruthWidget | None:
    """The widget a touch at ``px`` would hit: the last-drawn operable one under it."""
    for widget in reversed(truth.widgets):
        if widget.operable and _inside(widget, px):
            return widget
    return None


def _truth_before(
    records: Sequence[msg.SimTruth], stamps: Sequence[int], stamp_ns: int
) -> msg.SimTruth | None:
    index = bisect.bisect_right(stamps, stamp_ns)
    return records[index - 1] if index else None


def _truth_at_step(
    log: SessionLog, role: str, step: int, records: Sequence[msg.SimTruth], stamps: Sequence[int]
) -> msg.SimTruth | None:
    """The truth of ``role`` when its response to ``step`` had settled (its step result's photo)."""
    result = next((r for r in log.steps.get(role, ()) if r.step == step), None)
    return _truth_before(records, stamps, result.stamp_ns) if result is not None else None


def _responded(before: msg.SimTruth, after: msg.SimTruth) -> bool:
    """The app reacted: another screen, or code that had not run yet."""
    return (
        after.screen_id != before.screen_id
        or after.lines_covered > before.lines_covered
        or after.branches_covered > before.branches_covered
    )


def compat_truth(log: SessionLog, reported_steps: Sequence[tuple[int, ...]]) -> CompatTruth:
    """Judge the session's compatibility bugs (each given by its steps) against the seeded ones."""
    dut_profile = log.metadata.devices.get(ROLE_DUT, "")
    ref_profile = log.metadata.devices.get(ROLE_REF)
    dut = _sensing(dut_profile)
    dut_truth = log.truth.get(ROLE_DUT, ())
    if dut is None or not dut_truth:
        raise AnalyzerError(
            f"{log.path}: no simulator truth for a bundled device: record on the simulated rig with "
            "/sim topics (without --no-truth) to evaluate it"
        )
    dut_mask, dut_area = dut
    dut_stamps = [t.stamp_ns for t in dut_truth]
    ref = _sensing(ref_profile) if ref_profile else None
    ref_truth = log.truth.get(ROLE_REF, ())
    ref_stamps = [t.stamp_ns for t in ref_truth]
    uncompared = {e.step for e in log.events if e.kind in NOT_COMPARED}
    reaching: dict[int, str] = {}  # step -> the seeded bug it reached
    touched: set[str] = set()
    for op in log.main_operations:
        if op.kind not in POINTED:
            continue
        before = _truth_before(dut_truth, dut_stamps, op.stamp_ns)
        if before is None:
            continue
        dut_px = _to_px(dut_area, op.x, op.y)
        if _senses(dut_mask, dut_px):
            continue
        hidden = next((w for w in reversed(before.widgets) if w.operable and _inside(w, dut_px)), None)
        if hidden is not None:
            touched.add(f"{before.screen_id}/{hidden.id}")
        if ref is None:
            continue
        ref_before = _truth_before(ref_truth, ref_stamps, op.stamp_ns)
        if ref_before is None or ref_before.screen_id != before.screen_id:
            continue
        ref_mask, ref_area = ref
        ref_px = _to_px(ref_area, op.x, op.y)
        target = _top_operable(ref_before, ref_px)
        if target is None or not _senses(ref_mask, ref_px):
            continue
        if not any(w.id == target.id for w in before.widgets):
            continue
        # The operation triggered the bug only if the reference really responded and the device under
        # test really did not (a tap that missed the small widget on the reference triggers nothing).
        ref_after = _truth_at_step(log, ROLE_REF, op.step, ref_truth, ref_stamps)
        dut_after = _truth_at_step(log, ROLE_DUT, op.step, dut_truth, dut_stamps)
        if (
            ref_after is not None
            and _responded(ref_before, ref_after)
            and not (dut_after is not None and _responded(before, dut_after))
        ):
            reaching[op.step] = f"{before.screen_id}/{target.id}"
    reached = set(reaching.values())
    compared = {bug for step, bug in reaching.items() if step not in uncompared}
    found: set[str] = set()
    false_positives = 0
    for steps in reported_steps:
        hits = {reaching[s] for s in steps if s in reaching}
        found |= hits
        false_positives += not hits
    return CompatTruth(
        tuple(sorted(reached)),
        tuple(sorted(reached - compared)),
        tuple(sorted(found)),
        len(reported_steps),
        false_positives,
        tuple(sorted(touched)),
    )


def crash_truth(log: SessionLog) -> tuple[str, ...]:
    """The injected crash bugs the session hit, ``screen/widget`` (the bundled apps key their crash
    bugs so): an operation after which the device under test's app had crashed, on the widget it hit."""
    dut = _sensing(log.metadata.devices.get(ROLE_DUT, ""))
    truth = log.truth.get(ROLE_DUT, ())
    if dut is None or not truth:
        return ()
    _, area = dut
    stamps = [t.stamp_ns for t in truth]
    hit: set[str] = set()
    for op in log.main_operations:
        before = _truth_before(truth, stamps, op.stamp_ns)
        after = _truth_at_step(log, ROLE_DUT, op.step, truth, stamps)
        if before is None or after is None or before.crashed or not after.crashed:
            continue
        widget = _top_operable(before, _to_px(area, op.x, op.y))
        hit.add(f"{before.screen_id}/{widget.id if widget is not None else '?'}")
    return tuple(sorted(hit))


def _per_step(log: SessionLog) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Line and branch coverage after each step of the device under test."""
    steps = log.steps.get(ROLE_DUT, ())
    truth = log.truth.get(ROLE_DUT, ())
    stamps = [t.stamp_ns for t in truth]
    lines, branches = [], []
    for step in steps:
        t = _truth_before(truth, stamps, step.stamp_ns)
        lines.append(t.lines_covered / t.lines_total if t is not None and t.lines_total else 0.0)
        branches.append(t.branches_covered / t.branches_total if t is not None and t.branches_total else 0.0)
    return tuple(lines), tuple(branches)


def touch_travel(log: SessionLog) -> tuple[float, ...]:
    """Cumulative touch travel after each step of the device under test, in mm on its glass: the
    distance from each operation's touch (a slide's end) to the next one's, plus each slide's own
    stroke, over every operation on that device (the strategy's and the recovery's).

    This is the paper's movement distance: its Table 1 has 5-8 mm per operation, which leaves no
    room for the lift, the swing between the devices or the retreat out of the camera's view that
    our arm's whole path (``StepResult.travel_mm``) includes; those are the same for every
    strategy, and only the touch-to-touch part is what a strategy chooses."""
    profile = log.metadata.devices.get(ROLE_DUT, "")
    area = visible_area(profile)
    steps = log.steps.get(ROLE_DUT, ())
    if area is None:
        raise AnalyzerError(
            f"touch travel needs a bundled device profile, the device under test is {profile!r}"
        )
    from robotest.sim.profiles import load_profile  # evaluation only: the simulator's own facts

    px_per_mm = load_profile(profile).px_per_mm
    ops = [op for op in log.operations if operation_role(op) in (None, ROLE_DUT)]
    out: list[float] = []
    total, last, index = 0.0, None, 0
    for step in steps:
        while index < len(ops) and ops[index].stamp_ns < step.stamp_ns:
            op = ops[index]
            start = np.array(_to_px(area, op.x, op.y)) / px_per_mm
            end = np.array(_to_px(area, op.x2, op.y2)) / px_per_mm
            total += float(np.linalg.norm(end - start))
            if last is not None:
                total += float(np.linalg.norm(start - last))
            last, index = end, index + 1
        out.append(total)
    return tuple(out)


def _phase_means_ms(steps: Sequence[msg.StepResult]) -> dict[str, float]:
    if not steps:
        return dict.fromkeys(PHASES, 0.0)
    return {phase: statistics.fmean(getattr(s, f"{phase}_ns") for s in steps) / 1e6 for phase in PHASES}


def first_steps(log: SessionLog, steps: int) -> SessionLog:
    """The session as if its budget had been ``steps`` operations: everything before the strategy's
    next operation (the budget is only checked between steps, so nothing before differs)."""
    main = log.main_operations
    if len(main) <= steps:
        return log
    cut = main[steps].stamp_ns

    def before(records: Sequence[_Stamped]) -> tuple[_Stamped, ...]:
        return tuple(r for r in records if r.stamp_ns < cut)

    return replace(
        log,
        end_ns=cut,
        operations=before(log.operations),
        events=before(log.events),
        steps={role: before(v) for role, v in log.steps.items()},
        widgets={role: before(v) for role, v in log.widgets.items()},
        screens={role: before(v) for role, v in log.screens.items()},
        truth={role: before(v) for role, v in log.truth.items()},
    )


def evaluate_session(
    path: Path, session_id: str, budget: str, repeat: int, max_steps: int | None = None
) -> SessionEval:
    """Analyze one session log (as ``robotest analyze`` does) and judge it against the truth;
    with ``max_steps``, only its first that many steps."""
    log = load_session(path)
    if max_steps is not None:
        log = first_steps(log, max_steps)
    analysis = analyze_log(log, AnalyzeConfig())
    lines, branches = _per_step(log)
    travel = touch_travel(log)
    truth = log.truth.get(ROLE_DUT, ())
    final = truth[-1] if truth else None
    dut_steps = log.steps.get(ROLE_DUT, ())
    return SessionEval(
        session_id=session_id,
        app=log.metadata.app,
        strategy=log.metadata.strategy,
        budget=budget,
        repeat=repeat,
        steps=len(dut_steps),
        clock_s=log.seconds(log.end_ns),
        line=final.lines_covered / final.lines_total if final is not None and final.lines_total else 0.0,
        branch=(
            final.branches_covered / final.branches_total
            if final is not None and final.branches_total
            else 0.0
        ),
        line_by_step=lines,
        branch_by_step=branches,
        travel_by_step=travel,
        crash_keys=tuple(sorted(c.key for c in analysis.crashes)),
        compat_keys=tuple(sorted(c.key for c in analysis.compat)),
        crash_truth=crash_truth(log),
        travel_mm=travel[-1] if travel else 0.0,
        arm_travel_mm=dut_steps[-1].travel_mm if dut_steps else 0.0,
        compat=compat_truth(log, [c.steps for c in analysis.compat]),
        phases_mean_ms=_phase_means_ms(dut_steps),
        phases_median_ms=dict(analysis.phases_ms.get(ROLE_DUT, {})),
    )

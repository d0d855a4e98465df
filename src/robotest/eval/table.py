"""Table 1 from evaluated sessions: rows, the paper's relative differences, the issue's acceptance
checks, and the Markdown/JSON renderings. Pure functions of the per-session results."""

from __future__ import annotations

import statistics
from collections import defaultdict
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

from robotest.eval.paper import (
    APPROACHES,
    BUDGET_STEPS,
    BUDGET_TIME,
    PAPER_PHASES_S,
    PAPER_RELATIVES,
    PAPER_TABLE,
    Approach,
    Metric,
    approach_of,
)
from robotest.eval.session_eval import SessionEval


@dataclass(frozen=True)
class Row:
    """One approach under one budget, over every app and repeat."""

    approach: str
    strategy: str
    budget: str  # BUDGET_TIME or BUDGET_STEPS
    budget_value: str  # what was run, e.g. "200 steps" or "3600 s"
    sessions: int
    apps: int
    steps_mean: float
    line_pct: float  # mean over sessions
    branch_pct: float
    crash: int  # distinct: per app the union over repeats, summed over apps
    compat: int | None  # None when the approach has no reference device
    travel_mm: float | None  # touch travel, mean per session; None without an arm
    compat_seeded: int | None = None  # distinct seeded compatibility bugs found (simulator truth)
    crash_injected: int = 0  # distinct injected crash bugs hit (simulator truth)
    arm_travel_mm: float | None = None  # the arm's whole stylus path, mean per session


@dataclass(frozen=True)
class Relative:
    subject: str
    baseline: str
    metric: Metric
    budget: str
    paper_percent: float
    ours_percent: float | None  # None when a side has no sessions


@dataclass(frozen=True)
class Check:
    name: str
    passed: bool | None  # None: not computable from these sessions
    detail: str


@dataclass(frozen=True)
class Table:
    rows: tuple[Row, ...]
    relatives: tuple[Relative, ...]
    checks: tuple[Check, ...]

    def row(self, approach: str, budget: str) -> Row | None:
        for r in self.rows:
            if r.approach == approach and r.budget == budget:
                return r
        return None


def _distinct(evals: Iterable[SessionEval], keys: str) -> int:
    per_app: dict[str, set[str]] = defaultdict(set)
    for e in evals:
        per_app[e.app].update(getattr(e, keys))
    return sum(len(v) for v in per_app.values())


def _distinct_seeded(evals: Iterable[SessionEval]) -> int:
    return len({(e.app, bug) for e in evals for bug in e.compat.found})


def make_rows(evals: Sequence[SessionEval], budget_values: Mapping[str, str]) -> list[Row]:
    groups: dict[tuple[str, str], list[SessionEval]] = defaultdict(list)
    for e in evals:
        groups[(e.strategy, e.budget)].append(e)
    rows = []
    for approach in APPROACHES:
        for budget in (BUDGET_TIME, BUDGET_STEPS):
            group = groups.get((approach.strategy, budget), [])
            if not group:
                continue
            has_arm = approach.strategy != "monkey"
            rows.append(
                Row(
                    approach.label,
                    approach.strategy,
                    budget,
                    budget_values.get(budget, budget),
                    len(group),
                    len({e.app for e in group}),
                    statistics.fmean(e.steps for e in group),
                    100 * statistics.fmean(e.line for e in group),
                    100 * statistics.fmean(e.branch for e in group),
                    _distinct(group, "crash_keys"),
                    _distinct(group, "compat_keys") if approach.mirrored else None,
                    statistics.fmean(e.travel_mm for e in group) if has_arm else None,
                    _distinct_seeded(group) if approach.mirrored else None,
                    len({(e.app, bug) for e in group for bug in e.crash_truth}),
                    statistics.fmean(e.arm_travel_mm for e in group) if has_arm else None,
                )
            )
    return rows


def _value(row: Row, metric: Metric) -> float | None:
    return {
        "line": row.line_pct,
        "branch": row.branch_pct,
        "crash": float(row.crash),
        "compat": None if row.compat is None else float(row.compat),
        "travel": row.travel_mm,
    }[metric]


def relative_percent(subject: float | None, baseline: float | None) -> float | None:
    if subject is None or baseline is None or baseline == 0:
        return None
    return 100 * (subject - baseline) / baseline


def make_relatives(rows: Sequence[Row]) -> list[Relative]:
    by = {(r.approach, r.budget): r for r in rows}
    out = []
    for rel in PAPER_RELATIVES:
        s, b = by.get((rel.subject, rel.budget)), by.get((rel.baseline, rel.budget))
        ours = relative_percent(_value(s, rel.metric), _value(b, rel.metric)) if s and b else None
        out.append(Relative(rel.subject, rel.baseline, rel.metric, rel.budget, rel.percent, ours))
    return out


def _mean(values: Iterable[float]) -> float | None:
    items = list(values)
    return statistics.fmean(items) if items else None


def coverage_equal_steps(evals: Sequence[SessionEval]) -> Check:
    """Ours vs RoboTest-Center on the step budget: both ran exactly as many steps."""
    ours = [e for e in evals if e.strategy == "pop-novelty" and e.budget == BUDGET_STEPS]
    center = [e for e in evals if e.strategy == "pop-center" and e.budget == BUDGET_STEPS]
    if not ours or not center:
        return Check("ours_beats_center_coverage_equal_steps", None, "needs both on the step budget")
    ol, cl = _mean(e.line for e in ours), _mean(e.line for e in center)
    ob, cb = _mean(e.branch for e in ours), _mean(e.branch for e in center)
    assert ol is not None and cl is not None and ob is not None and cb is not None
    return Check(
        "ours_beats_center_coverage_equal_steps",
        ol > cl and ob > cb,
        f"line {100 * ol:.2f} % vs {100 * cl:.2f} %, branch {100 * ob:.2f} % vs {100 * cb:.2f} % "
        f"({len(ours)} and {len(center)} sessions)",
    )


def travel_equal_coverage(evals: Sequence[SessionEval]) -> Check:
    """Per app, the travel each session needed to reach the lower of the two approaches' mean final
    line coverage; compared over the sessions that reached it (a session that never did is counted)."""
    name = "ours_beats_center_travel_equal_coverage"
    by_app: dict[str, dict[str, list[SessionEval]]] = defaultdict(lambda: defaultdict(list))
    for e in evals:
        if e.budget == BUDGET_STEPS and e.strategy in ("pop-novelty", "pop-center"):
            by_app[e.app][e.strategy].append(e)
    travel: dict[str, list[float]] = {"pop-novelty": [], "pop-center": []}
    missed = {"pop-novelty": 0, "pop-center": 0}
    for groups in by_app.values():
        if len(groups) < 2:
            continue
        target = min(statistics.fmean(e.line for e in g) for g in groups.values())
        for strategy, group in groups.items():
            for e in group:
                t = e.travel_to_reach(target)
                if t is None:
                    missed[strategy] += 1
                else:
                    travel[strategy].append(t)
    if not travel["pop-novelty"] or not travel["pop-center"]:
        return Check(name, None, "needs sessions of both on the step budget that reach the common coverage")
    ours, center = statistics.fmean(travel["pop-novelty"]), statistics.fmean(travel["pop-center"])
    passed = ours < center and missed["pop-novelty"] <= missed["pop-center"]
    return Check(
        name,
        passed,
        f"mean travel to the common coverage {ours:.0f} mm vs {center:.0f} mm "
        f"({relative_percent(ours, center):+.1f} %); sessions that never reached it: "
        f"ours {missed['pop-novelty']}, center {missed['pop-center']}",
    )


def center_travel_margins(relatives: Sequence[Relative]) -> list[Check]:
    checks = []
    for rel in relatives:
        if rel.subject != "RoboTest-Center" or rel.metric != "travel" or rel.baseline == "RoboTest-Edge":
            continue
        name = f"center_vs_{rel.baseline.split('-')[-1].lower()}_travel_{rel.budget}"
        if rel.ours_percent is None:
            checks.append(Check(name, None, "needs both approaches on this budget"))
            continue
        checks.append(
            Check(
                name,
                rel.ours_percent <= rel.paper_percent,
                f"{rel.ours_percent:+.1f} % (paper {rel.paper_percent:+.1f} %: at least that much shorter)",
            )
        )
    return checks


def monkey_no_compat(evals: Sequence[SessionEval]) -> Check:
    monkey = [e for e in evals if e.strategy == "monkey"]
    if not monkey:
        return Check("monkey_finds_no_compat_bugs", None, "no Monkey sessions")
    reported = sum(len(e.compat_keys) for e in monkey)
    touched = sorted({f"{e.app}:{w}" for e in monkey for w in e.compat.touched_hidden})
    return Check(
        "monkey_finds_no_compat_bugs",
        reported == 0,
        f"{reported} reported over {len(monkey)} sessions, though its injected touches landed on "
        f"{len(touched)} seeded hidden widgets ({', '.join(touched) or 'none'}): without a reference "
        "device nothing tells it they failed",
    )


def reference_finds_reached(evals: Sequence[SessionEval]) -> Check:
    mirrored = {a.strategy for a in APPROACHES if a.mirrored}
    group = [e for e in evals if e.strategy in mirrored]
    if not group:
        return Check("reference_strategies_find_every_reached_compat_bug", None, "no mirrored sessions")
    missed = [
        f"{e.session_id}: {bug}" + (" (responses not compared)" if bug in e.compat.reached_uncompared else "")
        for e in group
        for bug in sorted(set(e.compat.reached) - set(e.compat.found))
    ]
    reached = sum(len(e.compat.reached) for e in group)
    false_positives = sum(e.compat.false_positives for e in group)
    reported = sum(e.compat.reported for e in group)
    detail = (
        f"{reached - len(missed)}/{reached} reached seeded bugs found over {len(group)} sessions, "
        f"{false_positives}/{reported} reported bugs false positives"
    )
    if missed:
        detail += "; missed: " + "; ".join(missed[:8]) + (" ..." if len(missed) > 8 else "")
    return Check(
        "reference_strategies_find_every_reached_compat_bug", not missed and false_positives == 0, detail
    )


def make_table(evals: Sequence[SessionEval], budget_values: Mapping[str, str]) -> Table:
    rows = make_rows(evals, budget_values)
    relatives = make_relatives(rows)
    checks = [
        coverage_equal_steps(evals),
        travel_equal_coverage(evals),
        *center_travel_margins(relatives),
        monkey_no_compat(evals),
        reference_finds_reached(evals),
    ]
    return Table(tuple(rows), tuple(relatives), tuple(checks))


# ------------------------------------------------------------------ rendering


def _fmt(value: float | None, digits: int = 2) -> str:
    return "N/A" if value is None else f"{value:.{digits}f}"


def _paper(approach: Approach, budget: str) -> dict[str, Any] | None:
    row = PAPER_TABLE.get((approach.label, budget))
    return asdict(row) if row is not None else None


def _compat_cell(row: Row) -> str:
    """The analyzer's distinct compatibility bugs, and in brackets the seeded ones they cover."""
    return "-" if row.compat is None else f"{row.compat} [{row.compat_seeded}]"


def table_lines(table: Table) -> list[list[str]]:
    """The table's cells, ours with the paper's beside them: one list of strings per row."""
    out = []
    for r in table.rows:
        p = PAPER_TABLE.get((r.approach, r.budget))
        if p is None:  # our own approach: not in the paper
            out.append([r.approach, r.budget, r.budget_value, str(r.sessions), f"{r.steps_mean:.0f}",
                        f"{r.line_pct:.2f}", f"{r.branch_pct:.2f}", f"{r.crash} [{r.crash_injected}]",
                        _compat_cell(r), _fmt(r.travel_mm, 0), _fmt(r.arm_travel_mm, 0)])  # fmt: skip
            continue
        out.append(
            [
                r.approach,
                r.budget,
                r.budget_value,
                str(r.sessions),
                f"{r.steps_mean:.0f}",
                f"{r.line_pct:.2f} ({p.line_pct:.2f})",
                f"{r.branch_pct:.2f} ({p.branch_pct:.2f})",
                f"{r.crash} [{r.crash_injected}] ({p.crash})",
                f"{_compat_cell(r)} ({'-' if p.compat is None else p.compat})",
                f"{_fmt(r.travel_mm, 0)} ({_fmt(p.travel_mm)})",
                _fmt(r.arm_travel_mm, 0),
            ]
        )
    return out


TABLE_HEADER = (
    "approach",
    "paper budget",
    "run budget",
    "sessions",
    "steps",
    "line % (paper)",
    "branch % (paper)",
    "crash bugs [injected hit] (paper)",
    "compat bugs [seeded found] (paper)",
    "touch travel mm (paper)",
    "arm path mm",
)


def phases_lines(
    phases_mean_ms: Mapping[str, float], phases_median_ms: Mapping[str, float]
) -> list[list[str]]:
    return [
        [
            phase,
            f"{phases_mean_ms.get(phase, 0.0) / 1000:.2f}",
            f"{phases_median_ms.get(phase, 0.0) / 1000:.2f}",
            f"{paper:.2f}",
        ]
        for phase, paper in PAPER_PHASES_S.items()
    ]


def render_markdown(
    table: Table,
    phases: tuple[Mapping[str, float], Mapping[str, float], int] | None,
    header: Sequence[str],
) -> str:
    lines = [*header, "", "## Table 1", "", "| " + " | ".join(TABLE_HEADER) + " |"]
    lines.append("|" + "---|" * len(TABLE_HEADER))
    lines += ["| " + " | ".join(cells) + " |" for cells in table_lines(table)]
    lines += [
        "",
        "Coverage: mean over sessions of the final line/branch coverage (simulator truth). Bugs: distinct "
        "per app over the repeats (the analyzer's deduplication), summed over apps; in brackets, from the "
        "simulator's truth, the distinct injected crash bugs hit and the seeded compatibility bugs "
        "the reports cover. Touch travel (the paper's movement distance, and the travel compared "
        "below): mean per session of the distance from each touch on the device under test to the "
        "next, slides' strokes included. Arm path: mean per session of the arm's whole stylus path "
        "on that device, with the lifts and the retreats out of the camera's view after every "
        "operation, which no strategy shortens.",
        "",
        "## Relative differences quoted by the paper",
        "",
        "| subject | baseline | metric | budget | paper | ours |",
        "|---|---|---|---|---|---|",
    ]
    for rel in table.relatives:
        lines.append(
            f"| {rel.subject} | {rel.baseline} | {rel.metric} | {rel.budget} | {rel.paper_percent:+.1f} % | "
            f"{'N/A' if rel.ours_percent is None else f'{rel.ours_percent:+.1f} %'} |"
        )
    lines += ["", "## Acceptance checks", "", "| check | result | detail |", "|---|---|---|"]
    for c in table.checks:
        verdict = {True: "pass", False: "FAIL", None: "n/a"}[c.passed]
        lines.append(f"| {c.name} | {verdict} | {c.detail} |")
    if phases is not None:
        mean, median, steps = phases
        lines += [
            "",
            f"## Case-study timing (HMI app, {steps} steps in all, seconds per operation)",
            "",
            "| phase | ours mean | ours median | paper (mean) |",
            "|---|---|---|---|",
        ]
        lines += ["| " + " | ".join(cells) + " |" for cells in phases_lines(mean, median)]
    return "\n".join(lines) + "\n"


def table_json(table: Table) -> dict[str, Any]:
    return {
        "rows": [{**asdict(r), "paper": _paper(approach_of(r.strategy), r.budget)} for r in table.rows],
        "relatives": [asdict(r) for r in table.relatives],
        "checks": [asdict(c) for c in table.checks],
    }

"""Table 1 from per-session results: aggregation, relative differences, acceptance checks, rendering."""

from __future__ import annotations

from dataclasses import replace

import pytest

from robotest.eval.paper import BUDGET_STEPS, BUDGET_TIME, PAPER_TABLE
from robotest.eval.run import case_study_of
from robotest.eval.session_eval import CompatTruth, SessionEval
from robotest.eval.table import make_table, relative_percent, render_markdown, table_json

NO_COMPAT = CompatTruth((), (), (), 0, 0, ())


def ev(
    strategy: str, repeat: int = 0, budget: str = BUDGET_STEPS, app: str = "shopping", **f: object
) -> SessionEval:
    base = SessionEval(
        session_id=f"{app}__{strategy}__r{repeat}", app=app, strategy=strategy, budget=budget, repeat=repeat,
        steps=4, clock_s=40.0, line=0.2, branch=0.1,
        line_by_step=(0.05, 0.1, 0.15, 0.2), branch_by_step=(0.0, 0.05, 0.1, 0.1),
        travel_by_step=(100.0, 200.0, 300.0, 400.0), crash_keys=(), compat_keys=(), crash_truth=(),
        travel_mm=400.0, arm_travel_mm=1000.0,
        compat=NO_COMPAT, phases_mean_ms={}, phases_median_ms={},
    )  # fmt: skip
    return replace(base, **f)  # type: ignore[arg-type]


def test_rows_average_coverage_and_count_distinct_bugs_per_app() -> None:
    evals = [
        ev(
            "pop-center",
            0,
            line=0.2,
            crash_keys=("a", "b"),
            compat_keys=("x",),
            travel_mm=300.0,
            crash_truth=("order_detail/cancel",),
        ),
        ev(
            "pop-center",
            1,
            line=0.4,
            crash_keys=("a",),
            compat_keys=("x",),
            travel_mm=500.0,
            crash_truth=("order_detail/cancel",),
        ),
        ev("pop-center", 0, app="notes", crash_keys=("a",)),  # same key, other app: another bug
        ev("monkey", 0, crash_keys=("m",)),
    ]
    table = make_table(evals, {BUDGET_STEPS: "4 steps"})
    center = table.row("RoboTest-Center", BUDGET_STEPS)
    assert center is not None
    assert center.sessions == 3 and center.apps == 2
    assert center.line_pct == pytest.approx(100 * (0.2 + 0.4 + 0.2) / 3)
    assert center.crash == 3 and center.compat == 1
    assert center.crash_injected == 1  # the analyzer's two keys in shopping are one injected bug
    assert center.travel_mm == pytest.approx(400.0) and center.arm_travel_mm == pytest.approx(1000.0)
    monkey = table.row("Monkey", BUDGET_STEPS)
    assert monkey is not None and monkey.compat is None and monkey.travel_mm is None  # "-" and "N/A"
    assert monkey.arm_travel_mm is None
    assert table.row("RoboTest-Center", BUDGET_TIME) is None


def test_relative_differences_and_the_travel_margin_checks() -> None:
    evals = [ev("pop-center", travel_mm=700.0), ev("vtest", travel_mm=1000.0), ev("random", travel_mm=900.0)]
    table = make_table(evals, {})
    rel = {(r.subject, r.baseline, r.metric, r.budget): r for r in table.relatives}
    center_vtest = rel[("RoboTest-Center", "VTest", "travel", BUDGET_STEPS)]
    assert center_vtest.ours_percent == pytest.approx(-30.0) and center_vtest.paper_percent == -25.4
    assert rel[("RoboTest-Center", "VTest", "travel", BUDGET_TIME)].ours_percent is None
    checks = {c.name: c for c in table.checks}
    assert checks["center_vs_vtest_travel_200step"].passed is True  # -30 % beats -25.4 %
    assert checks["center_vs_random_travel_200step"].passed is False  # -22.2 % misses -27.7 %
    assert checks["center_vs_vtest_travel_3600s"].passed is None
    assert relative_percent(1.0, 0.0) is None


def test_ours_against_center_at_equal_steps_and_at_equal_coverage() -> None:
    center = ev("pop-center", line=0.2, branch=0.1)
    # Ours reaches center's 20 % after 2 steps and 150 mm; center needs all 4 steps and 400 mm.
    ours = ev(
        "pop-novelty",
        line=0.3,
        branch=0.15,
        line_by_step=(0.1, 0.2, 0.25, 0.3),
        travel_by_step=(90, 150, 210, 260),
    )
    checks = {c.name: c for c in make_table([center, ours], {}).checks}
    assert checks["ours_beats_center_coverage_equal_steps"].passed is True
    equal_cov = checks["ours_beats_center_travel_equal_coverage"]
    assert equal_cov.passed is True and "150 mm vs 400 mm" in equal_cov.detail
    worse = replace(ours, line=0.1, line_by_step=(0.02, 0.05, 0.08, 0.1), travel_by_step=(200, 400, 600, 800))
    checks = {c.name: c for c in make_table([center, worse], {}).checks}
    assert checks["ours_beats_center_coverage_equal_steps"].passed is False
    # common coverage = ours' 10 %: ours reaches it at 800 mm, center at 200 mm
    assert checks["ours_beats_center_travel_equal_coverage"].passed is False


def test_compat_checks_judge_monkey_and_the_mirrored_strategies() -> None:
    found = CompatTruth(("home/search",), (), ("home/search",), 1, 0, ("home/search",))
    missed = CompatTruth(("home/search", "cart/help"), (), ("home/search",), 2, 1, ())
    monkey = ev("monkey", compat=CompatTruth((), (), (), 0, 0, ("home/search",)))
    table = make_table([monkey, ev("pop-center", compat=found), ev("pop-center", 1, compat=found)], {})
    center = table.row("RoboTest-Center", BUDGET_STEPS)
    assert center is not None and center.compat_seeded == 1  # the same seeded bug in both repeats
    checks = {c.name: c for c in table.checks}
    assert checks["monkey_finds_no_compat_bugs"].passed is True
    assert "1 seeded hidden widgets (shopping:home/search)" in checks["monkey_finds_no_compat_bugs"].detail
    assert checks["reference_strategies_find_every_reached_compat_bug"].passed is True
    checks = {c.name: c for c in make_table([ev("random", compat=missed)], {}).checks}
    ref_check = checks["reference_strategies_find_every_reached_compat_bug"]
    assert ref_check.passed is False and "1/2 reached" in ref_check.detail and "cart/help" in ref_check.detail
    assert checks["monkey_finds_no_compat_bugs"].passed is None


def test_markdown_and_json_carry_the_paper_beside_ours() -> None:
    table = make_table([ev("pop-center", line=0.25), ev("pop-novelty")], {BUDGET_STEPS: "4 steps"})
    md = render_markdown(table, ({"photo": 1500.0}, {"photo": 1000.0}, 10), ["# title"])
    paper = PAPER_TABLE[("RoboTest-Center", BUDGET_STEPS)]
    assert f"25.00 ({paper.line_pct:.2f})" in md and f"({paper.travel_mm:.2f})" in md
    assert "| photo | 1.50 | 1.00 | 1.16 |" in md
    assert "-25.4 %" in md
    data = table_json(table)
    assert data["rows"][0]["paper"]["line_pct"] == paper.line_pct
    assert data["rows"][1]["paper"] is None  # ours is not in the paper
    assert {c["name"] for c in data["checks"]} >= {"ours_beats_center_coverage_equal_steps"}


def test_case_study_pools_the_steps_of_its_sessions() -> None:
    a = ev("pop-center", steps=10, phases_mean_ms={"photo": 100.0}, phases_median_ms={"photo": 90.0})
    b = ev("pop-center", 1, steps=30, phases_mean_ms={"photo": 200.0}, phases_median_ms={"photo": 150.0})
    case = case_study_of([a, b], "hmi-7in")
    assert case is not None and case.steps == 40 and case.sessions == 2
    assert case.phases_mean_ms["photo"] == pytest.approx((10 * 100 + 30 * 200) / 40)
    assert case.phases_median_ms["photo"] == pytest.approx(120.0)
    assert case_study_of([], "hmi-7in") is None

"""The full-run estimate from recorded sessions' CPU costs."""

from __future__ import annotations

import pytest

from robotest.datasets.manifest import SessionEntry, SessionStatus
from robotest.errors import DatasetError
from robotest.eval.estimate import estimate_run, strategy_costs


def entry(
    strategy: str, steps: int, cpu: float, first: float, clock: float, status: SessionStatus = "done"
) -> SessionEntry:
    return SessionEntry(
        f"shopping__{strategy}__{steps}", "shopping", "phone-notch", None, strategy, 0, 1, f"{steps} steps",
        "s.mcap", status, steps=steps, duration_sim_s=clock, cpu_s=cpu, first_step_cpu_s=first,
    )  # fmt: skip


def test_costs_separate_set_up_from_steps_and_skip_unusable_sessions() -> None:
    entries = [
        entry("random", 11, cpu=30.0, first=20.0, clock=110.0),  # 1 CPU s per step after the first
        entry("random", 5, cpu=28.0, first=20.0, clock=60.0),  # 2 CPU s per step
        entry("random", 1, cpu=99.0, first=99.0, clock=10.0),  # too short to tell
        entry("random", 9, cpu=99.0, first=1.0, clock=10.0, status="failed"),
    ]
    (cost,) = strategy_costs(entries).values()
    assert cost.sessions == 2
    assert cost.setup_cpu_s == pytest.approx(20.0)
    assert cost.cpu_per_step_s == pytest.approx(1.5)
    assert cost.clock_per_step_s == pytest.approx((10.0 + 12.0) / 2)


def test_estimate_counts_sessions_steps_and_cpu_for_both_budgets() -> None:
    entries = [entry("vtest", 11, cpu=30.0, first=20.0, clock=110.0)]  # 1 CPU s/step, 10 clock s/step
    result = estimate_run(entries, ["vtest"], apps=2, repeats=3, steps=20, duration_s=100.0, cores=2)
    assert result.sessions == 12  # 2 apps x 3 repeats x 2 budgets
    assert result.steps == 6 * 20 + 6 * 10
    assert result.cpu_s == pytest.approx(6 * (20 + 19) + 6 * (20 + 9))
    assert result.wall_s == pytest.approx(result.cpu_s / 2)
    with pytest.raises(DatasetError, match="monkey"):
        estimate_run(entries, ["vtest", "monkey"], 1, 1, 10, None, 2)

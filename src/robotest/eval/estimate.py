"""How long the full Table 1 would take here, from the CPU time of sessions already recorded.

CPU seconds, not wall seconds, are measured per session (``SessionEntry.cpu_s``): on a shared machine
the wall time says more about the neighbours than about robotest. Per strategy: the set-up (rig,
camera and arm calibration, first step), the CPU per further step, and the simulated clock per step
(how many steps a clock budget buys). The estimate divides the total CPU by the cores the workers get.
"""

from __future__ import annotations

import statistics
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass

from robotest.datasets.manifest import SessionEntry
from robotest.errors import DatasetError


@dataclass(frozen=True)
class StrategyCost:
    strategy: str
    sessions: int  # measured sessions behind these numbers
    setup_cpu_s: float
    cpu_per_step_s: float
    clock_per_step_s: float


@dataclass(frozen=True)
class Estimate:
    costs: tuple[StrategyCost, ...]
    sessions: int
    steps: int
    cpu_s: float
    wall_s: float  # with ``cores`` fully available

    def lines(self) -> list[str]:
        out = [
            f"{c.strategy}: set-up {c.setup_cpu_s:.1f} CPU s, {c.cpu_per_step_s:.2f} CPU s/step, "
            f"{c.clock_per_step_s:.1f} clock s/step (from {c.sessions} sessions)"
            for c in self.costs
        ]
        out.append(
            f"total: {self.sessions} sessions, {self.steps} steps, {self.cpu_s / 3600:.1f} CPU h "
            f"-> {self.wall_s / 3600:.1f} h wall"
        )
        return out


def strategy_costs(entries: Sequence[SessionEntry]) -> dict[str, StrategyCost]:
    """Per strategy, the means over its finished sessions of at least two steps."""
    groups: dict[str, list[SessionEntry]] = defaultdict(list)
    for e in entries:
        if e.status == "done" and e.steps >= 2 and e.cpu_s > 0:
            groups[e.strategy].append(e)
    costs = {}
    for strategy, group in groups.items():
        per_step = [e.per_step_s(cpu=True) for e in group]
        costs[strategy] = StrategyCost(
            strategy,
            len(group),
            statistics.fmean(e.first_step_cpu_s for e in group),
            statistics.fmean(p for p in per_step if p is not None),
            statistics.fmean(e.duration_sim_s / e.steps for e in group),
        )
    return costs


def estimate_run(
    entries: Sequence[SessionEntry],
    strategies: Sequence[str],
    apps: int,
    repeats: int,
    steps: int | None,
    duration_s: float | None,
    cores: float,
) -> Estimate:
    """The cost of ``apps x repeats`` sessions per strategy and budget, at the measured rates."""
    if cores <= 0:
        raise DatasetError(f"cores must be > 0, got {cores}")
    costs = strategy_costs(entries)
    if missing := [s for s in strategies if s not in costs]:
        raise DatasetError(
            f"no finished session of at least 2 steps for {', '.join(missing)}: record a few first "
            "(robotest eval --quick) to measure them"
        )
    sessions = total_steps = 0
    cpu = 0.0
    for strategy in strategies:
        c = costs[strategy]
        budgets = [steps] if steps is not None else []
        if duration_s is not None:
            budgets.append(max(1, round(duration_s / c.clock_per_step_s)))
        for n in budgets:
            count = apps * repeats
            sessions += count
            total_steps += count * n
            cpu += count * (c.setup_cpu_s + (n - 1) * c.cpu_per_step_s)
    return Estimate(tuple(costs[s] for s in strategies), sessions, total_steps, cpu, cpu / cores)

"""Declarative simulated apps: spec format (docs/app-spec.md), engine, coverage and reachability."""

from __future__ import annotations

from dataclasses import dataclass

from robotest.sim.apps.engine import AppEngine, AppState, Outcome
from robotest.sim.apps.reach import ReachReport, Step, check_reachability, state_after
from robotest.sim.apps.spec import AppSpec, bundled_apps, load_app


@dataclass(frozen=True, slots=True)
class Coverage:
    """JaCoCo-style coverage: line coverage = covered lines / all lines, branch = outcomes / all."""

    lines_covered: int
    lines_total: int
    branches_covered: int
    branches_total: int
    covered_ids: frozenset[str]

    @property
    def line_ratio(self) -> float:
        return self.lines_covered / self.lines_total if self.lines_total else 0.0

    @property
    def branch_ratio(self) -> float:
        return self.branches_covered / self.branches_total if self.branches_total else 0.0


def coverage_of(spec: AppSpec, covered: frozenset[str] | set[str]) -> Coverage:
    lines = spec.line_ids & covered
    branches = spec.branch_ids & covered
    return Coverage(
        len(lines), len(spec.line_ids), len(branches), len(spec.branch_ids), frozenset(lines | branches)
    )


__all__ = [
    "AppEngine",
    "AppSpec",
    "AppState",
    "Coverage",
    "Outcome",
    "ReachReport",
    "Step",
    "bundled_apps",
    "check_reachability",
    "coverage_of",
    "load_app",
    "state_after",
]

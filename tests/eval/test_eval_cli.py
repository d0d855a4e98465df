"""``robotest eval`` end to end on a tiny budget: the table it writes agrees with the session logs."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from robotest.analyzer.metrics import coverage_over_time
from robotest.analyzer.session import load_session
from robotest.cli import app
from robotest.datasets.manifest import read_manifest
from robotest.eval.session_eval import touch_travel

pytestmark = pytest.mark.slow


def test_eval_writes_a_table_that_agrees_with_the_sessions(tmp_path: Path) -> None:
    out = tmp_path / "eval"
    args = ["eval", "-o", str(out), "--quick", "--strategies", "vtest,pop-center", "--repeats", "1"]
    args += ["--steps", "3", "--duration", "0", "--case-study-steps", "0"]
    result = CliRunner().invoke(app, args, env={"COLUMNS": "250"})
    assert result.exit_code == 0, result.output
    assert "Table 1" in result.output and "Acceptance checks" in result.output
    data = json.loads((out / "table1.json").read_text())
    assert data["budgets"] == {"200step": "3 steps"}
    rows = {r["approach"]: r for r in data["rows"]}
    assert set(rows) == {"VTest", "RoboTest-Center"}
    datasets = out / "datasets"
    for strategy, name, approach in (
        ("vtest", "table1-3step-single", "VTest"),
        ("pop-center", "table1-3step-mirrored", "RoboTest-Center"),
    ):
        manifest = read_manifest(datasets / name)
        (entry,) = manifest.sessions
        assert entry.strategy == strategy and entry.status == "done"
        row = rows[approach]
        assert row["sessions"] == 1 and row["steps_mean"] == 3
        log = load_session(datasets / name / entry.path)
        coverage = coverage_over_time(log)
        assert coverage is not None
        assert row["line_pct"] == pytest.approx(100 * coverage.lines.last)
        assert row["branch_pct"] == pytest.approx(100 * coverage.branches.last)
        assert row["arm_travel_mm"] == pytest.approx(entry.travel_mm, abs=0.01)  # the recorder's own
        assert row["travel_mm"] == pytest.approx(touch_travel(log)[-1])
        assert 0 < row["travel_mm"] < row["arm_travel_mm"]
        assert row["paper"]["line_pct"] > 0
    assert rows["VTest"]["compat"] is None and rows["RoboTest-Center"]["compat"] is not None
    relatives = {(r["subject"], r["baseline"], r["metric"], r["budget"]): r for r in data["relatives"]}
    travel = relatives[("RoboTest-Center", "VTest", "travel", "200step")]
    expected = 100 * (rows["RoboTest-Center"]["travel_mm"] / rows["VTest"]["travel_mm"] - 1)
    assert travel["ours_percent"] == pytest.approx(expected) and travel["paper_percent"] == -25.4
    checks = {c["name"]: c for c in data["checks"]}
    assert checks["monkey_finds_no_compat_bugs"]["passed"] is None  # Monkey did not run
    assert checks["center_vs_vtest_travel_200step"]["passed"] == (expected <= -25.4)
    assert checks["reference_strategies_find_every_reached_compat_bug"]["passed"] is not None
    assert data["case_study"] is None
    (center,) = [s for s in data["sessions"] if "pop-center" in s["session_id"]]
    assert center["phases_median_ms"]["photo"] > 0 and center["phases_median_ms"]["arm"] > 0
    md = (out / "table1.md").read_text()
    assert "| RoboTest-Center | 200step | 3 steps | 1 | 3 |" in md

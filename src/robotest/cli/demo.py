"""``robotest demo``: the main job end to end on the simulated rig — record, analyze, export for Rerun."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.console import Console

from robotest.analyzer.analysis import AnalyzeConfig, analyze_session
from robotest.analyzer.rerun_export import save_rrd
from robotest.cli.record import record_with_progress
from robotest.recorder.loop import Budget
from robotest.recorder.record import RecordConfig


def demo_command(
    out: Path = typer.Option(
        Path("robotest-demo"), "--out", help="Folder for the log, report and recording."
    ),
    app: str = typer.Option("shopping", "--app", help="A bundled app (robotest apps ls)."),
    steps: int = typer.Option(40, "--steps", help="Operations to explore."),
    strategy: str = typer.Option("pop-novelty", "--strategy", help="Exploration strategy."),
    seed: int = typer.Option(1, "--seed", help="Seed of the strategy and the simulated rig."),
) -> None:
    """Record a session on a phone with a notch, mirrored on a regular phone; analyze it; export it."""
    console = Console(stderr=True)
    out.mkdir(parents=True, exist_ok=True)
    session = out / "session.mcap"
    config = RecordConfig(
        app=app,
        device="phone-notch",
        reference="phone-regular",
        output=session,
        budget=Budget(steps=steps),
        strategy=strategy,
        seed=seed,
        overwrite=True,
    )
    console.print(f"1/3 record: {app} on phone-notch, mirrored on phone-regular, {strategy}, {steps} steps")
    recorded = record_with_progress(config, console)
    console.print("2/3 analyze")
    summary = analyze_session(session, out / "report", AnalyzeConfig())
    console.print("3/3 export for the Rerun viewer")
    rrd = out / "session.rrd"
    save_rrd(session, rrd)
    console.print(
        f"\n{recorded.steps} steps, {summary.screens} screens, {summary.crashes} crash bugs, "
        f"{summary.compat} compatibility bugs, travel {summary.travel_mm:.0f} mm "
        f"({recorded.clock_s:.0f} s of simulated time in {recorded.wall_s:.0f} s)"
    )
    console.print(f"session log:      {session}")
    console.print(f"report:           {out / 'report' / 'index.html'}")
    console.print(f"Rerun recording:  {rrd}   (open it with: .venv/bin/rerun {rrd})")

"""``robotest replay`` and ``robotest diff``."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.console import Console

from robotest.replayer.diff import diff_sessions, write_report
from robotest.replayer.replay import ReplayConfig, replay


def replay_command(
    session: Path = typer.Argument(..., help="The recorded session whose operations to re-issue."),
    device: str = typer.Option(..., "--device", help="Device profile of the device to replay on."),
    output: Path = typer.Option(..., "-o", "--output", help="The replay's session log (MCAP)."),
    rig: str = typer.Option("sim", "--rig", help="'sim' or a hardware rig file (TOML)."),
    seed: int | None = typer.Option(None, "--seed", help="Seed of the simulated rig (default: the source's)"),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace an existing output file."),
) -> None:
    """Re-issue a session's operations on another device, re-anchored on each target widget."""
    console = Console(stderr=True)
    summary = replay(ReplayConfig(session, device, output, rig, seed, overwrite))
    console.print(
        f"replayed {summary.steps} operations on {device}: travel {summary.travel_mm:.0f} mm, "
        f"{summary.clock_s:.0f} s of clock in {summary.wall_s:.0f} s wall"
    )
    console.print(f"log: {summary.path}")
    console.print(f"next: robotest diff {session} {summary.path} --report diff/")


def diff_command(
    dut: Path = typer.Argument(..., help="The session on the device under test."),
    reference: Path = typer.Argument(..., help="The same operations on the reference device (a replay)."),
    report: Path | None = typer.Option(None, "--report", help="Write diff.json and diff.md here."),
) -> None:
    """Pair two sessions' steps; an operation only the reference answers is a compatibility bug."""
    result = diff_sessions(dut, reference)
    counts = ", ".join(f"{k} {v}" for k, v in sorted(result.counts.items()))
    typer.echo(f"{len(result.steps)} paired steps: {counts}")
    for bug in result.compat_bugs:
        steps = ", ".join(map(str, bug.dut_steps))
        where = f"({bug.x:.3f}, {bug.y:.3f}) on {bug.target_text or '(no text)'}"
        typer.echo(f"compatibility bug: {bug.operation} at {where}: steps {steps}")
    if report is not None:
        for path in write_report(result, report):
            typer.echo(f"wrote {path}")

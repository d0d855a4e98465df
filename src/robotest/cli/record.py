"""``robotest record``: explore an app on a rig and log everything to one MCAP file."""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from robotest.clock import seconds_to_ns
from robotest.errors import ConfigError
from robotest.explore.base import strategy_names
from robotest.recorder.loop import Budget, RecordParams, RecordSummary
from robotest.recorder.loop import Progress as SessionProgress
from robotest.recorder.record import RecordConfig, record


def record_with_progress(config: RecordConfig, console: Console) -> RecordSummary:
    """Record with a progress bar: steps (or clock seconds), screens, crashes, compatibility, travel."""
    steps = config.budget.steps
    duration_s = config.budget.duration_ns / 1e9 if config.budget.duration_ns is not None else None
    total = float(steps) if steps is not None else duration_s
    columns = (
        TextColumn("[bold]recording"),
        BarColumn(),
        MofNCompleteColumn() if steps is not None else TextColumn("{task.completed:.0f}/{task.total:.0f} s"),
        TextColumn("{task.fields[stats]}"),
        TimeElapsedColumn(),
    )
    with Progress(*columns, console=console, transient=False) as bar:
        task = bar.add_task("record", total=total, stats="")

        def on_step(progress: SessionProgress) -> None:
            done = progress.steps if steps is not None else progress.elapsed_ns / 1e9
            stats = (
                f"screens {len(progress.screens)} · crashes {progress.crashes} · "
                f"compat {progress.compat_candidates} · travel {progress.travel_mm:.0f} mm"
            )
            bar.update(task, completed=min(done, total or done), stats=stats)

        return record(config, on_step)


def record_command(
    output: Path = typer.Option(..., "-o", "--output", help="The session log to write (MCAP)."),
    app: str = typer.Option(
        ...,
        "--app",
        help="A bundled app (robotest apps ls), an app spec file, or a web app as url:http://...",
    ),
    device: str = typer.Option("phone-notch", "--device", help="Device profile of the device under test."),
    reference: str | None = typer.Option(
        None, "--reference", help="Device profile of a reference device: mirror every operation on it."
    ),
    strategy: str = typer.Option(
        "pop-center", "--strategy", help=f"Exploration strategy: {', '.join(strategy_names())}."
    ),
    steps: int | None = typer.Option(None, "--steps", help="Budget: this many operations."),
    duration: float | None = typer.Option(None, "--duration", help="Budget: this many clock seconds."),
    seed: int = typer.Option(0, "--seed", help="Seed of the strategy and of the simulated rig."),
    rig: str = typer.Option("sim", "--rig", help="'sim' or a hardware rig file (TOML)."),
    theme: str = typer.Option("light", "--theme", help="UI theme of the simulated apps: light or dark."),
    app_label: str | None = typer.Option(
        None, "--app-label", help="The app's name under its launcher icon (needed on hardware)."
    ),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace an existing output file."),
    device_backend: str | None = typer.Option(
        None,
        "--device-backend",
        help="Simulated devices from a backend (app, web) or your module.path:Factory.",
    ),
    no_truth: bool = typer.Option(
        False, "--no-truth", help="Simulated rig: do not log the simulator's truth (/sim topics)."
    ),
    no_probe: bool = typer.Option(
        False,
        "--no-probe",
        help="With --reference: do not click the widgets only the reference shows (the paper's method).",
    ),
) -> None:
    """Record a session: explore the app, log every frame, detection, decision, command and event."""
    if (steps is None) == (duration is None):
        raise ConfigError("give exactly one budget: --steps N or --duration SECONDS")
    if theme not in ("light", "dark"):
        raise ConfigError(f"--theme must be light or dark, got {theme!r}")
    budget = Budget(steps=steps, duration_ns=seconds_to_ns(duration) if duration is not None else None)
    chosen_theme: Literal["light", "dark"] = "light" if theme == "light" else "dark"
    config = RecordConfig(
        app=app,
        device=device,
        output=output,
        budget=budget,
        strategy=strategy,
        reference=reference,
        seed=seed,
        rig=rig,
        theme=chosen_theme,
        app_label=app_label,
        overwrite=overwrite,
        device_backend=device_backend,
        log_truth=not no_truth,
        params=RecordParams(probe_reference_only=not no_probe),
    )
    console = Console(stderr=True)
    summary = record_with_progress(config, console)
    state = "interrupted, log finalised" if summary.interrupted else "done"
    console.print(
        f"[bold]{state}[/]: {summary.steps} steps, {summary.screens} screens, "
        f"{summary.crashes} crashes, {summary.compat_candidates} compatibility candidates, "
        f"travel {summary.travel_mm:.0f} mm on the device under test "
        f"({summary.arm_travel_mm:.0f} mm in all), "
        f"{summary.clock_s:.0f} s of clock in {summary.wall_s:.0f} s wall"
    )
    console.print(f"log: {summary.path}")
    console.print(
        "next: "
        f"robotest log check {summary.path} · robotest analyze {summary.path} --report report/ · "
        f"robotest view {summary.path}"
    )

"""``robotest eval``: the paper's Table 1 (and its case-study timing), reproduced on the simulated rig."""

from __future__ import annotations

import os
import shlex
import sys
from dataclasses import replace
from pathlib import Path

import typer
from rich.console import Console
from rich.progress import BarColumn, Progress, TaskID, TextColumn, TimeElapsedColumn
from rich.table import Table as RichTable

from robotest.cli.datasets import split_names
from robotest.datasets.make import MakeProgress
from robotest.datasets.manifest import find_datasets, read_manifest
from robotest.eval.estimate import estimate_run
from robotest.eval.run import EvalConfig, EvalResult, run_eval, write_results
from robotest.eval.table import TABLE_HEADER, phases_lines, table_lines


def eval_command(
    output: Path = typer.Option(..., "-o", "--output", help="Directory for datasets and result files."),
    quick: bool = typer.Option(
        False, "--quick", help="1 app, 2 repeats, 12 steps / 90 s, all approaches: minutes, not days."
    ),
    apps: str | None = typer.Option(
        None, "--apps", help="Comma-separated apps (default: bundled phone apps)."
    ),
    approaches: str | None = typer.Option(
        None, "--strategies", help="Comma-separated strategies of the approaches to run (default: all six)."
    ),
    repeats: int | None = typer.Option(None, "--repeats", help="Sessions per app and approach."),
    steps: int | None = typer.Option(None, "--steps", help="The step budget (paper: 200); 0 leaves it out."),
    duration: float | None = typer.Option(
        None, "--duration", help="The clock budget in seconds (paper: 3600); 0 leaves it out."
    ),
    case_study_steps: int | None = typer.Option(
        None, "--case-study-steps", help="Steps of the HMI timing case study (paper: 100); 0 leaves it out."
    ),
    workers: int = typer.Option(2, "--workers", help="Processes for recording and for analysis."),
    datasets_root: Path | None = typer.Option(
        None, "--datasets", help="ROOT of the recorded datasets (default: OUTPUT/datasets); resumable."
    ),
    steps_from_time: bool = typer.Option(
        False,
        "--steps-from-time",
        help="Judge the step budget on the first N steps of the clock-budget sessions (a third less time).",
    ),
    estimate: bool = typer.Option(
        False,
        "--estimate",
        help="Record nothing: estimate this run's time from the sessions under --datasets.",
    ),
) -> None:
    """Reproduce Table 1: coverage, distinct crash and compatibility bugs, travel; beside the paper."""
    config = EvalConfig.quick(output, workers) if quick else EvalConfig(output, workers=workers)
    if apps is not None:
        config = replace(config, apps=split_names(apps))
    if approaches is not None:
        config = replace(config, strategies=split_names(approaches))
    if repeats is not None:
        config = replace(config, repeats=repeats)
    if steps is not None:
        config = replace(config, steps=steps or None)
    if duration is not None:
        config = replace(config, duration_s=duration or None)
    if steps_from_time:
        config = replace(config, steps_from_time=True)
    if datasets_root is not None:
        config = replace(config, datasets_root=datasets_root)
    if case_study_steps is not None:
        config = replace(config, case_study_steps=case_study_steps or None)
    console = Console(stderr=True)
    if estimate:
        print_estimate(config)
        return
    result = _run_with_progress(config, console)
    command = (
        "robotest " + " ".join(shlex.quote(a) for a in sys.argv[1:]) if sys.argv[1:] else "robotest eval"
    )
    md, js = write_results(result, config, command)
    print_result(result, Console())
    console.print(f"results: {md} · {js} · {result.wall_s / 60:.1f} min")


def _run_with_progress(config: EvalConfig, console: Console) -> EvalResult:
    columns = (
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        TextColumn("{task.completed:.1f}/{task.total:.0f}"),
        TimeElapsedColumn(),
    )
    with Progress(*columns, console=console) as bar:
        tasks: dict[str, TaskID] = {}

        def on_dataset(name: str, p: MakeProgress) -> None:
            if name not in tasks:
                tasks[name] = bar.add_task(name, total=p.total)
            bar.update(tasks[name], total=p.total, completed=p.completed)

        def on_analysis(done: int, total: int) -> None:
            if "analysis" not in tasks:
                tasks["analysis"] = bar.add_task("analysis", total=total)
            bar.update(tasks["analysis"], completed=done)

        return run_eval(config, on_dataset, on_analysis)


def print_result(result: EvalResult, console: Console) -> None:
    table = RichTable(*TABLE_HEADER, title="Table 1 (paper in parentheses)")
    for cells in table_lines(result.table):
        table.add_row(*cells)
    console.print(table)
    relatives = RichTable(
        "subject", "baseline", "metric", "budget", "paper", "ours", title="Relative differences"
    )
    for rel in result.table.relatives:
        ours = "N/A" if rel.ours_percent is None else f"{rel.ours_percent:+.1f} %"
        relatives.add_row(
            rel.subject, rel.baseline, rel.metric, rel.budget, f"{rel.paper_percent:+.1f} %", ours
        )
    console.print(relatives)
    checks = RichTable("check", "result", "detail", title="Acceptance checks")
    for c in result.table.checks:
        verdict = {True: "[green]pass[/]", False: "[red]FAIL[/]", None: "n/a"}[c.passed]
        checks.add_row(c.name, verdict, c.detail)
    console.print(checks)
    if result.case_study is not None:
        cs = result.case_study
        phases = RichTable(
            "phase", "ours mean s", "ours median s", "paper s", title=f"Case study: {cs.app} on {cs.device}"
        )
        for cells in phases_lines(cs.phases_mean_ms, cs.phases_median_ms):
            phases.add_row(*cells)
        console.print(phases)


def print_estimate(config: EvalConfig) -> None:
    """The time ``config`` would take, at the CPU costs measured in the recorded datasets."""
    root = config.datasets_root or config.output / "datasets"
    entries = [e for d in find_datasets(root) for e in read_manifest(d).sessions]
    cores = float(os.cpu_count() or 1)
    result = estimate_run(
        entries,
        config.strategies,
        len(config.apps),
        config.repeats,
        None if config.steps_from_time else config.steps,  # the step row then costs nothing extra
        config.duration_s,
        cores,
    )
    typer.echo(f"estimate from {len(entries)} recorded sessions under {root}, {cores:.0f} cores:")
    for line in result.lines():
        typer.echo(f"  {line}")

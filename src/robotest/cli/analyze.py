"""``robotest analyze``: reports from session logs, optionally re-perceiving them; CI exit codes."""

from __future__ import annotations

from pathlib import Path

import typer

from robotest.analyzer.analysis import BUG_KINDS, AnalyzeConfig, analyze_target
from robotest.analyzer.params import parse_params
from robotest.errors import ConfigError


def parse_fail_on(text: str) -> frozenset[str]:
    """``"crash,compat"`` -> the bug kinds that make the command fail."""
    kinds = frozenset(part.strip() for part in text.split(",") if part.strip())
    if unknown := sorted(kinds - BUG_KINDS):
        raise ConfigError(
            f"--fail-on {text!r}: unknown bug kind {', '.join(unknown)}; use crash, compat or both"
        )
    return kinds


def analyze_command(
    target: Path = typer.Argument(..., help="A session log (.mcap) or a dataset directory of them."),
    report: Path | None = typer.Option(
        None, "--report", help="Report directory (default: <session>.report/ beside the log)."
    ),
    fail_on: str = typer.Option(
        "", "--fail-on", help="Exit 1 when bugs of these kinds are found: crash,compat."
    ),
    reperceive: bool = typer.Option(
        False, "--reperceive", help="Re-run perception and the comparator over the logged photos."
    ),
    param: list[str] = typer.Option(
        [], "--param", help="A perception parameter for --reperceive, section.field=value (repeatable)."
    ),
    workers: int = typer.Option(2, "--workers", help="Processes for a dataset directory."),
    ray: str | None = typer.Option(
        None, "--ray", help="Analyze a dataset as Ray tasks on the cluster at this address (ray extra)."
    ),
) -> None:
    """Analyze sessions: steps, screens, travel, phase times, crash and compatibility bugs, coverage."""
    kinds = parse_fail_on(fail_on)
    config = AnalyzeConfig(reperceive=reperceive, params=parse_params(param), workers=workers)
    report_dir = (
        report if report is not None else target.with_name(target.name.removesuffix(".mcap") + ".report")
    )
    runner = None
    if ray is not None:
        from robotest.datasets.ray_runner import ray_runner

        if not target.is_dir():
            raise ConfigError(f"--ray analyzes a dataset directory; {target} is not one (drop --ray)")

        runner = ray_runner(ray)
    summaries = analyze_target(target, report_dir, config, runner)
    failed = False
    for s in summaries:
        if s.error:
            typer.echo(f"{s.session}: error: {s.error}", err=True)
            failed = True
            continue
        line = (
            f"{s.session}: {s.steps} steps, {s.screens} screens, {s.crashes} crash bugs, "
            f"{s.compat} compatibility bugs, travel {s.travel_mm:.0f} mm"
        )
        if s.reproduced is not None:
            line += ", re-perception " + ("reproduced the recorded results" if s.reproduced else "differs")
        typer.echo(line)
    typer.echo(f"report: {report_dir / 'index.html'}")
    found = sum(s.bugs_of(kinds) for s in summaries)
    if kinds and found:
        typer.echo(f"failing: {found} bugs of kind {', '.join(sorted(kinds))}", err=True)
    if failed or (kinds and found):
        raise typer.Exit(1)

"""``robotest log info|check|recover``: look into, validate and salvage session logs."""

from __future__ import annotations

from pathlib import Path

import typer

from robotest.clock import ns_to_seconds
from robotest.schema import check, info, recover

app = typer.Typer(help="Inspect, validate and recover session logs (MCAP).", no_args_is_help=True)


@app.command("info")
def info_command(session: Path = typer.Argument(..., help="Session log (.mcap).")) -> None:
    """Topics, message counts, duration, session metadata and size."""
    summary = info(session)
    meta = summary.metadata
    typer.echo(
        f"file:        {summary.path} ({summary.size_bytes / 1e6:.2f} MB, {summary.chunk_count} chunks)"
    )
    typer.echo(f"schema:      version {meta.schema_version}, written by robotest {meta.tool_version}")
    typer.echo(f"duration:    {ns_to_seconds(summary.duration_ns):.3f} s ({meta.clock} clock)")
    typer.echo(f"messages:    {summary.message_count}")
    typer.echo(f"rig:         {meta.rig}")
    devices = ", ".join(f"{role}={profile}" for role, profile in meta.devices.items())
    typer.echo(f"devices:     {devices}")
    typer.echo(f"app:         {meta.app}")
    typer.echo(f"strategy:    {meta.strategy} (seed {meta.seed})")
    for key, value in meta.extra.items():
        typer.echo(f"{key + ':':<12} {value}")
    if summary.attachments:
        typer.echo(f"attachments: {', '.join(summary.attachments)}")
    typer.echo("topics:")
    width = max((len(topic) for topic in summary.topics), default=0)
    for topic, (type_name, count) in summary.topics.items():
        typer.echo(f"  {topic:<{width}}  {count:>8}  {type_name}")


@app.command("check")
def check_command(session: Path = typer.Argument(..., help="Session log (.mcap).")) -> None:
    """Validate a session log: one line per problem, exit code 1 if there is any."""
    problems = check(session)
    for problem in problems:
        typer.echo(f"{session}: {problem}")
    if problems:
        raise typer.Exit(1)
    typer.echo(f"{session}: ok")


@app.command("recover")
def recover_command(
    source: Path = typer.Argument(..., help="Truncated or unfinished session log."),
    output: Path = typer.Argument(..., help="Where to write the rebuilt, indexed log."),
) -> None:
    """Rebuild a valid, indexed log from every complete chunk of a damaged one."""
    report = recover(source, output)
    typer.echo(f"{output}: {report}")
    if not report.session_metadata:
        typer.echo(f"{output}: warning: no robotest.session metadata was salvaged", err=True)

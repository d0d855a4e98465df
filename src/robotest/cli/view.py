"""``robotest view``: a session in the Rerun viewer, or saved headless as an ``.rrd`` file."""

from __future__ import annotations

from pathlib import Path

import typer

from robotest.analyzer.rerun_export import ExportStats, open_viewer, save_rrd


def _describe(stats: ExportStats) -> str:
    return (
        f"{stats.photos} photos, {stats.rectified} rectified screens, {stats.widget_sets} widget sets, "
        f"{stats.joint_states} arm poses, {stats.operations} operations, {stats.events} events, "
        f"{stats.bugs} bugs"
    )


def view_command(
    session: Path = typer.Argument(..., help="Session log (.mcap)."),
    save: Path | None = typer.Option(
        None, "--save", help="Write a Rerun recording (.rrd) instead of opening the viewer."
    ),
) -> None:
    """Triage a session in Rerun: photos, screens, widgets, taps, the arm in 3D, events and bugs."""
    if save is not None:
        stats = save_rrd(session, save)
        typer.echo(f"saved {save}: {_describe(stats)}; open it with `rerun {save}`")
        return
    stats = open_viewer(session)
    typer.echo(f"sent to the Rerun viewer: {_describe(stats)}")

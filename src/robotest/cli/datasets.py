"""``robotest datasets make|ls|info``: collections of sessions recorded on the simulated rig."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import typer
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn
from rich.table import Table

from robotest.datasets.make import MakeProgress, make_dataset
from robotest.datasets.manifest import (
    DatasetSpec,
    Manifest,
    SessionEntry,
    find_datasets,
    read_manifest,
    totals,
)

app = typer.Typer(help="Datasets: many sessions with a manifest.", no_args_is_help=True)


def split_names(text: str) -> tuple[str, ...]:
    """``"a, b,c"`` -> ``("a", "b", "c")``."""
    return tuple(part.strip() for part in text.split(",") if part.strip())


def make_with_progress(
    spec: DatasetSpec, root: Path, workers: int, console: Console
) -> tuple[Path, Manifest]:
    """``make_dataset`` behind a progress bar counting sessions (fractions of running ones included)."""
    columns = (
        TextColumn(f"[bold]{spec.name}"),
        BarColumn(),
        TextColumn("{task.completed:.1f}/{task.total:.0f} sessions"),
        TextColumn("{task.fields[last]}"),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
    )
    with Progress(*columns, console=console) as bar:
        task = bar.add_task("make", total=1, last="")

        def on_progress(p: MakeProgress) -> None:
            last = f"{p.last.session_id}: {p.last.status}" if p.last is not None else ""
            bar.update(task, total=p.total, completed=p.completed, last=last)

        return make_dataset(spec, root, workers, on_progress)


@app.command("make")
def make_command(
    name: str = typer.Argument(..., help="Dataset name: the directory ROOT/NAME."),
    apps: str = typer.Option(..., "--apps", help="Comma-separated apps (robotest apps ls)."),
    devices: str = typer.Option("phone-notch", "--devices", help="Comma-separated devices under test."),
    reference: str = typer.Option(
        "", "--reference", help="Comma-separated reference devices (one per device class); none: no mirror."
    ),
    strategies: str = typer.Option("pop-center", "--strategies", help="Comma-separated strategies."),
    repeats: int = typer.Option(1, "--repeats", help="Sessions per app, device and strategy."),
    steps: int | None = typer.Option(None, "--steps", help="Budget: this many operations per session."),
    duration: float | None = typer.Option(
        None, "--duration", help="Budget: this many seconds of session clock per session."
    ),
    workers: int = typer.Option(2, "--workers", help="Sessions recorded at once, each in its own process."),
    output: Path = typer.Option(Path("datasets"), "-o", "--output", help="ROOT directory of datasets."),
) -> None:
    """Record a dataset (resumable: re-run the same command to finish a stopped one)."""
    spec = DatasetSpec(
        name=name,
        apps=split_names(apps),
        devices=split_names(devices),
        strategies=split_names(strategies),
        repeats=repeats,
        references=split_names(reference),
        steps=steps,
        duration_s=duration,
    )
    console = Console(stderr=True)
    dataset_dir, manifest = make_with_progress(spec, output, workers, console)
    show_manifest(manifest, Console())
    failed = [e for e in manifest.sessions if e.status != "done"]
    for e in failed:
        console.print(f"[red]{e.session_id}: {e.status}[/] {e.error}")
    console.print(
        f"dataset: {dataset_dir} · next: robotest analyze {dataset_dir} --report {dataset_dir}.report"
    )
    if failed:
        raise typer.Exit(1)


@app.command("ls")
def ls_command(root: Path = typer.Argument(Path("datasets"), help="Directory holding datasets.")) -> None:
    """List the datasets under ROOT with their totals."""
    table = Table("dataset", "budget", "sessions", "steps", "crashes", "compat", "sim h", "wall h")
    for directory in find_datasets(root):
        manifest = read_manifest(directory)
        t = totals(manifest.sessions)
        table.add_row(
            str(directory),
            manifest.spec.budget_label,
            f"{t['sessions']:.0f} done / {len(manifest.sessions)} tried",
            f"{t['steps']:.0f}",
            f"{t['crashes']:.0f}",
            f"{t['compat_candidates']:.0f}",
            f"{t['duration_sim_s'] / 3600:.2f}",
            f"{t['duration_wall_s'] / 3600:.2f}",
        )
    Console().print(table)


@app.command("info")
def info_command(dataset: Path = typer.Argument(..., help="A dataset directory.")) -> None:
    """Show a dataset's spec, one row per session and the totals."""
    show_manifest(read_manifest(dataset), Console())


def show_manifest(manifest: Manifest, console: Console) -> None:
    spec = manifest.spec
    console.print(
        f"[bold]{spec.name}[/]: apps {', '.join(spec.apps)} · devices {', '.join(spec.devices)} · "
        f"reference {', '.join(spec.references) or 'none'} · strategies {', '.join(spec.strategies)} · "
        f"{spec.repeats} repeats · budget {spec.budget_label}"
    )
    console.print(session_table(manifest.sessions))


def session_table(rows: Sequence[SessionEntry]) -> Table:
    table = Table(
        "session",
        "seed",
        "status",
        "steps",
        "screens",
        "crashes",
        "compat",
        "travel mm",
        "sim s",
        "wall s",
        show_footer=True,
    )
    for e in sorted(rows, key=lambda e: e.session_id):
        table.add_row(
            e.session_id,
            str(e.seed),
            e.status if e.status == "done" else f"[red]{e.status}[/]",
            str(e.steps),
            str(e.screens),
            str(e.crashes),
            str(e.compat_candidates),
            f"{e.travel_mm:.0f}",
            f"{e.duration_sim_s:.0f}",
            f"{e.duration_wall_s:.0f}",
        )
    t = totals(rows)
    footer = (
        f"total ({t['sessions']:.0f} done)",
        "",
        "",
        f"{t['steps']:.0f}",
        "",
        f"{t['crashes']:.0f}",
        f"{t['compat_candidates']:.0f}",
        f"{t['travel_mm']:.0f}",
        f"{t['duration_sim_s']:.0f}",
        f"{t['duration_wall_s']:.0f}",
    )
    for column, text in zip(table.columns, footer, strict=True):
        column.footer = text
    return table

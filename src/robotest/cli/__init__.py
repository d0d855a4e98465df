"""The ``robotest`` command line: parses, builds a config, calls a library function, nothing else.

Each command group lives in its own module of this package and is mounted here. A
:class:`~robotest.errors.RobotestError` is printed as one line on stderr with exit code 1, never
as a traceback.
"""

from __future__ import annotations

import sys

import typer

from robotest import __version__
from robotest.errors import RobotestError

app = typer.Typer(
    name="robotest",
    help="Non-intrusive GUI exploration testing with a camera and a robotic arm.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)


def _print_version(value: bool) -> None:
    if value:
        typer.echo(f"robotest {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(
        False, "--version", help="Print the version and exit.", callback=_print_version, is_eager=True
    ),
) -> None:
    """Non-intrusive GUI exploration testing with a camera and a robotic arm."""


def _mount() -> None:
    """Mount each command group; one line per group module of this package."""
    from robotest.cli import arm, log, sim
    from robotest.sim import gallery

    app.add_typer(log.app, name="log")
    app.add_typer(arm.app, name="arm")
    app.add_typer(sim.devices_app, name="devices")
    app.add_typer(sim.apps_app, name="apps")
    app.add_typer(gallery.app, name="sim")
    from robotest.cli import calibrate
    from robotest.cli.calibrate_arm import arm_command

    calibrate.app.command("arm")(arm_command)
    app.add_typer(calibrate.app, name="calibrate")
    from robotest.cli.record import record_command

    app.command("record")(record_command)
    from robotest.cli.replay import diff_command, replay_command

    app.command("replay")(replay_command)
    app.command("diff")(diff_command)
    from robotest.cli.analyze import analyze_command
    from robotest.cli.view import view_command

    app.command("analyze")(analyze_command)
    app.command("view")(view_command)
    from robotest.cli.demo import demo_command

    app.command("demo")(demo_command)
    from robotest.cli import datasets
    from robotest.cli.eval import eval_command

    app.add_typer(datasets.app, name="datasets")
    app.command("eval")(eval_command)


_mount()


def main(argv: list[str] | None = None) -> None:
    """Console-script entry point."""
    try:
        app(args=argv, prog_name="robotest")
    except RobotestError as err:
        typer.echo(f"error: {err}", err=True)
        sys.exit(1)

"""``robotest arm emulate uarm|dexarm|dobot``: serve an arm's firmware protocol on a pseudo-terminal."""

from __future__ import annotations

import signal
import threading

import typer

from robotest.arm.emulators.registry import EMULATORS, open_emulator
from robotest.errors import ConfigError

app = typer.Typer(help="Arm tools: firmware emulators.", no_args_is_help=True)


@app.command("emulate")
def emulate_command(
    firmware: str = typer.Argument(..., help=f"Which firmware to emulate: {', '.join(sorted(EMULATORS))}."),
    time_scale: float = typer.Option(
        1.0, "--time-scale", help="Motion time factor (0.1 = ten times faster)."
    ),
) -> None:
    """Print the pty path a driver can open, then serve until Ctrl-C."""
    if not time_scale > 0:
        raise ConfigError(f"--time-scale must be > 0, got {time_scale}")
    emulator = open_emulator(firmware, time_scale=time_scale)
    # started in the background by a script, SIGINT arrives ignored: stopping on it is this command's contract
    signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        # Ctrl-C may come as soon as the port is printed, before this thread runs on (a loaded machine)
        emulator.start()
        typer.echo(emulator.port)
        threading.Event().wait()  # a lock wait that a signal interrupts (POSIX, Python >= 3.2)
    except KeyboardInterrupt:
        typer.echo("stopped", err=True)
    finally:
        emulator.stop()

"""Drivers by name, and ``robotest arm emulate``."""

from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path

import pytest
import typer

from robotest.arm.drivers.registry import driver_names, open_arm, register_driver, unregister_driver
from robotest.arm.drivers.sim import GantryArm, SimArm
from robotest.arm.drivers.uarm import UArmDriver
from robotest.arm.emulators.registry import open_emulator
from robotest.cli import arm as arm_cli
from robotest.clock import SimClock
from robotest.errors import ConfigError
from robotest.geometry import DeskPoint


def test_every_driver_is_registered() -> None:
    assert driver_names() == ["dexarm", "dobot", "gantry-sim", "sim", "uarm"]


def test_open_arm_builds_sim_and_real_drivers() -> None:
    clock = SimClock()
    assert isinstance(open_arm("sim", clock=clock, home=DeskPoint(200.0, 0.0, 60.0)), SimArm)
    assert isinstance(open_arm("gantry-sim"), GantryArm)
    with open_emulator("uarm", time_scale=0.05) as emulator, open_arm("uarm", port=emulator.port) as arm:
        assert isinstance(arm, UArmDriver)
        assert arm.position() == DeskPoint(180.0, 0.0, 80.0)


def test_unknown_names_and_settings_are_config_errors() -> None:
    with pytest.raises(ConfigError, match="known drivers: dexarm, dobot"):
        open_arm("kuka")
    with pytest.raises(ConfigError, match="bad settings"):
        open_arm("sim", wheels=4)
    with pytest.raises(ConfigError, match="no emulator"):
        open_emulator("kuka")


def test_a_user_backend_can_be_registered() -> None:
    register_driver("my-sim", lambda **s: SimArm(SimClock(), **s))
    try:
        assert isinstance(open_arm("my-sim"), SimArm)
        with pytest.raises(ConfigError, match="already registered"):
            register_driver("my-sim", lambda **s: SimArm(SimClock(), **s))
    finally:
        unregister_driver("my-sim")


def test_cli_emulate_prints_the_port_and_stops_on_ctrl_c() -> None:
    process = subprocess.Popen(
        [sys.executable, "-m", "robotest.cli", "arm", "emulate", "dobot", "--time-scale", "0.1"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert process.stdout is not None
        port = process.stdout.readline().strip()
        assert port.startswith("/dev/pts/") and Path(port).exists()
        # the emulator is another process: on a loaded machine its reply may take more than a second
        with open_arm("dobot", port=port, reply_timeout_s=5.0) as arm:
            assert arm.position().x == pytest.approx(180.0)
        process.send_signal(signal.SIGINT)
        assert process.wait(timeout=10) == 0
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()


def test_cli_emulate_stops_on_a_ctrl_c_that_comes_as_the_port_is_printed(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # on a loaded machine a script may read the port and send SIGINT before the command waits
    printed: list[tuple[str, bool]] = []

    def echo(message: str, err: bool = False) -> None:
        printed.append((message, err))
        if message.startswith("/dev/pts/"):
            raise KeyboardInterrupt  # the signal, delivered right after the port is out

    monkeypatch.setattr(typer, "echo", echo)
    monkeypatch.setattr(signal, "signal", lambda *args: None)  # pytest keeps its own handler
    try:
        arm_cli.emulate_command("dobot", time_scale=0.1)
    except KeyboardInterrupt:
        pytest.fail("the Ctrl-C escaped the command (typer exits 130 on it)")
    assert printed[-1] == ("stopped", True)


def test_cli_emulate_refuses_an_unknown_firmware() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "robotest.cli", "arm", "emulate", "kuka"],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert result.returncode == 1 and "no emulator for 'kuka'" in result.stderr

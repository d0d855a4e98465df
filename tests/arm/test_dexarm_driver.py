"""The DexArm driver against its Marlin emulator on a pty, including bad input."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from robotest.arm.drivers.dexarm import DexArmConfig, DexArmDriver, desk_to_dexarm, dexarm_to_desk
from robotest.arm.emulators.dexarm import DexArmEmulator
from robotest.errors import DriverError
from robotest.geometry import DeskPoint


@pytest.fixture
def emulator() -> Iterator[DexArmEmulator]:
    emu = DexArmEmulator(time_scale=0.05)
    emu.start()
    yield emu
    emu.stop()


def _driver(emulator: DexArmEmulator, reply_timeout_s: float = 0.5) -> DexArmDriver:
    config = DexArmConfig(port=emulator.port, reply_timeout_s=reply_timeout_s, motion_timeout_s=5.0)
    return DexArmDriver(config)


def test_frames_convert_both_ways() -> None:
    point = DeskPoint(250.0, 40.0, 12.0)
    assert desk_to_dexarm(point, 5.0) == (-40.0, 250.0, 7.0)
    assert dexarm_to_desk(*desk_to_dexarm(point, 5.0), 5.0) == point


def test_move_in_the_dexarm_frame_and_wait_with_m400(emulator: DexArmEmulator) -> None:
    with _driver(emulator) as arm:
        assert arm.position() == DeskPoint(180.0, 0.0, 80.0)
        result = arm.move_to(DeskPoint(220.0, 30.0, 20.0), 150.0)
        assert result.end == DeskPoint(220.0, 30.0, 20.0)
        sent = [e.data for e in arm.telemetry.exchanges if e.direction == "tx"]
        assert sent[-3:] == [b"G1 F9000 X-30.00 Y220.00 Z20.00\r\n", b"M400\r\n", b"M114\r\n"]
        assert b"".join(emulator.received) == b"".join(sent)
        assert arm.telemetry.joint_samples[-1].names == ("yaw", "shoulder", "elbow", "wrist")


def test_unreachable_move_is_refused(emulator: DexArmEmulator) -> None:
    with _driver(emulator) as arm, pytest.raises(DriverError, match="out of reach"):
        arm.move_to(DeskPoint(600.0, 0.0, 20.0), 100.0)


@pytest.mark.parametrize(
    ("fault", "message"),
    [
        ("silent", "no complete reply"),
        ("partial", "partial line"),
        ("garbage", "unreadable reply"),
        ("error", "Printer halted"),
    ],
)
def test_bad_replies_are_clear_errors(emulator: DexArmEmulator, fault: str, message: str) -> None:
    with _driver(emulator, reply_timeout_s=0.2) as arm:
        emulator.faults.append(fault)  # type: ignore[arg-type]
        with pytest.raises(DriverError, match=message):
            arm.position()


def test_unknown_command_and_vanishing_port(emulator: DexArmEmulator) -> None:
    with _driver(emulator, reply_timeout_s=0.3) as arm:
        with pytest.raises(DriverError, match="Unknown command"):
            arm.command("M9999")
        emulator.vanish()
        with pytest.raises(DriverError, match="vanished"):
            arm.position()

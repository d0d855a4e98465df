"""The uArm driver against its firmware emulator on a pty, including bad input."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from robotest.arm.drivers.uarm import UArmConfig, UArmDriver
from robotest.arm.emulators.uarm import UArmEmulator
from robotest.errors import DriverError
from robotest.geometry import DeskPoint


@pytest.fixture
def emulator() -> Iterator[UArmEmulator]:
    emu = UArmEmulator(time_scale=0.05)
    emu.start()
    yield emu
    emu.stop()


def _driver(emulator: UArmEmulator, **overrides: float) -> UArmDriver:
    settings = {"reply_timeout_s": 0.5, "motion_timeout_s": 5.0, "poll_interval_s": 0.005, **overrides}
    return UArmDriver(UArmConfig(port=emulator.port, **settings))  # type: ignore[arg-type]


def test_move_waits_for_the_end_and_logs_every_byte(emulator: UArmEmulator) -> None:
    with _driver(emulator) as arm:
        assert arm.position() == DeskPoint(180.0, 0.0, 80.0)
        result = arm.move_to(DeskPoint(220.0, 30.0, 20.0), 150.0)
        assert result.end == DeskPoint(220.0, 30.0, 20.0)
        assert result.path_mm == pytest.approx(DeskPoint(180.0, 0.0, 80.0).distance_to(result.end))
        sent = [e.data for e in arm.telemetry.exchanges if e.direction == "tx"]
        assert b"#3 G1 X220.00 Y30.00 Z20.00 F9000\n" in sent
        assert any(d.startswith(b"#") and d.endswith(b"M2200\n") for d in sent)
        received = b"".join(e.data for e in arm.telemetry.exchanges if e.direction == "rx")
        assert b"$3 ok\n" in received and b"ok V0" in received
        assert any(r.startswith("@3 ") for r in arm.reports)  # reports while moving were skipped
        assert len(arm.telemetry.joint_samples) >= 2
        assert b"".join(emulator.received) == b"".join(sent)  # the log holds exactly what went out


def test_the_arcing_g0_move_is_available(emulator: UArmEmulator) -> None:
    config = UArmConfig(port=emulator.port, reply_timeout_s=0.5, poll_interval_s=0.005, move_code="G0")
    with UArmDriver(config) as arm:
        arm.move_to(DeskPoint(200.0, 0.0, 40.0), 150.0)
        assert b"#2 G0 X200.00 Y0.00 Z40.00 F9000\n" in [e.data for e in arm.telemetry.exchanges]


def test_unreachable_move_is_e22(emulator: UArmEmulator) -> None:
    with _driver(emulator) as arm, pytest.raises(DriverError, match=r"E22 \(the target is out of range"):
        arm.move_to(DeskPoint(600.0, 0.0, 20.0), 100.0)


@pytest.mark.parametrize(
    ("fault", "message"),
    [
        ("silent", "no complete reply"),
        ("partial", "partial line"),
        ("garbage", "unreadable reply"),
        ("wrong_sequence", "out of step"),
        ("error", r"E25 \(the operation failed\)"),
    ],
)
def test_bad_replies_are_clear_errors(emulator: UArmEmulator, fault: str, message: str) -> None:
    with _driver(emulator, reply_timeout_s=0.2) as arm:
        emulator.faults.append(fault)  # type: ignore[arg-type]
        with pytest.raises(DriverError, match=message):
            arm.position()


def test_port_vanishing_mid_session_is_a_driver_error(emulator: UArmEmulator) -> None:
    with _driver(emulator, reply_timeout_s=0.3) as arm:
        arm.move_to(DeskPoint(200.0, 0.0, 40.0), 150.0)
        emulator.vanish()
        with pytest.raises(DriverError, match="vanished"):
            arm.move_to(DeskPoint(210.0, 0.0, 40.0), 150.0)


def test_a_missing_port_is_a_driver_error() -> None:
    with pytest.raises(DriverError, match="cannot open serial port"):
        UArmDriver(UArmConfig(port="/dev/does-not-exist"))

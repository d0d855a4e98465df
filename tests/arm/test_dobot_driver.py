"""The Dobot driver and the third-party client pydobot against the Magician emulator."""

from __future__ import annotations

import struct
from collections.abc import Iterator

import pytest
from pydobot import Dobot

from robotest.arm.drivers.dobot import (
    DobotCommand,
    DobotConfig,
    DobotDriver,
    checksum,
    checksum_ok,
    encode_frame,
)
from robotest.arm.emulators.dobot import DobotEmulator
from robotest.errors import DriverError
from robotest.geometry import DeskPoint


@pytest.fixture
def emulator() -> Iterator[DobotEmulator]:
    emu = DobotEmulator(time_scale=0.05)
    emu.start()
    yield emu
    emu.stop()


def _driver(emulator: DobotEmulator, reply_timeout_s: float = 0.5) -> DobotDriver:
    return DobotDriver(
        DobotConfig(
            port=emulator.port, reply_timeout_s=reply_timeout_s, motion_timeout_s=5.0, poll_interval_s=0.005
        )
    )


def test_frame_layout_and_checksums() -> None:
    frame = encode_frame(DobotCommand.GET_POSE, 0x00)
    assert frame == bytes([0xAA, 0xAA, 0x02, 10, 0x00, (-10) & 0xFF])
    payload = bytes([84, 3]) + struct.pack("<B4f", 2, 200.0, 0.0, 30.0, 0.0)
    assert (sum(payload) + checksum(payload)) & 0xFF == 0
    # pydobot's "% 255" variant differs only when the sum is 0 or 1 mod 256; both are accepted.
    assert checksum_ok(bytes([0x00, 0x00]), 1) and checksum_ok(bytes([0x00, 0x00]), 0)
    assert not checksum_ok(bytes([10, 0]), 0x00)


def test_move_runs_through_the_queue(emulator: DobotEmulator) -> None:
    with _driver(emulator) as arm:
        assert arm.position() == pytest.approx(DeskPoint(180.0, 0.0, 80.0))
        result = arm.move_to(DeskPoint(220.0, 30.0, 20.0), 150.0)
        assert result.end == pytest.approx(DeskPoint(220.0, 30.0, 20.0), abs=1e-4)
        sent = b"".join(e.data for e in arm.telemetry.exchanges if e.direction == "tx")
        assert sent == b"".join(emulator.received)
        ptp = encode_frame(DobotCommand.SET_PTP_CMD, 0x03, struct.pack("<B4f", 2, 220.0, 30.0, 20.0, 0.0))
        assert ptp in sent
        assert len(arm.telemetry.joint_samples) >= 2
        assert arm.telemetry.joint_samples[-1].names == ("j1", "j2", "j3", "j4")


def test_unreachable_target_raises_the_alarm(emulator: DobotEmulator) -> None:
    with _driver(emulator) as arm:
        with pytest.raises(DriverError, match="alarms"):
            arm.move_to(DeskPoint(600.0, 0.0, 20.0), 100.0)
        arm.move_to(DeskPoint(200.0, 0.0, 40.0), 150.0)  # the alarm was cleared; the arm still works


@pytest.mark.parametrize(
    ("fault", "message"),
    [
        ("silent", "expected 3 bytes, got 0"),
        ("partial", "no complete reply"),
        ("garbage", "garbage"),
        ("wrong_sequence", "out of step"),
    ],
)
def test_bad_replies_are_clear_errors(emulator: DobotEmulator, fault: str, message: str) -> None:
    with _driver(emulator, reply_timeout_s=0.2) as arm:
        emulator.faults.append(fault)  # type: ignore[arg-type]
        with pytest.raises(DriverError, match=message):
            arm.position()


def test_vanishing_port(emulator: DobotEmulator) -> None:
    with _driver(emulator, reply_timeout_s=0.3) as arm:
        emulator.vanish()
        with pytest.raises(DriverError, match="vanished"):
            arm.position()


def test_pydobot_drives_the_emulator(emulator: DobotEmulator) -> None:
    client = Dobot(port=emulator.port)
    try:
        x, y, z, *_ = client.pose()
        assert (x, y, z) == pytest.approx((180.0, 0.0, 80.0))
        client.move_to(210.0, 20.0, 40.0, 0.0, wait=True)
        x, y, z, *_ = client.pose()
        assert (x, y, z) == pytest.approx((210.0, 20.0, 40.0), abs=1e-3)
        assert emulator.bad_frames == 0  # its "% 255" checksums were all accepted
    finally:
        client.close()

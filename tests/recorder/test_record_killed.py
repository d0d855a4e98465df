"""A recorder killed with SIGKILL leaves a log that `robotest log recover` restores."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from robotest.schema import SessionReader, check, recover, topics
from robotest.schema import messages as msg


def test_a_killed_recorder_leaves_a_recoverable_log(tmp_path: Path) -> None:
    log = tmp_path / "killed.mcap"
    command = [
        sys.executable,
        "-m",
        "robotest.cli",
        "record",
        "--app",
        "notes",
        "--device",
        "phone-regular",
        "--steps",
        "500",
        "--seed",
        "2",
        "-o",
        str(log),
    ]
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and (not log.exists() or log.stat().st_size < 400_000):
            assert process.poll() is None, process.stderr.read().decode() if process.stderr else ""
            time.sleep(0.2)
        time.sleep(1.5)  # let it run on past a few periodic flushes
        os.kill(process.pid, signal.SIGKILL)
        process.wait(timeout=10)
    finally:
        if process.poll() is None:
            process.kill()
    assert log.stat().st_size >= 400_000
    restored = tmp_path / "restored.mcap"
    report = recover(log, restored)
    assert report.messages > 0 and report.session_metadata
    assert check(restored) == []
    with SessionReader(restored) as reader:
        photos = list(reader.records(topics.camera_image("dut"), msg.CompressedImage))
        assert reader.metadata.app == "notes"
    assert len(photos) >= 3

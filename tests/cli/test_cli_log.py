"""``robotest log info|check|recover`` as a user types them."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from robotest.cli import main
from robotest.schema import topics
from robotest.schema.messages import StepResult
from tests.schema.conftest import session_entries, write_session


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    with pytest.raises(SystemExit) as exc:
        main(list(argv))
    out, err = capsys.readouterr()
    code = exc.value.code
    return (code if isinstance(code, int) else 1), out, err


@pytest.fixture
def session(tmp_path: Path) -> Path:
    return write_session(tmp_path / "session.mcap", session_entries(20), chunk_size=8 * 1024)


def test_info_lists_topics_counts_duration_and_metadata(
    capsys: pytest.CaptureFixture[str], session: Path
) -> None:
    code, out, _ = run(capsys, "log", "info", str(session))
    assert code == 0
    assert "messages:    260" in out
    assert "duration:    1.911 s (sim clock)" in out
    assert "devices:     dut=phone_notch, ref=phone_regular" in out
    assert "strategy:    pop_center (seed 7)" in out
    assert "source_session_id: abc123" in out
    line = next(x for x in out.splitlines() if "/dut/camera/image/compressed" in x)
    assert line.split()[1:] == ["20", "sensor_msgs/msg/CompressedImage"]


def test_check_passes_a_valid_session(capsys: pytest.CaptureFixture[str], session: Path) -> None:
    code, out, _ = run(capsys, "log", "check", str(session))
    assert (code, out) == (0, f"{session}: ok\n")


def test_check_prints_one_line_per_problem_and_exits_1(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    entries = session_entries(2)
    orphan = next(r for _, _, r in entries if isinstance(r, StepResult))
    entries.append(
        (
            topics.step("dut"),
            orphan.stamp_ns + 10**9,
            replace(orphan, stamp_ns=orphan.stamp_ns + 10**9, step=9),
        )
    )
    entries.append((topics.step("ref"), orphan.stamp_ns, replace(orphan, step=8)))
    path = write_session(tmp_path / "broken.mcap", entries)
    code, out, _ = run(capsys, "log", "check", str(path))
    assert code == 1
    assert out.splitlines() == [
        f"{path}: /dut/step: step result 9 at {orphan.stamp_ns + 10**9} ns has no operation",
        f"{path}: /ref/step: step result 8 at {orphan.stamp_ns} ns has no operation",
    ]


def test_recover_rebuilds_a_cut_session_that_then_passes_check(
    capsys: pytest.CaptureFixture[str], session: Path, tmp_path: Path
) -> None:
    data = session.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) * 6 // 10])
    assert run(capsys, "log", "check", str(cut))[0] == 1
    out_path = tmp_path / "recovered.mcap"
    code, out, _ = run(capsys, "log", "recover", str(cut), str(out_path))
    assert code == 0
    assert out.startswith(f"{out_path}: saved ")
    assert "damaged or incomplete record" in out
    assert run(capsys, "log", "check", str(out_path))[:2] == (0, f"{out_path}: ok\n")


@pytest.mark.parametrize("command", ["info", "check"])
@pytest.mark.parametrize("content", [b"", b"not an mcap file", None])
def test_bad_input_is_one_error_line_and_exit_1(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, command: str, content: bytes | None
) -> None:
    path = tmp_path / "bad.mcap"
    if content is not None:
        path.write_bytes(content)
    code, out, err = run(capsys, "log", command, str(path))
    assert code == 1
    lines = (err if command == "info" else out).splitlines()
    assert len(lines) == 1
    assert str(path) in lines[0]
    assert "Traceback" not in out + err


def test_recover_of_a_non_mcap_is_one_error_line(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    junk = tmp_path / "junk.bin"
    junk.write_bytes(b"\x00" * 100)
    code, _out, err = run(capsys, "log", "recover", str(junk), str(tmp_path / "out.mcap"))
    assert code == 1
    assert err.startswith(f"error: {junk}: ") and err.count("\n") == 1

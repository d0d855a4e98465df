from pathlib import Path

from robotest.analyzer.bugs import find_compat_bugs, find_crash_bugs
from robotest.analyzer.session import load_session
from tests.analyzer.conftest import write_compat_session, write_crash_session, write_mirrored_crash_session


def test_the_same_crash_twice_is_one_bug_and_another_screen_another(tmp_path: Path) -> None:
    path = tmp_path / "crashes.mcap"
    write_crash_session(path)
    bugs = find_crash_bugs(load_session(path))
    assert len(bugs) == 2
    buy, pay = bugs
    assert buy.steps == (2, 5) and pay.steps == (7,)
    assert buy.screen_fingerprint == "home" and pay.screen_fingerprint == "cart"
    assert [p.target_text for p in buy.last_operations] == ["Buy"]
    assert buy.message == "ShopNow has stopped" and buy.role == "dut"
    # the first occurrence's path starts at the session start; the third crash's at the previous crash
    assert [p.target_text for p in buy.path] == ["Buy"]
    assert [p.target_text for p in pay.path] == ["Cart", "Pay"]
    assert buy.before_frame_ns is not None and buy.before_frame_ns < buy.after_frame_ns


def test_a_longer_operation_history_tells_crashes_apart(tmp_path: Path) -> None:
    path = tmp_path / "crashes.mcap"
    write_crash_session(path)
    # with two operations in the key the two Buy crashes differ: one came from the launch, one from Back
    bugs = find_crash_bugs(load_session(path), last_operations=2)
    assert len(bugs) == 3


def test_one_button_crashing_both_devices_is_one_bug(tmp_path: Path) -> None:
    path = tmp_path / "mirrored.mcap"
    write_mirrored_crash_session(path)
    bugs = find_crash_bugs(load_session(path))
    # two taps 0.21 apart on one button (target-less, as Monkey's), each crashing both devices
    assert len(bugs) == 1
    assert bugs[0].steps == (1, 3) and bugs[0].role == "dut"
    assert [(p.x, p.y) for p in bugs[0].last_operations] == [(0.15, 0.22)]


def test_compat_candidates_on_one_target_are_one_bug(tmp_path: Path) -> None:
    path = tmp_path / "compat.mcap"
    write_compat_session(path)
    log = load_session(path)
    bugs = find_compat_bugs(log)
    assert len(bugs) == 1
    bug = bugs[0]
    assert bug.steps == (1, 3)
    assert bug.operation.kind == "click" and (bug.operation.x, bug.operation.y) == (0.05, 0.02)
    assert bug.screen_fingerprint == "home"
    assert bug.dut_before_ns is not None and bug.dut_before_ns < bug.dut_after_ns
    assert bug.ref_before_ns is not None and bug.ref_before_ns < bug.ref_after_ns
    assert find_crash_bugs(log) == []

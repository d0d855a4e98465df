from pathlib import Path

import pytest

from robotest.analyzer import metrics
from robotest.analyzer.session import load_session
from robotest.schema import messages as msg
from robotest.schema.writer import SessionWriter
from tests.analyzer.conftest import (
    HOME,
    TinySession,
    calibration_attachments,
    tiny_metadata,
    widget,
    write_crash_session,
)


def test_screens_travel_and_phases_come_from_the_log(tmp_path: Path) -> None:
    path = tmp_path / "crashes.mcap"
    write_crash_session(path)
    log = load_session(path)
    screens = metrics.screens_over_time(log)
    assert screens.values[0] == 1.0 and screens.last == 3.0  # home, crash, cart
    assert list(screens.seconds) == sorted(screens.seconds)
    travel = metrics.travel_over_time(log)
    assert travel.values == (50.0, 90.0, 130.0, 180.0, 220.0, 270.0)
    phases = metrics.phase_medians_ms(log.steps["dut"])
    assert phases["arm"] == 2000.0 and phases["photo"] == 60.0 and phases["response"] == 300.0
    assert phases["perception"] == pytest.approx(100.0 + 3.5e-6)  # steps 1..6 add 1..6 ns
    assert metrics.phase_medians_ms(()) == dict.fromkeys(metrics.PHASES, 0.0)
    assert metrics.coverage_over_time(log) is None and metrics.perception_accuracy(log) is None


def test_coverage_and_perception_accuracy_against_truth(tmp_path: Path) -> None:
    path = tmp_path / "truth.mcap"
    w, h = 720, 1560  # phone-notch, no housing over the panel
    truth_widgets = (
        *(
            msg.TruthWidget(
                t.id, "button", t.text, (t.box.x0 * w, t.box.y0 * h, t.box.x1 * w, t.box.y1 * h), True, True
            )
            for t in HOME
        ),
        msg.TruthWidget("missed", "button", "Help", (500.0, 1400.0, 700.0, 1500.0), True, True),
        msg.TruthWidget("hidden", "button", "Ghost", (0.0, 0.0, 100.0, 100.0), False, False),
    )
    with SessionWriter(path, tiny_metadata(), calibration_attachments(("dut",))) as writer:
        s = TinySession(writer)
        # perceived: both home buttons (one box a little off) and one box where truth has nothing
        shifted = widget("Cart", 0.11, 0.31, 0.41, 0.36)
        stamp = s.photo("dut", "home", (HOME[0], shifted, widget("", 0.5, 0.6, 0.6, 0.7)))
        s.truth("dut", stamp, "home", truth_widgets, lines=20)
        stamp = s.photo("dut", "home", HOME)
        s.truth("dut", stamp, "home", truth_widgets, lines=35)
    log = load_session(path)
    accuracy = metrics.perception_accuracy(log)
    assert accuracy is not None
    assert accuracy.frames == 2 and accuracy.truth_widgets == 6  # the invisible one does not count
    assert accuracy.found == 4 and accuracy.recall == pytest.approx(4 / 6)
    assert accuracy.perceived == 5 and accuracy.precision == pytest.approx(4 / 5)
    coverage = metrics.coverage_over_time(log)
    assert coverage is not None
    assert coverage.lines.values == (0.2, 0.35) and coverage.lines_total == 100
    assert coverage.branches.values == (5 / 25, 8 / 25)


def test_the_visible_area_leaves_out_the_housing() -> None:
    area = metrics.visible_area("hmi-7in-framed")
    assert area is not None and (area.x0, area.x1, area.y1) == (0.0, 736.0, 480.0)
    box = area.normalise((368.0, 0.0, 800.0, 240.0))
    assert box is not None and (box.x0, box.x1, box.y1) == (0.5, 1.0, 0.5)
    assert metrics.visible_area("no-such-device") is None

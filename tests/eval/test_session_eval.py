"""Ground truth of compatibility bugs from the /sim truth of a (synthetic) mirrored session."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from robotest.analyzer.session import SessionLog
from robotest.eval.session_eval import compat_truth, crash_truth, first_steps, touch_travel
from robotest.schema import messages as msg
from robotest.schema.session import SessionMetadata

# phone-notch's notch covers x 210..510, y 0..104 (device px, 720x1560); phone-regular has none.
SEARCH = (316.0, 54.0, 404.0, 100.0)  # shopping's search icon: drawn under the notch
ROW = (32.0, 400.0, 688.0, 528.0)


def truth(stamp_ns: int, screen: str, search_visible: bool, lines: int = 10) -> msg.SimTruth:
    widgets = (
        msg.TruthWidget("search", "image", "", SEARCH, search_visible, True),
        msg.TruthWidget("products[0]", "button", "Apples", ROW, True, True),
    )
    return msg.SimTruth(stamp_ns, screen, False, False, widgets, lines, 100, 2, 50)


def op(step: int, stamp_ns: int, x_px: float, y_px: float, kind: str = "click") -> msg.Operation:
    x, y = x_px / 720, y_px / 1560
    return msg.Operation(stamp_ns, step, kind, x, y, x, y, "random")


def result(o: msg.Operation) -> msg.StepResult:
    return msg.StepResult(
        o.stamp_ns + 500, o.step, o.kind, False, 1.0, "", "", 0.0, 0, 0, 0, 0, 0, "no_change"
    )


def session(
    operations: tuple[msg.Operation, ...],
    events: tuple[msg.Event, ...] = (),
    ref: bool = True,
    ref_responds: frozenset[int] = frozenset({1, 2}),
) -> SessionLog:
    """A mirrored session on the shopping home screen. The reference opens the search screen at the
    steps in ``ref_responds`` (then the recorder's back brings it home); the device under test never
    responds."""
    devices = {"dut": "phone-notch", **({"ref": "phone-regular"} if ref else {})}
    dut_truth = [truth(1_000, "home", False)] + [truth(o.stamp_ns + 500, "home", False) for o in operations]
    ref_truth = [truth(1_000, "home", True)]
    for o in operations:
        answered = o.step in ref_responds
        ref_truth.append(
            truth(o.stamp_ns + 500, "search" if answered else "home", True, 14 if answered else 10)
        )
        ref_truth.append(truth(o.stamp_ns + 700, "home", True))
    return SessionLog(
        path=Path("synthetic.mcap"),
        metadata=SessionMetadata("sim", devices, "shopping", "random", 0, "sim", 0),
        roles=tuple(devices),
        start_ns=0,
        end_ns=10**9,
        operations=operations,
        events=events,
        steps={role: tuple(result(o) for o in operations) for role in devices},
        widgets={},
        screens={},
        truth={"dut": tuple(dut_truth), **({"ref": tuple(ref_truth)} if ref else {})},
        frame_counts={},
        joint_state_count=0,
        calibrations={},
    )


def test_a_tap_on_the_hidden_icon_reaches_the_seeded_bug_and_its_report_is_right() -> None:
    log = session((op(1, 2_000, 360, 77), op(2, 3_000, 360, 464), op(3, 4_000, 100, 77)))
    result = compat_truth(log, [(1,)])
    assert result.reached == ("home/search",)
    assert result.found == ("home/search",)
    assert result.false_positives == 0 and result.reported == 1
    assert result.touched_hidden == ("home/search",)  # step 3 (x 100) is outside the notch: sensed


def test_a_report_at_a_step_that_reached_nothing_is_a_false_positive_and_a_miss_stays_missed() -> None:
    log = session((op(1, 2_000, 360, 77), op(2, 3_000, 360, 464)))
    result = compat_truth(log, [(2,)])
    assert result.reached == ("home/search",)
    assert result.found == ()
    assert result.false_positives == 1


def test_a_tap_that_the_reference_did_not_answer_reaches_nothing() -> None:
    log = session((op(1, 2_000, 360, 77),), ref_responds=frozenset())
    assert compat_truth(log, []).reached == ()
    assert compat_truth(log, [(1,)]).false_positives == 1


def test_uncompared_steps_are_told_apart() -> None:
    events = (msg.Event(2_100, 1, "mirror_out_of_sync", "screens differed"),)
    result = compat_truth(session((op(1, 2_000, 360, 77),), events), [])
    assert result.reached == ("home/search",) and result.reached_uncompared == ("home/search",)


def test_without_a_reference_hidden_touches_are_counted_but_nothing_is_reached() -> None:
    result = compat_truth(session((op(1, 2_000, 360, 77), op(2, 3_000, 0, 0, "back")), ref=False), [])
    assert result.reached == () and result.touched_hidden == ("home/search",)


def test_first_steps_is_the_session_as_if_its_budget_had_been_shorter() -> None:
    events = (msg.Event(3_100, 2, "compat_candidate", "only the reference changed"),)
    log = session((op(1, 2_000, 360, 77), op(2, 3_000, 360, 77), op(3, 4_000, 360, 464)), events)
    short = first_steps(log, 1)
    assert [o.step for o in short.operations] == [1] and short.events == ()
    assert short.end_ns == 3_000
    assert all(t.stamp_ns < 3_000 for t in short.truth["dut"]) and len(short.truth["dut"]) == 2
    assert [r.step for r in short.steps["ref"]] == [1]
    assert first_steps(log, 3) is log
    assert compat_truth(first_steps(log, 2), [(2,)]).found == ("home/search",)


def test_crash_truth_names_the_widget_whose_operation_crashed_the_app() -> None:
    log = session((op(1, 2_000, 360, 464), op(2, 3_000, 360, 464)))
    crashed = msg.SimTruth(2_500, "crash_dialog", True, False, (), 12, 100, 2, 50)
    log = replace(log, truth={**log.truth, "dut": (log.truth["dut"][0], crashed, log.truth["dut"][2])})
    assert crash_truth(log) == ("home/products[0]",)  # step 2 starts on the crash dialog: not counted


def test_touch_travel_is_the_path_from_touch_to_touch_on_the_device_under_test() -> None:
    mm = 720 / 64.0  # phone-notch: 720 px across 64 mm
    tap = op(1, 10_000, 90, 450)
    move = op(2, 20_000, 90 + 30 * mm, 450 + 40 * mm)  # 50 mm from the first
    slide = replace(op(3, 40_000, 90 + 30 * mm, 450 + 40 * mm, "slide"), y2=(450 + 60 * mm) / 1560)
    on_reference = replace(op(3, 30_000, 700, 1500), strategy="recovery", strategy_state='{"role": "ref"}')
    log = replace(session((tap, move, slide)), operations=(tap, move, on_reference, slide))
    assert touch_travel(log) == pytest.approx((0.0, 50.0, 70.0))  # the slide's 20 mm stroke

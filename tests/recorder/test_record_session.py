"""The whole record flow in-process on the simulated rig: a short session, its log, its guarantees."""

from pathlib import Path

import pytest

from robotest.recorder.loop import Budget, RecordParams, RecordSummary
from robotest.recorder.record import RecordConfig, record
from robotest.schema import SessionReader, check, topics
from robotest.schema import messages as msg

STEPS = 4


SUMMARIES: dict[Path, RecordSummary] = {}


def session(tmp_path: Path, name: str, **overrides: object) -> Path:
    settings: dict[str, object] = {
        "app": "notes",
        "device": "phone-notch",
        "output": tmp_path / name,
        "budget": Budget(steps=STEPS),
        "strategy": "pop-center",
        "seed": 3,
    }
    settings.update(overrides)
    config = RecordConfig(**settings)  # type: ignore[arg-type]
    summary = record(config)
    assert summary.steps == config.budget.steps
    SUMMARIES[config.output] = summary
    return config.output


def decisions(path: Path) -> list[tuple[int, str, float, float, str]]:
    with SessionReader(path) as reader:
        return [
            (op.step, op.kind, round(op.x, 6), round(op.y, 6), op.strategy)
            for op in reader.records(topics.OPERATION, msg.Operation)
        ]


def frames(path: Path) -> list[bytes]:
    with SessionReader(path) as reader:
        return [image.data for image in reader.records(topics.camera_image("dut"), msg.CompressedImage)]


@pytest.fixture(scope="module")
def first(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return session(tmp_path_factory.mktemp("rec"), "first.mcap")


def test_a_session_log_passes_check_and_holds_every_kind_of_record(first: Path) -> None:
    assert check(first) == []
    with SessionReader(first) as reader:
        present = set(reader.topics())
        steps = list(reader.records(topics.step("dut"), msg.StepResult))
    for topic in (
        topics.camera_image("dut"),
        topics.camera_info("dut"),
        topics.screen("dut"),
        topics.widgets("dut"),
        topics.step("dut"),
        topics.OPERATION,
        topics.ARM_COMMAND,
        topics.ARM_JOINT_STATES,
        topics.sim_truth("dut"),
    ):
        assert topic in present, topic
    assert [s.step for s in steps] == list(range(1, STEPS + 1))
    assert all(s.arm_ns > 0 and s.photo_ns > 0 for s in steps if s.outcome != "refused")


def test_a_single_device_is_charged_all_the_arm_travel(first: Path) -> None:
    summary = SUMMARIES[first]
    assert summary.travel_mm == pytest.approx(summary.arm_travel_mm) and summary.travel_mm > 0


def test_the_same_seed_gives_the_same_session(first: Path, tmp_path: Path) -> None:
    again = session(tmp_path, "again.mcap")
    assert decisions(again) == decisions(first)
    assert frames(again) == frames(first)


def test_decisions_do_not_depend_on_the_simulators_truth(first: Path, tmp_path: Path) -> None:
    blind = session(tmp_path, "blind.mcap", log_truth=False)
    with SessionReader(blind) as reader:
        assert not any(topics.is_sim(t) for t in reader.topics())
    assert decisions(blind) == decisions(first)


def test_a_reference_device_mirrors_every_operation_and_probes_what_the_notch_hides(tmp_path: Path) -> None:
    path = session(
        tmp_path, "mirror.mcap", app="shopping", seed=1, reference="phone-regular", budget=Budget(steps=2)
    )
    with SessionReader(path) as reader:
        dut_steps = list(reader.records(topics.step("dut"), msg.StepResult))
        ref_steps = list(reader.records(topics.step("ref"), msg.StepResult))
        dut, ref = [s.step for s in dut_steps], [s.step for s in ref_steps]
        probes = [
            o for o in reader.records(topics.OPERATION, msg.Operation) if o.strategy == msg.PROBE_STRATEGY
        ]
        candidates = [e for e in reader.records(topics.EVENTS, msg.Event) if e.kind == "compat_candidate"]
        hidden = next(
            w
            for t in reader.records(topics.sim_truth("dut"), msg.SimTruth)
            for w in t.widgets
            if w.id == "search"  # truth, for the test's judgement only
        )
    assert dut == ref == [1, 2]
    # Each device is charged its own exploration; the swings between the two are the arm's alone.
    summary = SUMMARIES[path]
    assert summary.travel_mm == dut_steps[-1].travel_mm > 0
    assert summary.arm_travel_mm > dut_steps[-1].travel_mm + ref_steps[-1].travel_mm
    # The search icon sits wholly under phone-notch's notch: only the reference shows it, so it is probed,
    # and the probe changes the reference alone.
    x0, y0, x1, y1 = hidden.box_px
    assert not hidden.visible
    probed = [(p.step, p.x * 720, p.y * 1560) for p in probes]
    assert any(x0 <= x <= x1 and y0 <= y <= y1 for _, x, y in probed), probed
    assert [e.step for e in candidates] == [step for step, x, y in probed if x0 <= x <= x1 and y0 <= y <= y1]


def test_without_probing_only_the_strategy_decides(tmp_path: Path) -> None:
    path = session(
        tmp_path,
        "noprobe.mcap",
        app="shopping",
        seed=1,
        reference="phone-regular",
        budget=Budget(steps=1),
        params=RecordParams(probe_reference_only=False),
    )
    assert {strategy for *_, strategy in decisions(path)} <= {"pop-center", msg.RECOVERY_STRATEGY}


def test_an_unread_app_label_is_found_on_the_launcher_by_trying_its_icons(tmp_path: Path) -> None:
    # a label OCR can never read (here: one not on the screen at all) leaves only the icon's look
    path = session(tmp_path, "unread.mcap", app_label="Qzxv", budget=Budget(steps=1))
    with SessionReader(path) as reader:
        learned = [e for e in reader.records(topics.EVENTS, msg.Event) if e.kind == "launcher_learned"]
        recovery = [
            (o.step, o.kind)
            for o in reader.records(topics.OPERATION, msg.Operation)
            if o.strategy == "recovery"
        ]
        explored = next(
            o for o in reader.records(topics.OPERATION, msg.Operation) if o.strategy != "recovery"
        )
        shown = [
            t.screen_id
            for t in reader.records(topics.sim_truth("dut"), msg.SimTruth)
            if t.stamp_ns < explored.stamp_ns
        ]  # truth, for the test's judgement only
    assert len(learned) == 1 and "found by trying" in learned[0].message
    assert recovery[:2] == [(0, "home"), (0, "click")]  # home, then the icon that reopened the app
    assert shown[-1] != "launcher"  # the exploration starts in the app again

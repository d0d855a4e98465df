"""Record on the notched phone, replay on the regular one, diff: the notch's hidden widget is found, and
two regular phones disagree nowhere. Ground truth comes from the simulator's /sim topics (evaluation).

The notched session is recorded with live mirroring, whose probe clicks the icon the notch hides; the
replay on a second regular phone and the diff must then find exactly the steps that clicked it."""

from pathlib import Path

import pytest

from robotest.recorder.loop import Budget
from robotest.recorder.record import RecordConfig, record
from robotest.replayer.diff import diff_sessions
from robotest.replayer.replay import ReplayConfig, recorded_operations, replay
from robotest.schema import SessionReader, topics
from robotest.schema import messages as msg

STEPS = 4
SEED = 1


def session(folder: Path, device: str, reference: str | None = None) -> Path:
    config = RecordConfig(
        app="shopping",
        device=device,
        output=folder / f"{device}.mcap",
        budget=Budget(steps=STEPS),
        strategy="pop-center",
        seed=SEED,
        reference=reference,
    )
    record(config)
    return config.output


def hidden_widget_taps(path: Path) -> set[int]:
    """Steps whose operation point lies on a widget the device does not show (truth: visible False)."""
    with SessionReader(path) as reader:
        operations = [
            op for op in reader.records(topics.OPERATION, msg.Operation) if op.strategy != "recovery"
        ]
        truths = list(reader.records(topics.sim_truth("dut"), msg.SimTruth))
    width, height = 720, 1560  # both phones' panels
    hits = set()
    for op in operations:
        before = [t for t in truths if t.stamp_ns <= op.stamp_ns][-1]
        x, y = op.x * width, op.y * height
        for w in before.widgets:
            x0, y0, x1, y1 = w.box_px
            if not w.visible and w.operable and x0 <= x <= x1 and y0 <= y <= y1:
                hits.add(op.step)
    return hits


@pytest.fixture(scope="module")
def notch_session(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return session(tmp_path_factory.mktemp("notch"), "phone-notch", reference="phone-regular")


def test_a_replay_reissues_every_operation_and_links_its_source(notch_session: Path, tmp_path: Path) -> None:
    out = tmp_path / "replay.mcap"
    summary = replay(ReplayConfig(notch_session, "phone-regular", out))
    assert summary.steps == len(recorded_operations(notch_session))
    with SessionReader(out) as reader:
        assert reader.metadata.extra["source_session"] == str(notch_session)
        assert reader.metadata.devices["dut"] == "phone-regular"
        replayed = [op for op in reader.records(topics.OPERATION, msg.Operation) if op.strategy == "replay"]
    assert [op.kind for op in replayed] == [op.kind.value for op in recorded_operations(notch_session)]

    report = diff_sessions(notch_session, out)
    found = {step for bug in report.compat_bugs for step in bug.dut_steps}
    reached = hidden_widget_taps(notch_session)
    assert reached, "the mirrored session should probe the widget the notch hides"
    assert found == reached


def test_two_regular_phones_show_no_compatibility_bug(tmp_path: Path) -> None:
    regular = session(tmp_path, "phone-regular")
    again = tmp_path / "again.mcap"
    replay(ReplayConfig(regular, "phone-regular", again, seed=SEED + 1))
    assert diff_sessions(regular, again).compat_bugs == ()

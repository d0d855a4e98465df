"""Re-perception over a real simulated session: the recorded results come back, changes are reported."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from numpy.typing import NDArray

from robotest.analyzer.params import PerceptionParams
from robotest.analyzer.reperceive import diff_widgets, make_eyes_factory, reperceive
from robotest.analyzer.session import load_session
from robotest.cli import main
from robotest.geometry import ScreenBox
from robotest.perception.ocr import TextReader
from robotest.recorder.eyes import Eyes
from robotest.schema import messages as msg
from robotest.schema import topics
from robotest.schema.reader import SessionReader


@pytest.mark.slow
def test_reperceiving_with_the_recorded_parameters_reproduces_the_recording(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, recorded_session: Path
) -> None:
    report = tmp_path / "report"
    with pytest.raises(SystemExit) as exc:
        main(["analyze", str(recorded_session), "--reperceive", "--report", str(report)])
    out, err = capsys.readouterr()
    assert exc.value.code == 0, err
    data = json.loads((report / "report.json").read_text())["reperception"]
    assert data["frame_changes"] == [] and data["step_changes"] == []
    assert data["crashes"]["gained"] == data["crashes"]["lost"] == []
    assert data["compat"]["gained"] == data["compat"]["lost"] == []
    assert data["reproduced"] and "re-perception reproduced the recorded results" in out
    log = load_session(recorded_session)
    with SessionReader(report / "reperceived.mcap") as side:
        counts = {t: i.message_count for t, i in side.topics().items()}
        assert side.metadata.extra["reperceived_from"] == str(recorded_session)
        for role in ("dut", "ref"):
            assert counts[topics.widgets(role)] == len(log.widgets[role]) == data["frames_by_role"][role]
            assert counts[topics.step(role)] == len(log.steps[role])
            new_steps = [e.record for e in side.messages(topics.step(role))]
            assert [s.changed for s in new_steps] == [s.changed for s in log.steps[role]]  # type: ignore[union-attr]


class _NoText:
    """An OCR engine that reads nothing: every text widget is lost."""

    def detect_and_read(
        self, image: NDArray[np.uint8]
    ) -> list[tuple[NDArray[np.float64], str, float, list[tuple[str, tuple[int, int, int, int]]]]]:
        return []

    def read(self, crop: NDArray[np.uint8]) -> tuple[str, float]:
        return "", 0.0


@pytest.mark.slow
def test_other_perception_is_reported_against_the_recording(tmp_path: Path, recorded_session: Path) -> None:
    log = load_session(recorded_session)
    reader = TextReader(backend=_NoText())
    real = make_eyes_factory(log, PerceptionParams())

    def blind_eyes(role: str) -> Eyes:
        eyes = real(role)
        eyes.state.extractor.reader = reader
        return eyes

    result = reperceive(log, tmp_path / "side.mcap", eyes_factory=blind_eyes)
    assert result.frames == sum(len(log.widgets[r]) for r in log.roles)
    assert not result.reproduced
    assert result.frame_changes, "reading no text must change the widgets of every screen with text"
    assert all(change.lost for change in result.frame_changes)
    lost_text = [c for c in result.frame_changes if any("'" in lost for lost in c.lost)]
    assert lost_text  # screen names are ordinal within a session, so they need not change with the text
    assert all("'" not in gained for c in result.frame_changes for gained in c.gained)


def test_diff_widgets_names_lost_and_gained_widgets() -> None:
    ok = msg.Widget("a", "button", "OK", ScreenBox(0.1, 0.1, 0.3, 0.2), 0.9)
    cancel = msg.Widget("b", "button", "Cancel", ScreenBox(0.5, 0.1, 0.8, 0.2), 0.9)
    recorded = msg.WidgetArray(1, (ok, cancel), "f1")
    assert diff_widgets("dut", recorded, msg.WidgetArray(1, (ok, cancel), "f1")) is None
    moved = msg.Widget("b", "button", "Cancel", ScreenBox(0.5, 0.1, 0.81, 0.2), 0.9)
    change = diff_widgets("dut", recorded, msg.WidgetArray(1, (ok, moved), "f1"))
    assert change is not None and change.recorded_fingerprint == change.new_fingerprint == "f1"
    assert change.lost == ("button 'Cancel' at (0.500, 0.100)-(0.800, 0.200)",)
    assert change.gained == ("button 'Cancel' at (0.500, 0.100)-(0.810, 0.200)",)
    renamed = diff_widgets("dut", recorded, msg.WidgetArray(1, (ok, cancel), "f2"))
    assert renamed is not None and renamed.lost == renamed.gained == ()

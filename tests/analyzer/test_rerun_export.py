"""``robotest view --save``: the .rrd read back holds photos, boxes, joint transforms and events."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import pytest
import rerun.blueprint as rrb
from rerun.chunk import RrdReader

from robotest.analyzer.rerun_export import TIMELINE, triage_blueprint
from robotest.analyzer.session import load_session
from robotest.cli import main
from tests.analyzer.conftest import write_crash_session


def rows_by_entity(path: Path) -> dict[str, dict[str, int]]:
    """Entity path -> component column -> rows holding it, over every chunk of the recording."""
    out: dict[str, dict[str, int]] = defaultdict(lambda: defaultdict(int))
    for chunk in RrdReader(path).stream():
        batch = chunk.to_record_batch()
        for name in batch.schema.names:
            column = batch.column(name)
            out[chunk.entity_path][name] += len(column) - column.null_count
    return out


def first_value(path: Path, entity: str, column: str) -> object:
    for chunk in RrdReader(path).stream():
        if chunk.entity_path == entity:
            return chunk.to_record_batch().column(column)[0].as_py()
    raise AssertionError(f"no {entity} in {path}")


def save(capsys: pytest.CaptureFixture[str], session: Path, rrd: Path) -> str:
    with pytest.raises(SystemExit) as exc:
        main(["view", str(session), "--save", str(rrd)])
    out, err = capsys.readouterr()
    assert exc.value.code == 0, err
    return out


def test_a_saved_recording_holds_frames_boxes_joints_and_events(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    session = tmp_path / "crashes.mcap"
    write_crash_session(session)
    rrd = tmp_path / "crashes.rrd"
    out = save(capsys, session, rrd)
    assert "10 photos, 10 rectified screens, 10 widget sets, 3 arm poses" in out
    rows = rows_by_entity(rrd)
    assert rows["/dut/camera"]["EncodedImage:blob"] == 10
    assert rows["/dut/screen"]["EncodedImage:blob"] == 10
    assert rows["/dut/camera"][TIMELINE] == 10
    assert rows["/dut/screen/widgets"]["Boxes2D:half_sizes"] == 10  # one box set per perceived photo
    assert rows["/dut/camera/widgets"]["LineStrips2D:strips"] == 10
    assert rows["/dut/camera/screen"]["LineStrips2D:strips"] == 10
    for joint in ("yaw", "shoulder", "elbow", "wrist", "tip"):
        assert rows[f"/arm/joints/{joint}"]["Transform3D:translation"] == 3
    assert rows["/arm/links"]["LineStrips3D:strips"] == 3
    assert rows["/log/events"]["TextLog:text"] == 3
    assert rows["/log/bugs"]["TextLog:text"] == 2  # two distinct crash bugs
    assert rows["/log/operations"]["TextLog:text"] == 9  # six steps and three recoveries
    assert rows["/dut/screen/tap"]["Points2D:positions"] == 9
    assert rows["/dut/camera/tap"]["Points2D:positions"] == 9
    # the tiny photos are the screen itself (identity homography, no distortion): the projected quad
    # is the photo's outline and a tap lands at its screen coordinates times the photo size
    assert first_value(rrd, "/dut/camera/screen", "LineStrips2D:strips") == [
        [[0.0, 0.0], [64.0, 0.0], [64.0, 128.0], [0.0, 128.0], [0.0, 0.0]]
    ]
    assert first_value(rrd, "/dut/camera/tap", "Points2D:positions") == [pytest.approx([16.0, 28.16])]
    assert rows["/scalars/dut/travel_mm"]["Scalars:scalars"] == 6


@pytest.mark.slow
def test_a_recorded_session_is_saved_with_both_devices(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, recorded_session: Path
) -> None:
    rrd = tmp_path / "recorded.rrd"
    save(capsys, recorded_session, rrd)
    rows = rows_by_entity(rrd)
    log = load_session(recorded_session)
    for role in ("dut", "ref"):
        assert rows[f"/{role}/camera"]["EncodedImage:blob"] == log.frame_counts[role]
        perceived = len(log.widgets[role])
        assert perceived >= 4  # the first look and one per step
        assert rows[f"/{role}/screen"]["EncodedImage:blob"] == perceived
        assert rows[f"/{role}/screen/widgets"]["Boxes2D:labels"] == perceived
    assert rows["/arm/joints/tip"]["Transform3D:translation"] == log.joint_state_count > 100
    assert rows["/log/operations"]["TextLog:text"] == len(log.operations)


def test_the_triage_layout_has_a_camera_and_a_screen_view_per_device() -> None:
    blueprint = triage_blueprint(("dut", "ref"))
    assert isinstance(blueprint, rrb.Blueprint)
    root = blueprint.root_container
    assert isinstance(root, rrb.Horizontal)
    columns = list(root.contents)
    devices = columns[:2]
    origins = [[str(view.origin) for view in column.contents] for column in devices]  # type: ignore[union-attr]
    assert origins == [["/dut/camera", "/dut/screen"], ["/ref/camera", "/ref/screen"]]
    side = [type(v).__name__ for v in columns[2].contents]  # type: ignore[union-attr]
    assert side == ["Spatial3DView", "TimeSeriesView", "TextLogView"]


def test_view_without_a_display_says_how_to_save(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    session = tmp_path / "crashes.mcap"
    write_crash_session(session)
    with pytest.raises(SystemExit) as exc:
        main(["view", str(session)])
    _, err = capsys.readouterr()
    assert exc.value.code == 1 and "--save" in err and err.count("\n") == 1

"""``robotest analyze`` on hand-built logs: the report's content, CI exit codes, datasets."""

from __future__ import annotations

import json
from html import unescape
from pathlib import Path

import cv2
import pytest

from robotest.cli import main
from tests.analyzer.conftest import write_compat_session, write_crash_session


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    with pytest.raises(SystemExit) as exc:
        main(list(argv))
    out, err = capsys.readouterr()
    code = exc.value.code
    return (code if isinstance(code, int) else 1), out, err


def test_a_crash_report_lists_each_bug_with_evidence_and_fails_ci(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    session = tmp_path / "crashes.mcap"
    write_crash_session(session)
    report = tmp_path / "report"
    code, out, err = run(
        capsys, "analyze", str(session), "--report", str(report), "--fail-on", "crash,compat"
    )
    assert code == 1
    assert "2 crash bugs, 0 compatibility bugs" in out and "failing: 2 bugs" in err
    data = json.loads((report / "report.json").read_text())
    assert data["summary"]["crash_bugs"] == 2 and data["summary"]["steps"] == 6
    assert data["summary"]["events"] == {"crash": 3}
    first = data["crash_bugs"][0]
    assert first["occurrences"] == 2 and first["steps"] == [2, 5]
    assert [p["target_text"] for p in first["path"]] == ["Buy"]
    evidence = cv2.imread(str(report / first["image"]))
    # before and after side by side: two 64x128 screens scaled to 480 px high, an 8 px gap, a caption
    assert evidence is not None and evidence.shape[:2] == (28 + 480, 2 * 240 + 8)
    for plot in ("screens", "travel", "phases"):
        assert (report / data["plots"][plot]).stat().st_size > 1000
    html = (report / "index.html").read_text()
    assert 'id="crash-bugs"' in html and html.count('class="evidence"') == 2
    assert "click 'Cart' → click 'Pay'" in unescape(html)  # the third crash's path since the previous one
    markdown = (report / "report.md").read_text()
    assert "| crash " not in markdown and markdown.count("ShopNow has stopped") == 2
    # a kind that was not found does not fail the pipeline
    code, _, _ = run(capsys, "analyze", str(session), "--report", str(report), "--fail-on", "compat")
    assert code == 0


def test_a_compat_report_shows_both_devices(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    session = tmp_path / "compat.mcap"
    write_compat_session(session)
    code, out, _ = run(capsys, "analyze", str(session), "--fail-on", "compat")
    assert code == 1 and "1 compatibility bugs" in out
    report = tmp_path / "compat.report"  # the default: beside the log
    data = json.loads((report / "report.json").read_text())
    bug = data["compat_bugs"][0]
    assert bug["steps"] == [1, 3] and bug["operation"]["x"] == 0.05
    image = cv2.imread(str(report / bug["image"]))
    assert image is not None and image.shape[:2] == (28 + 480, 4 * 240 + 3 * 8)  # four screens in a row
    assert {row["step"] for row in data["steps"]} == {1, 2, 3}
    assert data["steps"][0]["ref"]["outcome"] == "changed" and data["steps"][0]["dut"]["changed"] is False


def test_a_dataset_is_analyzed_in_processes_with_an_index(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    dataset = tmp_path / "dataset"
    (dataset / "day2").mkdir(parents=True)
    write_crash_session(dataset / "crashes.mcap")
    write_compat_session(dataset / "day2" / "compat.mcap")
    (dataset / "broken.mcap").write_bytes(b"not a log")
    report = dataset / "report"  # inside the dataset: its own files are not taken for sessions
    code, out, err = run(capsys, "analyze", str(dataset), "--report", str(report), "--workers", "2")
    assert code == 1  # a session failed to load
    assert "broken.mcap: error:" in err and "not an MCAP file" in err
    assert "crashes.mcap: 6 steps" in out and "compat.mcap: 3 steps" in out
    index = json.loads((report / "report.json").read_text())
    assert [s["session"] for s in index["sessions"]] == ["broken.mcap", "crashes.mcap", "day2/compat.mcap"]
    assert (report / "day2__compat" / "index.html").exists()
    html = (report / "index.html").read_text()
    assert 'href="crashes/index.html"' in html and 'href="day2__compat/index.html"' in html


def test_errors_are_one_line(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, _, err = run(capsys, "analyze", str(tmp_path / "missing.mcap"))
    assert code == 1 and err.count("\n") == 1 and "no such session log" in err
    session = tmp_path / "crashes.mcap"
    write_crash_session(session)
    code, _, err = run(capsys, "analyze", str(session), "--fail-on", "crashes")
    assert code == 1 and "unknown bug kind crashes" in err and "Traceback" not in err
    code, _, err = run(capsys, "analyze", str(session), "--param", "compare.cell_threshold=9")
    assert code == 1 and "add --reperceive" in err
    empty = tmp_path / "empty"
    empty.mkdir()
    code, _, err = run(capsys, "analyze", str(empty))
    assert code == 1 and "no *.mcap session logs" in err


def test_reperceive_with_params_reports_them_and_writes_the_side_file(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    session = tmp_path / "crashes.mcap"
    write_crash_session(session)
    report = tmp_path / "report"
    argv = [
        "analyze",
        str(session),
        "--report",
        str(report),
        "--reperceive",
        "--param",
        "compare.cell_threshold=12",
    ]
    code, out, err = run(capsys, *argv)
    assert code == 0, err
    data = json.loads((report / "report.json").read_text())["reperception"]
    assert data["params"] == {"compare.cell_threshold": "12.0"}
    assert data["frames"] == 10 and data["side_file"] == "reperceived.mcap"
    # the hand-made photos are plain rectangles, not the screens their logged widgets claim
    assert not data["reproduced"] and "re-perception differs" in out
    assert len(data["crashes"]["recorded"]) == 3 and data["crashes"]["lost"] == data["crashes"]["recorded"]
    assert (report / "reperceived.mcap").stat().st_size > 0
    assert "compare.cell_threshold=12.0" in (report / "report.md").read_text()

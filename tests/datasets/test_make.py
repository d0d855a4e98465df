"""``datasets make`` on the simulated rig: parallel sessions, manifest, resume; the CLI over it."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from robotest.cli import app, main
from robotest.datasets.make import MakeProgress, make_dataset
from robotest.datasets.manifest import MANIFEST_NAME, Manifest, read_manifest, session_seed, write_manifest
from robotest.schema.reader import SessionReader

from .conftest import STEPS

pytestmark = pytest.mark.slow
Made = tuple[Path, Manifest, list[MakeProgress]]


def test_every_session_is_recorded_and_described(small_dataset: Made) -> None:
    directory, manifest, seen = small_dataset
    assert read_manifest(directory) == manifest
    assert [e.session_id for e in manifest.sessions] == [
        "shopping__phone-notch__vtest__r00",
        "shopping__phone-notch__vtest__r01",
    ]
    for e in manifest.sessions:
        assert e.status == "done", e.error
        assert e.steps == STEPS
        assert e.seed == session_seed("shopping", "vtest", e.repeat)
        assert e.travel_mm > 0 and e.duration_sim_s > 0 and e.duration_wall_s >= e.first_step_wall_s > 0
        assert e.cpu_s > 0
        with SessionReader(directory / e.path) as reader:  # a finalised log with the planned seed
            assert reader.metadata.seed == e.seed
            assert reader.metadata.strategy == "vtest"
    assert manifest.sessions[0].travel_mm != manifest.sessions[1].travel_mm  # repeats differ
    assert seen[0].completed == 0 and seen[-1].completed == 2 and seen[-1].finished == 2


def test_a_rerun_skips_done_sessions_and_redoes_partial_ones(small_dataset: Made, tmp_path: Path) -> None:
    source, manifest, _ = small_dataset
    directory = tmp_path / "small"
    shutil.copytree(source, directory)
    kept, cut = manifest.sessions
    # A make killed while recording `cut`: its log is partial and the manifest does not list it.
    (directory / cut.path).write_bytes((directory / cut.path).read_bytes()[:5000])
    write_manifest(directory, Manifest(manifest.spec, (kept,)))
    kept_mtime = (directory / kept.path).stat().st_mtime_ns
    seen: list[MakeProgress] = []
    _, resumed = make_dataset(manifest.spec, tmp_path, 1, seen.append)
    assert seen[0].skipped == 1 and seen[-1].finished == 1
    assert (directory / kept.path).stat().st_mtime_ns == kept_mtime  # not recorded again
    redone = resumed.entry(cut.session_id)
    assert redone is not None and redone.status == "done" and redone.steps == STEPS
    assert redone.travel_mm == pytest.approx(cut.travel_mm)  # same seed, same session
    with SessionReader(directory / cut.path) as reader:
        assert reader.metadata.seed == cut.seed


def test_cli_info_and_ls_show_the_manifest(small_dataset: Made) -> None:
    directory, manifest, _ = small_dataset
    runner = CliRunner()
    info = runner.invoke(app, ["datasets", "info", str(directory)], env={"COLUMNS": "200"})
    assert info.exit_code == 0, info.output
    for e in manifest.sessions:
        assert e.session_id in info.output
    assert f"{sum(e.steps for e in manifest.sessions)}" in info.output
    assert "total (2 done)" in info.output
    listing = runner.invoke(app, ["datasets", "ls", str(directory.parent)], env={"COLUMNS": "200"})
    assert listing.exit_code == 0, listing.output
    assert str(directory) in listing.output and "2 done / 2 tried" in listing.output


def test_cli_make_refuses_a_changed_spec_and_reports_a_corrupt_manifest(
    small_dataset: Made, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    directory, _, _ = small_dataset
    root = directory.parent
    args = ["datasets", "make", "small", "--apps", "shopping", "--strategies", "vtest", "--repeats", "3"]
    with pytest.raises(SystemExit) as exit_info:
        main([*args, "--steps", str(STEPS), "-o", str(root)])
    assert exit_info.value.code == 1
    assert "different spec (repeats: 2 -> 3" in capsys.readouterr().err
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / MANIFEST_NAME).write_text(json.dumps({"format": 1, "spec": [], "sessions": []}))
    with pytest.raises(SystemExit):
        main(["datasets", "info", str(broken)])
    assert "field 'spec' must be an object" in capsys.readouterr().err


def test_cli_make_of_a_finished_dataset_records_nothing(small_dataset: Made) -> None:
    directory, manifest, _ = small_dataset
    mtimes = [(directory / e.path).stat().st_mtime_ns for e in manifest.sessions]
    args = ["datasets", "make", "small", "--apps", "shopping", "--devices", "phone-notch"]
    args += ["--strategies", "vtest", "--repeats", "2", "--steps", str(STEPS), "-o", str(directory.parent)]
    result = CliRunner().invoke(app, args, env={"COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    assert "total (2 done)" in result.output
    assert [(directory / e.path).stat().st_mtime_ns for e in manifest.sessions] == mtimes
    assert read_manifest(directory) == manifest

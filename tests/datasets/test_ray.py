"""Dataset analysis as Ray tasks on a local Ray cluster that the test starts (and stops)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from robotest.analyzer.analysis import AnalyzeConfig, analyze_dataset
from robotest.cli import app
from robotest.datasets.make import MakeProgress
from robotest.datasets.manifest import Manifest
from robotest.datasets.ray_runner import import_ray, ray_runner
from robotest.errors import AnalyzerError

Made = tuple[Path, Manifest, list[MakeProgress]]


def test_without_ray_the_error_says_how_to_install_it(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # makes `import ray` fail as if not installed
    with pytest.raises(AnalyzerError, match=r"robotest\[ray\]"):
        import_ray()
    with pytest.raises(AnalyzerError, match="cluster address"):
        ray_runner("")


@pytest.mark.slow
def test_analysis_on_a_local_ray_cluster_matches_local_processes(small_dataset: Made, tmp_path: Path) -> None:
    pytest.importorskip("ray", reason="ray is not installed: pip install 'robotest[ray]' to run this test")
    from ray.cluster_utils import Cluster

    directory = small_dataset[0]
    local = analyze_dataset(directory, tmp_path / "local", AnalyzeConfig(workers=2))
    cluster = Cluster(initialize_head=True, head_node_args={"num_cpus": 2, "include_dashboard": False})
    try:
        result = CliRunner().invoke(
            app, ["analyze", str(directory), "--report", str(tmp_path / "ray"), "--ray", cluster.address]
        )
    finally:
        cluster.shutdown()  # type: ignore[no-untyped-call]
    assert result.exit_code == 0, result.output
    assert len(local) == 2
    for s in local:
        assert s.error == "" and s.report is not None
        line = (
            f"{s.session}: {s.steps} steps, {s.screens} screens, {s.crashes} crash bugs, "
            f"{s.compat} compatibility bugs, travel {s.travel_mm:.0f} mm"
        )
        assert line in result.output  # the Ray tasks computed what the local processes did
        assert (tmp_path / "ray" / s.report.name / "report.json").is_file()
    assert (tmp_path / "ray" / "index.html").exists()


def test_ray_is_for_dataset_directories(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from robotest.cli import main

    session = tmp_path / "one.mcap"
    session.write_bytes(b"")
    with pytest.raises(SystemExit):
        main(["analyze", str(session), "--ray", "auto"])
    assert "--ray analyzes a dataset directory" in capsys.readouterr().err

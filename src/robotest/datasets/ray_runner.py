"""Dataset analysis on a Ray cluster (``robotest analyze DATASET --ray ADDRESS``), for users who
outgrow one machine. Ray is an optional extra: ``pip install 'robotest[ray]'``.

Each session is one Ray task running the same :func:`~robotest.analyzer.analysis.analyze_session_safely`
as the local process pool. The tasks read the logs and write the reports by path, so every node must
see the dataset and the report directory at the same paths (a shared file system) and have robotest
installed.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from robotest.analyzer.analysis import AnalyzeConfig, SessionRunner, SessionSummary, analyze_session_safely
from robotest.errors import AnalyzerError


def import_ray() -> Any:
    try:
        import ray
    except ImportError as err:
        raise AnalyzerError(
            "--ray needs the optional Ray extra: pip install 'robotest[ray]' (or drop --ray to analyze "
            "with local processes)"
        ) from err
    return ray


def ray_runner(address: str, cpus_per_session: float = 1.0) -> SessionRunner:
    """A :data:`SessionRunner` that connects to the Ray cluster at ``address`` (``host:port``, ``auto``,
    or ``ray://host:port`` for Ray Client) for the duration of one dataset analysis."""
    if not address:
        raise AnalyzerError("--ray needs a cluster address: host:port, auto or ray://host:port")
    if cpus_per_session <= 0:
        raise AnalyzerError(f"cpus_per_session must be > 0, got {cpus_per_session}")

    def run(jobs: Sequence[tuple[Path, Path]], config: AnalyzeConfig) -> list[SessionSummary]:
        ray = import_ray()
        try:
            ray.init(address=address, logging_level="warning", log_to_driver=False)
        except (ConnectionError, RuntimeError, ValueError) as err:
            raise AnalyzerError(
                f"--ray {address}: cannot connect to a Ray cluster there ({err}); start one with "
                "`ray start --head` and pass the address it prints"
            ) from err
        try:
            task = ray.remote(num_cpus=cpus_per_session)(analyze_session_safely)
            refs = [task.remote(path, report, config) for path, report in jobs]
            summaries: list[SessionSummary] = ray.get(refs)
        finally:
            ray.shutdown()
        return summaries

    return run

"""``robotest analyze``: one session or a dataset directory of sessions -> report directories.

A dataset is analyzed session by session in worker processes (each session is independent and
perception is CPU-bound), then an index page links the session reports.
"""

from __future__ import annotations

import concurrent.futures
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from robotest.analyzer import bugs, metrics
from robotest.analyzer.params import PerceptionParams
from robotest.analyzer.reperceive import Reperception, reperceive
from robotest.analyzer.session import SessionLog, load_session
from robotest.errors import AnalyzerError, ConfigError, RobotestError
from robotest.schema.topics import ROLE_DUT

BUG_KINDS = frozenset({"crash", "compat"})
SIDE_FILE = "reperceived.mcap"


@dataclass(frozen=True)
class AnalyzeConfig:
    """How to analyze; validated on construction."""

    reperceive: bool = False
    params: PerceptionParams = field(default_factory=PerceptionParams)
    crash_dedup_operations: int = 1  # how many last operations, with the screen, make a crash distinct
    workers: int = 2  # processes for a dataset

    def __post_init__(self) -> None:
        if self.workers < 1:
            raise ConfigError(f"AnalyzeConfig.workers must be >= 1, got {self.workers}")
        if self.crash_dedup_operations < 0:
            raise ConfigError(
                f"AnalyzeConfig.crash_dedup_operations must be >= 0, got {self.crash_dedup_operations}"
            )
        if not self.params.is_default and not self.reperceive:
            raise ConfigError("--param only applies to re-perception: add --reperceive")


@dataclass(frozen=True)
class SessionAnalysis:
    """Everything a session report shows."""

    log: SessionLog
    crashes: tuple[bugs.CrashBug, ...]
    compat: tuple[bugs.CompatBug, ...]
    screens: metrics.Series
    travel: metrics.Series
    phases_ms: Mapping[str, Mapping[str, float]]
    coverage: metrics.Coverage | None
    accuracy: Mapping[str, metrics.PerceptionAccuracy]
    event_counts: Mapping[str, int]
    reperception: Reperception | None

    @property
    def screen_count(self) -> int:
        return round(self.screens.last)


@dataclass(frozen=True)
class SessionSummary:
    """One line of a dataset index (picklable: it comes back from a worker process)."""

    session: Path
    report: Path | None
    steps: int = 0
    screens: int = 0
    crashes: int = 0
    compat: int = 0
    travel_mm: float = 0.0
    reproduced: bool | None = None  # re-perception only
    error: str = ""

    def bugs_of(self, kinds: frozenset[str]) -> int:
        return (self.crashes if "crash" in kinds else 0) + (self.compat if "compat" in kinds else 0)


def analyze_log(log: SessionLog, config: AnalyzeConfig, side_file: Path | None = None) -> SessionAnalysis:
    """Analyze a loaded session; with ``config.reperceive`` the new results go to ``side_file``."""
    reperception = None
    if config.reperceive:
        if side_file is None:
            raise AnalyzerError("re-perception needs a side file to write its results to")
        reperception = reperceive(log, side_file, config.params)
    return SessionAnalysis(
        log=log,
        crashes=tuple(bugs.find_crash_bugs(log, config.crash_dedup_operations)),
        compat=tuple(bugs.find_compat_bugs(log)),
        screens=metrics.screens_over_time(log),
        travel=metrics.travel_over_time(log),
        phases_ms={role: metrics.phase_medians_ms(log.steps.get(role, ())) for role in log.roles},
        coverage=metrics.coverage_over_time(log),
        accuracy={
            role: accuracy
            for role in log.roles
            if (accuracy := metrics.perception_accuracy(log, role)) is not None
        },
        event_counts=dict(sorted(Counter(e.kind for e in log.events).items())),
        reperception=reperception,
    )


def analyze_session(path: Path, report_dir: Path, config: AnalyzeConfig) -> SessionSummary:
    """Analyze one session log and write its report directory."""
    from robotest.analyzer.report import write_report

    _make_dir(report_dir)
    analysis = analyze_log(load_session(path), config, report_dir / SIDE_FILE)
    write_report(analysis, report_dir)
    return summary_of(analysis, report_dir)


def summary_of(analysis: SessionAnalysis, report_dir: Path | None) -> SessionSummary:
    log = analysis.log
    dut_steps = log.steps.get(ROLE_DUT, ())
    return SessionSummary(
        log.path,
        report_dir,
        len(dut_steps),
        analysis.screen_count,
        len(analysis.crashes),
        len(analysis.compat),
        dut_steps[-1].travel_mm if dut_steps else 0.0,
        analysis.reperception.reproduced if analysis.reperception is not None else None,
    )


def find_sessions(directory: Path, skip: Path | None = None) -> list[Path]:
    """Every ``*.mcap`` under ``directory``, sorted, leaving out anything under ``skip`` (the report)."""
    skip_resolved = skip.resolve() if skip is not None else None
    found = []
    for path in sorted(directory.rglob("*.mcap")):
        if skip_resolved is not None and path.resolve().is_relative_to(skip_resolved):
            continue
        found.append(path)
    return found


def analyze_session_safely(path: Path, report_dir: Path, config: AnalyzeConfig) -> SessionSummary:
    try:
        return analyze_session(path, report_dir, config)
    except RobotestError as err:  # one bad log must not sink the dataset; the index names it
        return SessionSummary(path, None, error=str(err))


# An alternative executor for a dataset (e.g. Ray): (session, report dir) pairs -> their summaries, in
# order, each computed by `analyze_session_safely`.
SessionRunner = Callable[[Sequence[tuple[Path, Path]], AnalyzeConfig], list[SessionSummary]]


def analyze_dataset(
    directory: Path, report_dir: Path, config: AnalyzeConfig, runner: SessionRunner | None = None
) -> list[SessionSummary]:
    """Analyze every session of ``directory`` in ``config.workers`` processes (or with ``runner``);
    write an index page."""
    from robotest.analyzer.report import write_index

    sessions = find_sessions(directory, report_dir)
    if not sessions:
        raise AnalyzerError(f"{directory}: no *.mcap session logs in this directory or below it")
    _make_dir(report_dir)
    targets = [report_dir / _report_name(path.relative_to(directory)) for path in sessions]
    if runner is not None:
        summaries = runner(list(zip(sessions, targets, strict=True)), config)
    elif config.workers == 1 or len(sessions) == 1:
        summaries = [analyze_session_safely(p, t, config) for p, t in zip(sessions, targets, strict=True)]
    else:
        with concurrent.futures.ProcessPoolExecutor(max_workers=min(config.workers, len(sessions))) as pool:
            futures = [
                pool.submit(analyze_session_safely, p, t, config)
                for p, t in zip(sessions, targets, strict=True)
            ]
            summaries = [f.result() for f in futures]
    write_index(summaries, directory, report_dir)
    return summaries


def analyze_target(
    target: Path, report_dir: Path, config: AnalyzeConfig, runner: SessionRunner | None = None
) -> list[SessionSummary]:
    """A session file or a dataset directory."""
    if target.is_dir():
        return analyze_dataset(target, report_dir, config, runner)
    if not target.exists():
        raise AnalyzerError(f"{target}: no such session log or dataset directory")
    return [analyze_session(target, report_dir, config)]


def _report_name(relative: Path) -> str:
    return "__".join(relative.with_suffix("").parts)


def _make_dir(path: Path) -> None:
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise AnalyzerError(f"cannot create the report directory {path}: {err.strerror}") from err

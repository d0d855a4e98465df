"""``robotest eval``: record the datasets Table 1 needs (``datasets make``), evaluate every session in
worker processes, build the table and the case-study timing, write Markdown and JSON."""

from __future__ import annotations

import concurrent.futures
import json
import statistics
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from robotest.datasets.make import MakeProgress, make_datasets
from robotest.datasets.manifest import DatasetSpec, SessionEntry
from robotest.errors import ConfigError
from robotest.eval.paper import APPROACHES, BUDGET_STEPS, BUDGET_TIME
from robotest.eval.session_eval import SessionEval, evaluate_session
from robotest.eval.table import Table, make_table, render_markdown, table_json


def phone_apps() -> tuple[str, ...]:
    """The bundled phone apps: Table 1's subjects (the paper's are phone apps; its HMI is the case study)."""
    from robotest.sim.apps import bundled_apps, load_app

    return tuple(name for name in bundled_apps() if load_app(name).device_class == "phone")


@dataclass(frozen=True)
class EvalConfig:
    """The experiment; the defaults are the paper's (10 repeats, 3600 s and 200 steps, all approaches)."""

    output: Path
    apps: tuple[str, ...] = field(default_factory=phone_apps)
    strategies: tuple[str, ...] = tuple(a.strategy for a in APPROACHES)
    repeats: int = 10
    steps: int | None = 200  # None: leave out the step budget
    duration_s: float | None = 3600.0  # None: leave out the time budget
    devices: tuple[str, ...] = ("phone-notch", "hmi-7in-framed")  # one device under test per class
    references: tuple[str, ...] = ("phone-regular", "hmi-7in")
    workers: int = 2
    case_study_app: str = "hmi"
    # hmi-7in, not hmi-7in-framed: on the framed panel `calibrate arm` refuses the screen it measures
    # (the frame hides 64 px, so it measures 140 mm of a 152.4 mm screen), so no 4-DOF session starts.
    case_study_device: str = "hmi-7in"
    case_study_steps: int | None = 100  # the paper's case study: 100 operations; None: leave it out
    # Two sessions (device placements): a placement where `calibrate arm` cannot see the stylus fails
    # its session, and the timing is then taken from the other one (the result names the failure).
    case_study_repeats: int = 2
    datasets_root: Path | None = None  # where the sessions go; default OUTPUT/datasets
    # Judge the step budget on the first `steps` steps of the clock-budget sessions instead of
    # recording sessions of its own: a session's first N steps do not depend on its budget.
    steps_from_time: bool = False

    def __post_init__(self) -> None:
        if self.repeats < 1:
            raise ConfigError(f"eval: --repeats must be >= 1, got {self.repeats}")
        if self.steps is None and self.duration_s is None:
            raise ConfigError("eval: give at least one budget (--steps or --duration)")
        if self.steps is not None and self.steps < 1:
            raise ConfigError(f"eval: --steps must be >= 1, got {self.steps}")
        if self.duration_s is not None and self.duration_s <= 0:
            raise ConfigError(f"eval: --duration must be > 0 s, got {self.duration_s}")
        if self.workers < 1:
            raise ConfigError(f"eval: --workers must be >= 1, got {self.workers}")
        known = {a.strategy for a in APPROACHES}
        if unknown := sorted(set(self.strategies) - known):
            raise ConfigError(
                f"eval: strategies {unknown} are not approaches of Table 1 ({', '.join(sorted(known))})"
            )
        if self.steps_from_time and (self.steps is None or self.duration_s is None):
            raise ConfigError("eval: --steps-from-time needs both budgets (--steps and --duration)")
        if self.case_study_repeats < 1:
            raise ConfigError(f"eval: case_study_repeats must be >= 1, got {self.case_study_repeats}")
        if self.case_study_steps is not None and self.case_study_steps < 2:
            raise ConfigError(f"eval: --case-study-steps must be >= 2, got {self.case_study_steps}")

    @staticmethod
    def quick(output: Path, workers: int = 2) -> EvalConfig:
        """Small enough for CI: one app, 2 repeats, 12 steps and 90 clock seconds, all six approaches."""
        return EvalConfig(
            output,
            apps=("shopping",),
            repeats=2,
            steps=12,
            duration_s=90.0,
            workers=workers,
            case_study_steps=10,
        )

    def dataset_specs(self) -> list[tuple[str, DatasetSpec]]:
        """(paper budget, spec) of every dataset: per budget, one with a reference device (the RoboTest
        variants) and one without (Monkey and VTest, as in the paper)."""
        budgets: list[tuple[str, str, int | None, float | None]] = []
        if self.duration_s is not None:
            budgets.append((BUDGET_TIME, f"{self.duration_s:g}s", None, self.duration_s))
        if self.steps is not None and not self.steps_from_time:
            budgets.append((BUDGET_STEPS, f"{self.steps}step", self.steps, None))
        mirrored = tuple(a.strategy for a in APPROACHES if a.mirrored and a.strategy in self.strategies)
        single = tuple(a.strategy for a in APPROACHES if not a.mirrored and a.strategy in self.strategies)
        specs = []
        for paper_budget, tag, steps, duration in budgets:
            for group, strategies, refs in (("mirrored", mirrored, self.references), ("single", single, ())):
                if strategies:
                    spec = DatasetSpec(
                        f"table1-{tag}-{group}",
                        self.apps,
                        self.devices,
                        strategies,
                        self.repeats,
                        refs,
                        steps,
                        duration,
                    )
                    specs.append((paper_budget, spec))
        return specs

    def case_study_spec(self) -> DatasetSpec | None:
        if self.case_study_steps is None:
            return None
        return DatasetSpec(
            f"casestudy-{self.case_study_app}-{self.case_study_device}-{self.case_study_steps}step",
            (self.case_study_app,),
            (self.case_study_device,),
            ("pop-center",),
            self.case_study_repeats,
            (),
            self.case_study_steps,
        )


@dataclass(frozen=True)
class CaseStudy:
    app: str
    device: str
    steps: int
    phases_mean_ms: dict[str, float]
    phases_median_ms: dict[str, float]
    sessions: int = 1


@dataclass(frozen=True)
class EvalResult:
    table: Table
    sessions: tuple[SessionEval, ...]
    failed: tuple[SessionEntry, ...]
    case_study: CaseStudy | None
    budgets: dict[str, str]  # paper budget -> what was run
    wall_s: float


def case_study_of(evals: Sequence[SessionEval], device: str) -> CaseStudy | None:
    """The per-phase times over the case study's sessions (``None`` when none finished)."""
    if not evals:
        return None
    steps = sum(e.steps for e in evals)
    phases = list(evals[0].phases_mean_ms)
    return CaseStudy(
        evals[0].app,
        device,
        steps,
        # over every step of every session
        {p: sum(e.phases_mean_ms[p] * e.steps for e in evals) / steps if steps else 0.0 for p in phases},
        # the median step of a session, averaged over the sessions
        {p: statistics.fmean(e.phases_median_ms[p] for e in evals) for p in phases},
        len(evals),
    )


Job = tuple[Path, str, str, int, int | None]  # evaluate_session's arguments
DatasetProgress = Callable[[str, MakeProgress], None]
AnalysisProgress = Callable[[int, int], None]


def _evaluate_all(
    jobs: Sequence[Job], workers: int, on_analysis: AnalysisProgress | None
) -> list[SessionEval]:
    if not jobs:
        return []
    results: list[SessionEval] = []
    with concurrent.futures.ProcessPoolExecutor(max_workers=min(workers, len(jobs))) as pool:
        futures = [pool.submit(evaluate_session, *job) for job in jobs]
        for done, future in enumerate(concurrent.futures.as_completed(futures), 1):
            results.append(future.result())
            if on_analysis is not None:
                on_analysis(done, len(jobs))
    return sorted(results, key=lambda e: (e.budget, e.session_id))


def run_eval(
    config: EvalConfig,
    on_dataset: DatasetProgress | None = None,
    on_analysis: AnalysisProgress | None = None,
) -> EvalResult:
    """Make (or resume) every dataset, evaluate every finished session, build the table."""
    start = time.perf_counter()
    root = config.datasets_root or config.output / "datasets"
    root.mkdir(parents=True, exist_ok=True)
    labelled = config.dataset_specs()
    case_spec = config.case_study_spec()
    if case_spec is not None:
        labelled.append(("case-study", case_spec))
    made = make_datasets([spec for _, spec in labelled], root, config.workers, on_dataset)
    jobs: list[Job] = []
    failed: list[SessionEntry] = []
    for (paper_budget, _), (dataset_dir, manifest) in zip(labelled, made, strict=True):
        for e in manifest.done():
            jobs.append((dataset_dir / e.path, e.session_id, paper_budget, e.repeat, None))
            if config.steps_from_time and paper_budget == BUDGET_TIME:
                jobs.append((dataset_dir / e.path, e.session_id, BUDGET_STEPS, e.repeat, config.steps))
        failed += [e for e in manifest.sessions if e.status != "done"]
    budgets = {label: spec.budget_label for label, spec in labelled if label != "case-study"}
    if config.steps_from_time:
        budgets[BUDGET_STEPS] = f"first {config.steps} steps of the {budgets[BUDGET_TIME]} sessions"
    evals = _evaluate_all(jobs, config.workers, on_analysis)
    table_evals = [e for e in evals if e.budget in (BUDGET_TIME, BUDGET_STEPS)]
    case_evals = [e for e in evals if e.budget == "case-study"]
    case_study = case_study_of(case_evals, config.case_study_device)
    return EvalResult(
        make_table(table_evals, budgets),
        tuple(table_evals),
        tuple(failed),
        case_study,
        budgets,
        time.perf_counter() - start,
    )


def write_results(result: EvalResult, config: EvalConfig, command: str) -> tuple[Path, Path]:
    """``table1.md`` and ``table1.json`` in ``config.output``."""
    config.output.mkdir(parents=True, exist_ok=True)
    header = [
        "# Table 1 reproduced on the simulated rig",
        "",
        f"Command: `{command}`",
        "",
        f"Apps: {', '.join(config.apps)}; devices {', '.join(config.devices)} (references "
        f"{', '.join(config.references)}; Monkey and VTest run without one, as in the paper); "
        f"{config.repeats} repeats; budgets: "
        + ", ".join(f"{k} -> {v}" for k, v in result.budgets.items())
        + f". Wall time {result.wall_s / 60:.1f} min (recording resumed from earlier runs is not counted).",
        "Paper numbers in parentheses (20 real Android apps on a Huawei Mate 20; ours: the bundled "
        "simulated apps).",
    ]
    if result.failed:
        header += [
            "",
            "Sessions that did not finish (left out): "
            + ", ".join(f"{e.session_id} ({e.status}: {e.error})" for e in result.failed),
        ]
    phases = None
    if result.case_study is not None:
        cs = result.case_study
        phases = (cs.phases_mean_ms, cs.phases_median_ms, cs.steps)
    md = config.output / "table1.md"
    md.write_text(render_markdown(result.table, phases, header), encoding="utf-8")
    data: dict[str, Any] = {
        "command": command,
        "config": {
            k: (str(v) if isinstance(v, Path) else list(v) if isinstance(v, tuple) else v)
            for k, v in asdict(config).items()
        },
        "budgets": result.budgets,
        "wall_s": round(result.wall_s, 1),
        **table_json(result.table),
        "case_study": asdict(result.case_study) if result.case_study is not None else None,
        "failed": [asdict(e) for e in result.failed],
        "sessions": [_session_json(e) for e in result.sessions],
    }
    js = config.output / "table1.json"
    js.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    return md, js


def _session_json(e: SessionEval) -> dict[str, Any]:
    return {
        "session_id": e.session_id,
        "budget": e.budget,
        "steps": e.steps,
        "clock_s": round(e.clock_s, 1),
        "line": round(e.line, 4),
        "branch": round(e.branch, 4),
        "crash_bugs": len(e.crash_keys),
        "compat_bugs": len(e.compat_keys),
        "travel_mm": round(e.travel_mm, 1),
        "arm_travel_mm": round(e.arm_travel_mm, 1),
        "compat_truth": asdict(e.compat),
        "phases_median_ms": {k: round(v, 1) for k, v in e.phases_median_ms.items()},
    }

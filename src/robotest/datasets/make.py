"""``robotest datasets make``: record every session of a spec on the simulated rig, in parallel.

Each session records in its own process (a fresh rig, OCR engine and simulator per session; the
processes come from a fork server that imported the recorder once). The parent collects results
and rewrites the manifest after each one, so a killed ``make`` resumes: re-running the same spec
skips the sessions marked ``done`` and records the others again from the start.
"""

from __future__ import annotations

import concurrent.futures
import multiprocessing
import queue
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from robotest.clock import seconds_to_ns
from robotest.datasets.manifest import (
    SESSIONS_DIR,
    DatasetSpec,
    Manifest,
    PlannedSession,
    SessionEntry,
    manifest_path,
    plan_sessions,
    read_manifest,
    write_manifest,
)
from robotest.errors import DatasetError, RobotestError

POLL_S = 0.25  # how often the parent drains step progress from the workers


@dataclass(frozen=True)
class MakeProgress:
    """Where a ``make`` stands; ``running`` maps a session to the fraction of its budget spent."""

    total: int
    skipped: int  # sessions already done before this run
    finished: int  # sessions that ended in this run (any status)
    running: Mapping[str, float] = field(default_factory=dict)
    last: SessionEntry | None = None

    @property
    def completed(self) -> float:
        return self.skipped + self.finished + sum(self.running.values())


def device_classes(spec: DatasetSpec) -> dict[str, str]:
    """The device class of every app, device and reference the spec names (unknown names fail here,
    before any process starts)."""
    from robotest.explore.base import strategy_class
    from robotest.sim.apps import load_app
    from robotest.sim.profiles import load_profile

    for name in spec.strategies:
        strategy_class(name)
    classes = {app: str(load_app(app).device_class) for app in spec.apps}
    for name in (*spec.devices, *spec.references):
        classes[name] = str(load_profile(name).device_class)
    return classes


def open_dataset(spec: DatasetSpec, root: Path) -> tuple[Path, Manifest]:
    """The dataset directory for ``spec`` under ``root`` and its manifest (new, or the existing one if
    it was made from the same spec; a different spec under the same name is refused)."""
    dataset_dir = root / spec.name
    if manifest_path(dataset_dir).exists():
        manifest = read_manifest(dataset_dir)
        if diffs := manifest.spec.differences(spec):
            raise DatasetError(
                f"{dataset_dir} was made from a different spec ({'; '.join(diffs)}); re-run with the "
                "original options to resume it, or choose another NAME (or -o ROOT) for the new spec"
            )
        return dataset_dir, manifest
    try:
        (dataset_dir / SESSIONS_DIR).mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise DatasetError(f"cannot create the dataset directory {dataset_dir}: {err.strerror}") from err
    manifest = Manifest(spec)
    write_manifest(dataset_dir, manifest)
    return dataset_dir, manifest


def record_session(
    planned: PlannedSession, dataset_dir: Path, spec: DatasetSpec, progress: Any = None, prefix: str = ""
) -> SessionEntry:
    """Record one planned session (in a worker process); failures come back as a ``failed`` entry.

    ``progress`` is a queue (or ``None``) that receives ``(prefix + session_id, fraction of budget)``
    after each step."""
    from robotest.recorder.loop import Budget
    from robotest.recorder.loop import Progress as StepProgress
    from robotest.recorder.record import RecordConfig, record

    start, cpu_start = time.perf_counter(), time.process_time()
    first_step_s = first_step_cpu_s = 0.0
    budget = Budget(
        steps=spec.steps,
        duration_ns=seconds_to_ns(spec.duration_s) if spec.duration_s is not None else None,
    )

    def on_step(p: StepProgress) -> None:
        nonlocal first_step_s, first_step_cpu_s
        if p.steps == 1:
            first_step_s = time.perf_counter() - start
            first_step_cpu_s = time.process_time() - cpu_start
        if progress is not None:
            if budget.steps is not None:
                fraction = p.steps / budget.steps
            else:
                assert budget.duration_ns is not None
                fraction = p.elapsed_ns / budget.duration_ns
            progress.put((prefix + planned.session_id, min(1.0, fraction)))

    try:
        config = RecordConfig(
            app=planned.app,
            device=planned.device,
            output=dataset_dir / planned.relative_path,
            budget=budget,
            strategy=planned.strategy,
            reference=planned.reference,
            seed=planned.seed,
            overwrite=True,  # a log without a `done` entry is partial: record it again
        )
        summary = record(config, on_step)
    except RobotestError as err:
        return failed_entry(planned, spec, str(err), time.perf_counter() - start)
    return replace(
        failed_entry(planned, spec, ""),
        status="interrupted" if summary.interrupted else "done",
        steps=summary.steps,
        screens=summary.screens,
        crashes=summary.crashes,
        compat_candidates=summary.compat_candidates,
        travel_mm=round(summary.travel_mm, 3),
        duration_sim_s=round(summary.clock_s, 3),
        duration_wall_s=round(summary.wall_s, 3),
        first_step_wall_s=round(first_step_s, 3),
        cpu_s=round(time.process_time() - cpu_start, 3),
        first_step_cpu_s=round(first_step_cpu_s, 3),
    )


def _context() -> multiprocessing.context.BaseContext:
    """A fork server that imported the recorder once: fresh processes without re-importing OpenCV
    and onnxruntime each time, and without inheriting the parent's threads (progress bar)."""
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload(["robotest.recorder.record"])
    return ctx


def make_dataset(
    spec: DatasetSpec,
    root: Path,
    workers: int = 2,
    on_progress: Callable[[MakeProgress], None] | None = None,
) -> tuple[Path, Manifest]:
    """Record every session of ``spec`` not yet ``done`` in ``root/spec.name``; return its manifest."""

    def forward(name: str, progress: MakeProgress) -> None:
        if on_progress is not None:
            on_progress(progress)

    return make_datasets([spec], root, workers, forward)[0]


@dataclass
class _Open:
    """One dataset being made: its directory, its manifest so far and its progress."""

    spec: DatasetSpec
    directory: Path
    manifest: Manifest
    total: int
    skipped: int
    finished: int = 0
    last: SessionEntry | None = None

    def progress(self, running: Mapping[str, float]) -> MakeProgress:
        mine = {k: v for k, v in running.items() if k.startswith(f"{self.spec.name}/")}
        return MakeProgress(self.total, self.skipped, self.finished, mine, self.last)


def make_datasets(
    specs: Sequence[DatasetSpec],
    root: Path,
    workers: int = 2,
    on_progress: Callable[[str, MakeProgress], None] | None = None,
) -> list[tuple[Path, Manifest]]:
    """Make several datasets with one pool of ``workers`` processes (no idle worker while one dataset
    finishes its last session); ``on_progress`` gets the dataset's name with its progress."""
    if workers < 1:
        raise DatasetError(f"--workers must be >= 1, got {workers}")
    if len({s.name for s in specs}) != len(specs):
        raise DatasetError(f"dataset names must differ, got {[s.name for s in specs]}")
    opened: list[_Open] = []
    todo: list[tuple[_Open, PlannedSession]] = []
    for spec in specs:
        planned = plan_sessions(spec, device_classes(spec))
        directory, manifest = open_dataset(spec, root)
        finished_before = {e.session_id for e in manifest.done()}
        remaining = [p for p in planned if p.session_id not in finished_before]
        dataset = _Open(spec, directory, manifest, len(planned), len(planned) - len(remaining))
        opened.append(dataset)
        todo += [(dataset, p) for p in remaining]

    def report(dataset: _Open, running: Mapping[str, float]) -> None:
        if on_progress is not None:
            on_progress(dataset.spec.name, dataset.progress(running))

    for dataset in opened:
        report(dataset, {})
    if todo:
        _record_all(todo, workers, report)
    return [(d.directory, d.manifest) for d in opened]


def _record_all(
    todo: Sequence[tuple[_Open, PlannedSession]],
    workers: int,
    report: Callable[[_Open, Mapping[str, float]], None],
) -> None:
    ctx = _context()
    with ctx.Manager() as manager:
        steps: Any = manager.Queue()
        running: dict[str, float] = {}  # "dataset/session" -> fraction of its budget
        pool = concurrent.futures.ProcessPoolExecutor(
            max_workers=min(workers, len(todo)), mp_context=ctx, max_tasks_per_child=1
        )
        try:
            pending = {
                pool.submit(record_session, p, d.directory, d.spec, steps, f"{d.spec.name}/"): (d, p)
                for d, p in todo
            }
            while pending:
                done, _ = concurrent.futures.wait(
                    pending, timeout=POLL_S, return_when=concurrent.futures.FIRST_COMPLETED
                )
                _drain(steps, running)
                for future in done:
                    dataset, planned = pending.pop(future)
                    entry = _entry_of(future, planned, dataset.spec)
                    dataset.manifest = dataset.manifest.with_entry(entry)
                    write_manifest(dataset.directory, dataset.manifest)
                    running.pop(f"{dataset.spec.name}/{entry.session_id}", None)
                    dataset.finished += 1
                    dataset.last = entry
                    report(dataset, running)
                if not done:
                    for dataset in {id(d): d for d, _ in pending.values()}.values():
                        report(dataset, running)
        finally:
            pool.shutdown(wait=True, cancel_futures=True)


def _drain(steps: Any, running: dict[str, float]) -> None:
    while True:
        try:
            session_id, fraction = steps.get_nowait()
        except queue.Empty:
            return
        running[session_id] = fraction


def _entry_of(
    future: concurrent.futures.Future[SessionEntry], planned: PlannedSession, spec: DatasetSpec
) -> SessionEntry:
    """The worker's entry, or a ``failed`` one when the worker died or hit a bug: one session must not
    sink a make that runs for hours (the manifest keeps the error for the bug report)."""
    try:
        return future.result()
    except concurrent.futures.process.BrokenProcessPool as err:
        return failed_entry(planned, spec, f"the worker process died: {err}")
    except Exception as err:  # recorded in the manifest; the session is retried on the next run
        return failed_entry(planned, spec, f"unexpected {type(err).__name__} (a bug, please report): {err}")


def failed_entry(planned: PlannedSession, spec: DatasetSpec, error: str, wall_s: float = 0.0) -> SessionEntry:
    return SessionEntry(
        planned.session_id,
        planned.app,
        planned.device,
        planned.reference,
        planned.strategy,
        planned.repeat,
        planned.seed,
        spec.budget_label,
        planned.relative_path,
        "failed",
        duration_wall_s=round(wall_s, 3),
        error=error,
    )

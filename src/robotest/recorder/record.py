"""``robotest record``: one session, from rig assembly to a finalised log."""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

from robotest.errors import ConfigError, RobotestError
from robotest.explore.base import Strategy, make_strategy
from robotest.perception.ocr import RapidOcrBackend
from robotest.recorder.eyes import Eyes
from robotest.recorder.loop import (
    Budget,
    Progress,
    Recorder,
    RecordParams,
    RecordSummary,
    stop_on_signals,
    summary_of,
)
from robotest.recorder.rig import Rig, Station
from robotest.recorder.sim_rig import SimRigRequest, open_sim_rig
from robotest.recorder.sink import SessionSink
from robotest.schema.session import SessionMetadata
from robotest.schema.writer import SessionWriter


@dataclass(frozen=True)
class RecordConfig:
    """Everything ``robotest record`` needs; validated on construction."""

    app: str
    device: str
    output: Path
    budget: Budget
    strategy: str = "pop-center"
    reference: str | None = None
    seed: int = 0
    rig: str = "sim"  # "sim" or the path of a hardware rig file
    theme: Literal["light", "dark"] = "light"
    app_label: str | None = None  # the app's name under its launcher icon; the sim reads it from the spec
    params: RecordParams = field(default_factory=RecordParams)
    overwrite: bool = False
    device_backend: str | None = None  # simulated rig: how devices are made (see robotest.sim.backends)
    log_truth: bool = True  # simulated rig: write the simulator's truth on the /sim topics (evaluation only)

    def __post_init__(self) -> None:
        if self.seed < 0:
            raise ConfigError(f"--seed must be >= 0, got {self.seed}")
        if self.theme not in ("light", "dark"):
            raise ConfigError(f"--theme must be light or dark, got {self.theme!r}")
        if not self.output.parent.exists():
            raise ConfigError(f"the folder of --output {self.output} does not exist")
        if self.reference is not None and self.reference == "":
            raise ConfigError("--reference needs a device profile")


def open_rig(config: RecordConfig, arm_kind: Literal["4dof", "gantry", "none"]) -> tuple[Rig, str]:
    """The rig for ``config`` and the app's launcher label."""
    if config.rig == "sim":
        label = config.app_label or _app_title(config.app)
        request = SimRigRequest(
            config.app,
            config.device,
            config.reference,
            config.theme,
            config.seed,
            arm_kind,
            config.device_backend,
        )
        return open_sim_rig(request), label
    from robotest.recorder.hardware import open_hardware_rig

    if config.app_label is None:
        raise ConfigError("on a hardware rig, give --app-label: the app's name under its launcher icon")
    return open_hardware_rig(Path(config.rig), config.device, config.reference), config.app_label


def _app_title(app: str) -> str:
    """The launcher label of a simulated app spec: its title."""
    from robotest.sim.apps import load_app
    from robotest.sim.web import is_web_app_arg

    if is_web_app_arg(app):
        raise ConfigError(
            f"--app {app!r} is a web app: give its launcher label (the page title) with --app-label"
        )
    return load_app(app).title


def record(
    config: RecordConfig,
    on_step: Callable[[Progress], None] | None = None,
    strategy: Strategy | None = None,
    extra_metadata: Mapping[str, str] | None = None,
) -> RecordSummary:
    """Record one session; the log is finalised whatever happens.

    ``strategy`` replaces the one ``config.strategy`` names (the replayer passes the recorded
    operations this way); ``extra_metadata`` goes into the session description."""
    wall_start = time.perf_counter()
    strategy = strategy or make_strategy(config.strategy, config.seed)
    rig, label = open_rig(config, strategy.arm_kind)
    if not config.log_truth:
        rig.truth = None
    try:
        metadata = SessionMetadata(
            rig=rig.description,
            devices={role: station.profile for role, station in rig.stations.items()},
            app=config.app,
            strategy=config.strategy,
            seed=config.seed,
            clock=rig.clock.kind,
            started_ns=rig.clock.now_ns(),
            extra={
                "arm_driver": rig.arm.name,
                "theme": config.theme,
                "app_label": label,
                **{f"arm_calibration.{role}": st.arm_calibration_source for role, st in rig.stations.items()},
                **(extra_metadata or {}),
            },
        )
        engine = RapidOcrBackend()  # one OCR engine for every station: it is the largest thing in memory

        def eyes_for(station: Station) -> Eyes:
            return Eyes(station.camera_calibration, engine, label)

        with SessionWriter(config.output, metadata, rig.attachments, overwrite=config.overwrite) as writer:
            sink = SessionSink(writer, rig.arm.name)
            recorder = Recorder(rig, strategy, sink, label, config.params, eyes_for)
            try:
                with stop_on_signals(recorder):
                    progress = recorder.run(config.budget, on_step)
            except RobotestError as err:
                sink.event(rig.clock.now_ns(), recorder.progress.steps, "session_aborted", str(err))
                raise
            finally:
                telemetry = rig.arm.telemetry
                sink.arm(telemetry.drain_exchanges(), telemetry.drain_joint_samples())
    finally:
        rig.close()
    return summary_of(progress, config.output, time.perf_counter() - wall_start)

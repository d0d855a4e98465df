"""Offline re-perception: run perception and the comparator again over a session's settled photos.

The recorder perceives one photo per observation (the settled one) and logs its detection and
widgets with the photo's timestamp, so the analyzer knows exactly which photos to re-perceive and
in which order. One pass over the log in time order feeds each device's photos to a fresh
:class:`~robotest.recorder.eyes.Eyes` (the same stateful tracker and incremental OCR the recorder
used), decodes each photo once, compares the screens before and after each operation as the
recorder did, and re-derives the bugs: crash dialogs seen where the recorder checks for them and
compatibility candidates (the reference changed, the device under test did not, and both showed the
same screen before the operation). The new results
go to a side MCAP (same topics, same timestamps) and are compared with the recorded ones.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path

import cv2
import numpy as np

from robotest import __version__
from robotest.analyzer.params import PerceptionParams
from robotest.analyzer.session import (
    SessionLog,
    calibration_name,
    event_data,
    operation_role,
)
from robotest.camera.base import Frame
from robotest.errors import AnalyzerError, PerceptionError
from robotest.perception.ocr import RapidOcrBackend
from robotest.recorder.eyes import Eyes, Look, ScreenKind, screens_agree, unknown_response
from robotest.recorder.sink import SessionSink, widget_record
from robotest.schema import messages as msg
from robotest.schema import topics
from robotest.schema.reader import SessionReader
from robotest.schema.session import SCHEMA_VERSION
from robotest.schema.writer import SessionWriter

EyesFactory = Callable[[str], Eyes]  # role -> the perception state for that device


@dataclass(frozen=True)
class FrameChange:
    """A settled photo whose widgets or fingerprint came out differently."""

    role: str
    stamp_ns: int
    recorded_fingerprint: str
    new_fingerprint: str
    lost: tuple[str, ...]  # widgets recorded but not found again
    gained: tuple[str, ...]  # widgets found now but not recorded


@dataclass(frozen=True)
class StepChange:
    """A step whose 'did the screen change' verdict differs."""

    role: str
    step: int
    recorded_changed: bool
    new_changed: bool
    recorded_similarity: float
    new_similarity: float

    @property
    def verdict_changed(self) -> bool:
        """The step now counts as changed where it did not, or the other way round (not only its
        similarity moved)."""
        return self.recorded_changed != self.new_changed


@dataclass(frozen=True)
class Reperception:
    """What re-perception found, against what was recorded."""

    output: Path
    params: Mapping[str, object]  # the parameters that differ from the recorder's
    frames_by_role: Mapping[str, int]
    decode_s: float
    perceive_s: float
    frame_changes: tuple[FrameChange, ...]
    step_changes: tuple[StepChange, ...]
    recorded_crash_frames: tuple[tuple[str, int], ...]  # (role, photo stamp) of each crash dialog
    new_crash_frames: tuple[tuple[str, int], ...]
    recorded_compat_steps: tuple[int, ...]
    new_compat_steps: tuple[int, ...]

    @property
    def crashes_gained(self) -> tuple[tuple[str, int], ...]:
        return tuple(sorted(set(self.new_crash_frames) - set(self.recorded_crash_frames)))

    @property
    def crashes_lost(self) -> tuple[tuple[str, int], ...]:
        return tuple(sorted(set(self.recorded_crash_frames) - set(self.new_crash_frames)))

    @property
    def compat_gained(self) -> tuple[int, ...]:
        return tuple(sorted(set(self.new_compat_steps) - set(self.recorded_compat_steps)))

    @property
    def compat_lost(self) -> tuple[int, ...]:
        return tuple(sorted(set(self.recorded_compat_steps) - set(self.new_compat_steps)))

    @property
    def reproduced(self) -> bool:
        """Every widget, fingerprint, verdict and bug came out as recorded."""
        return not (
            self.frame_changes
            or self.step_changes
            or self.crashes_gained
            or self.crashes_lost
            or self.compat_gained
            or self.compat_lost
        )

    @property
    def frames(self) -> int:
        return sum(self.frames_by_role.values())

    @property
    def frames_per_s(self) -> float:
        spent = self.decode_s + self.perceive_s
        return self.frames / spent if spent > 0 else 0.0


def make_eyes_factory(log: SessionLog, params: PerceptionParams) -> EyesFactory:
    """Eyes like the recorder's (one OCR engine shared by every device), with ``params`` applied."""
    engine = RapidOcrBackend(params.ocr)
    label = log.metadata.extra.get("app_label")

    def eyes_for(role: str) -> Eyes:
        calibration = log.calibrations.get(role)
        if calibration is None:
            raise AnalyzerError(
                f"{log.path}: no attachment {calibration_name(role)}: re-perception needs the camera "
                f"calibration the session was recorded with"
            )
        return Eyes(calibration, engine, label, params.screen, params.widgets, params.compare, params.ocr)

    return eyes_for


def _widget_key(w: msg.Widget) -> tuple[object, ...]:
    b = w.box
    return (
        w.id,
        w.kind,
        w.text,
        round(b.x0, 9),
        round(b.y0, 9),
        round(b.x1, 9),
        round(b.y1, 9),
        round(w.confidence, 6),
    )


def _describe(w: msg.Widget) -> str:
    label = f" {w.text!r}" if w.text else ""
    return f"{w.kind}{label} at ({w.box.x0:.3f}, {w.box.y0:.3f})-({w.box.x1:.3f}, {w.box.y1:.3f})"


def diff_widgets(role: str, recorded: msg.WidgetArray, new: msg.WidgetArray) -> FrameChange | None:
    """How the widgets of one photo differ, ``None`` when they are identical."""
    old_keys = {_widget_key(w): w for w in recorded.widgets}
    new_keys = {_widget_key(w): w for w in new.widgets}
    if old_keys.keys() == new_keys.keys() and recorded.screen_fingerprint == new.screen_fingerprint:
        return None
    lost = tuple(_describe(w) for k, w in old_keys.items() if k not in new_keys)
    gained = tuple(_describe(w) for k, w in new_keys.items() if k not in old_keys)
    return FrameChange(role, new.stamp_ns, recorded.screen_fingerprint, new.screen_fingerprint, lost, gained)


@dataclass
class _Device:
    eyes: Eyes
    recorded: dict[int, msg.WidgetArray]  # photo stamp -> the widgets the recorder logged for it
    current: Look | None = None
    before: Look | None = None  # the look when the step's operation was decided
    refused: bool = False
    changed: dict[int, bool | None] = field(default_factory=dict)  # step -> new verdict; None: screen lost
    frames: int = 0


def _crash_photos(log: SessionLog) -> list[tuple[str, int]]:
    """(role, photo stamp) of every crash dialog the recorder reported."""
    out = []
    for event in log.events:
        data = event_data(event)
        frame_ns = data.get("frame_ns")
        if event.kind == "crash" and isinstance(frame_ns, int):
            out.append((str(data.get("role", topics.ROLE_DUT)), frame_ns))
    return out


class _Pass:
    """One pass over a log in time order, doing what the recorder did at each record."""

    def __init__(
        self, log: SessionLog, sink: SessionSink, params: PerceptionParams, factory: EyesFactory
    ) -> None:
        self.log, self.sink, self.params = log, sink, params
        self.devices = {
            role: _Device(factory(role), {w.stamp_ns: w for w in log.widgets.get(role, ())})
            for role in log.roles
        }
        self.operation: msg.Operation | None = None  # the strategy's operation of the current step
        self.in_sync = True
        self.crashes: set[tuple[str, int]] = set()
        self.compat: set[int] = set()
        self.frame_changes: list[FrameChange] = []
        self.step_changes: list[StepChange] = []
        self.decode_s = self.perceive_s = 0.0

    def photo(self, role: str, photo: msg.CompressedImage) -> None:
        device = self.devices[role]
        recorded = device.recorded.get(photo.stamp_ns)
        if recorded is None:
            return  # taken while the screen was still moving: the recorder did not perceive it
        start = time.perf_counter()
        image = cv2.imdecode(np.frombuffer(photo.data, np.uint8), cv2.IMREAD_COLOR)
        if image is None:
            raise AnalyzerError(f"{self.log.path}: the {role} photo at {photo.stamp_ns} ns is not a JPEG")
        decoded = time.perf_counter()
        look = self._look(device.eyes, Frame(np.asarray(image, np.uint8), photo.stamp_ns), role)
        self.perceive_s += time.perf_counter() - decoded
        self.decode_s += decoded - start
        device.frames += 1
        device.current = look
        self.sink.detection(role, photo.stamp_ns, look.detection)
        new = msg.WidgetArray(photo.stamp_ns, tuple(widget_record(w) for w in look.widgets), look.fingerprint)
        self.sink.writer.write(topics.widgets(role), new, photo.stamp_ns)
        if (change := diff_widgets(role, recorded, new)) is not None:
            self.frame_changes.append(change)

    def _look(self, eyes: Eyes, frame: Frame, role: str) -> Look:
        try:
            return eyes.look(frame)
        except PerceptionError as err:  # as the recorder: a bad photo is logged and perceived as blind
            self.sink.event(frame.stamp_ns, 0, "perception_error", str(err), role=role)
            return Look.blind(frame, str(err))

    def operation_started(self, op: msg.Operation) -> None:
        """Before each operation the recorder checked the screens for a crash dialog: every device's
        before the strategy's operation, the recovered device's before a recovery."""
        checked = operation_role(op)
        if checked is None:
            self.operation = op
            for device in self.devices.values():
                device.before, device.refused = device.current, False
            self.in_sync = self._in_sync()
        for role in self.devices if checked is None else (checked,):
            seen = self.devices[role].current if role in self.devices else None
            if seen is None or seen.kind is not ScreenKind.CRASH_DIALOG:
                continue
            key = (role, seen.frame.stamp_ns)
            if key not in self.crashes:
                self.crashes.add(key)
                self.sink.event(
                    op.stamp_ns, op.step, "crash", seen.kind_evidence, role=role, frame_ns=seen.frame.stamp_ns
                )

    def _in_sync(self) -> bool:
        """Whether both devices showed the same screen before the operation (the recorder compares
        their responses only then)."""
        dut, ref = self.devices.get(topics.ROLE_DUT), self.devices.get(topics.ROLE_REF)
        if dut is None or ref is None or dut.current is None or ref.current is None:
            return True
        return screens_agree(dut.current, ref.current)

    def refused(self, event: msg.Event) -> None:
        role = event_data(event).get("role")
        if isinstance(role, str) and role in self.devices:
            self.devices[role].refused = True

    def step_done(self, role: str, recorded: msg.StepResult) -> None:
        device = self.devices[role]
        before, after = device.before, device.current
        if before is None or after is None:
            raise AnalyzerError(
                f"{self.log.path}: step {recorded.step} of {role!r} has no settled photo before or after "
                "its operation; the log is incomplete (run `robotest log check`)"
            )
        comparison = device.eyes.compare(before, after)  # the recorder's rule and the eyes' parameters
        changed = comparison.changed and not device.refused
        outcome = "refused" if device.refused else ("changed" if changed else "no_change")
        unknown = unknown_response(before.detection, after.detection)  # as the recorder: no evidence
        outcome = unknown or outcome
        device.changed[recorded.step] = None if unknown else changed
        self.sink.step(
            role,
            replace(
                recorded,
                changed=changed,
                similarity=comparison.similarity,
                fingerprint_before=before.fingerprint,
                fingerprint_after=after.fingerprint,
                perception_ns=after.perception_ns,
                outcome=outcome,
            ),
        )
        if changed != recorded.changed or abs(comparison.similarity - recorded.similarity) >= 1e-9:
            self.step_changes.append(
                StepChange(
                    role, recorded.step, recorded.changed, changed, recorded.similarity, comparison.similarity
                )
            )
        if role == topics.ROLE_REF:
            self._mirror(recorded)

    def _mirror(self, ref_step: msg.StepResult) -> None:
        """Only the reference responded: a compatibility bug candidate (as the recorder classifies)."""
        dut, ref = self.devices[topics.ROLE_DUT], self.devices[topics.ROLE_REF]
        only_reference = ref.changed.get(ref_step.step) is True and dut.changed.get(ref_step.step) is False
        if not (self.in_sync and only_reference):
            return
        op, dut_look, ref_look = self.operation, dut.current, ref.current
        if op is None or dut_look is None or ref_look is None:
            return
        self.compat.add(ref_step.step)
        self.sink.event(
            ref_step.stamp_ns,
            ref_step.step,
            "compat_candidate",
            f"{op.kind} at ({op.x:.3f}, {op.y:.3f}) changed the reference screen but not the device under "
            "test (re-perceived)",
            operation=op.kind,
            x=op.x,
            y=op.y,
            target_text=op.target.text if op.target else "",
            target_id=op.target.id if op.target else "",
            dut_frame_ns=dut_look.frame.stamp_ns,
            ref_frame_ns=ref_look.frame.stamp_ns,
        )


def reperceive(
    log: SessionLog,
    output: Path,
    params: PerceptionParams | None = None,
    eyes_factory: EyesFactory | None = None,
) -> Reperception:
    """Re-perceive every settled photo of ``log``; write the results to ``output`` (a new MCAP)."""
    params = params or PerceptionParams()
    changed_params = params.changed_fields()
    metadata = replace(  # the source's description, written by this robotest
        log.metadata,
        tool_version=__version__,
        schema_version=SCHEMA_VERSION,
        extra={
            **log.metadata.extra,
            "reperceived_from": str(log.path),
            "reperceive_params": json.dumps(changed_params, sort_keys=True, default=str),
        },
    )
    wanted = [topics.camera_image(r) for r in log.roles] + [topics.step(r) for r in log.roles]
    wanted += [topics.OPERATION, topics.EVENTS]
    with (
        SessionReader(log.path) as reader,
        SessionWriter(output, metadata, reader.attachments(), overwrite=True) as writer,
    ):
        sink = SessionSink(writer, log.metadata.extra.get("arm_driver", ""))
        run = _Pass(log, sink, params, eyes_factory or make_eyes_factory(log, params))
        available = reader.topics()
        for entry in reader.messages([t for t in wanted if t in available]):
            record, role = entry.record, topics.role_of(entry.topic)
            if isinstance(record, msg.CompressedImage) and role is not None:
                run.photo(role, record)
            elif isinstance(record, msg.Operation):
                run.operation_started(record)
            elif isinstance(record, msg.Event) and record.kind == "operation_refused":
                run.refused(record)
            elif isinstance(record, msg.StepResult) and role is not None:
                run.step_done(role, record)
    return Reperception(
        output=output,
        params=changed_params,
        frames_by_role={role: device.frames for role, device in run.devices.items()},
        decode_s=run.decode_s,
        perceive_s=run.perceive_s,
        frame_changes=tuple(run.frame_changes),
        step_changes=tuple(run.step_changes),
        recorded_crash_frames=tuple(sorted(_crash_photos(log))),
        new_crash_frames=tuple(sorted(run.crashes)),
        recorded_compat_steps=tuple(sorted({e.step for e in log.events if e.kind == "compat_candidate"})),
        new_compat_steps=tuple(sorted(run.compat)),
    )

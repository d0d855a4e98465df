"""Bugs found in a session from what the camera saw: crashes (deduplicated) and compatibility bugs.

A crash is a crash dialog the recorder recognised on a device (the ``crash`` event names the device
and the photo). Two crashes are the same bug when the screen before the crash looked the same
(its visual fingerprint) and the last operations that reached it touched the same widgets
(however: a click or a slide; an operation without a target is named by the perceived widget
under it). In a mirrored session, where each device names its screens on its own, a crash of the
reference is the same bug as the device under test's when both crashed at one step (one operation
on both) or right after touching a widget of the same text. A compatibility bug is an operation
that changed the reference screen but not the device under test's (``compat_candidate`` events of
a mirrored session); the same operation on the same screen is one bug however often it was tried.
Nothing here reads simulator truth.
"""

from __future__ import annotations

import bisect
import hashlib
from collections.abc import Sequence
from dataclasses import dataclass, replace

from robotest.analyzer.session import SessionLog, event_data
from robotest.schema import messages as msg
from robotest.schema.topics import ROLE_DUT, ROLE_REF

POSITION_GRID = 0.05  # operations without a target text are told apart at this resolution


@dataclass(frozen=True)
class PathStep:
    """One operation of a path, enough to replay it by hand or with ``robotest replay``."""

    step: int
    kind: str
    x: float
    y: float
    target_text: str

    @staticmethod
    def of(op: msg.Operation) -> PathStep:
        return PathStep(op.step, op.kind, op.x, op.y, op.target.text if op.target is not None else "")


@dataclass(frozen=True)
class CrashBug:
    """A distinct crash, with the evidence of its first occurrence."""

    key: str
    role: str  # the device it crashed on
    screen_fingerprint: str  # the visual state just before the crash
    last_operations: tuple[PathStep, ...]
    message: str  # the crash dialog's text
    steps: tuple[int, ...]  # every step at which this crash was seen
    before_frame_ns: int | None  # the device under test's settled photo before the crashing operation
    after_frame_ns: int  # the photo showing the crash dialog
    path: tuple[PathStep, ...]  # the operations from the app's (re)launch to the crash


@dataclass(frozen=True)
class CompatBug:
    """An operation to which the reference responded and the device under test did not."""

    key: str
    screen_fingerprint: str  # the device under test's screen before the operation
    operation: PathStep
    steps: tuple[int, ...]
    dut_before_ns: int | None
    dut_after_ns: int
    ref_before_ns: int | None
    ref_after_ns: int


def _key(*parts: str) -> str:
    return hashlib.blake2b("\n".join(parts).encode(), digest_size=5).hexdigest()


def _last_before(stamps: Sequence[int], time_ns: int) -> int | None:
    index = bisect.bisect_left(stamps, time_ns)
    return stamps[index - 1] if index else None


def _int(value: object) -> int | None:
    return value if isinstance(value, int) and not isinstance(value, bool) else None


def touched_widget(step: PathStep, widgets: Sequence[msg.Widget]) -> str:
    """What an operation touched: its target's text; else the smallest perceived widget around its
    point on the screen before it, by text or else by kind and centre (injected touches landing
    anywhere on one button touch one widget); else the point itself (at ``POSITION_GRID``)."""
    if step.target_text.strip():
        return f"text:{step.target_text.strip().lower()}"
    around = [w for w in widgets if w.box.x0 <= step.x <= w.box.x1 and w.box.y0 <= step.y <= w.box.y1]
    if not around:
        return f"@{round(step.x / POSITION_GRID)},{round(step.y / POSITION_GRID)}"
    touched = min(around, key=lambda w: w.box.area)
    if touched.text.strip():
        return f"text:{touched.text.strip().lower()}"
    cx, cy = (touched.box.x0 + touched.box.x1) / 2, (touched.box.y0 + touched.box.y1) / 2
    return f"{touched.kind}@{round(cx / POSITION_GRID)},{round(cy / POSITION_GRID)}"


def find_crash_bugs(log: SessionLog, last_operations: int = 1) -> list[CrashBug]:
    """Crash bugs seen on any device of the session, deduplicated, in the order first seen.

    The crashes of two devices at one step of a mirrored session (one operation on both) are one
    bug, and so are the later crashes that look like either of them."""
    settled = {role: log.settled_stamps(role) for role in log.roles}
    arrays = {w.stamp_ns: w for role in log.roles for w in log.widgets.get(role, ())}
    main = log.main_operations
    op_stamps = [op.stamp_ns for op in main]
    resets: dict[str, list[int]] = {role: [] for role in log.roles}  # the app starts afresh on that device
    first_seen: dict[str, CrashBug] = {}  # each device's own crash look, by its key, in order seen
    steps_of: dict[str, list[int]] = {}
    joined: dict[str, str] = {}  # key -> a key it is the same bug as (a union-find forest)
    at_step: dict[int, dict[str, str]] = {}  # step -> role -> key of the crash seen then
    by_text: dict[str, dict[str, str]] = {}  # touched widget's text -> role -> key of a crash after it

    def bug_of(key: str) -> str:
        while joined.get(key, key) != key:
            key = joined[key]
        return key

    for event in log.events:
        data = event_data(event)
        role = str(data.get("role", ROLE_DUT))
        if event.kind == "app_relaunched" and role in resets:
            resets[role].append(event.stamp_ns)
        if event.kind != "crash" or role not in settled:
            continue
        frame_ns = _int(data.get("frame_ns")) or event.stamp_ns
        crash_index = bisect.bisect_left(op_stamps, frame_ns)  # operations before the crash photo
        since = resets[role][-1] if resets[role] else -1
        ops = [op for op in main[:crash_index] if op.stamp_ns > since]
        path = tuple(PathStep.of(op) for op in ops)
        crashing = main[crash_index - 1] if crash_index else None
        before = _last_before(settled[role], crashing.stamp_ns) if crashing is not None else None
        fingerprint = arrays[before].screen_fingerprint if before in arrays else ""
        tail_ops = ops[-last_operations:] if last_operations else []
        touched = []
        for op in tail_ops:
            shown = _last_before(settled[role], op.stamp_ns)
            touched.append(touched_widget(PathStep.of(op), arrays[shown].widgets if shown in arrays else ()))
        key = _key("crash", role, fingerprint, *touched)
        first_seen.setdefault(
            key,
            CrashBug(
                key,
                role,
                fingerprint,
                path[len(path) - len(tail_ops) :],
                event.message,
                (),
                before,
                frame_ns,
                path,
            ),
        )
        steps_of.setdefault(key, []).append(event.step)
        # the other device's crash at this step, or after touching a widget of the same text
        same = [k for r, k in at_step.get(event.step, {}).items() if r != role]
        if touched and touched[-1].startswith("text:"):
            same += [k for r, k in by_text.get(touched[-1], {}).items() if r != role]
            by_text.setdefault(touched[-1], {}).setdefault(role, key)
        for other in same:
            if bug_of(other) != bug_of(key):
                joined[bug_of(key)] = bug_of(other)
        at_step.setdefault(event.step, {}).setdefault(role, key)
        resets[role].append(event.stamp_ns)
    bugs: dict[str, CrashBug] = {}  # by the bug's root key; the first crash seen stands for it
    for key, crash in first_seen.items():
        bug = bug_of(key)
        steps = sorted({*(bugs[bug].steps if bug in bugs else ()), *steps_of[key]})
        bugs[bug] = replace(bugs.get(bug, crash), steps=tuple(steps))
    return list(bugs.values())


def find_compat_bugs(log: SessionLog) -> list[CompatBug]:
    """Compatibility bugs of a mirrored session (device under test + reference), deduplicated.

    Two candidates are one bug when they touched the same place (at ``POSITION_GRID``) and took the
    reference to the same screen: a click and a double click on one hidden icon, or OCR reading its
    glyph as a letter once, do not make another bug; the same place on another screen does."""
    dut_settled = log.settled_stamps(ROLE_DUT)
    ref_settled = log.settled_stamps(ROLE_REF)
    fingerprints = {w.stamp_ns: w.screen_fingerprint for w in log.widgets.get(ROLE_DUT, ())}
    ref_fingerprints = {w.stamp_ns: w.screen_fingerprint for w in log.widgets.get(ROLE_REF, ())}
    by_step = {op.step: op for op in log.main_operations}
    found: dict[str, CompatBug] = {}
    for event in log.events:
        if event.kind != "compat_candidate" or event.step not in by_step:
            continue
        data = event_data(event)
        op = by_step[event.step]
        dut_before = _last_before(dut_settled, op.stamp_ns)
        ref_before = _last_before(ref_settled, op.stamp_ns)
        dut_after = _int(data.get("dut_frame_ns")) or (dut_settled[-1] if dut_settled else event.stamp_ns)
        ref_after = _int(data.get("ref_frame_ns")) or (ref_settled[-1] if ref_settled else event.stamp_ns)
        fingerprint = fingerprints.get(dut_before, "") if dut_before is not None else ""
        step = PathStep.of(op)
        place = f"@{round(op.x / POSITION_GRID)},{round(op.y / POSITION_GRID)}"
        key = _key("compat", place, ref_fingerprints.get(ref_after, ""))
        if key in found:
            found[key] = replace(found[key], steps=(*found[key].steps, event.step))
        else:
            found[key] = CompatBug(
                key, fingerprint, step, (event.step,), dut_before, dut_after, ref_before, ref_after
            )
    return list(found.values())

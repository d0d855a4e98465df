"""``robotest diff``: pair the steps of two sessions and classify how each device responded.

The paper's compatibility oracle (section 3.5): the same operation on a device under test and on a
reference device with a regular screen. Both respond, or neither does (a label, an image): normal.
Only the reference responds: the device under test could not be operated there — a compatibility
bug. Only the device under test responds: noted, it is not what the oracle looks for.
"""

from __future__ import annotations

import json
from collections import Counter
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Literal

from robotest.errors import ReplayError
from robotest.schema import SessionReader, topics
from robotest.schema import messages as msg

Verdict = Literal["both_responded", "neither_responded", "only_reference", "only_dut"]


@dataclass(frozen=True)
class PairedStep:
    dut_step: int
    ref_step: int
    operation: str
    x: float
    y: float
    target_text: str
    dut_changed: bool
    ref_changed: bool
    verdict: Verdict
    target_missing: bool  # the replay did not find the recorded target and used the recorded coordinates


@dataclass(frozen=True)
class CompatBug:
    """One compatibility bug: the operations that only the reference answered, at one place."""

    operation: str
    x: float
    y: float
    target_text: str
    dut_steps: tuple[int, ...]


@dataclass(frozen=True)
class DiffReport:
    dut: str
    reference: str
    steps: tuple[PairedStep, ...]
    compat_bugs: tuple[CompatBug, ...]

    @property
    def counts(self) -> dict[str, int]:
        return dict(Counter(s.verdict for s in self.steps))


def _operations(reader: SessionReader) -> dict[int, msg.Operation]:
    return {
        op.step: op
        for op in reader.records(topics.OPERATION, msg.Operation)
        if op.strategy != msg.RECOVERY_STRATEGY
    }


def _changes(reader: SessionReader) -> dict[int, bool]:
    """Whether each step changed the screen; steps that lost the screen in a photo (or found it
    elsewhere after the operation) tell nothing."""
    return {
        s.step: s.changed
        for s in reader.records(topics.step(topics.ROLE_DUT), msg.StepResult)
        if s.outcome not in (msg.OUTCOME_SCREEN_LOST, msg.OUTCOME_SCREEN_MOVED)
    }


def _missing_steps(reader: SessionReader) -> set[int]:
    return {e.step for e in reader.records(topics.EVENTS, msg.Event) if e.kind == "target_missing"}


def diff_sessions(dut_path: Path, ref_path: Path) -> DiffReport:
    """Pair ``ref_path``'s steps with ``dut_path``'s (through a replay's source steps, else by number)."""
    with SessionReader(dut_path) as dut, SessionReader(ref_path) as ref:
        dut_ops, dut_changed = _operations(dut), _changes(dut)
        ref_ops, ref_changed, missing = _operations(ref), _changes(ref), _missing_steps(ref)
    if not dut_ops:
        raise ReplayError(f"{dut_path}: no operations to compare")
    pairs: list[PairedStep] = []
    for ref_step, op in sorted(ref_ops.items()):
        source = _source_step(op)
        dut_step = source if source is not None else ref_step
        dut_op = dut_ops.get(dut_step)
        if dut_op is None or dut_step not in dut_changed or ref_step not in ref_changed:
            continue
        d, r = dut_changed[dut_step], ref_changed[ref_step]
        verdict: Verdict
        if d and r:
            verdict = "both_responded"
        elif not d and not r:
            verdict = "neither_responded"
        else:
            verdict = "only_reference" if r else "only_dut"
        text = dut_op.target.text if dut_op.target is not None else ""
        pairs.append(
            PairedStep(
                dut_step, ref_step, dut_op.kind, dut_op.x, dut_op.y, text, d, r, verdict, ref_step in missing
            )
        )
    if not pairs:
        raise ReplayError(
            f"no step of {ref_path} pairs with a step of {dut_path}: is one a replay of the other?"
        )
    return DiffReport(str(dut_path), str(ref_path), tuple(pairs), _group(pairs))


def _source_step(op: msg.Operation) -> int | None:
    try:
        value = json.loads(op.strategy_state).get("source_step")
    except (ValueError, AttributeError):
        return None
    return int(value) if isinstance(value, int) else None


def _group(pairs: list[PairedStep]) -> tuple[CompatBug, ...]:
    """Operations on the same spot (a 2 % cell of the screen) and the same target are one bug."""
    groups: dict[tuple[str, int, int], list[PairedStep]] = {}
    for p in pairs:
        if p.verdict == "only_reference":
            groups.setdefault((p.target_text, round(p.x * 50), round(p.y * 50)), []).append(p)
    return tuple(
        CompatBug(g[0].operation, g[0].x, g[0].y, g[0].target_text, tuple(p.dut_step for p in g))
        for g in groups.values()
    )


def write_report(report: DiffReport, directory: Path) -> list[Path]:
    """``diff.json`` and ``diff.md`` in ``directory``."""
    directory.mkdir(parents=True, exist_ok=True)
    data = {
        "dut": report.dut,
        "reference": report.reference,
        "counts": report.counts,
        "compat_bugs": [asdict(b) for b in report.compat_bugs],
        "steps": [asdict(s) for s in report.steps],
    }
    json_path = directory / "diff.json"
    json_path.write_text(json.dumps(data, indent=2))
    lines = [
        f"# diff: {report.dut} vs {report.reference}",
        "",
        "| verdict | steps |",
        "|---|---|",
        *(f"| {k} | {v} |" for k, v in sorted(report.counts.items())),
        "",
        f"## Compatibility bugs ({len(report.compat_bugs)})",
        "",
        "| operation | at (x, y) | target | device-under-test steps |",
        "|---|---|---|---|",
        *(
            f"| {b.operation} | ({b.x:.3f}, {b.y:.3f}) | {b.target_text or '-'} | "
            f"{', '.join(map(str, b.dut_steps))} |"
            for b in report.compat_bugs
        ),
    ]
    md_path = directory / "diff.md"
    md_path.write_text("\n".join(lines) + "\n")
    return [json_path, md_path]

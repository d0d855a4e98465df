"""Session reports: one directory with ``index.html`` (self-contained, images as files beside it),
``report.md`` and ``report.json``, all rendered from one plain-data description of the analysis."""

from __future__ import annotations

import html
import json
from collections.abc import Mapping, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

from robotest.analyzer import frames as imaging
from robotest.analyzer import plots
from robotest.analyzer.analysis import SessionAnalysis, SessionSummary
from robotest.analyzer.bugs import CompatBug, CrashBug, PathStep
from robotest.analyzer.metrics import Series
from robotest.analyzer.reperceive import Reperception
from robotest.analyzer.session import SessionLog, read_frames
from robotest.errors import AnalyzerError
from robotest.schema import messages as msg
from robotest.schema.topics import ROLE_DUT, ROLE_REF

Data = dict[str, Any]
IMAGES = "images"
PLOTS = "plots"


# ---- evidence images ---------------------------------------------------------------------------------


class _Evidence:
    """Rectified screens of the photos a report shows, each photo decoded once."""

    def __init__(self, log: SessionLog, wanted: Mapping[str, set[int]]) -> None:
        self.log = log
        self.photos = {role: read_frames(log.path, role, stamps) for role, stamps in wanted.items() if stamps}
        self.detections = {role: {d.stamp_ns: d for d in log.screens.get(role, ())} for role in log.roles}
        self.undistorters = {role: imaging.undistorter_for(log.calibrations.get(role)) for role in log.roles}

    def screen(self, role: str, stamp: int | None) -> imaging.Image | None:
        if stamp is None or stamp not in self.photos.get(role, {}):
            return None
        photo = imaging.decode_jpeg(self.photos[role][stamp], f"{self.log.path} {role} photo at {stamp} ns")
        detection = self.detections[role].get(stamp)
        rectified = None
        if detection is not None:
            rectified = imaging.rectified_screen(photo, detection, self.undistorters[role])
        return rectified if rectified is not None else photo


def _marked(
    image: imaging.Image | None, step: PathStep | None, op: msg.Operation | None
) -> imaging.Image | None:
    if image is None or step is None:
        return image
    end = (op.x2, op.y2) if op is not None else None
    return imaging.mark_point(image, step.x, step.y, end)


def _write_image(directory: Path, name: str, image: imaging.Image) -> str:
    relative = f"{IMAGES}/{name}"
    try:
        (directory / relative).write_bytes(imaging.encode_jpeg(image))
    except OSError as err:
        raise AnalyzerError(f"cannot write the report image {directory / relative}: {err.strerror}") from err
    return relative


def _evidence_images(analysis: SessionAnalysis, directory: Path) -> dict[str, str]:
    """Bug key -> the side-by-side evidence image (relative path)."""
    wanted: dict[str, set[int]] = {ROLE_DUT: set(), ROLE_REF: set()}
    for crash in analysis.crashes:
        wanted.setdefault(crash.role, set()).update(
            s for s in (crash.before_frame_ns, crash.after_frame_ns) if s is not None
        )
    for compat in analysis.compat:
        wanted[ROLE_DUT] |= {s for s in (compat.dut_before_ns, compat.dut_after_ns) if s is not None}
        wanted[ROLE_REF] |= {s for s in (compat.ref_before_ns, compat.ref_after_ns) if s is not None}
    if not any(wanted.values()):
        return {}
    evidence = _Evidence(analysis.log, wanted)
    ops = {(op.step, op.kind): op for op in analysis.log.main_operations}
    out: dict[str, str] = {}
    for crash in analysis.crashes:
        last = crash.path[-1] if crash.path else None
        op = ops.get((last.step, last.kind)) if last is not None else None
        image = imaging.side_by_side(
            [
                _marked(evidence.screen(crash.role, crash.before_frame_ns), last, op),
                evidence.screen(crash.role, crash.after_frame_ns),
            ],
            [
                f"{crash.role} before step {last.step}: {last.kind}" if last else f"{crash.role} before",
                f"{crash.role} after: crash",
            ],
        )
        out[crash.key] = _write_image(directory, f"crash_{crash.key}.jpg", image)
    for compat in analysis.compat:
        step = compat.operation
        op = ops.get((step.step, step.kind))
        image = imaging.side_by_side(
            [
                _marked(evidence.screen(ROLE_DUT, compat.dut_before_ns), step, op),
                evidence.screen(ROLE_DUT, compat.dut_after_ns),
                _marked(evidence.screen(ROLE_REF, compat.ref_before_ns), step, op),
                evidence.screen(ROLE_REF, compat.ref_after_ns),
            ],
            [
                "device under test, before",
                "device under test, after",
                "reference, before",
                "reference, after",
            ],
        )
        out[compat.key] = _write_image(directory, f"compat_{compat.key}.jpg", image)
    return out


def _plots(analysis: SessionAnalysis, directory: Path) -> dict[str, str]:
    base = directory / PLOTS
    out = {
        "screens": plots.line_plot(
            {"screens": analysis.screens}, "Screens discovered", "distinct screens", base / "screens.png"
        ),
        "travel": plots.line_plot({"travel": analysis.travel}, "Arm travel", "mm", base / "travel.png"),
        "phases": plots.phase_plot(analysis.phases_ms, base / "phases.png"),
    }
    if analysis.coverage is not None:
        out["coverage"] = plots.coverage_plot(analysis.coverage, base / "coverage.png")
    return {name: f"{PLOTS}/{path.name}" for name, path in out.items()}


# ---- the plain-data description ----------------------------------------------------------------------


def _series(series: Series) -> Data:
    return {"seconds": list(series.seconds), "values": list(series.values)}


def _steps(log: SessionLog) -> list[Data]:
    results = {role: {s.step: s for s in log.steps.get(role, ())} for role in log.roles}
    rows = []
    for op in log.main_operations:
        row: Data = {
            "step": op.step,
            "kind": op.kind,
            "x": round(op.x, 4),
            "y": round(op.y, 4),
            "target": op.target.text if op.target is not None else "",
        }
        for role in log.roles:
            result = results[role].get(op.step)
            if result is not None:
                row[role] = {
                    "outcome": result.outcome,
                    "changed": result.changed,
                    "similarity": round(result.similarity, 4),
                    "travel_mm": round(result.travel_mm, 1),
                }
        rows.append(row)
    return rows


def _crash(bug: CrashBug, image: str | None) -> Data:
    return {**asdict(bug), "occurrences": len(bug.steps), "image": image}


def _compat(bug: CompatBug, image: str | None) -> Data:
    return {**asdict(bug), "occurrences": len(bug.steps), "image": image}


def _reperception(result: Reperception, directory: Path) -> Data:
    return {
        "side_file": str(result.output.relative_to(directory))
        if result.output.is_relative_to(directory)
        else str(result.output),
        "params": {k: str(v) for k, v in result.params.items()},
        "frames": result.frames,
        "frames_by_role": dict(result.frames_by_role),
        "frames_per_s": round(result.frames_per_s, 2),
        "reproduced": result.reproduced,
        "frame_changes": [asdict(c) for c in result.frame_changes],
        "step_changes": [{**asdict(c), "verdict_changed": c.verdict_changed} for c in result.step_changes],
        "crashes": {
            "recorded": list(result.recorded_crash_frames),
            "new": list(result.new_crash_frames),
            "gained": list(result.crashes_gained),
            "lost": list(result.crashes_lost),
        },
        "compat": {
            "recorded": list(result.recorded_compat_steps),
            "new": list(result.new_compat_steps),
            "gained": list(result.compat_gained),
            "lost": list(result.compat_lost),
        },
    }


def report_data(
    analysis: SessionAnalysis, images: Mapping[str, str], plot_files: Mapping[str, str], directory: Path
) -> Data:
    """The report as plain data (what ``report.json`` holds and the pages show)."""
    log = analysis.log
    meta = log.metadata
    dut_steps = log.steps.get(ROLE_DUT, ())
    return {
        "session": {
            "path": str(log.path),
            "app": meta.app,
            "devices": dict(meta.devices),
            "strategy": meta.strategy,
            "seed": meta.seed,
            "rig": meta.rig,
            "clock": meta.clock,
            "duration_s": round((log.end_ns - log.start_ns) / 1e9, 3),
            "photos": dict(log.frame_counts),
            "joint_states": log.joint_state_count,
        },
        "summary": {
            "steps": len(dut_steps),
            "operations": len(log.operations),
            "screens": analysis.screen_count,
            "travel_mm": round(dut_steps[-1].travel_mm, 1) if dut_steps else 0.0,
            "crash_bugs": len(analysis.crashes),
            "compat_bugs": len(analysis.compat),
            "events": dict(analysis.event_counts),
        },
        "phases_ms": {
            role: {k: round(v, 2) for k, v in phases.items()} for role, phases in analysis.phases_ms.items()
        },
        "crash_bugs": [_crash(b, images.get(b.key)) for b in analysis.crashes],
        "compat_bugs": [_compat(b, images.get(b.key)) for b in analysis.compat],
        "steps": _steps(log),
        "screens_over_time": _series(analysis.screens),
        "travel_over_time": _series(analysis.travel),
        "coverage": None
        if analysis.coverage is None
        else {
            "lines": round(analysis.coverage.lines.last, 4),
            "branches": round(analysis.coverage.branches.last, 4),
            "lines_total": analysis.coverage.lines_total,
            "branches_total": analysis.coverage.branches_total,
            "lines_over_time": _series(analysis.coverage.lines),
            "branches_over_time": _series(analysis.coverage.branches),
        },
        "perception_accuracy": {
            role: {**asdict(acc), "recall": round(acc.recall, 4), "precision": round(acc.precision, 4)}
            for role, acc in analysis.accuracy.items()
        },
        "reperception": None
        if analysis.reperception is None
        else _reperception(analysis.reperception, directory),
        "plots": dict(plot_files),
    }


# ---- rendering -------------------------------------------------------------------------------------


def _path_text(path: Sequence[Mapping[str, Any]]) -> str:
    return (
        " → ".join(
            f"{p['kind']} {p['target_text']!r}"
            if p["target_text"]
            else f"{p['kind']} ({p['x']:.2f}, {p['y']:.2f})"
            for p in path
        )
        or "(at launch)"
    )


def render_markdown(data: Data) -> str:
    s, summary = data["session"], data["summary"]
    lines = [
        f"# robotest report: {s['app']} on {', '.join(f'{k}={v}' for k, v in s['devices'].items())}",
        "",
        f"Session `{s['path']}` — strategy {s['strategy']} (seed {s['seed']}), {s['clock']} clock, "
        f"{s['duration_s']} s.",
        "",
        f"- steps: {summary['steps']} ({summary['operations']} operations with recoveries)",
        f"- screens discovered: {summary['screens']}",
        f"- arm travel: {summary['travel_mm']} mm",
        f"- crash bugs: {summary['crash_bugs']}; compatibility bugs: {summary['compat_bugs']}",
        f"- events: {', '.join(f'{k} {v}' for k, v in summary['events'].items()) or 'none'}",
        "",
        "## Crash bugs",
        "",
        "| bug | device | message | seen at steps | screen | path | evidence |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for bug in data["crash_bugs"]:
        image = f"![crash {bug['key']}]({bug['image']})" if bug["image"] else ""
        lines.append(
            f"| {bug['key']} | {bug['role']} | {bug['message']} | {', '.join(map(str, bug['steps']))} | "
            f"{bug['screen_fingerprint']} | {_path_text(bug['path'])} | {image} |"
        )
    lines += [
        "",
        "## Compatibility bugs",
        "",
        "| bug | operation | at | target | steps | evidence |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for bug in data["compat_bugs"]:
        op = bug["operation"]
        image = f"![compat {bug['key']}]({bug['image']})" if bug["image"] else ""
        lines.append(
            f"| {bug['key']} | {op['kind']} | ({op['x']:.3f}, {op['y']:.3f}) | {op['target_text']} | "
            f"{', '.join(map(str, bug['steps']))} | {image} |"
        )
    lines += [
        "",
        "## Time per phase (median ms)",
        "",
        "| device | " + " | ".join(next(iter(data["phases_ms"].values()), {}).keys()) + " |",
    ]
    lines.append("| --- " * (1 + len(next(iter(data["phases_ms"].values()), {}))) + "|")
    for role, phases in data["phases_ms"].items():
        lines.append(f"| {role} | " + " | ".join(str(v) for v in phases.values()) + " |")
    if data["coverage"] is not None:
        c = data["coverage"]
        lines += [
            "",
            "## Coverage (simulator truth)",
            "",
            f"lines {c['lines']:.1%} of {c['lines_total']}, "
            f"branches {c['branches']:.1%} of {c['branches_total']}",
        ]
    if data["perception_accuracy"]:
        lines += ["", "## Perception accuracy (simulator truth)", ""]
        for role, acc in data["perception_accuracy"].items():
            lines.append(
                f"- {role}: widget recall {acc['recall']:.1%}, precision {acc['precision']:.1%} "
                f"over {acc['frames']} photos"
            )
    if data["reperception"] is not None:
        lines += ["", "## Re-perception", "", _reperception_text(data["reperception"])]
    lines += ["", "## Plots", ""] + [f"![{name}]({path})" for name, path in data["plots"].items()]
    lines += [
        "",
        "## Steps",
        "",
        "| step | operation | target | " + " | ".join(data["session"]["devices"]) + " |",
        "| --- " * (3 + len(data["session"]["devices"])) + "|",
    ]
    for row in data["steps"]:
        cells = [_outcome(row.get(role)) for role in data["session"]["devices"]]
        lines.append(
            f"| {row['step']} | {row['kind']} ({row['x']:.2f}, {row['y']:.2f}) | {row['target']} | "
            + " | ".join(cells)
            + " |"
        )
    return "\n".join(lines) + "\n"


def _outcome(result: Mapping[str, Any] | None) -> str:
    return "" if result is None else f"{result['outcome']} ({result['similarity']:.3f})"


def _reperception_text(r: Mapping[str, Any]) -> str:
    verdict = "reproduced the recorded results" if r["reproduced"] else "differs from the recorded results"
    params = ", ".join(f"{k}={v}" for k, v in r["params"].items()) or "the recorded parameters"
    verdicts = sum(1 for c in r["step_changes"] if c["verdict_changed"])
    return (
        f"Re-perceived {r['frames']} photos ({r['frames_per_s']} per s) with {params}: {verdict}. "
        f"{len(r['frame_changes'])} photos with other widgets, {verdicts} steps with the other "
        f"changed/unchanged verdict ({len(r['step_changes'])} with another similarity); "
        f"crashes gained {r['crashes']['gained']} lost {r['crashes']['lost']}; compatibility bugs "
        f"gained at steps {r['compat']['gained']} lost {r['compat']['lost']}. New results: {r['side_file']}."
    )


_CSS = """
body{font-family:system-ui,sans-serif;margin:2em;color:#222;max-width:1400px}
table{border-collapse:collapse;margin:0.5em 0 1.5em}
td,th{border:1px solid #ccc;padding:4px 8px;text-align:left;vertical-align:top;font-size:14px}
th{background:#f0f0f0} .none{color:#888} img.evidence{max-width:900px;display:block}
img.plot{max-width:640px;margin:0.5em} .ok{color:#070} .bad{color:#b00}
"""


def _e(value: object) -> str:
    return html.escape(str(value))


def _table(table_id: str, head: Sequence[str], rows: Sequence[Sequence[str]], empty: str) -> str:
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>" for row in rows)
    if not rows:
        body = f'<tr><td class="none" colspan="{len(head)}">{_e(empty)}</td></tr>'
    header = "".join(f"<th>{_e(h)}</th>" for h in head)
    return (
        f'<table id="{table_id}" class="bugs"><thead><tr>{header}</tr></thead><tbody>{body}</tbody></table>'
    )


def _img(src: str | None, alt: str, css: str = "evidence") -> str:
    return f'<img class="{css}" src="{_e(src)}" alt="{_e(alt)}">' if src else ""


def render_html(data: Data) -> str:
    s, summary = data["session"], data["summary"]
    devices = ", ".join(f"{k}={v}" for k, v in s["devices"].items())
    crash_rows = [
        [
            _e(b["key"]),
            _e(b["role"]),
            _e(b["message"]),
            _e(", ".join(map(str, b["steps"]))),
            _e(b["screen_fingerprint"]),
            _e(_path_text(b["path"])),
            _img(b["image"], f"crash {b['key']}"),
        ]
        for b in data["crash_bugs"]
    ]
    compat_rows = [
        [
            _e(b["key"]),
            _e(b["operation"]["kind"]),
            _e(f"({b['operation']['x']:.3f}, {b['operation']['y']:.3f})"),
            _e(b["operation"]["target_text"]),
            _e(", ".join(map(str, b["steps"]))),
            _img(b["image"], f"compat {b['key']}"),
        ]
        for b in data["compat_bugs"]
    ]
    phase_names = list(next(iter(data["phases_ms"].values()), {}).keys())
    phase_rows = [[_e(role), *(_e(v) for v in phases.values())] for role, phases in data["phases_ms"].items()]
    step_rows = [
        [
            _e(r["step"]),
            _e(f"{r['kind']} ({r['x']:.2f}, {r['y']:.2f})"),
            _e(r["target"]),
            *(_e(_outcome(r.get(role))) for role in s["devices"]),
        ]
        for r in data["steps"]
    ]
    parts = [
        f"<!doctype html><html><head><meta charset='utf-8'><title>robotest report: {_e(s['app'])}</title>"
        f"<style>{_CSS}</style></head><body>",
        f"<h1>robotest report: {_e(s['app'])} on {_e(devices)}</h1>",
        f"<p>Session <code>{_e(s['path'])}</code> — strategy {_e(s['strategy'])} (seed {_e(s['seed'])}), "
        f"{_e(s['clock'])} clock, {_e(s['duration_s'])} s.</p>",
        "<ul>"
        f"<li>steps: {summary['steps']} ({summary['operations']} operations with recoveries)</li>"
        f"<li>screens discovered: {summary['screens']}</li><li>arm travel: {summary['travel_mm']} mm</li>"
        f"<li class='{'bad' if summary['crash_bugs'] else 'ok'}'>crash bugs: {summary['crash_bugs']}</li>"
        f"<li class='{'bad' if summary['compat_bugs'] else 'ok'}'>"
        f"compatibility bugs: {summary['compat_bugs']}</li>"
        f"<li>events: {_e(', '.join(f'{k} {v}' for k, v in summary['events'].items()) or 'none')}</li></ul>",
        "<h2>Crash bugs</h2>",
        _table(
            "crash-bugs",
            ["bug", "device", "message", "seen at steps", "screen", "operation path", "before / after"],
            crash_rows,
            "no crash found",
        ),
        "<h2>Compatibility bugs</h2>",
        _table(
            "compat-bugs",
            ["bug", "operation", "at", "target", "steps", "device under test | reference"],
            compat_rows,
            "no compatibility bug found",
        ),
        "<h2>Plots</h2><div>" + "".join(_img(p, n, "plot") for n, p in data["plots"].items()) + "</div>",
        "<h2>Time per phase (median ms)</h2>",
        _table("phases", ["device", *phase_names], phase_rows, "no steps"),
    ]
    if data["coverage"] is not None:
        c = data["coverage"]
        parts.append(
            f"<h2>Coverage (simulator truth)</h2><p>lines {c['lines']:.1%} of {c['lines_total']}, "
            f"branches {c['branches']:.1%} of {c['branches_total']}</p>"
        )
    if data["perception_accuracy"]:
        items = "".join(
            f"<li>{_e(role)}: widget recall {a['recall']:.1%}, precision {a['precision']:.1%} "
            f"over {a['frames']} photos</li>"
            for role, a in data["perception_accuracy"].items()
        )
        parts.append(f"<h2>Perception accuracy (simulator truth)</h2><ul>{items}</ul>")
    if data["reperception"] is not None:
        parts.append(f"<h2>Re-perception</h2><p>{_e(_reperception_text(data['reperception']))}</p>")
    parts += [
        "<h2>Steps</h2>",
        _table("steps", ["step", "operation", "target", *s["devices"]], step_rows, "no steps"),
        "</body></html>",
    ]
    return "\n".join(parts)


def _write_text(path: Path, text: str) -> None:
    try:
        path.write_text(text, encoding="utf-8")
    except OSError as err:
        raise AnalyzerError(f"cannot write {path}: {err.strerror}") from err


def write_report(analysis: SessionAnalysis, directory: Path) -> Data:
    """Write ``index.html``, ``report.md``, ``report.json``, images and plots into ``directory``."""
    for sub in (IMAGES, PLOTS):
        (directory / sub).mkdir(parents=True, exist_ok=True)
    images = _evidence_images(analysis, directory)
    data = report_data(analysis, images, _plots(analysis, directory), directory)
    _write_text(directory / "report.json", json.dumps(data, indent=2, default=str))
    _write_text(directory / "report.md", render_markdown(data))
    _write_text(directory / "index.html", render_html(data))
    return data


def write_index(summaries: Sequence[SessionSummary], dataset: Path, directory: Path) -> None:
    """The dataset's index page (HTML, Markdown, JSON): one row per session, linking its report."""
    rows, md, items = [], [], []
    for s in summaries:
        link = f"{s.report.relative_to(directory)}/index.html" if s.report is not None else ""
        name = str(s.session.relative_to(dataset))
        cell = f'<a href="{_e(link)}">{_e(name)}</a>' if link else _e(name)
        status = (
            _e(s.error)
            if s.error
            else ("" if s.reproduced is None else ("reproduced" if s.reproduced else "differs"))
        )
        rows.append(
            [cell, _e(s.steps), _e(s.screens), _e(s.crashes), _e(s.compat), _e(f"{s.travel_mm:.0f}"), status]
        )
        md.append(
            f"| [{name}]({link}) | {s.steps} | {s.screens} | {s.crashes} | {s.compat} "
            f"| {s.travel_mm:.0f} | {status} |"
        )
        items.append({**asdict(s), "session": name, "report": link})
    head = [
        "session",
        "steps",
        "screens",
        "crash bugs",
        "compat bugs",
        "travel (mm)",
        "re-perception / error",
    ]
    _write_text(
        directory / "index.html",
        f"<!doctype html><html><head><meta charset='utf-8'><title>robotest dataset {_e(dataset)}</title>"
        f"<style>{_CSS}</style></head><body><h1>robotest dataset <code>{_e(dataset)}</code></h1>"
        f"<p>{len(summaries)} sessions, {sum(s.crashes for s in summaries)} crash bugs, "
        f"{sum(s.compat for s in summaries)} compatibility bugs.</p>"
        + _table("sessions", head, rows, "no sessions")
        + "</body></html>",
    )
    _write_text(
        directory / "report.md",
        f"# robotest dataset {dataset}\n\n| "
        + " | ".join(head)
        + " |\n"
        + "| --- " * len(head)
        + "|\n"
        + "\n".join(md)
        + "\n",
    )
    _write_text(
        directory / "report.json",
        json.dumps({"dataset": str(dataset), "sessions": items}, indent=2, default=str),
    )

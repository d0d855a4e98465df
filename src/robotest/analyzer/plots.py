"""Report plots (matplotlib, Agg backend, PNG): what a person would rather look at than read."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from robotest.analyzer.metrics import PHASES, Coverage, Series

_SIZE = (6.4, 3.2)
_DPI = 100


def _save(fig: object, path: Path) -> Path:
    fig.savefig(path, dpi=_DPI, bbox_inches="tight")  # type: ignore[attr-defined]
    plt.close(fig)  # type: ignore[arg-type]
    return path


def line_plot(
    series: Mapping[str, Series], title: str, ylabel: str, path: Path, percent: bool = False
) -> Path:
    """One line per named series over session time."""
    fig, ax = plt.subplots(figsize=_SIZE)
    for name, curve in series.items():
        values = [v * 100 for v in curve.values] if percent else list(curve.values)
        ax.step(curve.seconds, values, where="post", label=name)
    ax.set_title(title)
    ax.set_xlabel("session time (s)")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    if len(series) > 1:
        ax.legend()
    return _save(fig, path)


def coverage_plot(coverage: Coverage, path: Path) -> Path:
    return line_plot(
        {
            f"lines (of {coverage.lines_total})": coverage.lines,
            f"branches (of {coverage.branches_total})": coverage.branches,
        },
        "Code coverage (simulator truth)",
        "covered (%)",
        path,
        percent=True,
    )


def phase_plot(medians_ms: Mapping[str, Mapping[str, float]], path: Path) -> Path:
    """Stacked bar per device: the median time of each phase of a step."""
    fig, ax = plt.subplots(figsize=_SIZE)
    roles = list(medians_ms)
    bottoms = [0.0] * len(roles)
    for phase in PHASES:
        values = [medians_ms[role][phase] / 1000 for role in roles]
        ax.barh(roles, values, left=bottoms, label=phase)
        bottoms = [b + v for b, v in zip(bottoms, values, strict=True)]
    ax.set_title("Time per step, median of each phase")
    ax.set_xlabel("seconds")
    ax.legend(ncol=len(PHASES), fontsize="small", loc="upper center", bbox_to_anchor=(0.5, -0.25))
    return _save(fig, path)

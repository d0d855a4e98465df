"""Coverage per millimetre of arm travel: our pop-novelty strategy against the paper's PoP-guided ones.

Each strategy explores the same apps from the same seeds on the simulated rig (device under test only);
line coverage comes from the simulator's truth on the /sim topics (evaluation only), travel from the
recorder's step results. Figures are medians over the sessions of each strategy, and the ratio of
ours to pop-center is computed within the same run.
"""

from __future__ import annotations

import statistics
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from itertools import product
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import emit
from robotest.recorder.loop import Budget
from robotest.recorder.record import RecordConfig, record
from robotest.schema import SessionReader, topics
from robotest.schema import messages as msg

STRATEGIES = ("pop-novelty", "pop-center", "pop-edge", "random")
APPS = ("shopping", "settings")
SEEDS = (1, 2)
STEPS = int(sys.argv[1]) if len(sys.argv) > 1 else 60


def session(args: tuple[str, str, int, str]) -> dict[str, float | str | int]:
    strategy, app, seed, folder = args
    output = Path(folder) / f"{strategy}-{app}-{seed}.mcap"
    config = RecordConfig(
        app=app,
        device="phone-regular",
        output=output,
        budget=Budget(steps=STEPS),
        strategy=strategy,
        seed=seed,
    )
    summary = record(config)
    with SessionReader(output) as reader:
        truths = list(reader.records(topics.sim_truth("dut"), msg.SimTruth))
    last = truths[-1]
    coverage = last.lines_covered / last.lines_total
    return {
        "strategy": strategy,
        "app": app,
        "seed": seed,
        "line_coverage": coverage,
        "branch_coverage": last.branches_covered / max(1, last.branches_total),
        "travel_mm": summary.travel_mm,
        "screens": summary.screens,
    }


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp, ProcessPoolExecutor(max_workers=2) as pool:
        runs = list(pool.map(session, [(s, a, seed, tmp) for s, a, seed in product(STRATEGIES, APPS, SEEDS)]))
    by_strategy: dict[str, dict[str, float]] = {}
    for name in STRATEGIES:
        mine = [r for r in runs if r["strategy"] == name]
        coverage = [float(r["line_coverage"]) for r in mine]
        travel = [float(r["travel_mm"]) for r in mine]
        per_metre = [c / (t / 1000.0) for c, t in zip(coverage, travel, strict=True) if t > 0]
        by_strategy[name] = {
            "line_coverage_median": statistics.median(coverage),
            "branch_coverage_median": statistics.median(float(r["branch_coverage"]) for r in mine),
            "travel_mm_median": statistics.median(travel),
            "coverage_per_metre_median": statistics.median(per_metre),
        }
    ours, center = by_strategy["pop-novelty"], by_strategy["pop-center"]
    emit(
        {
            "benchmark": "strategy_efficiency",
            "steps": STEPS,
            "apps": list(APPS),
            "seeds": list(SEEDS),
            "strategies": by_strategy,
            "ours_vs_center": {
                "coverage_per_metre": ours["coverage_per_metre_median"] / center["coverage_per_metre_median"],
                "line_coverage": ours["line_coverage_median"] / center["line_coverage_median"],
                "travel": ours["travel_mm_median"] / center["travel_mm_median"],
            },
            "runs": runs,
        }
    )


if __name__ == "__main__":
    main()

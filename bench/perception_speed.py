"""Perception latency per step at 1280x720 on simulated photos: median per stage (undistort, screen
tracking, rectify, widgets with incremental OCR, comparator) and in total. Baseline in the same run:
the same frames with a full OCR pass every step (no incremental re-reading).

    python bench/perception_speed.py [--steps 25] [--seed 0]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _common import emit, percentile
from perception_accuracy import tap_random_widget, true_calibration
from robotest.perception.compare import compare_screens
from robotest.perception.ocr import RapidOcrBackend
from robotest.perception.pipeline import PerceptionState, perceive
from robotest.perception.widgets import WidgetExtractor
from robotest.sim.rig import SimRigConfig, build_sim_rig


def capture_session(steps: int, seed: int) -> list[np.ndarray]:
    """Photos of one device between operations (a tap on a random operable widget each step)."""
    rng = np.random.default_rng(seed)
    frames = []
    with build_sim_rig(SimRigConfig(app="settings", dut="phone-regular", seed=seed)) as rig:
        rig.clock.advance_ns(2_000_000_000)
        for step in range(steps):
            frames.append(rig.cameras["dut"].capture().image)
            if step % 3 != 2:  # every third step the operation has no visible effect (a re-photograph)
                tap_random_widget(rig, rng)
            else:
                rig.clock.advance_ns(1_000_000_000)
        truth = rig.truth.station("dut")
    frames.append(truth)  # type: ignore[arg-type]  # the calibration is derived from the last item
    return frames


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=25)
    parser.add_argument("--seed", type=int, default=3)
    args = parser.parse_args()
    items = capture_session(args.steps, args.seed)
    truth = items.pop()
    frames = items
    size = (int(frames[0].shape[1]), int(frames[0].shape[0]))
    backend = RapidOcrBackend()
    calibration = true_calibration(truth, size)  # type: ignore[arg-type]
    # warm-up: model loading is a start-up cost, not a per-step one
    perceive(frames[0], PerceptionState(calibration, backend=backend))
    state = PerceptionState(calibration, backend=backend)
    stages: dict[str, list[float]] = {}
    totals: list[float] = []
    found = 0
    previous = None
    reread: list[float] = []
    rectified_frames = []
    for frame in frames:
        result = perceive(frame, state)
        for name, ms in result.timings_ms.items():
            stages.setdefault(name, []).append(ms)
        compare_ms = 0.0
        if result.rectified is not None:
            found += 1
            rectified_frames.append(result.rectified)
            if previous is not None and previous.shape == result.rectified.shape:
                t = time.perf_counter()
                compare_screens(previous, result.rectified)
                compare_ms = (time.perf_counter() - t) * 1000
                stages.setdefault("compare", []).append(compare_ms)
            previous = result.rectified
            if state.extractor.last is not None:
                reread.append(state.extractor.last.reread_fraction)
        totals.append(result.timings_ms["total"] + compare_ms)
    # baseline: the same rectified screens with a full OCR pass every step
    full_ms = []
    extractor = WidgetExtractor(state.reader)
    for image in rectified_frames:
        extractor.reset()
        t = time.perf_counter()
        extractor.extract(image)
        full_ms.append((time.perf_counter() - t) * 1000)
    widgets_median = statistics.median(stages.get("widgets", [0.0]))
    emit(
        {
            "benchmark": "perception_speed",
            "resolution": list(size),
            "steps": len(frames),
            "screen_found": found,
            "median_ms": {name: statistics.median(v) for name, v in sorted(stages.items())},
            "p90_ms": {name: percentile(v, 90) for name, v in sorted(stages.items())},
            "total_per_step_ms": {"median": statistics.median(totals), "p90": percentile(totals, 90)},
            "ocr_reread_fraction_mean": float(np.mean(reread)) if reread else None,
            "baseline_full_ocr_widgets_ms_median": statistics.median(full_ms) if full_ms else None,
            "widgets_vs_full_ocr_ratio": widgets_median / statistics.median(full_ms) if full_ms else None,
            "targets_ms": {"total": 300, "compare": 150},
            "paper_gui_understanding_ms": 2050,
        }
    )


if __name__ == "__main__":
    main()

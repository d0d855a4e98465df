"""The recorder's own time per step on the simulated rig: photo + perception + guidance.

The paper's XiUOS breakdown is 1.16 s photo + 2.05 s understanding + 0.69 s guidance per step, on top
of the arm (2.47 s) and the device (3.54 s). On the simulated rig the arm and the device cost only
modelled clock time, so the wall time of a step is what the recorder itself spends: rendering and
logging the photos (the camera's share), perception and guidance. Target: median <= 0.4 s.
Median over the steps of several sessions (apps, seeds); the per-phase medians come from the log.
"""

from __future__ import annotations

import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import emit, percentile
from robotest.recorder.loop import Budget, Progress
from robotest.recorder.record import RecordConfig, record
from robotest.schema import SessionReader, topics
from robotest.schema import messages as msg

SESSIONS = (("shopping", "phone-notch", 1), ("notes", "phone-regular", 2), ("hmi", "hmi-7in", 3))
STEPS = 25


def run(app: str, device: str, seed: int, folder: Path) -> tuple[list[float], list[msg.StepResult]]:
    stamps: list[float] = []

    def on_step(progress: Progress) -> None:
        stamps.append(time.perf_counter())

    config = RecordConfig(
        app=app,
        device=device,
        output=folder / f"{app}.mcap",
        budget=Budget(steps=STEPS),
        strategy="pop-center",
        seed=seed,
    )
    start = time.perf_counter()
    record(config, on_step)
    steps = [b - a for a, b in zip([start, *stamps[:-1]], stamps, strict=True)][1:]  # the first holds set-up
    with SessionReader(config.output) as reader:
        results = list(reader.records(topics.step("dut"), msg.StepResult))
    return steps, results


def main() -> None:
    per_step: list[float] = []
    results: list[msg.StepResult] = []
    with tempfile.TemporaryDirectory() as tmp:
        for app, device, seed in SESSIONS:
            steps, logged = run(app, device, seed, Path(tmp))
            per_step += steps
            results += logged
    perception = [r.perception_ns / 1e9 for r in results]
    guidance = [r.guidance_ns / 1e9 for r in results]
    arm = [r.arm_ns / 1e9 for r in results]
    response = [r.response_ns / 1e9 for r in results]
    median_step = statistics.median(per_step)
    emit(
        {
            "benchmark": "explore_budget",
            "sessions": [f"{a}/{d}/seed{s}" for a, d, s in SESSIONS],
            "steps_measured": len(per_step),
            "step_wall_s": {"median": median_step, "p90": percentile(per_step, 90)},
            "perception_s_median": statistics.median(perception),
            "guidance_s_median": statistics.median(guidance),
            "simulated_arm_s_median": statistics.median(arm),
            "simulated_response_s_median": statistics.median(response),
            "paper_xiuos_s": {
                "photo": 1.16,
                "understanding": 2.05,
                "guidance": 0.69,
                "arm": 2.47,
                "response": 3.54,
            },
            "target_step_wall_s": 0.4,
            "meets_target": median_step <= 0.4,
        }
    )


if __name__ == "__main__":
    main()

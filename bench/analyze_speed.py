"""How fast ``robotest analyze`` is: sessions analyzed per minute (one process and a dataset in two
worker processes, against one worker in the same run) and frames re-perceived per second (against
the recorder's own perception time per frame, read from the session's step results).

Usage: ``python bench/analyze_speed.py [--session S.mcap] [--steps N] [--repeats R]``; without a
session it records one on the simulated rig (shopping on phone-notch, mirrored on phone-regular).
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import emit, median_seconds
from robotest.analyzer.analysis import AnalyzeConfig, analyze_dataset, analyze_session
from robotest.analyzer.reperceive import reperceive
from robotest.analyzer.session import load_session
from robotest.recorder.loop import Budget
from robotest.recorder.record import RecordConfig, record
from robotest.schema import topics
from robotest.schema.messages import StepResult
from robotest.schema.reader import SessionReader

DATASET_COPIES = 4


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--session", type=Path, help="A session log to analyze (default: record one).")
    parser.add_argument("--steps", type=int, default=6, help="Steps of the recorded session.")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="analyze-speed-") as tmp:
        work = Path(tmp)
        session = args.session
        if session is None:
            session = work / "session.mcap"
            record(
                RecordConfig(
                    app="shopping",
                    device="phone-notch",
                    output=session,
                    budget=Budget(steps=args.steps),
                    reference="phone-regular",
                    seed=1,
                )
            )
        config = AnalyzeConfig()
        one_s = median_seconds(lambda: analyze_session(session, work / "one", config), args.repeats)

        dataset = work / "dataset"
        dataset.mkdir()
        for index in range(DATASET_COPIES):
            shutil.copy(session, dataset / f"s{index}.mcap")

        def run_dataset(workers: int) -> float:
            start = time.perf_counter()
            analyze_dataset(dataset, work / f"report-{workers}", AnalyzeConfig(workers=workers))
            return time.perf_counter() - start

        serial_s = run_dataset(1)
        parallel_s = run_dataset(2)

        log = load_session(session)
        result = reperceive(log, work / "reperceived.mcap")
        # the same photos both times: the one perceived after each step (the side file's step results)
        recorder_ms = statistics.median(s.perception_ns / 1e6 for r in log.roles for s in log.steps[r])
        with SessionReader(result.output) as side:
            again = [e.record for e in side.messages([topics.step(r) for r in log.roles])]
        again_ms = statistics.median(s.perception_ns / 1e6 for s in again if isinstance(s, StepResult))
        per_frame_ms = (result.decode_s + result.perceive_s) / result.frames * 1000
        emit(
            {
                "benchmark": "analyze_speed",
                "session": {
                    "steps": len(log.steps["dut"]),
                    "roles": list(log.roles),
                    "photos": sum(log.frame_counts.values()),
                    "settled_photos": result.frames,
                },
                "sessions_per_minute": round(60 / one_s, 2),
                "analyze_session_s_median": round(one_s, 3),
                "dataset_sessions": DATASET_COPIES,
                "dataset_sessions_per_minute_1_worker": round(60 * DATASET_COPIES / serial_s, 2),
                "dataset_sessions_per_minute_2_workers": round(60 * DATASET_COPIES / parallel_s, 2),
                "dataset_speedup_2_vs_1_workers": round(serial_s / parallel_s, 2),
                "frames_reperceived_per_s": round(result.frames_per_s, 3),
                "reperceive_ms_per_frame": round(per_frame_ms, 1),
                "reperceive_decode_ms_per_frame": round(result.decode_s / result.frames * 1000, 2),
                "step_photo_perception_ms_median": {
                    "recorder": round(recorder_ms, 1),
                    "reperceive": round(again_ms, 1),
                },
                "reperceive_vs_recorder_time_ratio": round(again_ms / recorder_ms, 2),
                "reproduced": result.reproduced,
            }
        )


if __name__ == "__main__":
    main()

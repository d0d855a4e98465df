"""Perception accuracy on simulated photos with ground truth (robotest.sim rig truth, evaluation only).

Photos span every bundled device and app, both themes, random poses (any yaw, camera tilt up to 12°),
lens distortion, webcam degradations, and the arm's stylus hovering over the screen in a third of
them. Reports screen corner error (mean/p95, px at 1280x720), detection failures, widget
precision/recall at IoU >= 0.5, OCR word recall, comparator accuracy on photo pairs, and a Zhang
calibration check against the true lens; the paper's XiUOS figures are printed beside them.

Perception runs with the camera's true intrinsics (the calibration check below measures how close a
chessboard calibration gets to them); the photo itself is only ever seen as pixels.

    python bench/perception_accuracy.py [--photos 200] [--pairs 60] [--seed 0]
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _common import emit, percentile
from robotest.errors import ArmError
from robotest.geometry import DeskPoint, ScreenBox
from robotest.perception.calibration import CameraCalibration, Undistorter, calibrate_camera
from robotest.perception.compare import compare_screens
from robotest.perception.ocr import RapidOcrBackend, TextReader, ocr_up_scorer
from robotest.perception.screen import ScreenTracker, detect_screen, rectify
from robotest.perception.widgets import WidgetExtractor
from robotest.sim.profiles import load_profile
from robotest.sim.rig import SimRig, SimRigConfig, build_sim_rig
from robotest.sim.scene import PlacementOptions
from robotest.sim.world import StationTruth

APPS = ("banking", "city", "diet", "hmi", "music", "notes", "settings", "shopping")
DEVICES = ("hmi-7in-framed", "hmi-7in", "phone-notch", "phone-punch-hole", "phone-regular")
FAILURE_PX = 10.0  # a detection whose worst corner is further off than this counts as a failure
_WORD = re.compile(r"[A-Za-z0-9]+")


def rig_config(index: int, seed: int) -> SimRigConfig:
    """Photo ``index``: every device x app combination in turn, themes alternating in pairs."""
    return SimRigConfig(
        app=APPS[index % len(APPS)],
        dut=DEVICES[index % len(DEVICES)],
        theme="dark" if (index // 2) % 2 else "light",
        seed=seed * 100_000 + index,
        placement=PlacementOptions(mode="free", camera_tilt_deg=(0.0, 12.0)),
    )


def true_calibration(truth: StationTruth, size: tuple[int, int]) -> CameraCalibration:
    k = truth.intrinsics.matrix()
    dist = truth.intrinsics.dist_coeffs().ravel()
    rows = tuple((float(r[0]), float(r[1]), float(r[2])) for r in k)
    return CameraCalibration(rows, tuple(float(v) for v in dist), 0.0, size)


def visible_corners(truth: StationTruth, device: str) -> np.ndarray:
    """Corners of the part of the active area a camera can see (a housing may cover an edge)."""
    w, h = truth.panel_frame.geometry.resolution_px
    left, top, right, bottom = _frame_overlap(device)
    panel = np.array(
        [[left, top, 1], [w - right, top, 1], [w - right, h - bottom, 1], [left, h - bottom, 1]], float
    )
    pts = (truth.panel_to_undistorted @ panel.T).T
    return np.asarray(pts[:, :2] / pts[:, 2:], dtype=np.float64)


def _frame_overlap(device: str) -> tuple[int, int, int, int]:
    overlap = getattr(load_profile(device), "frame_overlap_px", (0, 0, 0, 0))
    return (int(overlap[0]), int(overlap[1]), int(overlap[2]), int(overlap[3]))


def hover_stylus(rig: SimRig, rng: np.random.Generator) -> bool:
    """Bring the stylus over the screen (it occludes part of it); False if the arm cannot reach."""
    frame = rig.truth.station("dut").panel_frame
    w, h = frame.geometry.resolution_px
    target = frame.panel_to_desk(w * rng.uniform(0.3, 0.7), h * rng.uniform(0.3, 0.7))
    try:
        rig.arm.move_to(DeskPoint(target.x, target.y, target.z + rng.uniform(8.0, 25.0)), 150.0)
    except ArmError:
        return False
    return True


def tap_random_widget(rig: SimRig, rng: np.random.Generator) -> None:
    """Change what the app shows (evaluation data only: the intrusive injector, not perception)."""
    panel = rig.truth.panel("dut")
    operable = [w for w in panel.widgets if w.operable and w.visible]
    if not operable:
        return
    x0, y0, x1, y1 = operable[int(rng.integers(0, len(operable)))].box_px
    rig.monkey_injector("dut").gesture("tap", (x0 + x1) / 2, (y0 + y1) / 2)
    rig.clock.advance_ns(1_500_000_000)


@dataclass
class Sample:
    index: int
    device: str
    theme: str
    occluded: bool
    photo: np.ndarray
    truth: StationTruth
    calibration: CameraCalibration


def make_sample(index: int, seed: int, rng: np.random.Generator) -> Sample:
    config = rig_config(index, seed)
    with build_sim_rig(config) as rig:
        rig.clock.advance_ns(2_000_000_000)
        for _ in range(index % 3):
            tap_random_widget(rig, rng)
        occluded = index % 3 == 1 and hover_stylus(rig, rng)
        photo = rig.cameras["dut"].capture().image
        truth = rig.truth.station("dut")
    size = (int(photo.shape[1]), int(photo.shape[0]))
    return Sample(index, config.dut, config.theme, occluded, photo, truth, true_calibration(truth, size))


def truth_boxes(truth: StationTruth) -> list[tuple[str, ScreenBox]]:
    w, h = truth.panel_frame.geometry.resolution_px
    out = []
    for tw in truth.panel.widgets:
        if not tw.visible:
            continue
        x0, y0, x1, y1 = tw.box_px
        box = ScreenBox(max(0.0, x0 / w), max(0.0, y0 / h), min(1.0, x1 / w), min(1.0, y1 / h))
        if box.area > 0:
            out.append((tw.text, box))
    return out


def inside_fraction(inner: ScreenBox, outer: ScreenBox) -> float:
    """Share of ``inner``'s area that lies in ``outer``."""
    ix = max(0.0, min(inner.x1, outer.x1) - max(inner.x0, outer.x0))
    iy = max(0.0, min(inner.y1, outer.y1) - max(inner.y0, outer.y0))
    return ix * iy / inner.area if inner.area > 0 else 0.0


def content_match(predicted: ScreenBox, truth: ScreenBox) -> bool:
    """The simulator reports view boxes (a clock view spans the row, an icon view includes its label);
    perception finds the content. A prediction lying inside a truth view is that view's content."""
    return predicted.iou(truth) >= 0.5 or inside_fraction(predicted, truth) >= 0.8


def words_of(text: str) -> list[str]:
    return [t.lower() for t in _WORD.findall(text)]


def evaluate_photos(count: int, seed: int, backend: RapidOcrBackend) -> dict[str, object]:
    rng = np.random.default_rng(seed)
    up = ocr_up_scorer(backend)
    reader = TextReader(backend=backend)
    errors: list[float] = []
    failures = 0
    not_found = 0
    orientation_errors = 0
    wrong_quad = 0
    tp_pred = tp_truth = n_pred = n_truth = 0
    cm_pred = cm_truth = 0
    n_truth_ok = words_total_ok = 0  # over photos whose screen was found correctly
    words_found = words_total = 0
    detect_ms: list[float] = []
    per_device: dict[str, list[float]] = {}
    for index in range(count):
        sample = make_sample(index, seed, rng)
        undistorted = Undistorter(sample.calibration).undistort(sample.photo)
        t = time.perf_counter()
        detection = detect_screen(undistorted, up_scorer=up)
        detect_ms.append((time.perf_counter() - t) * 1000)
        truth_visible = visible_corners(sample.truth, sample.device)
        truth_boxes_ = truth_boxes(sample.truth)
        n_truth += len(truth_boxes_)
        truth_words = [w for text, _ in truth_boxes_ for w in words_of(text)]
        words_total += len(truth_words)
        if not detection.found:
            failures += 1
            not_found += 1
            continue
        corners = np.asarray(detection.corners_px)
        err = np.linalg.norm(corners - truth_visible, axis=1)
        # a failure is either the wrong quadrilateral or the right one with the wrong side up
        best_err = min(
            (np.linalg.norm(np.roll(corners, k, 0) - truth_visible, axis=1) for k in range(4)),
            key=lambda e: float(e.mean()),
        )
        if float(err.max()) > FAILURE_PX:
            failures += 1
            if float(best_err.max()) <= FAILURE_PX:
                orientation_errors += 1
            else:
                wrong_quad += 1
            continue
        errors.extend(float(e) for e in err)
        per_device.setdefault(sample.device, []).extend(float(e) for e in err)
        n_truth_ok += len(truth_boxes_)
        words_total_ok += len(truth_words)
        extraction = WidgetExtractor(reader).extract(rectify(undistorted, detection))
        predicted = extraction.widgets
        n_pred += len(predicted)
        tp_pred += sum(any(p.box.iou(b) >= 0.5 for _, b in truth_boxes_) for p in predicted)
        tp_truth += sum(any(p.box.iou(b) >= 0.5 for p in predicted) for _, b in truth_boxes_)
        cm_pred += sum(any(content_match(p.box, b) for _, b in truth_boxes_) for p in predicted)
        cm_truth += sum(any(content_match(p.box, b) for p in predicted) for _, b in truth_boxes_)
        read = {w for line in extraction.lines for w in words_of(line.text)}
        words_found += sum(w in read for w in truth_words)
    return {
        "photos": count,
        "corner_error_px": {
            "mean": float(np.mean(errors)) if errors else None,
            "p95": percentile(errors, 95) if errors else None,
            "median": float(np.median(errors)) if errors else None,
            "per_device_mean": {d: float(np.mean(v)) for d, v in sorted(per_device.items())},
            "note": "against the visible active area (hmi-7in-framed: its housing covers 64 px); "
            "successful detections only",
        },
        "detection_failures": {
            "count": failures,
            "rate": failures / count,
            "not_found": not_found,
            "wrong_quadrilateral": wrong_quad,
            "right_quadrilateral_wrong_side_up": orientation_errors,
            "definition": f"not found, or worst corner > {FAILURE_PX:g} px",
        },
        "widgets": {
            "precision": tp_pred / n_pred if n_pred else None,
            "recall": tp_truth / n_truth if n_truth else None,
            "iou": 0.5,
            "content_match": {
                "precision": cm_pred / n_pred if n_pred else None,
                "recall": cm_truth / n_truth if n_truth else None,
                "definition": "IoU >= 0.5, or the prediction lies >= 80 % inside the truth view box",
                "recall_on_found_screens": cm_truth / n_truth_ok if n_truth_ok else None,
            },
            "recall_on_found_screens": tp_truth / n_truth_ok if n_truth_ok else None,
            "note": "recall counts truth widgets of failed detections as missed",
        },
        "ocr_word_recall": words_found / words_total if words_total else None,
        "ocr_word_recall_on_found_screens": words_found / words_total_ok if words_total_ok else None,
        "detect_ms_median": float(np.median(detect_ms)),
    }


def evaluate_pairs(count: int, seed: int, backend: RapidOcrBackend) -> dict[str, object]:
    """Pairs of photos of one rig: unchanged (re-photographed), or after a tap; the label is whether
    the panel the device emitted changed (simulator truth), and by how much."""
    rng = np.random.default_rng(seed + 1)
    up = ocr_up_scorer(backend)
    kinds: dict[str, list[bool]] = {"same": [], "small_change": [], "other_screen": []}
    compare_ms: list[float] = []
    skipped = 0
    for index in range(count):
        config = rig_config(index + 7, seed + 1)
        with build_sim_rig(config) as rig:
            rig.clock.advance_ns(2_000_000_000)
            first = rig.cameras["dut"].capture().image
            panel_a, screen_a = rig.truth.panel_image("dut").copy(), rig.truth.panel("dut").screen_id
            if index % 2 == 0:
                tap_random_widget(rig, rng)
            else:
                rig.clock.advance_ns(500_000_000)
            second = rig.cameras["dut"].capture().image
            panel_b, screen_b = rig.truth.panel_image("dut"), rig.truth.panel("dut").screen_id
            truth = rig.truth.station("dut")
        changed_fraction = float(
            (np.abs(panel_a.astype(np.int16) - panel_b.astype(np.int16)).max(axis=2) > 30).mean()
        )
        if screen_a != screen_b:
            kind = "other_screen"
        elif changed_fraction > 0:
            kind = "small_change"
        else:
            kind = "same"
        undistorter = Undistorter(true_calibration(truth, (int(first.shape[1]), int(first.shape[0]))))
        a, b = undistorter.undistort(first), undistorter.undistort(second)
        # as the recorder does: the tracker refines the second photo from the first one's quad
        tracker = ScreenTracker(up_scorer=up)
        det_a = tracker.update(a)
        det_b = tracker.update(b) if det_a.found else det_a
        if not (det_a.found and det_b.found):
            skipped += 1
            continue
        t = time.perf_counter()
        result = compare_screens(rectify(a, det_a), rectify(b, det_b))
        compare_ms.append((time.perf_counter() - t) * 1000)
        kinds[kind].append(result.changed == (kind != "same"))
    total = [ok for v in kinds.values() for ok in v]
    return {
        "pairs": count,
        "accuracy": float(np.mean(total)) if total else None,
        "by_kind": {k: {"n": len(v), "accuracy": float(np.mean(v)) if v else None} for k, v in kinds.items()},
        "skipped_no_detection": skipped,
        "compare_ms_median": float(np.median(compare_ms)) if compare_ms else None,
        "note": "labels from the emitted panel image (simulator truth); 'small_change' = same screen id, "
        "some pixels changed (a toggled switch, a typed character, a clock tick)",
    }


def evaluate_calibration(count: int, seed: int) -> dict[str, object]:
    """Zhang calibration from the rig's chessboard photos against the true intrinsics."""
    focal_err, centre_err, rms = [], [], []
    refused = 0
    for index in range(count):
        with build_sim_rig(rig_config(index, seed + 2)) as rig:
            frames = rig.calibration_photos("dut", count=12)
            truth = rig.truth.station("dut").intrinsics
        try:
            cal = calibrate_camera([f.image for f in frames], (9, 6), 25.0)
        except Exception:
            refused += 1
            continue
        k = truth.matrix()
        focal_err.append(abs(cal.k[0, 0] - k[0, 0]) / k[0, 0])
        centre_err.append(float(np.hypot(cal.k[0, 2] - k[0, 2], cal.k[1, 2] - k[1, 2])))
        rms.append(cal.rms_px)
    return {
        "rigs": count,
        "refused": refused,
        "focal_rel_error_mean": float(np.mean(focal_err)) if focal_err else None,
        "principal_point_error_px_mean": float(np.mean(centre_err)) if centre_err else None,
        "rms_px_mean": float(np.mean(rms)) if rms else None,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--photos", type=int, default=200)
    parser.add_argument("--pairs", type=int, default=60)
    parser.add_argument("--calibrations", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    backend = RapidOcrBackend()
    start = time.perf_counter()
    photos = evaluate_photos(args.photos, args.seed, backend)
    pairs = evaluate_pairs(args.pairs, args.seed, backend)
    calibration = evaluate_calibration(args.calibrations, args.seed)
    emit(
        {
            "benchmark": "perception_accuracy",
            "resolution": [1280, 720],
            "screen": photos,
            "comparator": pairs,
            "calibration": calibration,
            "targets": {
                "corner_mean_px": 1.5,
                "corner_p95_px": 3.0,
                "failure_rate": 0.01,
                "widget_precision": 0.9,
                "widget_recall": 0.9,
                "ocr_word_recall": 0.97,
                "comparator_accuracy": 0.98,
            },
            "paper_xiuos_widget_recognition": {"app1": 0.98, "app2": 0.96},
            "seconds": time.perf_counter() - start,
        }
    )


if __name__ == "__main__":
    main()

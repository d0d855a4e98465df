"""Perception accuracy on simulated photos with ground truth (robotest.sim rig truth, evaluation only).

Photos span every bundled device and app, both themes, random poses (any yaw, camera tilt up to 12°),
lens distortion, webcam degradations, and the arm's stylus hovering over the screen in a third of
them; two thirds show the app after one or two taps, photographed once it has finished reacting.
Reports screen corner error (mean/p95, px at 1280x720), detection failures, widget precision/recall
at IoU >= 0.5, OCR word recall, comparator accuracy on photo pairs (unchanged, one word changed, a
dialog opened, another screen), and a Zhang calibration check against the true lens; the paper's
XiUOS figures are printed beside them.

Perception runs with the camera's true intrinsics (the calibration check below measures how close a
chessboard calibration gets to them); the photo itself is only ever seen as pixels.

How the truth is turned into what a camera can see (simulator truth, evaluation only):

- Widgets: the simulator reports view boxes, which include padding nothing draws (a label's view
  spans its row, a tab's cell is the colour of its neighbours, a title's box reaches over its bar's
  edge). The truth box of a widget is the bounding box of what of it stands out in the emitted panel
  image as the camera samples it (see drawn_box): its fill where that differs from the colour around
  it on every side, else its ink; averaged over the panel pixels one photo pixel spans (a list's
  faint divider fades), without the pixels of a cutout, a rounded corner, the housing or a smaller
  widget drawn over it. Boxes are fractions of the screen's visible area, the part a detection
  rectifies (the framed HMI's housing covers 64 px). A widget with nothing that stands out, or with
  half of it under the arm (the arm is drawn into a mask by the simulator's own painter), is left
  out. Predictions and truths are matched one to one, greedily by descending IoU >= 0.5: precision
  = matches / predictions, recall = matches / truths (the truths of failed detections count as
  missed). Recall by truth kind, the same matching against the raw view boxes and a looser
  containment rule are reported as diagnostics.
- OCR words: a truth text counts only where the renderer actually inks it (the view is drawn again
  with its text drawing recorded) and that ink stands out from the pixels around it in the emitted
  image (not covered by a bar drawn over it, not in a cutout), each word on its own: a word whose
  letters are not all in view (one under the arm, in a cutout or a rounded corner, behind the
  housing: more than WORD_HIDDEN_FRACTION of its ink) is read by no camera and is left out, and it
  is legible: its text's ink (ascender to descender) is at least LEGIBLE_INK_PX tall in the
  undistorted photo. Recall over all drawn words and over every truth word are reported beside it.

    python bench/perception_accuracy.py [--photos 200] [--pairs 60] [--seed 0] [--screen-only]
        [--true-corners]

``detection_failures.photos`` lists every failed photo (device, theme, arm told to hover over the
screen, share of the screen under the arm, kind of failure, worst corner); ``--screen-only`` runs the
detection part alone; ``--true-corners`` adds ``widgets.on_true_corners``: widgets and OCR on every
screen rectified with its true corners, which splits what is lost between screen detection and
widget extraction.
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _common import emit, percentile
from robotest.errors import ArmError
from robotest.geometry import DeskPoint, ScreenBox
from robotest.perception.calibration import CameraCalibration, Undistorter, calibrate_camera
from robotest.perception.compare import compare_screens
from robotest.perception.ocr import RapidOcrBackend, TextReader, ocr_up_scorer
from robotest.perception.screen import (
    ScreenConfig,
    ScreenTracker,
    detect_screen,
    homography_for,
    rectified_size_for,
    rectify,
    warp,
)
from robotest.perception.types import ScreenDetection
from robotest.perception.widgets import WidgetExtractor
from robotest.sim import render
from robotest.sim.apps import AppState
from robotest.sim.apps.expr import Value
from robotest.sim.apps.spec import load_app
from robotest.sim.profiles import load_profile
from robotest.sim.rig import SimRig, SimRigConfig, build_sim_rig
from robotest.sim.scene import PlacementOptions
from robotest.sim.world import StationTruth

APPS = ("banking", "city", "diet", "hmi", "music", "notes", "settings", "shopping")
DEVICES = ("hmi-7in-framed", "hmi-7in", "phone-notch", "phone-punch-hole", "phone-regular")
FAILURE_PX = 10.0  # a detection whose worst corner is further off than this counts as a failure
HIDDEN_FRACTION = 0.5  # a truth widget with at least this share of its box under the arm is not seen
# a word with more than this share of its ink hidden has a letter no camera sees (the rest is the
# arm mask's and the cutout's anti-aliased edge)
WORD_HIDDEN_FRACTION = 0.03
SETTLE_LIMIT_NS = 10_000_000_000  # a tapped app still changing after this (frozen) is photographed as is
LEGIBLE_INK_PX = 8.0  # text whose ink (ascender to descender) is shorter than this in the photo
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


def wait_until_settled(rig: SimRig) -> None:
    """Let the app finish reacting to the taps. A slow device (the HMIs: 0.9 s median latency, then
    a 0.5 s cross-fade) may still be changing screens 1.5 s after one; photographed then, it shows two
    screens at once, and its truth (the new one) is not what it shows."""
    deadline = rig.clock.now_ns() + SETTLE_LIMIT_NS
    while not rig.settled("dut") and rig.clock.now_ns() < deadline:
        rig.clock.advance_ns(100_000_000)


@dataclass
class Sample:
    index: int
    device: str
    theme: str
    occluded: bool
    photo: np.ndarray
    truth: StationTruth
    calibration: CameraCalibration
    panel_image: np.ndarray  # what the panel emitted (truth: where each text's ink is)
    arm_mask: np.ndarray  # undistorted photo px covered by the arm (truth)


def make_sample(index: int, seed: int, rng: np.random.Generator) -> Sample:
    config = rig_config(index, seed)
    with build_sim_rig(config) as rig:
        rig.clock.advance_ns(2_000_000_000)
        for _ in range(index % 3):
            tap_random_widget(rig, rng)
        occluded = index % 3 == 1 and hover_stylus(rig, rng)
        wait_until_settled(rig)
        photo = rig.cameras["dut"].capture().image
        truth = rig.truth.station("dut")
        panel_image = rig.truth.panel_image("dut").copy()
        arm = rig.truth.arm_mask("dut")  # undistorted photo px under the arm
    size = (int(photo.shape[1]), int(photo.shape[0]))
    return Sample(
        index,
        config.dut,
        config.theme,
        occluded,
        photo,
        truth,
        true_calibration(truth, size),
        panel_image,
        arm,
    )


@dataclass(frozen=True)
class TruthItem:
    """One truth widget as the camera can see it."""

    kind: str  # the simulator's widget kind (evaluation only: recall by kind)
    text: str
    box: ScreenBox  # what of it can be seen (see drawn_box)
    view: ScreenBox  # the simulator's view box (includes invisible padding)
    arm_covered: float  # share of its box under the arm
    ink_px: float  # height of its text's ink in the undistorted photo (0 without text)
    # per word of words_of(text): its ink is drawn and stands out, and none of its letters is hidden
    # (under the arm, in a cutout or a rounded corner, behind the housing)
    words_seen: tuple[bool, ...]

    @property
    def seen(self) -> bool:
        return self.arm_covered < HIDDEN_FRACTION

    def seen_words(self) -> list[str]:
        return [w for w, seen in zip(words_of(self.text), self.words_seen, strict=True) if seen]

    def legible_words(self) -> list[str]:
        return self.seen_words() if self.ink_px >= LEGIBLE_INK_PX else []


def _to_photo(truth: StationTruth, points: np.ndarray) -> np.ndarray:
    pts = np.hstack([points, np.ones((len(points), 1))]) @ truth.panel_to_undistorted.T
    return np.asarray(pts[:, :2] / pts[:, 2:], dtype=np.float64)


def word_inks(
    kind: str, text: str, box: tuple[int, int, int, int], size: tuple[int, int]
) -> list[tuple[str, np.ndarray]]:
    """Per word of ``words_of(text)``, the panel pixels the simulator's renderer inks for it (the
    widget's subtitle, icon and fill left out): the view is drawn again with text drawing recorded,
    then only that text is drawn into masks; [] where the renderer draws no text for the view."""
    calls: list[tuple[tuple[int, int], int, int, str]] = []

    def record(
        img: np.ndarray,
        shown: str,
        org: tuple[int, int],
        color: object,
        sz: int,
        *,
        weight: int = 400,
        align: str = "left",
    ) -> None:
        if shown == text:
            calls.append((org, sz, weight, align))

    w, h = size
    original = render.put_text
    render.put_text = record  # type: ignore[assignment]
    try:
        blank = np.zeros((h, w, 3), np.uint8)
        render.draw_view(blank, render.View("w", kind, text, box), render.THEMES["light"])
    except ValueError:
        pass  # a kind the renderer draws no text for
    finally:
        render.put_text = original
    if not calls:
        return []
    org, sz, weight, align = calls[0]

    def drawn(shown: str, at: tuple[int, int], how: str) -> np.ndarray:
        mask = np.zeros((h, w, 3), np.uint8)
        original(mask, shown, at, (255, 255, 255), sz, weight=weight, align=how)
        return np.asarray(mask[:, :, 0] > 127)

    ink = drawn(text, org, align)
    if not ink.any():
        return []
    # a word's ink is what its prefix adds to the prefix before it, both drawn left-aligned where
    # the whole text starts (found from where the text inks when drawn left-aligned at x = 0)
    start = int(np.nonzero(ink.any(axis=0))[0][0]) - int(
        np.nonzero(drawn(text, (0, org[1]), "left").any(axis=0))[0][0]
    )
    inks = []
    for match in _WORD.finditer(text):
        before = (
            drawn(text[: match.start()], (start, org[1]), "left") if match.start() else np.zeros_like(ink)
        )
        inks.append(
            (match.group().lower(), drawn(text[: match.end()], (start, org[1]), "left") & ~before & ink)
        )
    return inks


def ink_shown(panel: np.ndarray, ink: np.ndarray) -> bool:
    """The text's ink stands out from the pixels around it in the emitted image (not covered by a bar
    drawn over it, not in a cutout)."""
    if not ink.any():
        return False
    ring = cv2.dilate(ink.astype(np.uint8), np.ones((5, 5), np.uint8)) > 0
    ring &= ~ink
    grey = panel.astype(np.float32).mean(axis=2)
    return bool(abs(float(np.median(grey[ink])) - float(np.median(grey[ring]))) >= 25.0)


def camera_blur_px(truth: StationTruth) -> int:
    """How many panel pixels one photo pixel spans (rounded, at least 1): the camera averages the
    panel over squares of about this side, so a detail finer and fainter than that is not seen."""
    w, h = truth.panel_frame.geometry.resolution_px
    corners = _to_photo(truth, np.array([[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]]))
    x, y = corners[:, 0], corners[:, 1]
    photo_area = 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))
    return max(1, round(float(np.sqrt(w * h / photo_area)))) if photo_area > 0 else 1


def drawn_box(
    panel: np.ndarray,
    shown: np.ndarray,
    box: tuple[int, int, int, int],
    blur_px: int,
    others: list[tuple[int, int, int, int]],
) -> tuple[int, int, int, int] | None:
    """The part of a widget's view box a camera can see, in panel px; None if nothing stands out.

    ``shown`` is where the panel emits (no cutout, rounded corner or housing); ``others`` are the
    boxes of smaller widgets drawn over this one (see _drawn_over), not its pixels. The box
    is averaged over ``blur_px`` squares as one photo pixel averages it, so a faint hairline (a
    list's divider) fades. The widget's own colour is the box's median. Where it differs from the
    colour outside the box on every side (a button's fill), the widget is whatever differs from what
    lies outside; otherwise its colour continues past its box (a title in its bar, a tab among tabs,
    a row on the page) and the widget is what differs from its own colour: its ink, an outline, less
    the bands along the box's edges that differ nearly all across (see _peeled)."""
    h, w = panel.shape[:2]
    x0, y0, x1, y1 = max(0, box[0]), max(0, box[1]), min(w, box[2]), min(h, box[3])
    if x1 - x0 < 1 or y1 - y0 < 1:
        return None
    inside = panel[y0:y1, x0:x1]
    inside_shown = shown[y0:y1, x0:x1].copy()
    for ox0, oy0, ox1, oy1 in others:
        inside_shown[max(0, oy0 - y0) : max(0, oy1 - y0), max(0, ox0 - x0) : max(0, ox1 - x0)] = False
    if blur_px > 1:  # within the box only: the edge of a bar around it must not bleed in
        k = (blur_px, blur_px)
        inside = cv2.blur(inside, k, borderType=cv2.BORDER_REPLICATE)
        inside_shown = cv2.blur(inside_shown.astype(np.float32), k, borderType=cv2.BORDER_REPLICATE) >= 0.999
    if not inside_shown.any():
        return None
    inside = inside.astype(np.int16)
    own = np.median(inside[inside_shown], axis=0)
    outside = []
    for strip, strip_shown in (
        (panel[max(0, y0 - 3) : y0, x0:x1], shown[max(0, y0 - 3) : y0, x0:x1]),
        (panel[y1 : y1 + 3, x0:x1], shown[y1 : y1 + 3, x0:x1]),
        (panel[y0:y1, max(0, x0 - 3) : x0], shown[y0:y1, max(0, x0 - 3) : x0]),
        (panel[y0:y1, x1 : x1 + 3], shown[y0:y1, x1 : x1 + 3]),
    ):
        if strip_shown.any():
            outside.append(np.median(strip[strip_shown].astype(np.int16), axis=0))
    filled = bool(outside) and all(np.abs(own - c).max() > 30 for c in outside)
    if filled:
        differs = np.all([np.abs(inside - c).max(axis=2) > 30 for c in outside], axis=0)
    else:
        differs = _peeled(np.abs(inside - own).max(axis=2) > 30, inside_shown)
    rows, cols = np.nonzero(differs & inside_shown)
    if len(rows) == 0:
        return None
    return x0 + int(cols.min()), y0 + int(rows.min()), x0 + int(cols.max()) + 1, y0 + int(rows.max()) + 1


def _peeled(differs: np.ndarray, shown: np.ndarray) -> np.ndarray:
    """``differs`` without the bands along the box's edges that differ nearly all across: there the
    view box reaches over its bar's edge into the next region (a title's box into the status bar), or
    runs along a row's divider, neither of which is the widget's ink. A band along its top and its
    bottom with its sides in view differing along half their length at least (a frame's rounded
    corners take the rest; the housing may hide one side) is the widget's own frame (a text field's
    outline), which is seen, and stays."""

    def across(lines: np.ndarray, seen: np.ndarray, r: int, share: float = 0.9) -> bool:
        return bool(seen[r].any()) and float(lines[r][seen[r]].mean()) >= share

    sides = [r for r in (0, -1) if shown.T[r].any()]
    if (
        across(differs, shown, 0)
        and across(differs, shown, -1)
        and sides
        and all(across(differs.T, shown.T, r, 0.5) for r in sides)
    ):
        return differs
    differs = differs.copy()
    for _ in range(2):  # the box's transpose: columns as rows
        for rows in (range(differs.shape[0]), range(differs.shape[0] - 1, -1, -1)):
            for r in rows:
                if not across(differs, shown, r):
                    break
                differs[r] = False
        differs, shown = differs.T, shown.T
    return differs


def _drawn_over(other: tuple[int, int, int, int], box: tuple[int, int, int, int]) -> bool:
    """``other`` is a smaller widget overlapping ``box``: its pixels there are its own (an icon in a
    title's bar, a navigation button over a tab's cell), not the larger widget's."""
    ix = min(other[2], box[2]) - max(other[0], box[0])
    iy = min(other[3], box[3]) - max(other[1], box[1])
    smaller = (other[2] - other[0]) * (other[3] - other[1]) < (box[2] - box[0]) * (box[3] - box[1])
    return ix > 0 and iy > 0 and smaller


def truth_items(sample: Sample) -> list[TruthItem]:
    """The truth widgets the simulator reports visible (not entirely under a cutout, a rounded corner
    or the housing), in the coordinates of the screen's visible area, with how much of each the arm
    covers and how tall its text's ink is in the photo."""
    truth = sample.truth
    w, h = truth.panel_frame.geometry.resolution_px
    left, top, right, bottom = _frame_overlap(sample.device)
    shown = load_profile(sample.device).emitting_mask()
    blur_px = camera_blur_px(truth)
    mh, mw = sample.arm_mask.shape

    def on_screen(x0: float, y0: float, x1: float, y1: float) -> ScreenBox:
        vw, vh = w - left - right, h - top - bottom
        return ScreenBox(
            max(0.0, (x0 - left) / vw),
            max(0.0, (y0 - top) / vh),
            min(1.0, (x1 - left) / vw),
            min(1.0, (y1 - top) / vh),
        )

    in_view = np.zeros((h, w), bool)
    in_view[top : h - bottom, left : w - right] = True
    in_view &= shown

    def under_arm(points: np.ndarray) -> np.ndarray:
        """Per panel point (x, y), whether the arm covers it in the undistorted photo."""
        pts = _to_photo(truth, points)
        xi = np.clip(np.round(pts[:, 0]).astype(int), 0, mw - 1)
        yi = np.clip(np.round(pts[:, 1]).astype(int), 0, mh - 1)
        return np.asarray(sample.arm_mask[yi, xi], bool)

    def hidden_share(ink: np.ndarray) -> float:
        """Share of ``ink`` no camera sees: under the arm, or off the screen's visible area."""
        rows, cols = np.nonzero(ink)
        hidden = under_arm(np.column_stack([cols, rows]).astype(np.float64) + 0.5) | ~in_view[rows, cols]
        return float(hidden.mean())

    out = []
    views = [tw.box_px for tw in truth.panel.widgets]
    for tw in truth.panel.widgets:
        if not tw.visible:
            continue
        others = [v for v in views if _drawn_over(v, tw.box_px)]
        drawn = drawn_box(sample.panel_image, shown, tw.box_px, blur_px, others)
        if drawn is None:
            continue  # nothing of it stands out: no camera can see it
        x0, y0, x1, y1 = drawn
        box = on_screen(x0, y0, x1, y1)
        view = on_screen(*tw.box_px)
        if box.area <= 0:
            continue
        gx, gy = np.meshgrid(np.linspace(x0 + 0.5, x1 - 0.5, 12), np.linspace(y0 + 0.5, y1 - 0.5, 6))
        covered = float(under_arm(np.column_stack([gx.ravel(), gy.ravel()])).mean())
        ink_height = 0.0
        words_seen = [False] * len(words_of(tw.text))
        inks = word_inks(tw.kind, tw.text, tw.box_px, (w, h)) if words_seen else []
        ink = np.any([m for _, m in inks], axis=0) if inks else None
        if ink is not None and ink_shown(sample.panel_image, ink):
            rows, cols = np.nonzero(ink)
            cx = float(cols.mean())
            ends = _to_photo(truth, np.array([[cx, rows.min()], [cx, rows.max() + 1.0]]))
            ink_height = float(np.linalg.norm(ends[1] - ends[0]))
            words_seen = [bool(m.any()) and hidden_share(m) <= WORD_HIDDEN_FRACTION for _, m in inks]
        out.append(TruthItem(tw.kind, tw.text, box, view, covered, ink_height, tuple(words_seen)))
    return out


_HEIGHT_BANDS = (0.0, 4.0, 6.0, 8.0, 10.0, 14.0, 1000.0)


def _height_band(ink_px: float) -> tuple[float, float]:
    i = max(0, int(np.searchsorted(_HEIGHT_BANDS, ink_px, side="right")) - 1)
    return _HEIGHT_BANDS[i], _HEIGHT_BANDS[min(i + 1, len(_HEIGHT_BANDS) - 1)]


def one_to_one_matches(
    predicted: list[ScreenBox], truth: list[ScreenBox], threshold: float
) -> list[tuple[int, int]]:
    """The (prediction, truth) pairs matched greedily by descending IoU, each prediction and each
    truth used at most once."""
    if not predicted or not truth:
        return []
    iou = np.array([[p.iou(t) for t in truth] for p in predicted])
    matched: list[tuple[int, int]] = []
    while True:
        i, j = np.unravel_index(int(np.argmax(iou)), iou.shape)
        if iou[i, j] < threshold:
            return matched
        matched.append((int(i), int(j)))
        iou[i, :] = -1.0
        iou[:, j] = -1.0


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


def truth_rectified(undistorted: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """The screen rectified with its true corners (TL, TR, BR, BL in undistorted px; simulator truth,
    evaluation only): what widget extraction would be given by a perfect screen detection."""
    size = rectified_size_for(corners, ScreenConfig())
    return np.asarray(warp(undistorted, homography_for(corners, size), size))


def evaluate_photos(
    count: int, seed: int, backend: RapidOcrBackend, screen_only: bool = False, true_corners: bool = False
) -> dict[str, object]:
    """Screen detection, widgets and OCR on ``count`` photos; ``screen_only``: detection alone;
    ``true_corners``: widgets and OCR also on every screen rectified with its true corners."""
    rng = np.random.default_rng(seed)
    up = ocr_up_scorer(backend)
    reader = TextReader(backend=backend)
    errors: list[float] = []
    matched = matched_views = n_pred = n_truth = n_truth_ok = 0
    cm_pred = cm_truth = 0
    by_kind: dict[str, list[int]] = {}  # truth kind: [matched, seen] on found screens
    by_predicted_kind: dict[str, list[int]] = {}  # predicted kind: [matched, predicted]
    words = {"legible": [0, 0, 0], "seen": [0, 0, 0]}  # found, total, total on found screens
    words_found_all = words_total_all = 0
    detect_ms: list[float] = []
    per_device: dict[str, list[float]] = {}
    by_height: dict[tuple[float, float], tuple[int, int]] = {}  # found screens: (hits, words) per band
    ceiling = [0, 0, 0]  # on true corners: matched, predicted, legible words read
    failed: list[dict[str, object]] = []
    for index in range(count):
        sample = make_sample(index, seed, rng)
        undistorted = Undistorter(sample.calibration).undistort(sample.photo)
        t = time.perf_counter()
        detection = detect_screen(undistorted, up_scorer=up)
        detect_ms.append((time.perf_counter() - t) * 1000)
        truth_visible = visible_corners(sample.truth, sample.device)
        kind, worst = _judged(detection, truth_visible)
        if kind == "ok":
            err = np.linalg.norm(np.asarray(detection.corners_px) - truth_visible, axis=1)
            errors.extend(float(e) for e in err)
            per_device.setdefault(sample.device, []).extend(float(e) for e in err)
        else:
            failed.append(
                {
                    "photo": index,
                    "device": sample.device,
                    "theme": sample.theme,
                    "arm_over_screen": bool(sample.occluded),
                    "arm_covers": round(arm_share(sample.arm_mask, truth_visible), 3),
                    "failure": kind,
                    "worst_corner_px": worst,
                }
            )
        if screen_only:
            continue
        items = truth_items(sample)
        seen = [it for it in items if it.seen]
        n_truth += len(seen)
        word_sets = {
            "legible": [w for it in items for w in it.legible_words()],
            "seen": [w for it in items for w in it.seen_words()],
        }
        for key, ws in word_sets.items():
            words[key][1] += len(ws)
        all_words = [w for it in items for w in words_of(it.text)]
        words_total_all += len(all_words)
        if true_corners:
            ideal = WidgetExtractor(reader).extract(truth_rectified(undistorted, truth_visible))
            ideal_boxes = [p.box for p in ideal.widgets]
            ceiling[0] += len(one_to_one_matches(ideal_boxes, [it.box for it in seen], 0.5))
            ceiling[1] += len(ideal.widgets)
            ideal_read = {w for line in ideal.lines for w in words_of(line.text)}
            ceiling[2] += sum(w in ideal_read for w in word_sets["legible"])
        if kind != "ok":
            continue
        n_truth_ok += len(seen)
        for key, ws in word_sets.items():
            words[key][2] += len(ws)
        extraction = WidgetExtractor(reader).extract(rectify(undistorted, detection))
        predicted = [p.box for p in extraction.widgets]
        n_pred += len(predicted)
        pairs = one_to_one_matches(predicted, [it.box for it in seen], 0.5)
        matched += len(pairs)
        matched_truths = {j for _, j in pairs}
        matched_predictions = {i for i, _ in pairs}
        for i, widget in enumerate(extraction.widgets):
            of_type = by_predicted_kind.setdefault(str(widget.kind), [0, 0])
            of_type[0] += i in matched_predictions
            of_type[1] += 1
        for j, it in enumerate(seen):
            of_kind = by_kind.setdefault(it.kind, [0, 0])
            of_kind[0] += j in matched_truths
            of_kind[1] += 1
        matched_views += len(one_to_one_matches(predicted, [it.view for it in seen], 0.5))
        cm_pred += sum(any(content_match(p, it.view) for it in seen) for p in predicted)
        cm_truth += sum(any(content_match(p, it.view) for p in predicted) for it in seen)
        read = {w for line in extraction.lines for w in words_of(line.text)}
        for it in items:
            ws = it.seen_words()
            if ws:
                band = _height_band(it.ink_px)
                hits, total = by_height.get(band, (0, 0))
                by_height[band] = (hits + sum(w in read for w in ws), total + len(ws))
        for key, ws in word_sets.items():
            words[key][0] += sum(w in read for w in ws)
        words_found_all += sum(w in read for w in all_words)

    def ratio(a: int, b: int) -> float | None:
        return a / b if b else None

    def failing(kind: str) -> int:
        return sum(f["failure"] == kind for f in failed)

    screen: dict[str, object] = {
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
            "count": len(failed),
            "rate": len(failed) / count,
            "not_found": failing("not_found"),
            "wrong_quadrilateral": failing("wrong_quadrilateral"),
            "right_quadrilateral_wrong_side_up": failing("wrong_side_up"),
            "definition": f"not found, or worst corner > {FAILURE_PX:g} px",
            "photos": failed,
        },
        "detect_ms_median": float(np.median(detect_ms)),
    }
    if screen_only:
        return screen
    on_true_corners: dict[str, object] = (
        {
            "on_true_corners": {
                "widget_precision": ratio(ceiling[0], ceiling[1]),
                "widget_recall": ratio(ceiling[0], n_truth),
                "ocr_word_recall": ratio(ceiling[2], words["legible"][1]),
                "definition": "the same matching and word counting with every photo's screen rectified "
                "with its true corners (simulator truth): what a perfect screen detection would give; "
                "the gap to the figures above is what detection costs, failures and corner error together",
            }
        }
        if true_corners
        else {}
    )
    return screen | {
        "widgets": {
            "precision": ratio(matched, n_pred),
            "recall": ratio(matched, n_truth),
            "recall_on_found_screens": ratio(matched, n_truth_ok),
            "recall_on_found_screens_by_kind": {
                kind: {"recall": ratio(hit, total), "truths": total}
                for kind, (hit, total) in sorted(by_kind.items())
            },
            "precision_by_predicted_kind": {
                kind: {"precision": ratio(hit, total), "predicted": total}
                for kind, (hit, total) in sorted(by_predicted_kind.items())
            },
            "iou": 0.5,
            "definition": "one-to-one greedy matching by IoU >= 0.5 between predicted widgets and the "
            "truth widgets a camera can see: the truth box is the bounding box of what of the widget "
            "stands out in the emitted image averaged over the panel pixels one photo pixel spans (its "
            "fill where that differs from all around it, else its ink), in the screen's visible area "
            f"(widgets with none are left out), and widgets with >= {HIDDEN_FRACTION:.0%} of their view "
            "under the arm are left out; recall counts the truth widgets of failed detections as missed",
            "against_view_boxes": {
                "precision": ratio(matched_views, n_pred),
                "recall": ratio(matched_views, n_truth),
                "definition": "the same one-to-one IoU >= 0.5 matching against the simulator's view "
                "boxes, which include padding no camera sees (a label's view spans its row)",
            },
            "content_match": {
                "precision": ratio(cm_pred, n_pred),
                "recall": ratio(cm_truth, n_truth),
                "definition": "not one-to-one: IoU >= 0.5, or the prediction lies >= 80 % inside the "
                "truth view box (a diagnostic, not the target metric)",
            },
        }
        | on_true_corners,
        "ocr_word_recall": ratio(words["legible"][0], words["legible"][1]),
        "ocr_word_recall_on_found_screens": ratio(words["legible"][0], words["legible"][2]),
        "ocr_words": {
            "legible": words["legible"][1],
            "seen": words["seen"][1],
            "all": words_total_all,
            "recall_seen_words": ratio(words["seen"][0], words["seen"][1]),
            "recall_all_words": ratio(words_found_all, words_total_all),
            "definition": "a word counts when the renderer inks it, the ink stands out in the emitted "
            f"image, all its letters are in view (<= {WORD_HIDDEN_FRACTION:.0%} of its ink under the arm, "
            "in a cutout or a rounded corner, or behind the housing), and it is legible: its text's ink "
            "(ascender to descender) is "
            f">= {LEGIBLE_INK_PX:g} px tall in the undistorted photo; 'seen' = inked and visible at any "
            "size; words of failed detections count as missed; case-insensitive alphanumeric tokens",
            "recall_by_ink_height_px": {
                f"{lo:g}-{hi:g}": ratio(hits, total) for (lo, hi), (hits, total) in sorted(by_height.items())
            },
            "words_by_ink_height_px": {
                f"{lo:g}-{hi:g}": total for (lo, hi), (_, total) in sorted(by_height.items())
            },
        },
    }


def arm_share(arm_mask: np.ndarray, quad: np.ndarray) -> float:
    """Share of the screen's visible area (``quad``, undistorted photo px) under the arm (truth): the
    arm at rest may lie over a device too, not only when told to hover over it (arm_over_screen)."""
    inside = np.zeros(arm_mask.shape, np.uint8)
    cv2.fillConvexPoly(inside, np.round(quad).astype(np.int32), 1)
    covered = inside > 0
    return float((arm_mask[covered] > 0).mean()) if covered.any() else 0.0


def _judged(detection: ScreenDetection, truth: np.ndarray) -> tuple[str, float | None]:
    """ok, not_found, wrong_quadrilateral or wrong_side_up (the right quadrilateral, turned), and the
    worst corner's error in px (under the best turn for a wrong side up; None if not found)."""
    if not detection.found:
        return "not_found", None
    corners = np.asarray(detection.corners_px)
    worst = float(np.linalg.norm(corners - truth, axis=1).max())
    if worst <= FAILURE_PX:
        return "ok", worst
    turned = min(float(np.linalg.norm(np.roll(corners, k, 0) - truth, axis=1).max()) for k in range(1, 4))
    return ("wrong_side_up", turned) if turned <= FAILURE_PX else ("wrong_quadrilateral", worst)


PAIR_KINDS = ("same", "one_word", "dialog", "other_screen")


ONE_WORD_MAX_SHARE = 0.05  # of the panel: a changed value whose pixels span more is no "one word"


def _bumped(value: Value) -> Value:
    if isinstance(value, bool):
        return not value
    if isinstance(value, int):
        return value + 1
    return value + "x" if value else "a"


def change_one_value(rig: SimRig) -> bool:
    """Change one of the app's values so that a small part of the screen changes (a counter, a
    label): the first value, in spec order, whose change does so. False if none does."""
    state = rig.app_state("dut")
    if state is None:
        return False
    before = rig.truth.panel_image("dut").astype(np.int16)
    for i in range(len(state.values)):
        values = (*state.values[:i], _bumped(state.values[i]), *state.values[i + 1 :])
        rig.show_state("dut", AppState(state.stack, values))
        rows, cols = np.nonzero(np.abs(rig.truth.panel_image("dut") - before).max(axis=2) > 30)
        if len(rows) and (np.ptp(rows) + 1) * (np.ptp(cols) + 1) <= ONE_WORD_MAX_SHARE * before[..., 0].size:
            return True
    rig.show_state("dut", state)
    return False


def change_between_photos(rig: SimRig, kind: str, rng: np.random.Generator) -> None:
    """What happens between the two photos of a pair (evaluation tooling: the simulator's app state
    is set directly): nothing but time; one of the app's values changed, so a word or a number on
    the screen changes; the app's dialog opened over the screen; taps until another screen shows."""
    if kind == "one_word":
        change_one_value(rig)
    elif kind == "dialog":
        state = rig.app_state("dut")
        modal = next(screen.id for screen in load_app(rig.config.app).screens if screen.modal)
        if state is not None:
            rig.show_state("dut", AppState((*state.stack, modal), state.values))
    elif kind == "other_screen":
        start = rig.truth.panel("dut").screen_id
        for _ in range(6):
            tap_random_widget(rig, rng)
            if rig.truth.panel("dut").screen_id != start:
                break
    rig.clock.advance_ns(500_000_000)


def evaluate_pairs(count: int, seed: int, backend: RapidOcrBackend) -> dict[str, object]:
    """Pairs of photos of one rig, the kinds of the issue in turn: re-photographed unchanged, one
    word changed, a dialog opened, another screen. The label is whether the panel the device
    emitted changed (simulator truth); a pair whose intended change did not happen (the taps found
    no way to another screen) is left out and counted."""
    rng = np.random.default_rng(seed + 1)
    up = ocr_up_scorer(backend)
    kinds: dict[str, list[bool]] = {kind: [] for kind in PAIR_KINDS}
    compare_ms: list[float] = []
    skipped = no_change = 0
    for index in range(count):
        kind = PAIR_KINDS[index % len(PAIR_KINDS)]
        config = rig_config(index + 7, seed + 1)
        with build_sim_rig(config) as rig:
            rig.clock.advance_ns(2_000_000_000)
            first = rig.cameras["dut"].capture().image
            panel_a, screen_a = rig.truth.panel_image("dut").copy(), rig.truth.panel("dut").screen_id
            change_between_photos(rig, kind, rng)
            second = rig.cameras["dut"].capture().image
            panel_b, screen_b = rig.truth.panel_image("dut"), rig.truth.panel("dut").screen_id
            truth = rig.truth.station("dut")
        changed = bool((np.abs(panel_a.astype(np.int16) - panel_b.astype(np.int16)).max(axis=2) > 30).any())
        if kind == "same" and changed:
            kind = "one_word" if screen_a == screen_b else "other_screen"  # something ticked anyway
        elif (kind != "same" and not changed) or (kind == "other_screen" and screen_a == screen_b):
            no_change += 1
            continue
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
        kinds[kind].append(result.changed == changed)
    total = [ok for v in kinds.values() for ok in v]
    return {
        "pairs": count,
        "accuracy": float(np.mean(total)) if total else None,
        "by_kind": {k: {"n": len(v), "accuracy": float(np.mean(v)) if v else None} for k, v in kinds.items()},
        "skipped_no_detection": skipped,
        "skipped_intended_change_did_not_happen": no_change,
        "compare_ms_median": float(np.median(compare_ms)) if compare_ms else None,
        "note": "labels from the emitted panel image (simulator truth): changed iff a pixel differs by "
        "more than 30 levels; one_word = one of the app's values changed, redrawing at most 5 % of "
        "the screen (a same pair whose clock ticked over counts as one); dialog = the app's modal "
        "dialog opened over the screen",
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
    parser.add_argument(
        "--screen-only",
        action="store_true",
        help="screen detection alone (no widgets, OCR, pairs or calibration): a quicker loop when "
        "working on screen recognition",
    )
    parser.add_argument(
        "--true-corners",
        action="store_true",
        help="also extract widgets and read text on each screen rectified with its true corners "
        "(simulator truth): what a perfect screen detection would give; about a third longer",
    )
    args = parser.parse_args()
    backend = RapidOcrBackend()
    start = time.perf_counter()
    if args.screen_only:
        screen = evaluate_photos(args.photos, args.seed, backend, screen_only=True)
        emit(
            {
                "benchmark": "perception_accuracy",
                "resolution": [1280, 720],
                "screen": screen,
                "targets": {"corner_mean_px": 1.5, "corner_p95_px": 3.0, "failure_rate": 0.01},
                "seconds": time.perf_counter() - start,
            }
        )
        return
    photos = evaluate_photos(args.photos, args.seed, backend, true_corners=args.true_corners)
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

"""Widget extraction from a rectified screen, as in the paper: text widgets by two-granularity OCR,
non-text widgets by Canny + morphological closing + bounding rectangles of contours with the nesting
rule (0.85) and removal of overly large candidates, plus the faint outlines of a light theme's text
fields that Canny misses; the two are merged by position (the pieces of a line the OCR could not
read joined), what is no widget is dropped (a front camera's hole, a divider, a speck, a smudge of
noise), each widget's kind is guessed from its appearance, a settings row, a slider with its label,
a tab and a list's row become one widget each, and ids stay stable across frames of the same screen.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray

from robotest.errors import PerceptionError
from robotest.geometry import ScreenBox
from robotest.perception._image import BgrImage, as_bgr
from robotest.perception.compare import local_changes
from robotest.perception.ocr import Box, TextLine, TextReader, Word
from robotest.perception.types import Widget, WidgetKind

Boxes = NDArray[np.int64]  # N x 4: x0, y0, x1, y1 (exclusive) in screen px
BEZEL_PX = 3  # a rectified screen's outermost pixels may show its bezel (the detected edge's blur)


@dataclass(frozen=True, slots=True)
class WidgetConfig:
    nest_threshold: float = 0.85  # the paper's threshold for replacing a nesting candidate
    max_area_fraction: float = 0.3  # candidates larger than this share of the screen are containers
    min_side_fraction: float = 0.012  # candidates thinner than this share of the shorter side are noise
    # a widget with no text read whose longer side is below this share of the screen's shorter side
    # is noise (the camera's grain, a speck on the arm): too small to tap or to tell, unless it stands
    # out of a plain surround by far (an app bar's dot of an icon, see _is_dot)
    min_widget_fraction: float = 0.022
    # grey levels by which some of a piece the edge detector boxed, with no text read, stands out of
    # its surround (see _is_faint): UI outlines and fills stand out by far more; on the accuracy
    # bench's photos no widget is lost below 30, and the camera's noise and shading stay under it
    min_contrast: float = 24.0
    # grey levels by which a widget with no text read, as finally boxed, stands out of its surround
    # somewhere (see _is_faint); its pieces need only min_contrast (a dim subtitle joins its row). On
    # the accuracy bench's photos (two seeds, 4285 predictions) 36 drops 68 false widgets and 2 true
    # ones: specks of grain, the shading of a card, a stretch of the arm. A text field is exempt: its
    # outline is faint by design.
    min_widget_contrast: float = 36.0
    closing_px: int = 5
    container_fraction: float = 0.08  # parents larger than this keep their children as widgets
    reocr_changed_fraction: float = 0.45  # beyond this share of changed cells, re-read the whole screen
    remembered_frames: int = 8  # frames a similar later frame reuses the text of (1: the previous only)

    def __post_init__(self) -> None:
        if not 0 < self.nest_threshold <= 1:
            raise PerceptionError(f"WidgetConfig.nest_threshold must be in (0, 1], got {self.nest_threshold}")
        if not 0 < self.max_area_fraction <= 1 or not 0 < self.container_fraction <= 1:
            raise PerceptionError("WidgetConfig: max_area_fraction and container_fraction must be in (0, 1]")
        if (
            not 0 <= self.min_side_fraction < 0.5
            or not 0 <= self.min_widget_fraction < 0.5
            or self.closing_px < 1
        ):
            raise PerceptionError(
                "WidgetConfig: min_side_fraction and min_widget_fraction in [0, 0.5), closing_px >= 1"
            )
        if not 0 <= self.min_contrast <= self.min_widget_contrast <= 255:
            raise PerceptionError(
                "WidgetConfig: 0 <= min_contrast <= min_widget_contrast <= 255, got "
                f"{self.min_contrast} and {self.min_widget_contrast}"
            )
        if not 0 < self.reocr_changed_fraction <= 1:
            raise PerceptionError("WidgetConfig.reocr_changed_fraction must be in (0, 1]")
        if self.remembered_frames < 1:
            raise PerceptionError(
                f"WidgetConfig.remembered_frames must be >= 1 (1: the previous frame only), "
                f"got {self.remembered_frames}"
            )


# ---------------------------------------------------------------------------------------------- non-text


def containment(boxes: Boxes, tolerance: int = 2) -> NDArray[np.bool_]:
    """``C[i, j]``: box j lies inside box i (within ``tolerance`` px), i != j."""
    x0, y0, x1, y1 = (boxes[:, k] for k in range(4))
    inside = (
        (x0[:, None] - tolerance <= x0[None, :])
        & (y0[:, None] - tolerance <= y0[None, :])
        & (x1[:, None] + tolerance >= x1[None, :])
        & (y1[:, None] + tolerance >= y1[None, :])
    )
    np.fill_diagonal(inside, False)
    return inside


def box_areas(boxes: Boxes) -> NDArray[np.float64]:
    return np.asarray((boxes[:, 2] - boxes[:, 0]) * (boxes[:, 3] - boxes[:, 1]), dtype=np.float64)


def apply_nesting_rule(boxes: Boxes, threshold: float) -> Boxes:
    """Replace a nesting candidate by its nested candidates where they are nearly as large
    (area ratio >= ``threshold``): the outline and the fill of one widget give two contours."""
    if len(boxes) < 2:
        return boxes
    boxes = np.unique(boxes, axis=0)
    areas = box_areas(boxes)
    # within the tolerance two near-equal boxes contain each other: only the larger one is the parent
    index = np.arange(len(boxes))
    smaller = (areas[None, :] < areas[:, None]) | (
        (areas[None, :] == areas[:, None]) & (index[None, :] > index[:, None])
    )
    inside = containment(boxes) & smaller
    ratio = np.where(inside, areas[None, :] / np.maximum(areas[:, None], 1.0), 0.0)
    replaced = ratio.max(axis=1) >= threshold
    return np.asarray(boxes[~replaced], dtype=np.int64)


def _edge_threshold(grey: NDArray[np.uint8]) -> float:
    """Canny's upper threshold from the screen's own contrast: a dark theme photographed by a webcam
    has a fraction of a light one's, and fixed thresholds lose its outlines."""
    gx = cv2.Sobel(grey, cv2.CV_32F, 1, 0)[::2, ::2]  # every other pixel tells the percentile as well
    gy = cv2.Sobel(grey, cv2.CV_32F, 0, 1)[::2, ::2]
    strong = float(np.percentile(cv2.magnitude(gx, gy), 99))
    return float(np.clip(0.35 * strong, 30.0, 75.0))


SIDE_TO_SIDE = 0.9  # of a row between the screen's side bands: a bar's boundary covers this much


def _side_to_side_rows(closed: NDArray[np.integer[Any] | np.floating[Any]], edge: int) -> NDArray[np.bool_]:
    """Rows on a line from side to side of the screen (a bar's boundary): the edges, thickened 3 px
    to take a slightly slanted line, cover ``SIDE_TO_SIDE`` of the row between the bands left out at
    the sides (gaps where something as bright as the bar touches it), both of its ends included (a
    button flush with one side does not reach the other)."""
    w = closed.shape[1]
    on = cv2.dilate(closed, np.ones((3, 1), np.uint8))[:, edge : w - edge] > 0
    end = max(2, round(0.02 * w))
    return np.asarray(
        (on.mean(axis=1) >= SIDE_TO_SIDE) & on[:, :end].all(axis=1) & on[:, -end:].all(axis=1), np.bool_
    )


COARSE = 2  # the second edge pass looks at the screen this many times smaller
COARSE_AREA = 0.02  # of the screen's area: a shape only the second pass finds is at least this large
COARSE_HELD = 0.25  # of its area: a shape found at full size that it holds is smaller than this
# of the darker of the two: by this much a shape only the second pass finds differs in its fill
# from what is beside it on every side (a dim card on a dark page; a pale card on a light page is
# some 10 % darker than the page and, like its outline, hardly shows)
COARSE_FILL = 0.25


def detect_non_text(
    screen: BgrImage, config: WidgetConfig | None = None, arm: NDArray[np.bool_] | None = None
) -> Boxes:
    """Candidate non-text widgets: bounding rectangles of closed Canny contours, filtered. A second
    pass at half the size finds large shapes whose blurred outline ramps too gently for the first (a
    card's, 30 grey levels over 10 px in a defocused photo): a ramp twice as steep there. ``arm``:
    the screen's px under the arm (``arm_cover`` of the screen, if not given)."""
    config = config or WidgetConfig()
    image = as_bgr(screen, "rectified screen", min_side=16)
    h, w = image.shape[:2]
    grey = np.asarray(cv2.GaussianBlur(cv2.cvtColor(image, cv2.COLOR_BGR2GRAY), (3, 3), 0), np.uint8)
    # the arm's outline and stripes would join the widgets it reaches over into one contour with it
    if arm is None:
        arm = arm_cover(grey)
    found = _plausible_shapes(grey, *_edge_shapes(grey, arm, BEZEL_PX, config.closing_px), config)
    small = np.asarray(cv2.resize(grey, (w // COARSE, h // COARSE), interpolation=cv2.INTER_AREA), np.uint8)
    small_arm = cv2.resize(arm.astype(np.uint8), small.shape[::-1], interpolation=cv2.INTER_NEAREST) > 0
    band, closing = -(-BEZEL_PX // COARSE), max(3, config.closing_px // COARSE)
    contours, boxes = _edge_shapes(small, small_arm, band, closing)
    boxes = np.minimum(boxes * COARSE, [w, h, w, h])
    coarse = _plausible_shapes(grey, contours, boxes, config)
    # what holds a large shape found at full size is that shape again, or neighbours the coarser
    # closing merged (two buttons 2 px apart); a card holds only its small icon
    if len(coarse) and len(found):
        held = containment(np.concatenate([coarse, found]))[: len(coarse), len(coarse) :]
        share = np.where(held, box_areas(found)[None, :], 0.0).max(axis=1) / box_areas(coarse)
        coarse = coarse[share < COARSE_HELD]
    coarse = coarse[box_areas(coarse) >= COARSE_AREA * w * h]
    coarse = coarse[[_fill_stands_out(grey, b) for b in coarse]].reshape(-1, 4)
    found = np.concatenate([found, coarse])
    if arm.any():
        found = _join_across(found[[not _mostly_in(arm, b) for b in found]], arm)
    return apply_nesting_rule(found, config.nest_threshold)


def _fill_stands_out(grey: NDArray[np.uint8], box: NDArray[np.int64]) -> bool:
    """Whether the middle of ``box`` differs by ``COARSE_FILL`` from what lies 3 to 8 px outside it,
    on each side within the screen (at least two)."""
    x0, y0, x1, y1 = (int(v) for v in box)
    inset_x, inset_y = max(2, (x1 - x0) // 6), max(2, (y1 - y0) // 6)
    fill = float(np.median(grey[y0 + inset_y : y1 - inset_y, x0 + inset_x : x1 - inset_x]))
    beside = [float(np.median(side)) for side in _surround_sides(grey, (x0, y0, x1, y1), 3, 8) if side.size]
    return len(beside) >= 2 and all(
        abs(fill - level) >= COARSE_FILL * max(min(fill, level), 1.0) for level in beside
    )


def _edge_shapes(
    grey: NDArray[np.uint8], arm: NDArray[np.bool_], edge: int, closing_px: int
) -> tuple[Sequence[NDArray[np.integer[Any] | np.floating[Any]]], Boxes]:
    """The closed contours of ``grey``'s edges and their bounding boxes, the arm and the screen's
    border bands of ``edge`` px left out."""
    high = _edge_threshold(grey)
    edges = cv2.Canny(grey, high / 3, high)
    edges[arm] = 0
    # the bezel's outline would join every widget the screen's edge cuts (a button under the
    # housing) into one contour around the screen
    edges[:edge] = 0
    edges[-edge:] = 0
    edges[:, :edge] = 0
    edges[:, -edge:] = 0
    closed = cv2.morphologyEx(edges, cv2.MORPH_CLOSE, np.ones((closing_px, closing_px), np.uint8))
    # a bar's boundary from side to side would join what touches it (an icon under a camera cutout,
    # lit like the status bar over it) into one contour across the screen, which is dropped
    closed[_side_to_side_rows(closed, edge)] = 0
    contours, _ = cv2.findContours(closed, cv2.RETR_LIST, cv2.CHAIN_APPROX_SIMPLE)
    rects = np.array([cv2.boundingRect(c) for c in contours], np.int64).reshape(-1, 4)
    boxes = np.column_stack([rects[:, 0], rects[:, 1], rects[:, 0] + rects[:, 2], rects[:, 1] + rects[:, 3]])
    return contours, np.asarray(boxes, np.int64)


def _plausible_shapes(
    grey: NDArray[np.uint8],
    contours: Sequence[NDArray[np.integer[Any] | np.floating[Any]]],
    boxes: Boxes,
    config: WidgetConfig,
) -> Boxes:
    """The boxes (screen px) of ``contours`` that may be widgets: neither too thin nor too large, no
    bar across the screen, nothing the screen's top or bottom edge cuts, no slanting band (the arm),
    no camera cutout."""
    h, w = grey.shape
    edge = BEZEL_PX
    boxes = boxes.copy()
    min_side = max(3, round(config.min_side_fraction * min(w, h)))
    sides_ok = (boxes[:, 2] - boxes[:, 0] >= min_side) & (boxes[:, 3] - boxes[:, 1] >= min_side)
    # what reaches the band left out reaches the screen's edge
    reach = edge + 1
    boxes[:, :2] = np.where(boxes[:, :2] <= reach, 0, boxes[:, :2])
    boxes[:, 2] = np.where(boxes[:, 2] >= w - reach, w, boxes[:, 2])
    boxes[:, 3] = np.where(boxes[:, 3] >= h - reach, h, boxes[:, 3])
    # edges of the screen border itself (and near-full-screen panels) are not widgets
    not_huge = box_areas(boxes) <= config.max_area_fraction * w * h
    # bars from edge to edge (status bar, app bar) and the screen border hold widgets but are none
    x0, y0, x1, y1 = (boxes[:, k] for k in range(4))
    full_width = (x0 <= 0.02 * w) & (x1 >= 0.98 * w)
    # what the screen's top or bottom edge cuts (a rounded corner, a bar's end, the arm reaching in)
    # is no widget, unless it reaches past the middle; a side edge cuts what a layout sets flush
    # with it (a switch at a row's end, an image to the edge), which stays
    cut = ((y0 <= edge) & (y1 < h / 2)) | ((y1 >= h - edge) & (y0 > h / 2))
    kept = np.flatnonzero(sides_ok & not_huge & ~full_width & ~cut)
    kept = kept[[not _long_slant(contours[int(i)]) for i in kept]]
    unlit = float(np.percentile(grey[::2, ::2], 0.5))
    kept = kept[[not _is_cutout(grey, boxes[int(i)], unlit) for i in kept]]
    return np.asarray(boxes[kept], np.int64).reshape(-1, 4)


ARM_SCALE = 4  # the arm is looked for at a quarter of the screen's size, where its blurred edges are sharp
# A small shape within ARM_REACH px of the arm is a piece of what the arm hides (a list row's first
# letters, a button's end, a glyph of a key) or of the arm itself (its rim, its stylus): the widget
# shows whole once the arm moves on. Small: under ARM_PIECE_AREA of the screen (a list row's title
# is 0.005-0.01, an app bar's icon 0.0005).
ARM_REACH = 4
ARM_PIECE_AREA = 0.003

_Edge = tuple[NDArray[np.float64], NDArray[np.float64], float]  # start, end (small px), angle (degrees)


def arm_cover(grey: NDArray[np.uint8]) -> NDArray[np.bool_]:
    """Where the arm reaching over the screen covers it: the bands between two long edges parallel
    to each other and slanting across the screen (a link's outline, its highlight stripe), grown over
    what around them has the link's grey, up to half a link's width (its round end, where widgets it
    lies on broke its edges). A screen's layout is drawn square to it, so it has no such edges; an arm
    square to the screen is not seen."""
    h, w = grey.shape
    small = np.asarray(
        cv2.resize(grey, (w // ARM_SCALE, h // ARM_SCALE), interpolation=cv2.INTER_AREA), np.uint8
    )
    edges = _slanting_edges(small)
    widest = 0.35 * min(small.shape)  # a link is narrower than a third of the screen
    bands = np.zeros(small.shape, np.uint8)
    reach = 0.0
    for k, (a0, a1, a_angle) in enumerate(edges):
        along = (a1 - a0) / np.linalg.norm(a1 - a0)
        normal = np.array([-along[1], along[0]])
        span_a = (0.0, float(np.dot(a1 - a0, along)))
        for b0, b1, b_angle in edges[k + 1 :]:
            turn = abs(a_angle - b_angle)
            offset = float(np.dot((b0 + b1) / 2 - a0, normal))
            if min(turn, 180 - turn) > 4 or not 2 <= abs(offset) <= widest:
                continue
            span_b = sorted((float(np.dot(b0 - a0, along)), float(np.dot(b1 - a0, along))))
            shared = min(span_a[1], span_b[1]) - max(span_a[0], span_b[0])
            if shared < 0.5 * min(span_a[1] - span_a[0], span_b[1] - span_b[0]):
                continue  # one after the other along a line, not the two sides of one band
            first, last = min(span_a[0], span_b[0]), max(span_a[1], span_b[1])
            near_side = [a0 + along * first, a0 + along * last]
            band = np.array([*near_side, near_side[1] + normal * offset, near_side[0] + normal * offset])
            cv2.fillPoly(bands, [np.round(band).astype(np.int32)], 1)
            reach = max(reach, abs(offset) / 2)
    if not bands.any():
        return np.zeros((h, w), bool)
    link = np.abs(small.astype(np.int16) - int(np.median(small[bands > 0]))) <= 10
    cover = bands > 0
    for _ in range(round(reach)):
        cover |= cv2.dilate(cover.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool) & link
    full = cv2.resize(cover.astype(np.uint8), (w, h), interpolation=cv2.INTER_NEAREST)
    return cv2.dilate(full, np.ones((9, 9), np.uint8)).astype(bool)  # its blurred rim


def _slanting_edges(small: NDArray[np.uint8]) -> list[_Edge]:
    """Straight edges of at least 15 % of the shorter side, 5 degrees or more off square."""
    length = max(8, round(0.15 * min(small.shape)))
    found = cv2.HoughLinesP(
        cv2.Canny(small, 10, 30), 1, np.pi / 180, threshold=length // 2, minLineLength=length, maxLineGap=2
    )
    edges: list[_Edge] = []
    for x0, y0, x1, y1 in [] if found is None else found.reshape(-1, 4).astype(np.float64):
        angle = float(np.degrees(np.arctan2(y1 - y0, x1 - x0)) % 180)
        if min(angle % 90, 90 - angle % 90) >= 5:  # text's tops and the layout's edges are square
            edges.append((np.array([x0, y0]), np.array([x1, y1]), angle))
    return edges


def _join_across(boxes: Boxes, arm: NDArray[np.bool_]) -> Boxes:
    """The pieces of a widget the arm lies across are one box: two boxes of one row (or column),
    their ends within 3 px (or 15 % of their height), with the arm over most of what is between them."""
    x0, y0, x1, y1 = (boxes[:, k] for k in range(4))
    across: list[tuple[int, int]] = []
    for side_by_side in (True, False):
        start, end = (x0, x1) if side_by_side else (y0, y1)
        low, high = (y0, y1) if side_by_side else (x0, x1)  # the extent the two share
        # the arm's blurred rim may stay on a piece, a few px past the widget
        slack = np.maximum(3, 0.15 * np.minimum((high - low)[:, None], (high - low)[None, :]))
        aligned = (np.abs(low[:, None] - low[None, :]) <= slack) & (
            np.abs(high[:, None] - high[None, :]) <= slack
        )
        for i, j in zip(*np.nonzero((end[:, None] <= start[None, :]) & aligned), strict=True):
            between = arm[y0[i] : y1[i], x1[i] : x0[j]] if side_by_side else arm[y1[i] : y0[j], x0[i] : x1[i]]
            if between.size and between.mean() >= 0.7:
                across.append((int(i), int(j)))
    joined = [_enclosing(boxes[m]) for m in _groups(range(len(boxes)), across)]
    return np.array(joined, np.int64).reshape(-1, 4)


def _groups(items: Iterable[int], pairs: Iterable[tuple[int, int]]) -> list[list[int]]:
    """The groups of ``items`` that ``pairs`` join, directly or through others (union-find), each in
    the order of ``items``."""
    parent = {i: i for i in items}

    def root(i: int) -> int:
        while parent[i] != i:
            i = parent[i]
        return i

    for i, j in pairs:
        parent[root(j)] = root(i)
    groups: dict[int, list[int]] = {}
    for i in parent:
        groups.setdefault(root(i), []).append(i)
    return list(groups.values())


def _enclosing(boxes: Boxes) -> NDArray[np.int64]:
    """The box around all of ``boxes``."""
    return np.concatenate([boxes[:, :2].min(axis=0), boxes[:, 2:].max(axis=0)]).astype(np.int64)


def _mostly_in(mask: NDArray[np.bool_], box: NDArray[np.int64]) -> bool:
    """Whether half or more of ``box`` is in ``mask``."""
    x0, y0, x1, y1 = (int(v) for v in box)
    patch = mask[y0:y1, x0:x1]
    return bool(patch.size and patch.mean() >= 0.5)


def _is_cutout(grey: NDArray[np.uint8], box: NDArray[np.int64], unlit: float) -> bool:
    """A blob as dark as the darkest of the screen, on a brighter surround, by the screen's top edge
    (or a side, on a landscape screen): where the display lights nothing, the front camera's round
    hole or the notch (a wide one, in the middle of the edge). Elsewhere such a blob may be a button
    (a navigation bar's dark home button). ``unlit``: the screen's darkest grey level (a low
    percentile)."""
    x0, y0, x1, y1 = (int(v) for v in box)
    bw, bh = x1 - x0, y1 - y0
    h, w = grey.shape
    round_hole = 0.75 <= bw / max(bh, 1) <= 1.33 and min(bw, bh) >= 6
    by_camera = y1 <= 0.08 * h or (w > h and (x1 <= 0.08 * w or x0 >= 0.92 * w))
    wide = bw > 1.5 * bh and y1 <= 0.1 * h
    if not ((by_camera and round_hole) or wide):
        return False
    ring = _surround(grey, (x0, y0, x1, y1), 2, 6)
    if ring.size == 0:
        return False
    patch = grey[y0:y1, x0:x1].astype(np.float64)
    centre = float(np.median(patch[bh // 4 : bh - bh // 4, bw // 4 : bw - bw // 4]))
    surround = float(np.median(ring))
    if centre > unlit + 20 or surround - centre < 15:
        return False
    unlit_px = patch < (centre + surround) / 2
    # a notch hangs from the middle of the edge, but its box may reach past it along the bars'
    # boundary the edge detector joined to it: the notch is the widest run of mostly unlit columns
    # (a dark chip beside it in the box is not of it)
    steps = np.flatnonzero(
        np.diff(np.concatenate([[0], (unlit_px.mean(axis=0) >= 0.5).astype(np.int8), [0]]))
    )
    starts, ends = steps[::2], steps[1::2]
    widest = int(np.argmax(ends - starts)) if len(starts) else -1
    notch = wide and widest >= 0 and abs(x0 + (starts[widest] + ends[widest]) / 2 - w / 2) <= 0.05 * w
    if not ((by_camera and round_hole) or notch):
        return False
    if notch:
        unlit_px = unlit_px[:, starts[widest] : ends[widest]]
    dark = float(unlit_px.mean())
    # a disc fills pi/4 of its box; a notch's rounded corners leave less of its box bright
    return 0.6 <= dark <= (0.92 if round_hole and not notch else 0.98)


def _surround_sides(grey: NDArray[np.uint8], box: Box, near: int, far: int) -> list[NDArray[np.uint8]]:
    """The strips from ``near`` to ``far`` px outside ``box`` above, below, left and right of it
    (empty where the screen ends)."""
    x0, y0, x1, y1 = box
    return [
        grey[max(0, y0 - far) : max(0, y0 - near), x0:x1],
        grey[y1 + near : y1 + far, x0:x1],
        grey[y0:y1, max(0, x0 - far) : max(0, x0 - near)],
        grey[y0:y1, x1 + near : x1 + far],
    ]


def _surround(grey: NDArray[np.uint8], box: Box, near: int, far: int) -> NDArray[np.uint8]:
    """The pixels from ``near`` to ``far`` px outside ``box``, along its four sides."""
    return np.concatenate([side.ravel() for side in _surround_sides(grey, box, near, far)])


def _is_faint(grey: NDArray[np.uint8], box: Box, min_contrast: float) -> bool:
    """What hardly stands out of what is around it (the camera's noise in a dark theme, shading on
    the arm): under 2 % of the box and its rim (an outline's contour may be its inner edge) differ
    from the surround beyond by ``min_contrast`` grey levels."""
    h, w = grey.shape
    x0, y0, x1, y1 = max(0, box[0] - 2), max(0, box[1] - 2), min(w, box[2] + 2), min(h, box[3] + 2)
    ring = _surround(grey, (x0, y0, x1, y1), 1, 5)
    if y1 <= y0 or x1 <= x0 or ring.size == 0:
        return False
    around = int(np.median(ring))
    differs = np.abs(grey[y0:y1, x0:x1].astype(np.int16) - around) >= min_contrast
    return float(differs.mean()) < 0.02


DOT_PLAIN = 4.0  # grey levels: the median deviation of a plain surround (a bar's fill, the camera's grain)


def _is_dot(grey: NDArray[np.uint8], box: ScreenBox, min_contrast: float) -> bool:
    """A widget too small to tell from the camera's grain by its size alone (an app bar's dot of an
    icon) tells by its contrast: it stands out of a plain surround by three times what a widget
    must (grain and shading stand out by less than once that)."""
    h, w = grey.shape
    x0, y0, x1, y1 = _pixels(box, (w, h))
    if y1 <= y0 or x1 <= x0:
        return False
    ring = _surround(grey, (x0, y0, x1, y1), 3, 8).astype(np.float64)
    if ring.size == 0:
        return False
    around = float(np.median(ring))
    # plain: most of it (its blur's halo and a bar's edge nearby aside) within the grain of its level
    if float(np.median(np.abs(ring - around))) > DOT_PLAIN:
        return False
    return float(np.abs(grey[y0:y1, x0:x1].astype(np.float64) - around).max()) >= 3 * min_contrast


def _is_hairline(grey: NDArray[np.uint8], box: Box) -> bool:
    """A long, thin line, level or upright, the same all along (a list's divider, a card's or a
    bar's edge, a straight edge of the arm), not a widget: text or a slider's knob make it differ
    along its length. Its pieces may have been joined as an unread text (see join_unread_text)."""
    x0, y0, x1, y1 = box
    patch = grey[y0:y1, x0:x1].astype(np.float64)
    if y1 - y0 > x1 - x0:
        patch = patch.T  # upright: along its columns
    length, width = patch.shape[1], patch.shape[0]
    if length < 6 * width or width > 0.025 * min(grey.shape):
        return False
    margin = length // 10  # its ends may round off
    patch = patch[:, margin : length - margin]
    across = patch.mean(axis=1)
    contrast = float(across.max() - across.min())
    if contrast < 1:
        return True
    along = patch.mean(axis=0)
    return float(np.percentile(along, 95) - np.percentile(along, 5)) < 0.4 * contrast


SLANT_BOX = 1.3  # a slanting contour's bounding box over its least rectangle, at least


def _long_slant(contour: NDArray[np.integer[Any] | np.floating[Any]]) -> bool:
    """A long, thin, slanting contour. A screen's layout is drawn square to the screen; the arm
    reaching over it is not, and its outline and stripes are no widgets. A level box whose outline
    broke at two opposite corners has a tilted least rectangle too, but one hardly smaller than its
    upright bounding box: slanting 12 degrees or more, a band 3:1 has a box 1.6 times its area."""
    (_, _), (a, b), angle = cv2.minAreaRect(contour)
    tilt = abs(angle) % 90
    _, _, width, height = cv2.boundingRect(contour)
    return bool(
        max(a, b) > 3 * max(min(a, b), 1.0) and 12 <= tilt <= 78 and width * height >= SLANT_BOX * a * b
    )


OUTLINE_DEPTH = 3.5  # grey levels a drawn outline lies under its surround, averaged along it
OUTLINE_SIDE = (0.6, 0.85)  # share of each side the runs cover: on every side, and on average


def outlined_boxes(grey: NDArray[np.uint8]) -> Boxes:
    """Boxes drawn as a thin dark line on a light fill and a light background, as a light theme
    draws a text field. Canny's thresholds follow the screen's strongest edges (a filled button's),
    and such a line, a few levels deep once the camera blurred it, is under them. Its depth under
    what lies either side (a black-hat), averaged along rows and along columns (where the camera's
    grain averages out and a line does not), opened to straight runs along each axis; a box whose
    four sides those runs follow along most of their length."""
    h, w = grey.shape
    width = max(5, round(0.005 * max(h, w))) * 2 - 1  # wider than a blurred 1-px line
    hat = cv2.morphologyEx(grey, cv2.MORPH_BLACKHAT, np.ones((width, width), np.uint8)).astype(np.float32)
    level = (cv2.blur(hat, (15, 1)) >= OUTLINE_DEPTH).astype(np.uint8)
    upright = (cv2.blur(hat, (1, 9)) >= OUTLINE_DEPTH).astype(np.uint8)
    min_width, min_height = max(8, w // 8), max(6, h // 60)
    runs = cv2.bitwise_or(
        cv2.morphologyEx(level, cv2.MORPH_OPEN, np.ones((1, min_width), np.uint8)),
        cv2.morphologyEx(upright, cv2.MORPH_OPEN, np.ones((min_height, 1), np.uint8)),
    )
    runs = cv2.dilate(runs, np.ones((3, 3), np.uint8))
    rim = width - 1  # the dark bezel's blur along the screen's edge is such a line all round
    runs[:rim] = 0
    runs[-rim:] = 0
    runs[:, :rim] = 0
    runs[:, -rim:] = 0
    contours, _ = cv2.findContours(runs, cv2.RETR_LIST, cv2.CHAIN_APPROX_SIMPLE)
    found = []
    for contour in contours:
        x, y, bw, bh = cv2.boundingRect(contour)
        if bw < min_width or bh < min_height or bw * bh > 0.3 * w * h or bw >= 0.96 * w:
            continue  # too small, or a panel or a bar across the screen (containers, not fields)
        patch = runs[y : y + bh, x : x + bw] > 0
        band = 5  # px inside the box's border a side's line may wander (a rounded corner, the blur)
        shares = [
            float(patch[:band].any(axis=0).mean()),
            float(patch[-band:].any(axis=0).mean()),
            float(patch[:, :band].any(axis=1).mean()),
            float(patch[:, -band:].any(axis=1).mean()),
        ]
        if min(shares) >= OUTLINE_SIDE[0] and float(np.mean(shares)) >= OUTLINE_SIDE[1]:
            found.append((x, y, x + bw, y + bh))
    return np.array(found, np.int64).reshape(-1, 4)


# ---------------------------------------------------------------------------------------------- text


def ink_box(screen: BgrImage, box: Box) -> Box:
    """A text box shrunk to its ink. The OCR detector pads the boxes it finds (about half a line
    height on every side): the widget is what is drawn. Ink is what differs from the box's median by
    more than half the strongest difference in it (the edge of a soft stroke sits halfway); the box
    is kept as it is where too little stands out to tell. The screen's bezel is no ink."""
    h, w = screen.shape[:2]
    x0, y0, x1, y1 = box
    x0, y0 = max(BEZEL_PX, x0), max(BEZEL_PX, y0)
    x1, y1 = min(w - BEZEL_PX, x1), min(h - BEZEL_PX, y1)
    patch = screen[y0:y1, x0:x1]
    if patch.shape[0] < 4 or patch.shape[1] < 4:
        return box
    grey = cv2.cvtColor(patch, cv2.COLOR_BGR2GRAY).astype(np.int16)
    difference = np.abs(grey - int(np.median(grey)))  # a text's ink covers less than half its box
    strongest = int(np.percentile(difference, 99))
    if strongest < 40:
        return box
    ink = _without_edge_bands(difference > strongest // 2)
    # a bar's edge caught in the box may differ from it twice as much as the glyphs do, and leave
    # a speck of them: with the bar's rows left out, the glyphs are ink against what differs most
    # among them
    band = (difference > strongest // 2) & ~ink
    bar_rows, bar_cols = band.mean(axis=1) >= 0.6, band.mean(axis=0) >= 0.6
    inner = grey[~bar_rows][:, ~bar_cols]
    if inner.size and (bar_rows.any() or bar_cols.any()) and ink.sum() < 0.05 * inner.size:
        apart = np.abs(grey - int(np.median(inner)))
        glyphs = int(np.percentile(apart[~bar_rows][:, ~bar_cols], 99))
        if 40 <= glyphs < 0.8 * strongest:
            ink = (apart > glyphs // 2) & ~bar_rows[:, None] & ~bar_cols[None, :]
            # a blurred bar's edge ramps to it over a few rows, each mostly ink at the glyphs'
            # threshold: those rows are the bar's, not glyphs
            kept_rows, kept_cols = np.flatnonzero(~bar_rows), np.flatnonzero(~bar_cols)
            inside = np.s_[kept_rows[0] : kept_rows[-1] + 1, kept_cols[0] : kept_cols[-1] + 1]
            ink[inside] = _without_edge_bands(ink[inside])
    rows, cols = np.nonzero(ink)
    if len(rows) == 0:
        return box
    return x0 + int(cols.min()), y0 + int(rows.min()), x0 + int(cols.max()) + 1, y0 + int(rows.max()) + 1


def _without_edge_bands(ink: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """``ink`` without the rows and columns along its edges that are mostly ink: glyphs do not span
    a box, the screen's edge or a bar's edge caught in it (a status bar's text) does. Mostly, not
    nearly all: a soft, blurred edge is ink only along part of a row (0.9 loses 5 of the bench's
    185 status texts)."""
    ink = ink.copy()
    for _ in range(2):  # rows, then (transposed) columns
        for order in (range(ink.shape[0]), range(ink.shape[0] - 1, -1, -1)):
            for r in order:
                if ink[r].mean() < 0.6:
                    break
                ink[r] = False
        ink = ink.T
    return ink


# ---------------------------------------------------------------------------------------------- merging


@dataclass(frozen=True, slots=True)
class _Raw:
    box: Box
    text: str
    confidence: float
    has_frame: bool  # a non-text outline/fill around it
    unread: bool = False  # pieces of one line of text the OCR could not read, joined


def _overlap_fraction(inner: NDArray[np.int64], outer: NDArray[np.int64]) -> NDArray[np.float64]:
    """``F[i, j]``: share of inner box i's area that lies in outer box j."""
    ix = np.maximum(
        0, np.minimum(inner[:, None, 2], outer[None, :, 2]) - np.maximum(inner[:, None, 0], outer[None, :, 0])
    )
    iy = np.maximum(
        0, np.minimum(inner[:, None, 3], outer[None, :, 3]) - np.maximum(inner[:, None, 1], outer[None, :, 1])
    )
    return np.asarray(ix * iy / np.maximum(box_areas(inner)[:, None], 1.0), dtype=np.float64)


def merge_text_and_boxes(
    lines: list[TextLine], boxes: Boxes, size: tuple[int, int], config: WidgetConfig
) -> list[_Raw]:
    """One widget per text (framed by the smallest widget-sized box around it, if any) plus every
    non-text box that holds no text and is not a glyph of one."""
    w, h = size
    text_boxes = _lone_characters_to_glyphs(lines, boxes)
    n_boxes = len(boxes)
    areas = box_areas(boxes) if n_boxes else np.zeros(0)
    holds_box = containment(boxes)  # [i, j]: box j lies in box i
    widget_sized = areas <= config.container_fraction * w * h
    used_box = np.zeros(n_boxes, bool)
    raws: list[_Raw] = []
    if len(text_boxes) and n_boxes:
        text_in_box = _overlap_fraction(text_boxes, boxes)  # texts x boxes
        # glyphs and underlines of a text are not widgets of their own
        pad = np.maximum(2, (text_boxes[:, 3] - text_boxes[:, 1]) // 5)[:, None]
        padded = text_boxes + np.hstack([-pad, -pad, pad, pad])
        glyph = (_overlap_fraction(boxes, padded) > 0.6).any(axis=1)
        held = text_in_box > 0.8
        framing = widget_sized & ~glyph & _holds_one_row(held, text_boxes)
        framed: dict[int, list[int]] = {}  # box -> the texts it frames
        for i in range(len(lines)):
            holders = np.flatnonzero(held[i] & framing)
            if len(holders):
                framed.setdefault(int(holders[np.argmin(areas[holders])]), []).append(i)
        frame_of = {members[0]: j for j, members in framed.items()}
        in_frame = {i for members in framed.values() for i in members}
        for i, line in enumerate(lines):
            if i in frame_of:
                j = frame_of[i]
                used_box[j] = True
                x0, y0, x1, y1 = (int(v) for v in boxes[j])
                members = sorted(framed[j], key=lambda k: lines[k].box[0])
                text = " ".join(lines[k].text for k in members)
                confidence = min(lines[k].confidence for k in members)
                raws.append(_Raw((x0, y0, x1, y1), text, confidence, True))
            elif i not in in_frame:
                x0, y0, x1, y1 = (int(v) for v in text_boxes[i])
                raws.append(_Raw((x0, y0, x1, y1), line.text, line.confidence, False))
        # the outer edge of a framing outline goes with the text (a text field's border gives two
        # contours), and so does whatever lies inside either (a button's shading)
        absorbed = np.zeros(n_boxes, bool)
        if used_box.any():
            outer_edge = holds_box[:, used_box] & (areas[used_box][None, :] >= 0.7 * areas[:, None])
            frame = used_box | outer_edge.any(axis=1)
            absorbed = frame | holds_box[frame].any(axis=0)
        keep = ~used_box & ~glyph & ~absorbed
    else:
        raws.extend(_Raw(t.box, t.text, t.confidence, False) for t in lines)
        keep = np.ones(n_boxes, bool)
    candidates = boxes[keep]
    if len(candidates):
        # parts mostly inside a larger widget-sized box (a switch's knob, an icon's strokes) belong to it
        inside = holds_box[np.ix_(keep, keep)]
        cand_areas = areas[keep]
        part_of = (_overlap_fraction(candidates, candidates).T > 0.6) & (
            cand_areas[:, None] > cand_areas[None, :]
        )
        small_parent = part_of & (cand_areas[:, None] <= config.container_fraction * w * h)
        is_part = small_parent.any(axis=0)
        # containers (cards, list panels) are not widgets: the widgets they hold spread across them,
        # where an image card's icon, one box or its strokes', sits in its middle
        texts_in = _overlap_fraction(text_boxes, candidates) > 0.8  # texts x candidates
        large = cand_areas > config.container_fraction * w * h
        container = np.zeros(len(candidates), bool)
        for c in np.flatnonzero(large):
            held_boxes = np.vstack([candidates[inside[c] & ~is_part], text_boxes[texts_in[:, c]]])
            container[c] = _spread_over(held_boxes, candidates[c], config.closing_px + 1)
        # and what lies in a large box that is no container is part of that one widget (an image
        # card's icon)
        is_part |= (part_of & (large & ~container)[:, None]).any(axis=0)
        for box in candidates[~is_part & ~container]:
            x0, y0, x1, y1 = (int(v) for v in box)
            raws.append(_Raw((x0, y0, x1, y1), "", 1.0, True))
    return raws


SPREAD = 0.5  # of a container's width or height: what it holds spans it (an image's icon does not)


def _spread_over(members: Boxes, box: NDArray[np.int64], inset: int) -> bool:
    """Whether two or more ``members`` lie ``inset`` px or more inside ``box`` and, together, span
    half its width or height: the widgets of a panel do, an image's icon does not. What lies closer
    is its own outline, broken where it is faint."""
    x0, y0, x1, y1 = (int(v) for v in box)
    members = members[
        (members[:, 0] >= x0 + inset)
        & (members[:, 1] >= y0 + inset)
        & (members[:, 2] <= x1 - inset)
        & (members[:, 3] <= y1 - inset)
    ]
    if len(members) < 2:
        return False
    mx0, my0, mx1, my1 = _enclosing(members)
    return bool(mx1 - mx0 >= SPREAD * (x1 - x0) or my1 - my0 >= SPREAD * (y1 - y0))


def _lone_characters_to_glyphs(lines: list[TextLine], boxes: Boxes) -> Boxes:
    """The texts' boxes, a lone character's wider than tall shrunk to the non-text boxes in it: the
    OCR reads an icon as a letter ("山" for a bar chart) and boxes it with the gap beside it, as wide
    as a word, while the edge detector outlines the icon itself."""
    text_boxes = np.array([t.box for t in lines], np.int64).reshape(-1, 4)
    for i, line in enumerate(lines):
        x0, y0, x1, y1 = line.box
        if len(line.text.strip()) != 1 or x1 - x0 <= 1.5 * (y1 - y0) or not len(boxes):
            continue
        inside = boxes[_overlap_fraction(boxes, text_boxes[i : i + 1])[:, 0] > 0.9]
        if len(inside):
            text_boxes[i] = _enclosing(inside)
    return text_boxes


def _holds_one_row(held: NDArray[np.bool_], text_boxes: Boxes) -> NDArray[np.bool_]:
    """Per box: whether the texts it holds (``held[text, box]``) are one, or a row of them side by
    side (a button's icon read as "+" and its label): it frames them as one widget. Texts one over
    another are a card's or a list's, each its own widget."""
    out = np.zeros(held.shape[1], bool)
    for j in range(held.shape[1]):
        inside = text_boxes[held[:, j]]
        if len(inside) == 1:
            out[j] = True
        elif len(inside) > 1:
            heights = inside[:, 3] - inside[:, 1]
            out[j] = bool(inside[:, 3].min() - inside[:, 1].max() >= 0.5 * heights.min())
    return out


STATUS_BAR = 0.05  # of the screen's height: the band at its top where the status icons are
STATUS_GAP = 1.6  # of a status text's height: a glyph lost between two of its pieces leaves this gap


def join_unread_text(raws: list[_Raw], size: tuple[int, int]) -> list[_Raw]:
    """Text the OCR could not read reaches the edge detector as pieces (a word or a few letters
    each, where the gaps between them are wider than the closing): the pieces of one line, of one
    height and a word's gap apart, are one text widget."""
    w, h = size
    max_height = 0.065 * min(w, h)
    pieces = [i for i, r in enumerate(raws) if not r.text and 0 < r.box[3] - r.box[1] <= max_height]
    pieces.sort(key=lambda i: raws[i].box[0])

    def joinable(a: Box, b: Box) -> bool:  # b starts right of a's start
        ha, hb = a[3] - a[1], b[3] - b[1]
        gap = b[0] - a[2]
        overlap = min(a[3], b[3]) - max(a[1], b[1])
        # the status bar's clock and battery level lose thin glyphs between their pieces (the 7 of
        # "87%"): a lost glyph's gap apart, they are still one text
        widest = STATUS_GAP if max(a[3], b[3]) <= STATUS_BAR * h else 0.8
        return (
            -2 <= gap <= widest * max(ha, hb)
            and overlap >= 0.6 * min(ha, hb)
            and max(ha, hb) <= 2 * min(ha, hb)
        )

    pairs = (
        (i, j) for k, i in enumerate(pieces) for j in pieces[k + 1 :] if joinable(raws[i].box, raws[j].box)
    )
    lines = [m for m in _groups(pieces, pairs) if len(m) > 1]
    joined = {i for m in lines for i in m}
    out = [r for i, r in enumerate(raws) if i not in joined]
    for m in lines:
        x0, y0, x1, y1 = (int(v) for v in _enclosing(np.array([raws[i].box for i in m])))
        out.append(_Raw((x0, y0, x1, y1), "", 1.0, False, unread=True))
    return out


STROKE_GAP = 0.08  # of the larger piece's height (side by side) or width (stacked): one drawing's gap
STROKE_SIDE = 0.03  # of the screen's shorter side: a piece of a drawing is no smaller than this
STROKES_AREA = 0.02  # of the screen's area: what they make together is an icon, not a row or a card


def join_icon_strokes(raws: list[_Raw], size: tuple[int, int]) -> list[_Raw]:
    """One icon the edge detector boxed in pieces (a bar chart's two bars, a switch's track and its
    knob, an ellipse whose blurred outline broke in two): shapes with no text, each sizeable, side by
    side or stacked over at least half the smaller one's extent, overlapping or with a gap of a few
    percent of their size between them, and together no larger than an icon, are one shape."""
    w, h = size
    shapes = [i for i, r in enumerate(raws) if not r.text and not r.unread]
    smallest, largest = STROKE_SIDE * min(w, h), STROKES_AREA * w * h

    def joinable(a: Box, b: Box) -> bool:
        (wa, ha), (wb, hb) = (a[2] - a[0], a[3] - a[1]), (b[2] - b[0], b[3] - b[1])
        union = (max(a[2], b[2]) - min(a[0], b[0])) * (max(a[3], b[3]) - min(a[1], b[1]))
        if min(wa, ha, wb, hb) < smallest or union > largest:
            return False
        # how far they overlap across and down (negative: the gap between them)
        over_x, over_y = min(a[2], b[2]) - max(a[0], b[0]), min(a[3], b[3]) - max(a[1], b[1])
        side_by_side = -over_x <= STROKE_GAP * max(ha, hb) and over_y >= 0.5 * min(ha, hb)
        stacked = -over_y <= STROKE_GAP * max(wa, wb) and over_x >= 0.5 * min(wa, wb)
        return side_by_side or stacked

    pairs = (
        (i, j) for k, i in enumerate(shapes) for j in shapes[k + 1 :] if joinable(raws[i].box, raws[j].box)
    )
    groups = [m for m in _groups(shapes, pairs) if len(m) > 1]
    # pairs chain: what a chain of them makes together must be an icon too
    icons = [(m, _enclosing(np.array([raws[i].box for i in m]))) for m in groups]
    icons = [(m, box) for m, box in icons if box_areas(box[None])[0] <= largest]
    joined = {i for m, _ in icons for i in m}
    out = [r for i, r in enumerate(raws) if i not in joined]
    for m, box in icons:
        x0, y0, x1, y1 = (int(v) for v in box)
        out.append(_Raw((x0, y0, x1, y1), "", 1.0, any(raws[i].has_frame for i in m)))
    return out


# ---------------------------------------------------------------------------------------------- kinds


# of the screen's height: a slider's track with its knob is thinner (on an HMI 27 of 569 px, 0.047); an
# empty input field (0.054 on an HMI) and a full-width button (0.06) are not
SLIDER_HEIGHT = 0.05


def guess_kind(
    screen: BgrImage,
    raw: _Raw,
    keyboard_rows: bool,
    labels: Boxes | None = None,
    unread_labels: Boxes | None = None,
) -> WidgetKind:
    """The widget kind from appearance: fill, outline, shape, texture, text; ``labels``: the boxes of
    the texts read, ``unread_labels``: of lines the OCR could not read (for a checkbox's label)."""
    h, w = screen.shape[:2]
    x0, y0, x1, y1 = raw.box
    bw, bh = max(1, x1 - x0), max(1, y1 - y0)
    aspect = bw / bh
    if keyboard_rows and raw.text and len(raw.text.strip()) <= 2 and bh < 0.09 * h:
        return WidgetKind.KEY
    if raw.unread:
        return WidgetKind.TEXT
    patch = screen[y0:y1, x0:x1]
    if patch.size == 0:
        return WidgetKind.TEXT if raw.text else WidgetKind.BUTTON
    hsv = cv2.cvtColor(patch, cv2.COLOR_BGR2HSV)
    border = max(1, min(bw, bh) // 6)
    core = hsv[border : -border or None, border : -border or None] if min(bw, bh) > 4 * border else hsv
    # the surroundings: a ring from 3 to 10 px outside the box (clear of its own outline)
    ring_y0, ring_y1 = max(0, y0 - 10), min(h, y1 + 10)
    ring_x0, ring_x1 = max(0, x0 - 10), min(w, x1 + 10)
    around_img = cv2.cvtColor(screen[ring_y0:ring_y1, ring_x0:ring_x1], cv2.COLOR_BGR2HSV)
    outside = np.ones(around_img.shape[:2], bool)
    outside[max(0, y0 - 3 - ring_y0) : y1 + 3 - ring_y0, max(0, x0 - 3 - ring_x0) : x1 + 3 - ring_x0] = False
    around = (
        around_img[outside].astype(np.float64)
        if outside.any()
        else around_img.reshape(-1, 3).astype(np.float64)
    )
    background = np.median(around, axis=0)
    core_px = core.reshape(-1, 3).astype(np.float64)
    fill = np.median(core_px, axis=0)
    filled = bool(abs(fill[2] - background[2]) > 25 or (fill[1] > 80 and abs(fill[1] - background[1]) > 40))
    texture = float(np.std(core_px[:, 2]))
    if raw.text:
        if not raw.has_frame:
            return WidgetKind.TEXT
        if filled:
            return WidgetKind.BUTTON
        if aspect > 2.5:
            return WidgetKind.INPUT  # an outlined, mostly empty field holding a hint or a value
        return WidgetKind.BUTTON
    if aspect > 6 and bh < SLIDER_HEIGHT * h:
        return WidgetKind.SLIDER
    if 1.3 <= aspect <= 2.8 and 0.018 * h <= bh < 0.08 * h:  # an HMI's toggle is 7 % of its height
        return WidgetKind.SWITCH
    if (
        0.8 <= aspect <= 1.25
        and bw < 0.14 * w  # an HMI's layout on a phone: 13 % of its width
        and y0 > STATUS_BAR * h  # a status bar's outlined icons (a battery) are no checkboxes
        and _is_checkbox(screen, raw.box)
        and _has_label_beside(raw.box, labels, w, unread_labels)
    ):
        return WidgetKind.SWITCH
    if texture > 25 and bw * bh > 0.01 * w * h:
        return WidgetKind.IMAGE
    if aspect > 2.5 and not filled:
        return WidgetKind.INPUT
    return WidgetKind.BUTTON


def _has_label_beside(box: Box, labels: Boxes | None, width: int, unread: Boxes | None = None) -> bool:
    """A checkbox sits on the row of its label: before it, close, or at the row's end, up to 0.9 of
    the screen's ``width`` right of it (as attach_labels joins them); an icon usually does not. An
    ``unread`` label (a line the OCR could not read) counts only with the checkbox at the row's end,
    the two centred on each other."""
    x0, y0, x1, y1 = box
    size = x1 - x0

    def on_row(found: Boxes, close_after: bool) -> bool:
        same_row = (np.minimum(found[:, 3], y1) - np.maximum(found[:, 1], y0)) > 0.5 * (y1 - y0)
        after = close_after & (found[:, 0] >= x1) & (found[:, 0] - x1 < 3 * size)
        # far from it only on its very row: centred on each other (not the caption of the tab beside)
        centred = (np.abs(found[:, 1] + found[:, 3] - y0 - y1) / 2 < 0.25 * (y1 - y0)) & (
            (found[:, 3] - found[:, 1]) <= 2 * (y1 - y0)
        )
        before = (found[:, 2] <= x0) & (x0 - found[:, 2] < 0.9 * width) & centred
        return bool((same_row & (after | before)).any())

    return any(
        found is not None and len(found) and on_row(found, close_after)
        for found, close_after in ((labels, True), (unread, False))
    )


# what OCR reads a lone icon as: a square or a circle (口, □, O), an arrow or a chevron (a back
# button's ←), a check mark, a close cross, a menu's bars (☰)
_ICON_GLYPHS = frozenset("□口○〇◯OoD0■●←→↑↓‹›<>«»✓✔✕×☰≡")


def is_icon_glyph(text: str) -> bool:
    """A lone character OCR read from an icon: that is an icon, not text."""
    stripped = text.strip()
    return len(stripped) == 1 and stripped in _ICON_GLYPHS


def _is_checkbox(screen: BgrImage, box: Box) -> bool:
    """A square with a clear outline and a plain centre (or a tick) is a checkbox. The outline is
    the ring, of the box's outermost 2 px and the 2 px around it, that differs most from the
    centre (a contour may run along the outline's inner edge)."""
    h, w = screen.shape[:2]
    x0, y0, x1, y1 = max(0, box[0] - 2), max(0, box[1] - 2), min(w, box[2] + 2), min(h, box[3] + 2)
    grey = cv2.cvtColor(screen[y0:y1, x0:x1], cv2.COLOR_BGR2GRAY).astype(np.float64)
    centre = grey[
        grey.shape[0] // 4 : -grey.shape[0] // 4 or None, grey.shape[1] // 4 : -grey.shape[1] // 4 or None
    ]
    if not centre.size or min(grey.shape) < 9:
        return False
    rings = [
        np.concatenate(
            [
                grey[k, k : -k or None],
                grey[-1 - k, k : -k or None],
                grey[k : -k or None, k],
                grey[k : -k or None, -1 - k],
            ]
        )
        for k in range(max(4, min(grey.shape) // 4))
    ]
    return max(abs(float(r.mean()) - float(centre.mean())) for r in rings) > 22


KEY_PITCH = 0.06  # of the screen width: letters this far apart are a keyboard's keys, not a word


def split_key_rows(lines: list[TextLine], size: tuple[int, int]) -> list[TextLine]:
    """A row of a soft keyboard read as one text ("qwertyuiop", "1 2 3 4 5", "n m") becomes one text
    per key: in the lower part of the screen, characters spaced as widely as keys (a word's letters
    are a few times closer)."""
    w, h = size
    out: list[TextLine] = []
    for line in lines:
        chars = [c for c in line.text if not c.isspace()]
        x0, y0, x1, y1 = line.box
        spaced_pair = len(chars) == 2 and len(line.text.split()) == 2  # "5 6", "n m"; not "OK"
        if (len(chars) < 3 and not spaced_pair) or y0 <= 0.45 * h or (x1 - x0) / len(chars) < KEY_PITCH * w:
            out.append(line)
            continue
        singles = [word for word in line.words if len(word.text.strip()) == 1]
        if len(singles) == len(chars) == len(line.words):  # the engine boxed each key: keep its boxes
            keys = [(word.text.strip(), word.box) for word in singles]
        else:  # keys are evenly spaced
            pitch = (x1 - x0) / len(chars)
            keys = [
                (c, (round(x0 + i * pitch), y0, round(x0 + (i + 1) * pitch), y1)) for i, c in enumerate(chars)
            ]
        out.extend(TextLine(c, box, line.confidence, (Word(c, box),)) for c, box in keys)
    return out


def _keyboard_present(lines: list[TextLine], size: tuple[int, int]) -> bool:
    """Many one-letter texts in rows across the lower half of the screen: a soft keyboard."""
    _, h = size
    singles = [t for t in lines if len(t.text.strip()) == 1 and t.box[1] > 0.45 * h]
    return len(singles) >= 10


def _run_end(mask: NDArray[np.bool_], start: int, gap: int) -> int:
    """Where the True entries of ``mask`` from ``start`` on end, bridging gaps up to ``gap``."""
    end = start
    for k in np.flatnonzero(mask[start:]) + start:
        if k - end > gap:
            break
        end = int(k) + 1
    return end


TRACK_CONTRAST = 8.0  # grey levels a slider's unfilled track lies off the row around it, at least
TRACK_GAP = 0.02  # of the screen's width: breaks in a track this short (noise, the knob's rim) are bridged


def slider_track(grey: NDArray[np.uint8], box: Box) -> tuple[int, int]:
    """The x-extent of the slider whose filled part and knob are ``box``: its track goes on past them,
    unfilled, as a line a few levels off the background that the edge detector loses, to where the
    slider ends (where a tap or a slide must reach). A column is track where the box's 3 middle rows
    differ by ``TRACK_CONTRAST`` from the median of the box's rows."""
    x0, y0, x1, y1 = box
    width = grey.shape[1]
    middle = (y0 + y1) // 2
    rows = grey[y0:y1].astype(np.float64)
    track = grey[max(0, middle - 1) : middle + 2].astype(np.float64).mean(axis=0)
    on = np.abs(track - np.median(rows, axis=0)) >= TRACK_CONTRAST
    gap = max(2, round(TRACK_GAP * width)) - 1  # px of no track between two of track
    on[:BEZEL_PX] = on[width - BEZEL_PX :] = False  # the bezel's blur is no track
    left = x0 - _run_end(on[x0 - 1 :: -1] if x0 > 0 else on[:0], 0, gap)
    return left, _run_end(on, x1, gap)


def attach_labels(
    found: list[tuple[WidgetKind, ScreenBox, str, float]], screen_aspect: float
) -> list[tuple[WidgetKind, ScreenBox, str, float]]:
    """A switch or checkbox and the text on its row, left of it, are one widget (a settings row):
    tapping the row toggles it, and the label says what it toggles; the label may be unread (boxed
    by the edge detector as a line). So are a slider and the text (read or not) just above its
    start. ``screen_aspect``: the screen's width / height in px."""
    texts = [i for i, f in enumerate(found) if f[0] is WidgetKind.TEXT]
    lines = {
        i
        for i, (k, b, t, _) in enumerate(found)
        if k is not WidgetKind.TEXT and not t and _unread_line(b, screen_aspect)
    }
    used: set[int] = set()
    out: list[tuple[WidgetKind, ScreenBox, str, float]] = []
    for kind, box, text, confidence in found:
        if kind in (WidgetKind.SWITCH, WidgetKind.SLIDER) and not text:
            best, best_gap = -1, np.inf
            # an unread line is a checkbox's label, centred on its row, or a toggle's at the other
            # end of a settings row with nothing between: squat blobs taken for switches are as
            # often unread captions (a tab bar's), each on the row of the next
            square = 0.8 <= box.width * screen_aspect / max(box.height, 1e-9) <= 1.25
            # a slider's unread label is a line above its track's start (unless it is such a line)
            track = kind is WidgetKind.SLIDER and not _unread_line(box, screen_aspect)
            for i in texts + sorted(lines) if kind is WidgetKind.SWITCH or track else texts:
                label = found[i][1]
                centred = abs(label.center.y - box.center.y) <= 0.25 * box.height
                if (
                    i in lines
                    and kind is WidgetKind.SWITCH
                    and not (centred and (square or _row_ends(found, label, box)))
                ):
                    continue
                gap = _label_gap(kind, box, label)
                if i not in used and gap is not None and gap < best_gap:
                    best, best_gap = i, gap
            if best >= 0:
                used.add(best)
                _, label_box, label_text, label_conf = found[best]
                union = ScreenBox(
                    min(box.x0, label_box.x0),
                    min(box.y0, label_box.y0),
                    max(box.x1, label_box.x1),
                    max(box.y1, label_box.y1),
                )
                out.append((kind, union, label_text, min(confidence, label_conf)))
                continue
        out.append((kind, box, text, confidence))
    return [f for i, f in enumerate(out) if i not in used]  # out[i] stands for found[i]


def _row_ends(
    found: list[tuple[WidgetKind, ScreenBox, str, float]], start: ScreenBox, end: ScreenBox
) -> bool:
    """Whether ``start`` and ``end`` begin and end a row across the screen (within 10 % of its
    sides) with nothing of ``found`` on the row between them."""
    if start.x0 > 0.1 or end.x1 < 0.9:
        return False
    for _, box, _, _ in found:
        if _on_one_row(box, end) and box.x0 >= start.x1 and box.x1 <= end.x0:
            return False
    return True


def _on_one_row(a: ScreenBox, b: ScreenBox) -> bool:
    """``a`` and ``b`` overlap by more than half the lower one's height: on one row of a layout."""
    return _rows_overlap(a.y0, a.y1, b.y0, b.y1)


def _rows_overlap(a0: float, a1: float, b0: float, b1: float) -> bool:
    """Spans ``a0..a1`` and ``b0..b1`` overlap by more than half the shorter one."""
    return min(a1, b1) - max(a0, b0) > 0.5 * min(a1 - a0, b1 - b0)


def _fraction(box: Box, size: tuple[int, int]) -> ScreenBox:
    """A box in screen px as fractions of the screen, clipped to it."""
    w, h = size
    x0, y0, x1, y1 = box
    return ScreenBox(max(0.0, x0 / w), max(0.0, y0 / h), min(1.0, x1 / w), min(1.0, y1 / h))


def _pixels(box: ScreenBox, size: tuple[int, int]) -> Box:
    """``box`` in px of a screen ``size`` (width, height) px, rounded outwards."""
    w, h = size
    return int(box.x0 * w), int(box.y0 * h), int(np.ceil(box.x1 * w)), int(np.ceil(box.y1 * h))


def _unread_line(box: ScreenBox, screen_aspect: float) -> bool:
    """A box shaped like a short line of text: 2 to 12 times as wide as tall (a slider's track is
    longer), under 4 % of the screen's height."""
    aspect = box.width * screen_aspect / max(box.height, 1e-9)
    return 2.0 <= aspect <= 12.0 and box.height < 0.04


def _label_gap(kind: WidgetKind, control: ScreenBox, label: ScreenBox) -> float | None:
    """How far ``label`` is from the switch or slider ``control`` it may name, None if it names
    none: a switch's label is on its row, left of it within 0.9 of the screen's width (or under its
    left end); a slider's is above its start, within a text height."""
    if kind is WidgetKind.SWITCH:
        overlap = min(label.y1, control.y1) - max(label.y0, control.y0)
        gap = control.x0 - label.x1
        if label.x0 < control.x0 and label.x1 <= control.center.x:
            gap = max(gap, 0.0)  # running on under the knob at its left end (an HMI's "Hydraulic pump")
        return gap if overlap > 0.5 * min(label.height, control.height) and 0 <= gap < 0.9 else None
    gap = control.y0 - label.y1
    at_start = abs(label.x0 - control.x0) <= 0.04 and label.x1 <= control.x1  # 0.04 of the width
    return gap if at_start and -0.5 * label.height <= gap < label.height else None


# icon heights: how far below a glyph its caption may be where the glyph's tile (a launcher icon's,
# a tab's) is too faint for the edge detector, which then sees the glyph alone
FAR_CAPTION_GAP = 3.0


def attach_captions(
    found: list[tuple[WidgetKind, ScreenBox, str, float]], screen_aspect: float
) -> list[tuple[WidgetKind, ScreenBox, str, float]]:
    """An icon and the caption centred just below it are one widget (a tab, a launcher icon): a tap on
    either does the same, and the caption says what. The caption may be unread (tiny text is boxed by
    the edge detector as a wide, short blob). ``screen_aspect``: the screen's width / height in px."""
    icons = [i for i, (k, b, t, _) in enumerate(found) if _is_icon(k, b, t, screen_aspect)]
    rows = {
        i: [
            k
            for k in icons
            if min(found[k][1].y1, found[i][1].y1) - max(found[k][1].y0, found[i][1].y0)
            > 0.5 * found[i][1].height
        ]
        for i in icons
    }
    # an unread caption far below is an icon's only on a row of icons (a tab bar's), each captioned
    captioned = {
        i
        for i in icons
        if _caption_of(found, i, set(), FAR_CAPTION_GAP, screen_aspect, len(rows[i]) > 1) >= 0
    }
    used: set[int] = set()
    out: list[tuple[WidgetKind, ScreenBox, str, float]] = []
    for i in icons:
        if i in used:
            continue
        icon, confidence = found[i][1], found[i][3]
        # a caption sits within an icon's height below it, or further below a glyph on a tile the
        # edge detector did not see, as long as every icon on its row has one (a launcher's row, a
        # tab bar; not a keyboard's row of keys over the next row's)
        row = rows[i]
        reach = FAR_CAPTION_GAP if set(row) <= captioned else 1.0
        best = _caption_of(found, i, used, reach, screen_aspect, len(row) > 1)
        if best >= 0:
            used.update((i, best))
            _, caption, c_text, c_conf = found[best]
            union = ScreenBox(
                min(icon.x0, caption.x0), icon.y0, max(icon.x1, caption.x1), max(icon.y1, caption.y1)
            )
            out.append((WidgetKind.BUTTON, union, c_text, min(confidence, c_conf)))
    return out + [f for i, f in enumerate(found) if i not in used]


def _caption_of(
    found: list[tuple[WidgetKind, ScreenBox, str, float]],
    icon: int,
    used: set[int],
    reach: float,
    screen_aspect: float,
    unread_far: bool,
) -> int:
    """The index of the caption nearest below ``found[icon]``, within ``reach`` icon heights of it (a
    caption further than one height away is read text or, if ``unread_far``, an unread line), or
    -1."""
    box = found[icon][1]
    best, best_gap = -1, reach
    size = max(box.width, box.height / screen_aspect)  # a thin glyph's box is off its centre
    for j, (c_kind, caption, c_text, _) in enumerate(found):
        if j == icon or j in used or c_kind is WidgetKind.KEY:
            continue
        gap = (caption.y0 - box.y1) / box.height
        centred = abs((caption.x0 + caption.x1) - (box.x0 + box.x1)) / 2 <= 0.5 * size
        caption_like = (
            caption.height <= 1.6 * box.height
            and caption.width <= 8 * box.width
            and (bool(c_text) or caption.width * screen_aspect > 1.5 * caption.height)
            and (
                gap < 1.0
                or sum(ch.isalnum() for ch in c_text) >= 2
                or (unread_far and not c_text and _unread_line(caption, screen_aspect))
            )
        )
        if -0.3 <= gap < best_gap and centred and caption_like and (gap < 1.0 or _alone(found, icon, j)):
            best, best_gap = j, gap
    return best


def _alone(found: list[tuple[WidgetKind, ScreenBox, str, float]], icon: int, caption: int) -> bool:
    """Nothing lies between ``found[icon]`` and the caption far below it, nor beside the caption on
    its row within its width (the texts of a list, a button under an image)."""
    i_box, c_box = found[icon][1], found[caption][1]
    x0, x1 = min(i_box.x0, c_box.x0), max(i_box.x1, c_box.x1)
    for k, (_, box, _, _) in enumerate(found):
        if k in (icon, caption):
            continue
        between = box.x1 > x0 and box.x0 < x1 and box.y1 > i_box.y1 and box.y0 < c_box.y0
        on_row = min(box.y1, c_box.y1) - max(box.y0, c_box.y0) > 0.5 * c_box.height
        beside = on_row and box.x0 < c_box.x1 + c_box.width and box.x1 > c_box.x0 - c_box.width
        if between or beside:
            return False
    return True


# of the screen's area: on the bench's photos (seed 0) a launcher's icon with its caption is 0.035 at most,
# an image card 0.09 (median)
ICON_AREA = 0.05


def _is_icon(kind: WidgetKind, box: ScreenBox, text: str, screen_aspect: float) -> bool:
    """A roughly square shape (a button, an image, a squat blob taken for a switch), or a lone
    character (an icon read as one, a row's number). Not much wider than tall: a list row's title
    and subtitle, boxed as one blob, are 1.6 times as wide and would take the next row's title as
    a caption. No larger than an icon: an image card takes no caption."""
    if (
        box.width * box.height > ICON_AREA
        or not 0.6 <= box.width * screen_aspect / max(box.height, 1e-9) <= 1.5
    ):
        return False
    if kind is WidgetKind.TEXT:
        return len(text.strip()) == 1
    return not text and kind in (WidgetKind.BUTTON, WidgetKind.IMAGE, WidgetKind.SWITCH)


def _cut_across(whole: ScreenBox, cut: ScreenBox) -> bool:
    """``cut`` is shorter than ``whole`` but spans most of its width and no more: the same icon cut
    by a bar drawn over it."""
    slack = 0.1 * whole.width
    return (
        cut.height < whole.height
        and cut.width >= 0.6 * whole.width
        and whole.x0 - slack <= cut.x0
        and cut.x1 <= whole.x1 + slack
    )


def group_list_rows(
    found: list[tuple[WidgetKind, ScreenBox, str, float]], screen_aspect: float
) -> list[tuple[WidgetKind, ScreenBox, str, float]]:
    """A list's rows: icons stacked in a column, each with the texts that follow it on its row (a
    title, its subtitle; read, or only boxed by the edge detector), are one list widget per row: a
    tap anywhere on the row opens it. ``screen_aspect``: the screen's width / height in px."""
    icons = [i for i, (k, b, t, _) in enumerate(found) if _is_icon(k, b, t, screen_aspect)]

    def stacked(a: ScreenBox, b: ScreenBox) -> bool:
        # within twice each other's height (the boxes are of an icon's ink, and one list's icons
        # differ: a round avatar over glyphs half its height, bench seed 1 #126), or one cut short
        # by a bar drawn over it (a list's last row under its tab bar, seed 0 #84)
        aligned = abs(a.center.x - b.center.x) <= 0.5 * a.width
        alike = 0.5 <= b.height / a.height <= 2.0 or _cut_across(a, b) or _cut_across(b, a)
        return aligned and alike and (b.y0 >= a.y1 or a.y0 >= b.y1)

    def right_of(a: ScreenBox, b: ScreenBox) -> bool:
        return a.x0 >= b.x1 and min(a.y1, b.y1) - max(a.y0, b.y0) > 0

    column = [i for i in icons if any(j != i and stacked(found[i][1], found[j][1]) for j in icons)]
    # a column right of another, on its rows (a list's short subtitles, boxed alike), is its text
    heads = [i for i in column if not any(right_of(found[i][1], found[j][1]) for j in column)]
    followers = sorted(
        (j for j, (k, _, _, _) in enumerate(found) if j not in heads and k is not WidgetKind.KEY),
        key=lambda j: found[j][1].x0,
    )
    taken: set[int] = set()
    rows: list[tuple[int, list[int]]] = []
    for i in sorted(heads, key=lambda i: found[i][1].y0):
        icon = found[i][1]
        # as a share of the screen's width, of the largest icon in its column: a list gives every
        # icon the same slot, so a small glyph's title starts as far right as the avatar's
        size = max(
            max(found[k][1].width, found[k][1].height / screen_aspect)
            for k in heads
            if k == i or stacked(icon, found[k][1])
        )
        top, bottom = icon.y0 - 0.5 * icon.height, icon.y1 + 0.5 * icon.height
        reach = icon.x1 + 2 * size  # a row's text starts within about an icon's size of it
        members = []
        for j in followers:
            box = found[j][1]
            on_row = min(box.y1, bottom) - max(box.y0, top) >= 0.8 * box.height
            # a row's texts are lines, wider than tall (a title over its subtitle may be one box,
            # up to twice the icon's height); a captioned icon beside it is a tab, not its text;
            # the letters of an unread subtitle, boxed one by one, are of the row as well
            line = box.width * screen_aspect > box.height and box.height <= 2.5 * icon.height
            letter = not found[j][2] and box.height <= 0.6 * icon.height
            if j not in taken and on_row and (line or letter) and icon.x0 <= box.x0 <= reach:
                members.append(j)
                reach = max(reach, box.x1 + size)
        # a text on the row, read or boxed as a line (wider than tall): not a grid of icons
        if any(found[j][2] or found[j][1].width * screen_aspect > 1.5 * found[j][1].height for j in members):
            rows.append((i, members))
            taken.update(members)
    if len(rows) < 2:
        return found
    grouped: list[tuple[WidgetKind, ScreenBox, str, float]] = []
    for i, members in rows:
        parts = [found[j] for j in [i, *members]]
        union = ScreenBox(
            min(p[1].x0 for p in parts),
            min(p[1].y0 for p in parts),
            max(p[1].x1 for p in parts),
            max(p[1].y1 for p in parts),
        )
        texts = sorted((p for p in parts if p[2]), key=lambda p: (p[1].y0, p[1].x0))
        confidence = min(p[3] for p in parts)
        grouped.append((WidgetKind.LIST, union, " ".join(p[2] for p in texts), confidence))
    used = {i for i, _ in rows} | taken
    return grouped + [f for i, f in enumerate(found) if i not in used]


ROW_INK = 12.0  # grey levels off a row's local background: a dark theme's dim subtitle (15-20), not grain
ROW_LINE_GAP = 0.25  # of a row's height: the gap between its title and its subtitle is narrower


def list_row_extent(grey: NDArray[np.uint8], box: ScreenBox) -> ScreenBox:
    """A list row's box grown over the faint ink that neither OCR read nor the edge detector boxed (a
    dark theme's dim subtitle under its title, longer than it): ink, ``ROW_INK`` off the background
    (the median over four times the row's height around each pixel, where ink is the lesser part): below
    the box with gaps under ``ROW_LINE_GAP`` of its height (the next row lies further), then right
    of it with gaps under its height (between words). A line across the row (a divider) is no ink."""
    h, w = grey.shape
    x0, y0, x1, y1 = _pixels(box, (w, h))
    height = y1 - y0
    if height < 2 or w - x0 < 3:
        return box
    bottom, top = min(h, y1 + (height + 1) // 2), max(0, y0 - 2 * height)
    context = grey[top : min(h, y1 + 2 * height), x0:]
    # the background is smooth: its median is taken at a scale where the row is 8 px high
    scale = max(1, height // 8)
    size = (max(1, context.shape[1] // scale), max(1, context.shape[0] // scale))
    small = cv2.resize(context, size, interpolation=cv2.INTER_AREA)
    median = cv2.medianBlur(np.asarray(small, np.uint8), 4 * (height // scale) + 1)
    background = cv2.resize(median, (context.shape[1], context.shape[0]))[y0 - top : bottom - top]
    ink = np.abs(grey[y0:bottom, x0:].astype(np.int16) - background.astype(np.int16)) >= ROW_INK
    ink[ink.mean(axis=1) > 0.5] = False
    below = _run_end(ink[:, : x1 - x0].sum(axis=1) >= 2, height, max(2, int(ROW_LINE_GAP * height)))
    right = _run_end(ink[:below].sum(axis=0) >= 2, x1 - x0, max(2, height))
    return ScreenBox(box.x0, box.y0, min(1.0, (x0 + right) / w), min(1.0, (y0 + below) / h))


TAB_BAR_TOP = 0.8  # of the screen's height: a tab bar at the screen's foot lies below this
TAB_INK = 18.0  # grey levels off the bar's own colour: a tab's icon or caption
TAB_GAP = 0.03  # of the screen's width: ink this close is one tab's (a caption's letters)
TAB_STACK = 0.04  # of the screen's height: ink this close is one tab's (an HMI's icon 3 % over its caption)
TAB_SIDE = 0.02  # of the screen's width: no tab reaches this close to a side (the bezel's blur does)


def split_tab_bar(
    found: list[tuple[WidgetKind, ScreenBox, str, float]], grey: NDArray[np.uint8]
) -> list[tuple[WidgetKind, ScreenBox, str, float]]:
    """A tab bar at the screen's foot: 3 to 5 evenly spaced clusters of ink side by side on one row,
    each an icon over its caption. Its parts reach the edge detector and the OCR in pieces that
    cross the tabs (unread captions joined along the row, two captions read as one line, a faint
    icon lost, an icon and its caption apart): the row's ink, clustered, gives each tab's extent.
    A row whose pieces are one per cluster already stays as it is, and so does a row with a cluster
    no piece overlaps (ink no detector saw: the arm, a shadow). ``grey``: the screen in grey."""
    h, w = grey.shape
    low = [i for i, f in enumerate(found) if f[1].y0 >= TAB_BAR_TOP and f[0] is not WidgetKind.KEY]
    pairs = ((i, j) for k, i in enumerate(low) for j in low[k + 1 :] if _on_one_row(found[i][1], found[j][1]))
    replaced: set[int] = set()
    tabs: list[tuple[WidgetKind, ScreenBox, str, float]] = []
    for row in _groups(low, pairs):
        y0 = int(min(found[i][1].y0 for i in row) * h)
        y1 = int(np.ceil(max(found[i][1].y1 for i in row) * h))
        clusters = [
            (x0, y0 + t, x1, y0 + b) for x0, t, x1, b in _ink_clusters(grey[y0:y1].astype(np.float32), (w, h))
        ]
        if not 3 <= len(clusters) <= 5:
            continue
        pitch = np.diff([(c[0] + c[2]) / 2 for c in clusters])
        if float(pitch.std()) > 0.1 * float(pitch.mean()):
            continue  # not evenly spaced: no tab bar
        # pieces x clusters: which piece reaches across which cluster
        hits = np.array(
            [[found[i][1].x0 * w < c[2] and found[i][1].x1 * w > c[0] for c in clusters] for i in row]
        )
        if not hits.any(axis=0).all() or ((hits.sum(axis=0) == 1).all() and (hits.sum(axis=1) == 1).all()):
            continue
        for c, across in zip(clusters, hits.T, strict=True):
            box = _fraction(c, (w, h))
            inside = sorted(
                (i for i in row if box.contains(found[i][1].center)), key=lambda i: found[i][1].y0
            )
            text = " ".join(found[i][2] for i in inside if found[i][2])
            tabs.append((WidgetKind.BUTTON, box, text, min((found[i][3] for i in inside), default=1.0)))
            replaced.update(i for i, hit in zip(row, across, strict=True) if hit)
    return tabs + [f for i, f in enumerate(found) if i not in replaced]


def _ink_clusters(band: NDArray[np.float32], size: tuple[int, int]) -> list[Box]:
    """The boxes (in ``band``'s px) of the clusters of ink in a band across the screen, on the line
    of the tallest (a row of ink above or below it in the band is not of it), left to right."""
    w, h = size
    ink = np.abs(band - np.median(band)) > TAB_INK
    side = max(BEZEL_PX, round(TAB_SIDE * w))
    ink[:, :side] = ink[:, w - side :] = False
    close = cv2.getStructuringElement(
        cv2.MORPH_RECT, (max(1, round(TAB_GAP * w)), max(1, round(TAB_STACK * h)))
    )
    count, labels = cv2.connectedComponents(cv2.morphologyEx(ink.astype(np.uint8), cv2.MORPH_CLOSE, close))
    boxes: list[Box] = []
    for label in range(1, count):
        ys, xs = np.nonzero((labels == label) & ink)  # the ink, not the closing's bridges
        if len(xs) >= 4:
            boxes.append((int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1))
    if not boxes:
        return []
    tallest = max(boxes, key=lambda b: b[3] - b[1])
    on_line = (b for b in boxes if _rows_overlap(b[1], b[3], tallest[1], tallest[3]))
    return sorted(on_line, key=lambda b: b[0])


# ---------------------------------------------------------------------------------------------- ids


def _new_id(kind: WidgetKind, box: ScreenBox, text: str) -> str:
    c = box.center
    key = f"{kind.value}|{text}|{round(c.x * 40)}|{round(c.y * 80)}"
    return "w" + hashlib.blake2b(key.encode(), digest_size=5).hexdigest()


def assign_ids(
    widgets: list[tuple[WidgetKind, ScreenBox, str, float]], previous: tuple[Widget, ...]
) -> tuple[Widget, ...]:
    """Reuse the id of the previous frame's widget that is the same one (same kind or text, IoU >= 0.5);
    otherwise derive it from kind, text and position."""
    out: list[Widget] = []
    taken: set[str] = set()
    for kind, box, text, confidence in widgets:
        best: Widget | None = None
        best_iou = 0.5
        for old in previous:
            if old.widget_id in taken or (old.kind != kind and old.text != text):
                continue
            iou = old.box.iou(box)
            if iou >= best_iou:
                best, best_iou = old, iou
        widget_id = best.widget_id if best is not None else _new_id(kind, box, text)
        while widget_id in taken:
            widget_id = widget_id + "'"
        taken.add(widget_id)
        out.append(Widget(widget_id, kind, box, text, confidence))
    return tuple(out)


# ---------------------------------------------------------------------------------------------- extractor


def changed_cells(previous: BgrImage, current: BgrImage) -> NDArray[np.bool_]:
    """Which cells (rows x columns) differ between two rectified screens of one size."""
    return local_changes(previous, current)


def _regions_of(cells: NDArray[np.bool_], size: tuple[int, int]) -> list[Box]:
    rows, cols = cells.shape
    w, h = size
    mask = cv2.dilate(cells.astype(np.uint8), np.ones((3, 3), np.uint8))
    _, _, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    regions = []
    for x, y, cw, ch, _ in stats[1:]:
        regions.append(
            (int(x * w / cols), int(y * h / rows), int((x + cw) * w / cols), int((y + ch) * h / rows))
        )
    return regions


@dataclass(frozen=True, slots=True)
class Extraction:
    widgets: tuple[Widget, ...]
    lines: tuple[TextLine, ...]
    reread_fraction: float  # share of the screen OCR ran on this frame (1.0 = full pass)


@dataclass(frozen=True, slots=True)
class _Remembered:
    image: BgrImage
    extraction: Extraction


class WidgetExtractor:
    """Extracts widgets frame after frame; re-reads only the regions that changed since the most
    similar of the last few frames of that size (the previous one, or a screen visited before: an
    exploration keeps coming back to the same few screens), and keeps widget ids stable."""

    def __init__(self, reader: TextReader, config: WidgetConfig | None = None) -> None:
        self.reader = reader
        self.config = config or WidgetConfig()
        self._memory: list[_Remembered] = []  # most recently used first

    @property
    def last(self) -> Extraction | None:
        """The latest frame's extraction (None before the first frame or after a reset)."""
        return self._memory[0].extraction if self._memory else None

    def reset(self) -> None:
        self._memory.clear()

    def extract(self, screen: BgrImage) -> Extraction:
        image = as_bgr(screen, "rectified screen", min_side=16)
        h, w = image.shape[:2]
        base = self._most_similar(image)
        lines, fraction = self._read_text(image, base)
        lines = split_key_rows([t for t in lines if not is_icon_glyph(t.text)], (w, h))
        grey = np.asarray(cv2.cvtColor(image, cv2.COLOR_BGR2GRAY), np.uint8)
        smooth = np.asarray(cv2.GaussianBlur(grey, (3, 3), 0), np.uint8)
        arm = arm_cover(smooth)
        outlined = outlined_boxes(grey)
        boxes = apply_nesting_rule(
            np.vstack([detect_non_text(image, self.config, arm), outlined]), self.config.nest_threshold
        )
        raws = join_unread_text(merge_text_and_boxes(lines, boxes, (w, h), self.config), (w, h))
        raws = join_icon_strokes(raws, (w, h))
        contrast = self.config.min_contrast
        drawn = {tuple(int(v) for v in box) for box in outlined}  # faint by design, not noise
        raws = [
            r
            for r in raws
            if r.text or r.box in drawn or not (_is_hairline(grey, r.box) or _is_faint(grey, r.box, contrast))
        ]
        keyboard = _keyboard_present(lines, (w, h))
        # a label is a word or more (a lone character may be an icon read as one)
        words = [t.box for t in lines if sum(c.isalnum() for c in t.text) >= 2]
        labels = np.array(words, np.int64).reshape(-1, 4)
        unread = [r.box for r in raws if not r.text and _unread_line(_fraction(r.box, (w, h)), w / h)]
        unread_labels = np.array(unread, np.int64).reshape(-1, 4)
        found = []
        for raw in raws:
            x0, y0, x1, y1 = raw.box if raw.has_frame or not raw.text else ink_box(image, raw.box)
            box = _fraction((x0, y0, x1, y1), (w, h))
            kind = guess_kind(image, raw, keyboard, labels, unread_labels)
            if kind is WidgetKind.SLIDER:
                x0, x1 = slider_track(grey, (x0, y0, x1, y1))
                box = _fraction((x0, y0, x1, y1), (w, h))
            found.append((kind, box, raw.text, raw.confidence))
        found = group_list_rows(attach_captions(attach_labels(found, w / h), w / h), w / h)
        found = split_tab_bar(found, grey)
        if any(f[0] is WidgetKind.LIST for f in found):
            found = [
                (k, list_row_extent(smooth, b) if k is WidgetKind.LIST else b, t, c) for k, b, t, c in found
            ]
        smallest = self.config.min_widget_fraction * min(w, h)
        beside_arm = cv2.dilate(arm.astype(np.uint8), np.ones((2 * ARM_REACH + 1,) * 2, np.uint8)) > 0

        def reported(kind: WidgetKind, box: ScreenBox, text: str) -> bool:
            """A widget read as text, or one large enough to tap that stands out (a text field's
            outline is faint by design); not a small piece beside the arm."""
            x0, y0, x1, y1 = _pixels(box, (w, h))
            if box.area < ARM_PIECE_AREA and beside_arm[y0:y1, x0:x1].any():
                return False
            if text:
                return True
            tappable = max(box.width * w, box.height * h) >= smallest or _is_dot(grey, box, contrast)
            return tappable and (
                kind is WidgetKind.INPUT
                or not _is_faint(grey, _pixels(box, (w, h)), self.config.min_widget_contrast)
            )

        found = [f for f in found if reported(f[0], f[1], f[2])]
        found.sort(key=lambda f: (round(f[1].y0, 3), f[1].x0))
        previous = base[0].extraction.widgets if base is not None else ()
        result = Extraction(assign_ids(found, previous), tuple(lines), fraction)
        # a frame read from a remembered one supersedes it: the memory keeps distinct screens
        self._remember(_Remembered(image, result), base[0] if base is not None and fraction < 1.0 else None)
        return result

    def _most_similar(self, image: BgrImage) -> tuple[_Remembered, NDArray[np.bool_]] | None:
        """The remembered frame of this size with the fewest changed cells, and those cells."""
        best: tuple[_Remembered, NDArray[np.bool_]] | None = None
        for seen in self._memory:
            if seen.image.shape != image.shape:
                continue
            cells = changed_cells(seen.image, image)
            if best is None or cells.mean() < best[1].mean():
                best = (seen, cells)
                if not cells.any():
                    break
        return best

    def _remember(self, seen: _Remembered, superseded: _Remembered | None) -> None:
        self._memory = [m for m in self._memory if m is not superseded]
        self._memory.insert(0, seen)
        del self._memory[self.config.remembered_frames :]

    def _read_text(
        self, image: BgrImage, base: tuple[_Remembered, NDArray[np.bool_]] | None
    ) -> tuple[list[TextLine], float]:
        if base is None:
            return self.reader.read_screen(image), 1.0
        prev, cells = base[0].extraction, base[1]
        fraction = float(cells.mean())
        if fraction == 0.0:
            return list(prev.lines), 0.0
        if fraction > self.config.reocr_changed_fraction:
            return self.reader.read_screen(image), 1.0
        h, w = image.shape[:2]
        regions = _regions_of(cells, (w, h))
        if len(regions) > 1:
            # one OCR call over the changed area beats several (each pays the detector's overhead)
            arr = np.array(regions)
            regions = [
                (int(arr[:, 0].min()), int(arr[:, 1].min()), int(arr[:, 2].max()), int(arr[:, 3].max()))
            ]
            r = regions[0]
            if (r[2] - r[0]) * (r[3] - r[1]) > self.config.reocr_changed_fraction * w * h:
                return self.reader.read_screen(image), 1.0
        region_arr = np.array(regions, np.int64).reshape(-1, 4)
        kept = []
        for line in prev.lines:
            touched = (
                _overlap_fraction(np.array([line.box], np.int64), region_arr)[0].max() > 0
                if len(region_arr)
                else False
            )
            if not touched:
                kept.append(line)
        # grow regions to whole text rows so a changed word is read with its neighbours
        fresh: list[TextLine] = []
        for region in regions:
            x0, y0, x1, y1 = region
            for line in prev.lines:
                lx0, ly0, lx1, ly1 = line.box
                if lx1 > x0 and lx0 < x1 and ly1 > y0 and ly0 < y1:
                    x0, y0, x1, y1 = min(x0, lx0), min(y0, ly0), max(x1, lx1), max(y1, ly1)
            pad = max(4, h // 100)
            fresh.extend(self.reader.read_screen(image, (x0 - pad, y0 - pad, x1 + pad, y1 + pad)))
        area = float(sum((r[2] - r[0]) * (r[3] - r[1]) for r in regions)) / (w * h)
        return kept + fresh, min(1.0, area)

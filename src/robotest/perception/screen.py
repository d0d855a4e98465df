"""Screen recognition: where the device's screen is in an undistorted photo, which way is up, and
the homography to a rectified screen image.

Candidates come from three kinds of evidence on a downscaled copy (edge contours, bright regions of
the HSV value channel, dense-edge regions), and dark bodies are also read from the straight runs of
their outlines (the arm across a body merges with it). They are scored so desk decoys lose: a screen
is emissive, framed by a darker uniform bezel, textured by its UI and rectangular. The winner's
sides are then re-located at full resolution from gradient profiles across each side, and fitted
robustly (outliers come from the arm, a notch or rounded corners), and the corners are the side
lines' intersections. A dark UI as dark as its bezel shows its edge only as the faint line of the
panel's unlit border inside the body's outline: where that line holds the screen found, it wins.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import NamedTuple

import cv2
import numpy as np
from numpy.typing import NDArray

from robotest.errors import PerceptionError
from robotest.perception._image import BgrImage, GreyImage, as_bgr
from robotest.perception.types import ScreenDetection

Quad = NDArray[np.float64]  # 4 x 2, TL, TR, BR, BL
UpScorer = Callable[[BgrImage], float]  # rectified screen -> evidence that it is upright (higher = more)


@dataclass(frozen=True, slots=True)
class ScreenConfig:
    """How to look for the screen; the defaults need no per-device configuration."""

    work_long_side: int = 640  # candidate search runs on a copy this large
    rectified_long_side: int = 960  # long side of the rectified screen image
    orientation: str = "auto"  # "auto", "portrait" or "landscape": the UI's orientation if known
    screen_size_mm: tuple[float, float] | None = None  # (width, height) of the active area if known
    min_area_fraction: float = 0.01
    max_area_fraction: float = 0.92
    min_score: float = 0.35
    side_samples: int = 48
    fit_candidates: int = 10  # best-looking candidates whose bezel is searched for the screen's edges

    def __post_init__(self) -> None:
        if self.orientation not in ("auto", "portrait", "landscape"):
            raise PerceptionError(
                "ScreenConfig.orientation must be 'auto', 'portrait' or 'landscape', "
                f"got {self.orientation!r}"
            )
        if not 160 <= self.work_long_side <= 4096:
            raise PerceptionError(
                f"ScreenConfig.work_long_side must be in 160..4096, got {self.work_long_side}"
            )
        if not 64 <= self.rectified_long_side <= 4096:
            raise PerceptionError(
                f"ScreenConfig.rectified_long_side must be in 64..4096, got {self.rectified_long_side}"
            )
        if not 0 < self.min_area_fraction < self.max_area_fraction <= 1:
            raise PerceptionError("ScreenConfig needs 0 < min_area_fraction < max_area_fraction <= 1")
        if not 0 <= self.min_score <= 1:
            raise PerceptionError(f"ScreenConfig.min_score must be in 0..1, got {self.min_score}")
        if self.screen_size_mm is not None and min(self.screen_size_mm) <= 0:
            raise PerceptionError(f"ScreenConfig.screen_size_mm must be positive, got {self.screen_size_mm}")
        if not 1 <= self.fit_candidates <= 40:
            raise PerceptionError(f"ScreenConfig.fit_candidates must be in 1..40, got {self.fit_candidates}")
        if self.side_samples < 12:
            raise PerceptionError(f"ScreenConfig.side_samples must be >= 12, got {self.side_samples}")


# ---------------------------------------------------------------------------------------------- geometry


def polygon_area(points: NDArray[np.float64]) -> float:
    """Signed shoelace area; positive when the points run clockwise on screen (y down)."""
    x, y = points[:, 0], points[:, 1]
    return float(0.5 * (np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y)))


def _line_intersection(
    p1: NDArray[np.float64], p2: NDArray[np.float64], p3: NDArray[np.float64], p4: NDArray[np.float64]
) -> NDArray[np.float64] | None:
    d1, d2 = p2 - p1, p4 - p3
    denom = d1[0] * d2[1] - d1[1] * d2[0]
    if abs(denom) < 1e-9:
        return None
    t = ((p3[0] - p1[0]) * d2[1] - (p3[1] - p1[1]) * d2[0]) / denom
    return np.asarray(p1 + t * d1, dtype=np.float64)


def reduce_to_quad(polygon: NDArray[np.float64]) -> Quad | None:
    """The quadrilateral enclosing a convex polygon found by repeatedly extending the neighbours of
    the edge whose removal adds the least area (a cut corner becomes a corner again)."""
    pts = [np.asarray(p, dtype=np.float64) for p in polygon]
    while len(pts) > 4:
        n = len(pts)
        best: tuple[float, int, NDArray[np.float64]] | None = None
        for i in range(n):
            a, b, c, d = pts[i - 1], pts[i], pts[(i + 1) % n], pts[(i + 2) % n]
            x = _line_intersection(a, b, c, d)
            if x is None:
                continue
            added = abs(polygon_area(np.array([b, x, c])))
            # the intersection must lie beyond the removed edge, not behind it
            if np.dot(x - b, b - a) < 0 or np.dot(x - c, c - d) < 0:
                continue
            if best is None or added < best[0]:
                best = (added, i, x)
        if best is None:
            return None
        _, i, x = best
        j = (i + 1) % n
        pts[i] = x
        del pts[j]
    if len(pts) != 4:
        return None
    quad = np.array(pts, dtype=np.float64)
    return quad if polygon_area(quad) > 0 else quad[::-1].copy()


def _interior_angles_deg(quad: Quad) -> NDArray[np.float64]:
    prev = np.roll(quad, 1, axis=0) - quad
    nxt = np.roll(quad, -1, axis=0) - quad
    cos = (prev * nxt).sum(1) / (np.linalg.norm(prev, axis=1) * np.linalg.norm(nxt, axis=1) + 1e-9)
    return np.asarray(np.degrees(np.arccos(np.clip(cos, -1, 1))), dtype=np.float64)


def _off_square_deg(quad: Quad) -> float:
    """How far the quad's worst corner is from a right angle."""
    return float(np.abs(_interior_angles_deg(quad) - 90).max())


def side_lengths(quad: Quad) -> NDArray[np.float64]:
    return np.asarray(np.linalg.norm(np.roll(quad, -1, axis=0) - quad, axis=1), dtype=np.float64)


# ---------------------------------------------------------------------------------------------- candidates


@dataclass(frozen=True, slots=True)
class _Candidate:
    quad: Quad  # in work-image px, clockwise
    fill: float  # region area / quad area


def _candidates(value_small: GreyImage, config: ScreenConfig) -> list[_Candidate]:
    h, w = value_small.shape
    image_area = float(h * w)
    blurred = np.asarray(cv2.GaussianBlur(value_small, (5, 5), 0), dtype=np.uint8)
    edges = np.asarray(cv2.Canny(blurred, 20, 60), dtype=np.uint8)
    masks: list[GreyImage] = []
    masks.append(np.asarray(cv2.dilate(edges, np.ones((3, 3), np.uint8)), dtype=np.uint8))
    _, bright = cv2.threshold(blurred, 0, 255, cv2.THRESH_BINARY | cv2.THRESH_OTSU)
    masks.append(np.asarray(cv2.morphologyEx(bright, cv2.MORPH_CLOSE, np.ones((9, 9), np.uint8)), np.uint8))
    dense = cv2.morphologyEx(edges, cv2.MORPH_CLOSE, np.ones((15, 15), np.uint8))
    masks.append(np.asarray(cv2.morphologyEx(dense, cv2.MORPH_OPEN, np.ones((5, 5), np.uint8)), np.uint8))
    found: list[_Candidate] = []
    for index, mask in enumerate(masks):
        mode = cv2.RETR_LIST if index == 0 else cv2.RETR_EXTERNAL
        contours, _ = cv2.findContours(mask, mode, cv2.CHAIN_APPROX_SIMPLE)
        for contour in contours:
            area = cv2.contourArea(contour)
            if area < config.min_area_fraction * image_area * 0.5:
                continue
            hull = cv2.convexHull(contour)
            hull_area = cv2.contourArea(hull)
            if hull_area > config.max_area_fraction * image_area:
                continue
            approx = cv2.approxPolyDP(hull, 0.01 * cv2.arcLength(hull, True), True).reshape(-1, 2)
            if len(approx) < 4:
                continue
            quad = reduce_to_quad(approx.astype(np.float64))
            if quad is None:
                continue
            quad_area = polygon_area(quad)
            if (
                not config.min_area_fraction * image_area
                <= quad_area
                <= config.max_area_fraction * image_area
            ):
                continue
            if (
                np.any(quad < -0.05 * max(h, w))
                or np.any(quad[:, 0] > w * 1.05)
                or np.any(quad[:, 1] > h * 1.05)
            ):
                continue
            found.append(_Candidate(quad, float(min(1.0, area / quad_area))))
    found.extend(_framed_regions(blurred, config))
    found.extend(_dark_bodies(value_small, config))
    return _dedupe(found)


_DARK_BODY = 70  # value (0-255) below which a region is read as a device body, not the desk or a screen


def _dark_bodies(blurred: GreyImage, config: ScreenConfig) -> list[_Candidate]:
    """Dark, compact blobs: device bodies (with the screen inside when it is dark or framed); the
    screen is then found inside them. Dark slabs on the desk come out too and lose on texture."""
    h, w = blurred.shape
    image_area = float(h * w)
    dark = (blurred < _DARK_BODY).astype(np.uint8) * 255
    # closed: a thin bezel ring stays whole; opened: a body touching a dark slab comes apart
    closed = cv2.morphologyEx(dark, cv2.MORPH_CLOSE, np.ones((5, 5), np.uint8))
    opened = cv2.morphologyEx(closed, cv2.MORPH_OPEN, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (9, 9)))
    contours = [
        c
        for mask in (closed, opened)
        for c in cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)[0]
    ]
    found: list[_Candidate] = []
    for contour in contours:
        area = cv2.contourArea(contour)
        if area < config.min_area_fraction * image_area:
            continue
        quad = _quad_of_points(np.asarray(contour, dtype=np.int32))
        if quad is None:
            continue
        quad_area = polygon_area(quad)
        if config.min_area_fraction * image_area <= quad_area <= config.max_area_fraction * image_area:
            found.append(_Candidate(quad, float(min(1.0, area / quad_area))))
    return found


@dataclass(frozen=True, slots=True)
class _Run:
    """A straight stretch of a region's outline (collinear pieces merged)."""

    point: NDArray[np.float64]
    direction: NDArray[np.float64]  # unit
    length: float  # px of outline along it


_MAX_RUNS = 12  # longest runs per region tried as sides: C(12, 4) = 495 combinations


def _outline_quads(value_small: GreyImage, config: ScreenConfig) -> list[Quad]:
    """Device bodies told by the straight runs of their outlines. The arm lying across a body is as dark
    as the housing, so the dark region's hull takes it in, but the body's four sides still run straight
    along much of their length: per dark region, the near-rectangles closed by four of its longest
    runs that the region's outline follows along most of their perimeter."""
    h, w = value_small.shape
    image_area = float(h * w)
    blurred = np.asarray(cv2.GaussianBlur(value_small, (5, 5), 0), dtype=np.uint8)
    dark = (blurred < _DARK_BODY).astype(np.uint8)
    # as thresholded, a thin bezel ring stays whole (around a light screen); opened, a body touching a
    # dark slab comes apart from it
    masks = [dark, cv2.morphologyEx(dark, cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))]
    contours = [c for m in masks for c in cv2.findContours(m, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)[0]]
    # a fifth of the smallest screen's side: shorter runs are the outline's corners and bumps
    min_run = 0.2 * math.sqrt(config.min_area_fraction * image_area)
    found: list[_Candidate] = []
    for contour in contours:
        if cv2.contourArea(contour) < config.min_area_fraction * image_area:
            continue
        runs = _straight_runs(np.asarray(contour, np.int32), (w, h), min_run)
        outline = np.full((h, w), 255, np.uint8)
        cv2.drawContours(outline, [contour], -1, 0, 1)
        distance = np.asarray(cv2.distanceTransform(outline, cv2.DIST_L2, 3), dtype=np.float32)
        closing = [_Candidate(quad, 1.0) for quad in _closing_quads(runs, distance, image_area, config)]
        found.extend(_dedupe(closing)[:3])
    return [c.quad for c in _dedupe(found)]


def _straight_runs(contour: NDArray[np.int32], size: tuple[int, int], min_length: float) -> list[_Run]:
    """The outline's straight runs at least ``min_length`` long, off the photo's border (a region cut
    by the border is straight there), pieces on one line merged, longest first."""
    w, h = size
    polygon = cv2.approxPolyDP(contour, 1.5, True).reshape(-1, 2).astype(np.float64)
    pieces = []
    for k in range(len(polygon)):
        p, q = polygon[k], polygon[(k + 1) % len(polygon)]
        length = float(np.linalg.norm(q - p))
        on_border = all(min(x, y, w - 1 - x, h - 1 - y) <= 2 for x, y in (p, q))
        if length >= min_length and not on_border:
            pieces.append((p, q, length))
    runs: list[_Run] = []
    for p, q, length in sorted(pieces, key=lambda piece: -piece[2]):
        direction = (q - p) / length
        middle = (p + q) / 2
        for i, run in enumerate(runs):
            across = middle - run.point
            if (
                abs(_cross(direction, run.direction)) < math.sin(math.radians(3.0))
                and abs(_cross(across, run.direction)) < 3.0
            ):
                runs[i] = replace(run, length=run.length + length)
                break
        else:
            runs.append(_Run(middle, direction, length))
    runs.sort(key=lambda run: -run.length)
    return runs[:_MAX_RUNS]


def _cross(a: NDArray[np.float64], b: NDArray[np.float64]) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def _closing_quads(
    runs: list[_Run], distance: NDArray[np.float32], image_area: float, config: ScreenConfig
) -> list[Quad]:
    """The near-rectangles with four of ``runs`` as sides, best first: two pairs of nearly parallel
    runs (perspective tilts a pair by a few degrees) across each other, the outline (``distance``: px
    to it) within 2.5 px of at least 45 % of the perimeter and of 30 % of every side."""
    h, w = distance.shape
    scored: list[tuple[float, Quad]] = []
    for combo in itertools.combinations(runs, 4):
        for partner in (1, 2, 3):  # the run parallel to the first; the other two cross them
            others = [k for k in (1, 2, 3) if k != partner]
            a0, a1, b0, b1 = combo[0], combo[partner], combo[others[0]], combo[others[1]]
            if _angle_deg(a0, a1) > 20.0 or _angle_deg(b0, b1) > 20.0 or _angle_deg(a0, b0) < 55.0:
                continue
            corners = [
                _run_crossing(a0, b0),
                _run_crossing(b0, a1),
                _run_crossing(a1, b1),
                _run_crossing(b1, a0),
            ]
            if any(c is None for c in corners):
                continue
            quad = np.array(corners, dtype=np.float64)
            if polygon_area(quad) < 0:
                quad = quad[::-1].copy()
            area = polygon_area(quad)
            if not config.min_area_fraction * image_area <= area <= config.max_area_fraction * image_area:
                continue
            if not cv2.isContourConvex(quad.astype(np.float32).reshape(-1, 1, 2)):
                continue
            if _off_square_deg(quad) > 30:
                continue
            sides = [_perimeter_points(quad[k], quad[(k + 1) % 4]) for k in range(4)]
            followed = []
            for points in sides:
                xi, yi = np.round(points[:, 0]).astype(int), np.round(points[:, 1]).astype(int)
                inside = (xi >= 0) & (xi < w) & (yi >= 0) & (yi < h)
                on = np.zeros(len(points), bool)
                on[inside] = distance[yi[inside], xi[inside]] <= 2.5
                followed.append(on)
            total = float(np.concatenate(followed).mean())
            if total >= 0.45 and min(float(on.mean()) for on in followed) >= 0.3:
                scored.append((total, quad))
    scored.sort(key=lambda tq: -tq[0])
    return [quad for _, quad in scored]


def _angle_deg(a: _Run, b: _Run) -> float:
    """The angle between two runs' lines, 0..90."""
    return math.degrees(math.acos(min(1.0, abs(float(a.direction @ b.direction)))))


def _run_crossing(a: _Run, b: _Run) -> NDArray[np.float64] | None:
    return _line_intersection(a.point, a.point + a.direction, b.point, b.point + b.direction)


def _perimeter_points(p: NDArray[np.float64], q: NDArray[np.float64]) -> NDArray[np.float64]:
    """Points every 2 px along p->q."""
    n = max(2, int(np.linalg.norm(q - p) / 2))
    return np.asarray(p + (q - p) * np.linspace(0.0, 1.0, n, endpoint=False)[:, None], dtype=np.float64)


def _quad_of_points(points: NDArray[np.int32]) -> Quad | None:
    hull = cv2.convexHull(points)
    approx = cv2.approxPolyDP(hull, 0.01 * cv2.arcLength(hull, True), True).reshape(-1, 2)
    return reduce_to_quad(approx.astype(np.float64)) if len(approx) >= 4 else None


def _framed_regions(blurred: GreyImage, config: ScreenConfig) -> list[_Candidate]:
    """Regions enclosed by a uniform dark frame (a bezel): robust to the arm or a sheet of paper
    touching the device, which merge the device's outline with theirs."""
    h, w = blurred.shape
    image_area = float(h * w)
    f = blurred.astype(np.float32)
    mean = cv2.blur(f, (5, 5))
    std = np.sqrt(np.maximum(cv2.blur(f * f, (5, 5)) - mean * mean, 0))
    edges = cv2.dilate(cv2.Canny(blurred, 8, 24), np.ones((3, 3), np.uint8))
    frame = ((f < 90) & (std < 4.0) & (edges == 0)).astype(np.uint8)
    _, labels, stats, _ = cv2.connectedComponentsWithStats(frame, connectivity=8)
    found: list[_Candidate] = []
    order = np.argsort(-stats[1:, cv2.CC_STAT_AREA]) + 1
    for label in order[:12]:
        if stats[label, cv2.CC_STAT_AREA] < 0.002 * image_area:
            break
        x, y, bw, bh = stats[label, :4]
        component = (labels[y : y + bh, x : x + bw] == label).astype(np.uint8)
        pts = cv2.findNonZero(component)
        if pts is None:
            continue
        hull = cv2.convexHull(pts)
        hull_mask = np.zeros_like(component)
        cv2.fillConvexPoly(hull_mask, hull, 1)
        inside = (hull_mask > 0) & (component == 0)
        if inside.sum() < max(config.min_area_fraction * image_area, 0.5 * hull_mask.sum()):
            continue  # a solid dark object, not a frame
        _, inner_labels, inner_stats, _ = cv2.connectedComponentsWithStats(
            inside.astype(np.uint8), connectivity=4
        )
        biggest = 1 + int(np.argmax(inner_stats[1:, cv2.CC_STAT_AREA]))
        inner_pts = cv2.findNonZero((inner_labels == biggest).astype(np.uint8))
        if inner_pts is None:
            continue
        quad = _quad_of_points(inner_pts + np.array([x, y], np.int32))
        if quad is None:
            continue
        area = polygon_area(quad)
        if config.min_area_fraction * image_area <= area <= config.max_area_fraction * image_area:
            found.append(_Candidate(quad, float(min(1.0, inner_stats[biggest, cv2.CC_STAT_AREA] / area))))
    return found


def _dedupe(candidates: list[_Candidate]) -> list[_Candidate]:
    kept: list[_Candidate] = []
    for cand in sorted(candidates, key=lambda c: -c.fill):
        scale = math.sqrt(abs(polygon_area(cand.quad)))
        if all(_quad_distance(cand.quad, k.quad) > 0.03 * scale for k in kept):
            kept.append(cand)
    return kept[:40]


def _in_order_of(quad: Quad, reference: Quad) -> Quad:
    """``quad``'s corners turned (cyclically) to match ``reference``'s: corner and side i of each are
    the same."""
    shift = min(
        range(4), key=lambda k: float(np.linalg.norm(np.roll(quad, k, axis=0) - reference, axis=1).mean())
    )
    return np.roll(quad, shift, axis=0)


def _quad_distance(a: Quad, b: Quad) -> float:
    """Mean corner distance under the best cyclic correspondence."""
    return float(np.linalg.norm(_in_order_of(b, a) - a, axis=1).mean())


def _insets(outer: Quad, inner: Quad) -> NDArray[np.float64]:
    """Per side of ``outer``: how far inside it the matching side of ``inner`` runs (at its middle;
    negative: outside), as a share of ``outer``'s size."""
    inner = _in_order_of(inner, outer)
    centre = outer.mean(axis=0)
    insets = np.empty(4)
    for i in range(4):
        a, b = outer[i], outer[(i + 1) % 4]
        normal = np.array([a[1] - b[1], b[0] - a[0]]) / max(float(np.linalg.norm(b - a)), 1e-9)
        if float(np.dot(centre - a, normal)) < 0:
            normal = -normal
        insets[i] = float(np.dot((inner[i] + inner[(i + 1) % 4]) / 2 - a, normal))
    return insets / math.sqrt(abs(polygon_area(outer)))


_MAX_BEZEL = 0.2  # of a body's size: no bezel, with a housing over it, is wider
SAME_SCREEN_PX = 10.0  # mean corner distance within which two quads are fits of one screen


def _bezel_inside(body: Quad, screen: Quad) -> bool:
    """``screen`` lies a bezel's width inside ``body``, not anywhere the bezel search led (a UI element,
    the desk): inside it on every side (the outline's runs are a few px off), equally far on three."""
    insets = np.sort(_insets(body, screen))
    if insets[0] < -0.03 or insets[3] > _MAX_BEZEL:
        return False
    three = insets[:3]  # a housing widens the fourth
    # a phone's bezel is a few px: there the runs' own error, not the bezel, sets the tolerance
    return float(three[2] - three[0]) <= max(0.02, 0.25 * float(three[1]))


def _score(value_small: GreyImage, edges_small: GreyImage, cand: _Candidate) -> float:
    """How screen-like a quadrilateral is, 0..1: border contrast (emissive inside, darker frame), the
    same frame on every side, UI texture inside and none right outside, rectangular shape."""
    quad = cand.quad
    size = math.sqrt(abs(polygon_area(quad)))
    band = max(2.0, 0.04 * size)
    centre = quad.mean(axis=0)
    radius = float(np.linalg.norm(quad - centre, axis=1).mean())

    def scaled(factor: float) -> NDArray[np.float64]:
        return np.asarray(centre + (quad - centre) * factor, dtype=np.float64)

    wide = scaled(1 + 7 * band / radius)
    x0, y0 = np.floor(wide.min(0)).astype(int) - 1
    x1, y1 = np.ceil(wide.max(0)).astype(int) + 2
    h, w = value_small.shape
    x0, y0, x1, y1 = max(0, x0), max(0, y0), min(w, x1), min(h, y1)
    if x1 - x0 < 8 or y1 - y0 < 8:
        return 0.0
    value = value_small[y0:y1, x0:x1]
    edges = edges_small[y0:y1, x0:x1] > 0
    offset = np.array([x0, y0], np.float64)

    def mask_of(poly: NDArray[np.float64]) -> NDArray[np.bool_]:
        m = np.zeros(value.shape, np.uint8)
        cv2.fillConvexPoly(m, np.round(poly - offset).astype(np.int32).reshape(-1, 1, 2), 255)
        return m > 0

    full = mask_of(quad)
    interior = mask_of(scaled(1 - band / radius))
    outer = scaled(1 + band / radius)
    ring_sides = []
    side_changes = []
    for i in range(4):
        j = (i + 1) % 4
        side = mask_of(np.array([quad[i], quad[j], outer[j], outer[i]])) & ~full
        if side.sum() >= 3:
            ring_sides.append(value[side])
            # a screen's frame ends in the desk a little further out on every side; a part of a screen
            # (an app bar, the half above a dark panel) has more screen beyond its cut side
            level = float(np.median(value[side]))
            change = 0.0
            for k in range(2, 7):
                a_, b_ = scaled(1 + k * band / radius), scaled(1 + (k + 1) * band / radius)
                far = mask_of(np.array([b_[i], b_[j], a_[j], a_[i]]))
                far &= ~mask_of(a_)
                if far.sum() >= 3:
                    change = max(change, abs(float(np.median(value[far])) - level))
            side_changes.append(change)
    inside_band = full & ~interior
    wide_ring = mask_of(wide) & ~full
    if inside_band.sum() < 10 or len(ring_sides) < 3 or interior.sum() < 50:
        return 0.0
    ring = np.concatenate(ring_sides)
    side_means = np.array([float(r.mean()) for r in ring_sides])
    v_band, v_ring = float(value[inside_band].mean()), float(ring.mean())
    texture = float(edges[interior].mean())
    # UI texture right outside means the quad is a part of a screen (an app bar, a dialog), not all of it
    outside_texture = float(edges[wide_ring].mean()) if wide_ring.any() else 0.0
    contrast = min(1.0, max(0.0, (v_band - v_ring) / 50.0))
    emissive = min(1.0, max(0.0, (float(np.percentile(value[interior], 90)) - v_ring) / 80.0))
    tex = min(1.0, texture / 0.06)
    same_frame = max(0.0, 1.0 - float(side_means.max() - side_means.min()) / 60.0)
    uniform_frame = min(1.0, max(0.0, 1.0 - float(np.median([r.std() for r in ring_sides])) / 35.0))
    contained = max(0.0, 1.0 - outside_texture / max(0.02, 0.5 * texture))
    angles = _interior_angles_deg(quad)
    rect = float(max(0.0, 1.0 - np.abs(angles - 90).max() / 35.0)) * cand.fill
    framed = min(1.0, min(side_changes) / 30.0) if len(side_changes) == 4 else 0.0
    return (
        0.15 * contrast
        + 0.1 * emissive
        + 0.15 * tex
        + 0.1 * same_frame
        + 0.05 * uniform_frame
        + 0.1 * rect
        + 0.15 * contained
        + 0.2 * framed
    )


# ---------------------------------------------------------------------------------------------- refinement


@dataclass(frozen=True, slots=True)
class _SideFit:
    point: NDArray[np.float64]
    direction: NDArray[np.float64]
    inlier_fraction: float
    strength: float  # median gradient magnitude at the found edge
    offset: float  # median offset of the edge from the side searched around (outward positive)


def _profiles(
    value_f: NDArray[np.float32],
    a: NDArray[np.float64],
    b: NDArray[np.float64],
    offsets: NDArray[np.float64],
    samples: int,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float32]]:
    """Brightness profiles across side a->b: (base points, tangent, outward normal, samples x offsets)."""
    tangent = (b - a) / float(np.linalg.norm(b - a))
    normal = np.array([tangent[1], -tangent[0]], dtype=np.float64)  # outward for a clockwise quad (y down)
    ts = np.linspace(0.1, 0.9, samples)
    base = a[None, :] + ts[:, None] * (b - a)[None, :]
    # average parallel profiles against noise and JPEG blocks
    profiles = _sampled_profiles(value_f, base, tangent, normal, offsets, (-3.0, -1.5, 0.0, 1.5, 3.0))
    return base, tangent, normal, profiles


def _sampled_profiles(
    value_f: NDArray[np.float32],
    base: NDArray[np.float64],
    tangent: NDArray[np.float64],
    normal: NDArray[np.float64],
    offsets: NDArray[np.float64],
    shifts: tuple[float, ...],
) -> NDArray[np.float32]:
    """Brightness at ``offsets`` along ``normal`` from each base point, averaged over the profiles
    shifted by ``shifts`` along ``tangent``: samples x offsets."""
    profiles = np.zeros((len(base), len(offsets)), np.float32)
    for shift in shifts:
        pts = base[:, None, :] + shift * tangent + offsets[None, :, None] * normal[None, None, :]
        profiles += cv2.remap(
            value_f,
            pts[..., 0].astype(np.float32),
            pts[..., 1].astype(np.float32),
            cv2.INTER_LINEAR,
            borderMode=cv2.BORDER_REPLICATE,
        )
    return np.asarray(profiles / len(shifts), dtype=np.float32)


def _fit_side(
    value_f: NDArray[np.float32],
    a: NDArray[np.float64],
    b: NDArray[np.float64],
    low: float,
    high: float,
    samples: int,
    falling_only: bool = False,
    outermost: bool = False,
) -> _SideFit | None:
    """Fit the strongest straight edge parallel to side a->b between offsets ``low``..``high`` px."""
    if float(np.linalg.norm(b - a)) < 8:
        return None
    offsets = np.arange(low, high + 0.01, 0.5)
    base, tangent, normal, profiles = _profiles(value_f, a, b, offsets, samples)
    grad = np.gradient(profiles, axis=1)
    # an emissive screen is brighter than its frame: brightness falls when crossing outward; where the
    # frame is brighter (a dark UI on a light bezel) the majority sign of the strongest edges decides
    falling = falling_only or float(np.median(-grad.min(axis=1))) >= float(np.median(grad.max(axis=1)))
    signed = -grad if falling else grad
    rows = np.arange(samples)
    idx = np.argmax(signed, axis=1)
    if outermost and falling:
        # the most outward clear local maximum, not the strongest: a bezel edge is weaker than the UI inside
        core = signed[:, 1:-1]
        is_peak = (core >= signed[:, :-2]) & (core >= signed[:, 2:]) & (core >= 1.2)
        last = core.shape[1] - 1 - np.argmax(is_peak[:, ::-1], axis=1)
        idx = np.where(is_peak.any(axis=1), last + 1, 0)
    peak = signed[rows, idx]
    inner_idx = np.clip(idx, 1, len(offsets) - 2)
    left, mid, right = signed[rows, inner_idx - 1], signed[rows, inner_idx], signed[rows, inner_idx + 1]
    denom = left - 2 * mid + right
    sub = np.clip(
        np.where(np.abs(denom) > 1e-6, 0.5 * (left - right) / np.where(denom == 0, 1, denom), 0.0), -0.5, 0.5
    )
    edge_offset = offsets[inner_idx] + sub * 0.5
    valid = (peak > 1.0) & (idx > 0) & (idx < len(offsets) - 1)
    if valid.sum() < 6:
        return None
    pts_v = (base + edge_offset[:, None] * normal[None, :])[valid]
    weights = peak[valid]
    centre, direction, inliers = robust_line(pts_v, weights)
    if np.dot(direction, tangent) < 0:
        direction = -direction
    return _SideFit(
        centre,
        direction,
        float(inliers.sum()) / samples,
        float(np.median(weights[inliers])),
        float(np.median(edge_offset[valid][inliers])),
    )


_PAIRS = np.random.default_rng(0).integers(0, 1 << 30, size=(60, 2))


def robust_line(
    points: NDArray[np.float64], weights: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
    """Least-median-of-squares line through ``points`` (a notch, the arm or text along a side are
    outliers), then a weighted total-least-squares refit on the inliers: (centre, direction, inliers)."""
    n = len(points)
    i, j = _PAIRS[:, 0] % n, _PAIRS[:, 1] % n
    keep = i != j
    p, q = points[i[keep]], points[j[keep]]
    d = q - p
    d /= np.linalg.norm(d, axis=1, keepdims=True) + 1e-12
    normals = np.stack([d[:, 1], -d[:, 0]], axis=1)
    resid = np.abs(((points[None, :, :] - p[:, None, :]) * normals[:, None, :]).sum(2))
    medians = np.median(resid, axis=1)
    best = int(np.argmin(medians))
    inliers = resid[best] <= max(0.75, 2.5 * 1.4826 * float(medians[best]))
    centre, direction = points.mean(0), d[best]
    for _ in range(3):
        sel, wsel = points[inliers], weights[inliers]
        centre = (sel * wsel[:, None]).sum(0) / wsel.sum()
        dev = sel - centre
        _, eigvecs = np.linalg.eigh((dev * wsel[:, None]).T @ dev)
        direction = eigvecs[:, 1]
        nrm = np.array([direction[1], -direction[0]])
        r = np.abs((points - centre) @ nrm)
        new_inliers = r <= max(0.75, 2.5 * 1.4826 * float(np.median(r[inliers])))
        if new_inliers.sum() < 6 or np.array_equal(new_inliers, inliers):
            break
        inliers = new_inliers
    return centre, direction, inliers


def _intersect_fits(fits: list[_SideFit]) -> Quad | None:
    corners = []
    for i in range(4):
        prev, cur = fits[i - 1], fits[i]
        x = _line_intersection(prev.point, prev.point + prev.direction, cur.point, cur.point + cur.direction)
        if x is None:
            return None
        corners.append(x)
    quad = np.array(corners, dtype=np.float64)
    return quad if polygon_area(quad) > 0 else None


def refine_quad(
    value_f: NDArray[np.float32], quad: Quad, radius: float, samples: int, outermost: bool = True
) -> tuple[Quad, float] | None:
    """Re-locate each side from edge profiles; returns the new quad and the worst side's inlier fraction.
    ``outermost`` takes the outermost clear edge (a screen inside a body), else the strongest."""
    fits = [
        _fit_side(value_f, quad[i], quad[(i + 1) % 4], -radius, radius, samples, outermost=outermost)
        for i in range(4)
    ]
    if any(f is None for f in fits):
        return None
    refined = _intersect_fits([f for f in fits if f is not None])
    if refined is None or np.linalg.norm(refined - quad, axis=1).max() > 3 * radius + 2:
        return None
    return refined, min(f.inlier_fraction for f in fits if f is not None)


def inner_screen(
    value_f: NDArray[np.float32], quad: Quad, samples: int, min_inset: float = 1.5
) -> Quad | None:
    """If ``quad`` is (partly) a device body, the screen inside it. Per side: an edge parallel to it a
    few px inside with a uniform frame (the bezel) between, darker than the screen; or the side is
    already the screen's edge (bright inside, dark just outside)."""
    size = math.sqrt(abs(polygon_area(quad)))
    depth = max(6.0, 0.12 * size)
    fits: list[_SideFit] = []
    insets = []
    for i in range(4):
        a, b = quad[i], quad[(i + 1) % 4]
        fit = _fit_side(value_f, a, b, -depth, -min_inset, samples, falling_only=True, outermost=True)
        if (
            fit is not None
            and fit.inlier_fraction >= 0.5
            and _frame_between(value_f, a, b, fit.offset, samples)
        ):
            fits.append(fit)
            insets.append(-fit.offset)
            continue
        _, tangent, _, prof = _profiles(value_f, a, b, np.array([-3.0, 3.0]), samples)
        if float(np.median(prof[:, 0] - prof[:, 1])) < 20.0:
            return None
        fits.append(_SideFit((a + b) / 2, tangent, 1.0, 0.0, 0.0))
        insets.append(0.0)
    positive = [v for v in insets if v > 0]
    if not positive:
        return None  # the quad already is the screen
    if max(positive) > 3.0 * min(positive) + 3:
        return None
    return _intersect_fits(fits)


def snap_to_bezel(value_f: NDArray[np.float32], quad: Quad, samples: int) -> Quad | None:
    """Move each side to the screen's edge against its bezel. Across a side, the median brightness
    profile of a screen edge reads: screen (bright), a short dark plateau (the bezel), then the desk
    (brighter again). A side on the body's outline has that plateau just inside; a side cut through
    the screen (a UI boundary) has it further out. Each side moves parallel to its nearest plateau."""
    size = math.sqrt(abs(polygon_area(quad)))
    offsets = np.arange(-0.15 * size, 1.5 * size, 0.5)
    shifts = []
    for i in range(4):
        a, b = quad[i], quad[(i + 1) % 4]
        _, _, _, prof = _profiles(value_f, a, b, offsets, samples)
        profile = np.median(prof, axis=0)
        shift = _bezel_offset(profile, offsets, size)
        shifts.append(0.0 if shift is None else shift)
    if max(abs(v) for v in shifts) < 0.75:
        return quad
    snapped = _shifted(quad, shifts)
    if snapped is None or abs(polygon_area(snapped)) < 0.3 * abs(polygon_area(quad)):
        return None
    return snapped


def _shifted(quad: Quad, shifts: list[float]) -> Quad | None:
    """``quad`` with each side moved along its outward normal by its shift (px), kept parallel."""
    moved = []
    for side, shift in enumerate(shifts):
        a, b = quad[side], quad[(side + 1) % 4]
        tangent = (b - a) / float(np.linalg.norm(b - a))
        normal = np.array([tangent[1], -tangent[0]])
        moved.append(_SideFit((a + b) / 2 + shift * normal, tangent, 1.0, 0.0, shift))
    return _intersect_fits(moved)


def _bezel_offset(profile: NDArray[np.float32], offsets: NDArray[np.float64], size: float) -> float | None:
    """Offset of the screen's edge (the inner end of the dark bezel plateau nearest to 0): first with
    the bezel's level taken near the side, then over the whole profile (a side cut through the screen)."""
    near = np.abs(offsets) <= 0.15 * size
    for level in (float(profile[near].min()), float(profile.min())):
        found = _plateau_edge(profile, offsets, size, level)
        if found is not None:
            return found
    return None


def _plateau_edge(
    profile: NDArray[np.float32], offsets: NDArray[np.float64], size: float, level: float
) -> float | None:
    best: float | None = None
    for margin in (10.0, 6.0):  # dark themes: the screen is only a little brighter than its bezel
        dark = profile < level + margin
        for start, end in _runs(dark):
            width = (end - start) * 0.5
            if start == 0 or end >= len(profile) - 3 or width > 0.15 * size:
                continue
            inside = float(profile[max(0, start - 6) : start].mean())
            outside = float(profile[end + 1 : end + 7].mean())
            plateau = float(profile[start : end + 1].mean())
            if inside < plateau + margin or outside < plateau + margin:
                continue
            # the edge: steepest fall into the plateau
            lo = max(1, start - 6)
            grad = np.gradient(profile[lo : start + 3])
            edge = float(offsets[lo + int(np.argmin(grad))])
            if best is None or abs(edge) < abs(best):
                best = edge
        if best is not None:
            return best
    return None


def _runs(mask: NDArray[np.bool_]) -> list[tuple[int, int]]:
    """(start, end) index pairs of the True runs of a 1-D mask, inclusive."""
    padded = np.concatenate([[False], mask, [False]]).astype(np.int8)
    change = np.flatnonzero(np.diff(padded))
    return [(int(s), int(e) - 1) for s, e in zip(change[::2], change[1::2], strict=True)]


def _frame_between(
    value_f: NDArray[np.float32], a: NDArray[np.float64], b: NDArray[np.float64], offset: float, samples: int
) -> bool:
    """Halfway between side a->b and a parallel edge ``offset`` px inside lies a uniform frame darker
    than the screen just inside the edge (lighting and glare differ per side, so judged per side)."""
    _, _, _, prof = _profiles(value_f, a, b, np.array([offset / 2, offset - 3.0, 3.0]), samples)
    level = float(np.median(prof[:, 0]))
    uniform = float((np.abs(prof[:, 0] - level) < 14.0).mean())
    # and beyond the side lies the desk, not more bezel (a dark app bar inside a screen is no frame)
    beyond = float(np.median(prof[:, 2]))
    return uniform >= 0.6 and float(np.median(prof[:, 1])) >= level + 3.0 and beyond >= level + 12.0


# ---------------------------------------------------------------------------------------------- bezel fit


@dataclass(frozen=True, slots=True)
class _Line:
    """A straight edge near one side of a rough quad: offset from the side's midpoint along the outward
    normal at along-side coordinate u is ``offset + slope * u``."""

    offset: float
    slope: float
    strength: float  # robust gradient (grey levels per px) across it
    polarity: int  # +1: brightness rises outward, -1: falls


@dataclass(frozen=True, slots=True)
class _SideScan:
    base: NDArray[np.float64]  # side midpoint
    tangent: NDArray[np.float64]
    normal: NDArray[np.float64]  # outward
    u: NDArray[np.float64]  # along-side coordinate of each sample
    offsets: NDArray[np.float64]
    profiles: NDArray[np.float32]  # samples x offsets
    lines: tuple[_Line, ...]  # sorted inner to outer


_SLOPES = np.tan(np.radians(np.linspace(-5.0, 5.0, 11)))


def _scan_side(
    value_f: NDArray[np.float32],
    a: NDArray[np.float64],
    b: NDArray[np.float64],
    reach: float,
    samples: int,
    step: float,
    min_edge: float = 2.0,
) -> _SideScan:
    """Profiles across side a->b over +-``reach`` px and the straight edges in them. An edge's strength is
    the gradient that 40 % of the samples along the side reach (a notch, the arm or a glare spot may
    cover the rest), searched over small tilts of the line against the side."""
    length = float(np.linalg.norm(b - a))
    tangent = (b - a) / length
    normal = np.array([tangent[1], -tangent[0]], dtype=np.float64)
    centre = (a + b) / 2
    u = (np.linspace(0.08, 0.92, samples) - 0.5) * length
    offsets = np.arange(-reach, reach + 1e-6, step)
    base = centre[None, :] + u[:, None] * tangent[None, :]
    profiles = _sampled_profiles(value_f, base, tangent, normal, offsets, (-1.0, 0.0, 1.0))
    grad = np.asarray(np.gradient(profiles, axis=1), dtype=np.float64) / step
    k = len(offsets)
    cols = np.arange(k)[None, None, :]
    shift_idx = np.round(_SLOPES[:, None] * u[None, :] / step).astype(np.int64)[:, :, None]
    idx = cols + shift_idx
    sheared = np.take_along_axis(
        np.broadcast_to(grad, (len(_SLOPES), samples, k)), np.clip(idx, 0, k - 1), axis=2
    )
    sheared = np.where((idx >= 0) & (idx < k), sheared, 0.0)
    # the value 40 % of the samples reach, rising (high quantile) and falling (low quantile, negated):
    # a notch may cover half a side, the arm more of another
    lo_k, hi_k = int(0.4 * samples), samples - 1 - int(0.4 * samples)
    part = np.partition(sheared, (lo_k, hi_k), axis=1)
    per_slope = np.stack([part[:, hi_k, :], -part[:, lo_k, :]])  # 2 x slopes x offsets
    which = np.argmax(per_slope, axis=1)
    best = np.take_along_axis(per_slope, which[:, None, :], axis=1)[:, 0, :]
    best_slope = _SLOPES[which]
    lines: list[_Line] = []
    for p, polarity in ((0, 1), (1, -1)):
        s = best[p]
        peaks = np.flatnonzero((s[1:-1] >= s[:-2]) & (s[1:-1] > s[2:]) & (s[1:-1] >= min_edge)) + 1
        for i in peaks:
            left, mid, right = s[i - 1], s[i], s[i + 1]
            denom = left - 2 * mid + right
            sub = float(np.clip(0.5 * (left - right) / denom, -0.5, 0.5)) if abs(denom) > 1e-9 else 0.0
            lines.append(_Line(float(offsets[i] + sub * step), float(best_slope[p, i]), float(mid), polarity))
    lines.sort(key=lambda ln: ln.offset)
    # a blurred step gives one peak; weaker peaks close to a much stronger one are its shoulders
    kept: list[_Line] = []
    for line in sorted(lines, key=lambda ln: -ln.strength):
        if all(
            abs(line.offset - k_.offset) > (4.0 if k_.strength > 2.5 * line.strength else 1.5)
            or (line.polarity != k_.polarity and k_.strength <= 2.5 * line.strength)
            for k_ in kept
        ):
            kept.append(line)
    kept.sort(key=lambda ln: ln.offset)
    return _SideScan(centre, tangent, normal, u, offsets, np.asarray(profiles, np.float32), tuple(kept))


FLANK = 0.5  # of a blurred edge's peak gradient: the most its flank, a px or two off its centre, has


def _flank_of(line: _Line, edge: _Line, u: NDArray[np.float64]) -> bool:
    """Whether ``line`` is a flank of ``edge``: rising or falling as it does, under ``FLANK`` of the
    edge's strength, and crossing it between the side's first and last samples (along-side ``u``)."""
    first = line.offset - edge.offset + (line.slope - edge.slope) * u[0]
    last = line.offset - edge.offset + (line.slope - edge.slope) * u[-1]
    return line.polarity == edge.polarity and line.strength < FLANK * edge.strength and first * last <= 0


def _band_mask(scan: _SideScan, inner: _Line, outer_offsets: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Samples x offsets: the middle of the band between ``inner`` and ``outer_offsets`` (its ends are
    blurred into the edges)."""
    at = scan.offsets[None, :]
    lo = (inner.offset + inner.slope * scan.u)[:, None]
    hi = outer_offsets[:, None]
    margin = np.clip(0.3 * (hi - lo), 1.0, 2.5)
    return np.asarray((at >= lo + margin) & (at <= hi - margin), dtype=np.bool_)


# a screen's edge and its body's outline are parallel: fitted on the grid of ``_SLOPES`` their slopes
# differ by one step at most; a hypothesis whose outline is further off, an edge's flank or a line in
# the dark UI taken for the screen's edge, is the less likely
PARALLEL_SLOPE = 1.5 * float(np.diff(_SLOPES).min())
SKEWED_OUTLINE = 0.5  # bezel quality lost: half an outline's credit (``_Bezel.outline`` is up to 1)


@dataclass(frozen=True, slots=True)
class _Bezel:
    screen: _Line  # the screen's edge
    gap: float | None  # px to the body's outline (the bezel's width); None when the outline is not seen
    level: float  # the bezel's brightness
    strength: float
    outline: float  # the outline's strength relative to the side's strongest edge (0.5 if unseen)
    darkest: float  # 1 if the bezel is darker than what lies beyond its outline (a body on a desk)
    penalty: float = 0.0  # against wider hypotheses on the same side, and an outline not parallel


@dataclass(frozen=True, slots=True)
class _Band:
    uniform: bool  # across the band, and along the side only smooth changes
    level: float  # its median brightness along the side
    floor: float  # the brightness of its darkest tenth along the side (where glare is weakest)


class _BandEnd(NamedTuple):
    """Where a bezel hypothesis's band ends."""

    gap: float | None  # px from the screen's edge to the outline; None: the band runs to the scan's end
    band: _Band
    outline: float  # as ``_Bezel.outline``
    skewed: bool  # the outline is not parallel to the screen's edge
    beyond: float | None  # the brightness just beyond the outline (None: not seen)


def _band_stats(
    scan: _SideScan,
    inner: _Line,
    outer_offsets: NDArray[np.float64],
    whole_side: bool = False,
    tolerance: float = 5.0,
    rows: NDArray[np.bool_] | None = None,
) -> _Band | None:
    """The band between ``inner`` and ``outer_offsets``; None if too thin. The
    band may be interrupted (the arm over a bezel) unless ``whole_side``: then it runs along all of
    ``rows`` (the samples along the side not covered by something else; default all)."""
    judged = np.ones(len(scan.u), np.bool_) if rows is None else rows
    mask = _band_mask(scan, inner, outer_offsets) & judged[:, None]
    counts = mask.sum(axis=1)
    ok = counts > 0
    if ok.sum() < 0.5 * judged.sum():
        return None
    values = np.where(mask, scan.profiles, 0.0)
    means = values.sum(axis=1)[ok] / counts[ok]
    spread = np.sqrt(np.maximum((values * values).sum(axis=1)[ok] / counts[ok] - means * means, 0.0))
    level = float(np.median(means))
    floor = float(np.percentile(means, 10))
    # uniform across the band; along the side only smooth changes (glare, vignetting), not UI
    steps = np.abs(np.diff(means))
    if whole_side:
        # the rough side may run past the screen's corners: judge the middle 80 %
        trim = len(steps) // 10
        if ok.sum() < 0.9 * judged.sum() or float(np.percentile(steps[trim : len(steps) - trim], 95)) > 4.0:
            return _Band(False, level, floor)
    return _Band(float(np.median(spread)) <= tolerance and float(np.median(steps)) <= 3.0, level, floor)


def _beyond_level(scan: _SideScan, outline: _Line, near: float = 2.0, far: float = 6.0) -> float | None:
    """Median brightness ``near``..``far`` px outside ``outline`` (negative: inside it; None if that is
    outside the scan)."""
    at = scan.offsets[None, :]
    edge = (outline.offset + outline.slope * scan.u)[:, None]
    values = scan.profiles[(at >= edge + near) & (at <= edge + far)]
    return float(np.median(values)) if values.size >= len(scan.u) else None


CLEAR_EDGE = 0.8  # of the side's strongest edge: as strong, a lit screen's clear edge


def _bezels(scan: _SideScan, screen_bright: float) -> list[_Bezel]:
    """Hypotheses for this side: an edge (the screen's), then a uniform dark band (the bezel) as wide
    as it stays uniform (weak edges inside it are noise), ending at the body's outline or at the end
    of the scan (an open band: its width unknown). ``screen_bright`` is the screen's bright level: a
    bezel is darker than the light the screen emits (at least where the glass shows no glare: a room
    light's reflection lifts bezel and screen alike, and may lift a dark UI's bezel over that)."""
    out: list[_Bezel] = []
    limit = min(screen_bright - 25.0, 0.55 * screen_bright)
    lines = scan.lines
    end = np.full(len(scan.u), float(scan.offsets[-1]) + 1.0)
    strongest = max((ln.strength for ln in lines), default=1.0)
    for j, inner in enumerate(lines):
        if any(_flank_of(inner, edge, scan.u) for edge in lines):
            continue  # tilted across a stronger edge, it only found that edge's flank
        found: _BandEnd | None = None
        # a band from a lit screen's clear edge (as strong as the side's strongest) that goes on past
        # a real boundary (a thin bezel's outline, then the body's side) may end there too (from a
        # dark UI's faint edges more hypotheses only make more wrong combinations)
        boundaries: list[_BandEnd] = []
        clear_edge = inner.strength >= CLEAR_EDGE * strongest
        for outer in [*lines[j + 1 :], None]:
            outer_offsets = outer.offset + outer.slope * scan.u if outer is not None else end
            gap = float(np.median(outer_offsets - inner.offset - inner.slope * scan.u))
            if gap < 3.0:
                continue
            # a thin bezel's band takes some of the blurred rim light of the body's outline
            band = _band_stats(scan, inner, outer_offsets, tolerance=5.0 + 0.04 * screen_bright)
            if band is None:
                continue
            if not band.uniform:
                if gap < 5.0:
                    continue  # too thin to judge between two blurred edges
                break
            if outer is None and found is not None:
                break  # the band ends at a seen outline: that is the bezel
            beyond = _beyond_level(scan, outer) if outer is not None else None
            found = _BandEnd(
                gap if outer is not None else None,
                band,
                outer.strength / strongest if outer is not None else 0.5,
                outer is not None and abs(outer.slope - inner.slope) > PARALLEL_SLOPE,
                beyond,
            )
            if clear_edge and beyond is not None and abs(beyond - band.level) > 8.0:
                boundaries.append(found)
        if found is None:
            continue
        # the body's side beyond a thin bezel is at least half as wide as the bezel: a boundary close
        # to the band's end is that end's blur
        ends = [
            b for b in boundaries if found.gap is None or (b.gap is not None and b.gap <= found.gap / 1.5)
        ]
        for width, band, outline, skewed, beyond in [*ends, found]:
            # a band lifted by glare over the limit in part of the side: only from a screen's edge
            # that is brighter inside (a dark UI's panel beside the bezel is as dark as it); a thin
            # bezel between a lit screen and a bright desk, which the blur lifts over it
            lit = band.level > limit and not (inner.polarity < 0 and band.floor <= limit)
            if not lit or _blurred_valley(scan, inner, width, band, beyond):
                # only where nothing darker is seen: the arm's dark flank beside its lit stripe is one too
                penalty = (SKEWED_OUTLINE if skewed else 0.0) + (BLURRED_PENALTY if lit else 0.0)
                darkest = 0.5 if beyond is None else float(beyond > band.level + 8.0)
                out.append(_Bezel(inner, width, band.level, inner.strength, outline, darkest, penalty))
    closed = [b for b in out if b.gap is not None]
    return closed or out


BLURRED_BEZEL_PX = 16.0  # the widest bezel the blur lifts over a screen's light from both sides
BLURRED_VALLEY = 15.0  # grey levels such a bezel still lies under the screen and the desk beside it
BLURRED_PENALTY = 1.0  # bezel quality lost: an outline's whole credit (``_Bezel.outline`` is up to 1)


def _blurred_valley(
    scan: _SideScan, inner: _Line, width: float | None, band: _Band, beyond: float | None
) -> bool:
    """A thin band from a screen's edge (``inner``, brighter inside) well darker than the lit screen
    inside it and the desk ``beyond`` it: a bezel, however bright the blur of both has made it."""
    if width is None or width > BLURRED_BEZEL_PX or beyond is None or inner.polarity > 0:
        return False
    inside = _beyond_level(scan, inner, -6.0, -2.0)
    return inside is not None and min(inside, beyond) >= band.level + BLURRED_VALLEY


# grey levels a light UI's page lies over its bezel, at least (bench seed 1 #176: 199; the dark UI of
# a once-failed notched phone: 28)
LIT_PAGE = 100.0


def _lit_inside(scan: _SideScan, bezel: _Bezel) -> bool:
    """The screen just inside the bezel's inner edge is a light UI's lit page, with no dark margin to
    take for bezel (its band is wider than the others' by the body's side, seen past a tilt)."""
    inside = _beyond_level(scan, bezel.screen, -6.0, -2.0)
    return inside is not None and inside >= bezel.level + LIT_PAGE


LIT_STRIP = 4.0  # grey levels a strip of lit screen (a dark UI's status bar) lies over the bezel
LIT_STRIP_PX = 3.0  # the narrowest such strip, and the narrowest band of bezel beyond it


def _holds_lit_strip(scan: _SideScan, bezel: _Bezel) -> bool:
    """Whether the band taken for ``bezel`` begins with lit screen: from its screen edge a band at
    least ``LIT_STRIP_PX`` wide, a falling edge, then to the outline a band ``LIT_STRIP`` levels
    darker or more. A dark UI's status bar is a few levels over the bezel, its edge there faint; the
    edge taken for the screen's (the app bar's, faint too beside the body's outline) lies that strip
    further in. A lit screen's clear edge (``CLEAR_EDGE``) is the screen's (what follows is its
    glow)."""
    inner = bezel.screen
    if bezel.gap is None or inner.strength >= CLEAR_EDGE * max(line.strength for line in scan.lines):
        return False
    start = inner.offset + inner.slope * scan.u
    end = start + bezel.gap
    for line in scan.lines:
        if line.polarity > 0:
            continue
        at = line.offset + line.slope * scan.u
        if float(np.median(at - start)) < LIT_STRIP_PX or float(np.median(end - at)) < LIT_STRIP_PX:
            continue
        strip, rest = _band_stats(scan, inner, at), _band_stats(scan, line, end)
        if strip is not None and rest is not None and strip.level >= rest.level + LIT_STRIP:
            return True
    return False


BAR_CROSSING_BLUR = 3.0  # px inside a screen's edge that its blur spans: a band's extra part is judged past
BEZEL_STEADY = 3.0  # grey levels: a bezel nothing lies over stays this close to its level along the side
BAR_SAMPLES = 3  # samples along a side: the fewest a bar across its band spans (fewer are a glyph's stroke)


def _crossed_by_lit_bar(scan: _SideScan, bezel: _Bezel, narrow: float) -> bool:
    """Whether a dark UI's bar (its status bar, a tab bar) runs across the band taken for ``bezel``,
    which is wider than the ``narrow`` width other sides agree on: in a run of samples along the side,
    the band's extra part (clear of its edge's blur) is ``LIT_STRIP`` levels brighter than the bezel
    beyond it, which stays at its level there (the arm over the band changes both). A chin is one
    material along its whole length; a dark UI's margin as dark as the bezel is not, where a bar
    crosses it. A run along more than half the side is a lit screen's glow, not a bar (and a screen
    edge as clear as the side's strongest is a lit screen's)."""
    if bezel.gap is None or bezel.gap - narrow < BAR_CROSSING_BLUR + 1.0 + LIT_STRIP_PX:
        return False
    if bezel.screen.strength >= CLEAR_EDGE * max(line.strength for line in scan.lines):
        return False
    start = (bezel.screen.offset + bezel.screen.slope * scan.u)[:, None]
    split = start + bezel.gap - narrow
    at = scan.offsets[None, :]
    extra = (at >= start + BAR_CROSSING_BLUR) & (at <= split - 1.0)
    beyond = (at >= split + 1.0) & (at <= start + bezel.gap - 2.0)  # clear of the outline's blur
    extra_n, beyond_n = extra.sum(axis=1), beyond.sum(axis=1)
    judged = (extra_n > 0) & (beyond_n > 0)
    if judged.mean() < 0.5:
        return False
    extra_level = np.where(extra, scan.profiles, 0.0).sum(axis=1) / np.maximum(extra_n, 1)
    beyond_level = np.where(beyond, scan.profiles, 0.0).sum(axis=1) / np.maximum(beyond_n, 1)
    steady = np.abs(beyond_level - np.median(beyond_level[judged])) <= BEZEL_STEADY
    lit = judged & steady & (extra_level >= beyond_level + LIT_STRIP)
    longest = max((end - begin + 1 for begin, end in _runs(lit)), default=0)
    return BAR_SAMPLES <= longest <= 0.5 * len(scan.u)


def _line_points(scan: _SideScan, line: _Line) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Two points on ``line`` in image px."""
    pts = []
    for u in (-1.0, 1.0):
        pts.append(scan.base + u * scan.tangent + (line.offset + line.slope * u) * scan.normal)
    return pts[0], pts[1]


def _quad_of_lines(scans: list[_SideScan], lines: list[_Line]) -> Quad | None:
    fits = []
    for scan, line in zip(scans, lines, strict=True):
        p, q = _line_points(scan, line)
        d = (q - p) / float(np.linalg.norm(q - p))
        fits.append(_SideFit(p, d, 1.0, line.strength, line.offset))
    return _intersect_fits(fits)


# grey levels between the brightest and the darkest side's bezel that cost a combination one unit of a
# side's quality: one material, a bezel differs from side to side only by glare; the desk beyond a dark
# body's outline, taken for the bezel, is far brighter. Dearer (15) and a side left unseen beats the
# arm's band beside a phone, whose quad grown to the arm's far edge then wins
BEZEL_LEVEL_RANGE = 20.0


def fit_screen_in_body(
    value_f: NDArray[np.float32], rough: Quad, samples: int, step: float = 0.5
) -> tuple[Quad, float] | None:
    """The screen near a rough quadrilateral (a body's outline, the screen itself or a part of it):
    per side, the edge of the screen is the inner edge of the bezel — a uniform band darker than the
    screen's light, between that edge and the body's outline. The bezel is equally wide on every side
    of a device (up to perspective; a housing may cover one side), so a side whose screen edge cannot
    be seen (a dark UI on a black bezel) is placed that far inside its outline. Returns the quad and
    a 0..1 evidence score (share of sides with a seen bezel, and their agreement)."""
    size = math.sqrt(abs(polygon_area(rough)))
    if float(side_lengths(rough).min()) < 8.0 or not np.isfinite(rough).all():
        return None
    reach = max(10.0, 0.2 * size)
    mask = np.zeros(value_f.shape, np.uint8)
    cv2.fillConvexPoly(mask, np.round(rough).astype(np.int32), 1)
    inside = value_f[mask > 0]
    if inside.size < 50:
        return None
    bright = float(np.percentile(inside, 90))
    # a dark UI's edge against its bezel is faint: fainter edges count near a dark screen
    min_edge = _edge_threshold(bright)
    scans = [
        _scan_side(value_f, rough[i], rough[(i + 1) % 4], reach, samples, step, min_edge) for i in range(4)
    ]
    options = [_prefer_outermost(_bezels(scan, bright)) for scan in scans]
    levels = [min(b.level for b in o if b.gap is not None) for o in options if any(b.gap for b in o)]
    if levels:  # an open band is the bezel only if it looks like the bezels seen elsewhere
        typical_level = float(np.median(levels))
        options = [
            [b for b in o if b.gap is not None or abs(b.level - typical_level) <= 20.0] for o in options
        ]
    seen = [i for i in range(4) if options[i]]
    if len(seen) < 2:
        return None
    # the combination of per-side hypotheses whose bezel widths agree best (relative to the side's
    # scale), preferring strong edges; a side without a seen bezel gets the typical width
    best: tuple[float, list[_Bezel | None]] | None = None
    for combo in _combinations(options, bright):
        seen_here = [c for c in combo if c is not None]
        if len(seen_here) < 2:
            continue
        gaps = np.array([c.gap for c in seen_here if c.gap is not None])
        spread = float(np.std(np.log(gaps))) if len(gaps) > 1 else 0.3
        side_levels = [c.level for c in seen_here]
        value = (
            sum(_bezel_quality(c, bright) for c in seen_here)
            - 6.0 * spread
            - (max(side_levels) - min(side_levels)) / BEZEL_LEVEL_RANGE
        )
        if best is None or value > best[0]:
            best = (value, combo)
    if best is None:
        return None
    chosen = best[1]
    if sum(c is not None for c in chosen) < 2:
        return None
    gaps = np.array([c.gap for c in chosen if c is not None and c.gap is not None])
    typical = float(np.median(gaps)) if len(gaps) else None
    bezel_level = float(np.median([c.level for c in chosen if c is not None]))
    lines: list[_Line] = []
    n_seen = 0
    lengths = side_lengths(rough)
    for i, c in enumerate(chosen):
        if c is not None and (c.gap is None or typical is None or 1 / 2.2 <= c.gap / typical <= 2.2):
            # a device's bezels along its long sides are its narrowest (a housing or a chin widens a
            # short side's): a long side's band wider than a width two other sides agree on ends at
            # a dark UI's own boundary, and the side lies that width inside its outline (a bezel
            # seen, as wide as elsewhere); so does any side's band that begins with lit screen (a
            # dark UI's status bar, dimmer than the UI but brighter than the bezel) or that a dark
            # UI's bar crosses (its margin, as dark as the bezel, taken for a chin). A light UI's lit
            # page has no dark margin: its long side's band is wider by the body's side a tilt shows
            narrow = _narrowest_agreed(
                [o.gap for o in chosen if o is not None and o is not c and o.gap is not None]
            )
            if (
                c.gap is not None
                and narrow is not None
                and (
                    (
                        lengths[i] > lengths[(i + 1) % 4]
                        and c.gap > 1.3 * narrow
                        and not _lit_inside(scans[i], c)
                    )
                    or (
                        c.gap > narrow + LIT_STRIP_PX
                        and (_holds_lit_strip(scans[i], c) or _crossed_by_lit_bar(scans[i], c, narrow))
                    )
                )
                and (moved := _outline(scans[i], narrow, bezel_level)) is not None
            ):
                lines.append(moved)
            else:
                lines.append(_unlit_strip(scans[i], c, typical) or c.screen)
            n_seen += 1
            continue
        # no bezel seen here: the outline, if one is, moved in by the typical width
        outline = _outline(scans[i], typical, bezel_level) if typical is not None else None
        if outline is None:
            return None
        lines.append(outline)
    quad = _quad_of_lines(scans, lines)
    if quad is None:
        return None
    spread = float(np.std(np.log(gaps))) if len(gaps) > 1 else 0.5
    darkest = float(np.mean([c.darkest for c in chosen if c is not None]))
    return quad, 0.5 * n_seen / 4 + 0.25 * max(0.0, 1.0 - spread / 0.5) + 0.25 * darkest


PANEL_LINE_DEPTH = 1.0  # grey levels a panel's edge line lies under the bezel and the screen beside it
PANEL_STEP_DEPTH = 2.5  # grey levels a dark UI lies under its bezel, at least, for its edge to show
PANEL_STEP_BEZEL = 5.0  # grey levels a step's bezel may lie off the other sides' (one finish, glare)
PANEL_STEP_FOOT = 3.5  # px inside a blurred step's middle that its foot lies, at most
PANEL_BORDER_DEPTH = 0.5  # grey levels the panel's unlit border at a step's foot lies under the UI
PANEL_LINE_AGREE = 1.25  # the widest bezel width at which the line is seen over the narrowest
HOUSING_WIDTHS = (1.6, 3.0)  # a housing's bezel, in bezel widths: a side within this keeps its place
_PANEL_LINE_RIM = 6.0  # px inside a body's outline that its blurred edge spans
_PANEL_LINES_PER_SIDE = 5  # the outermost lines per side that are combined
_LINE_TILTS = np.tan(np.radians(np.linspace(-1.0, 1.0, 21)))  # of a panel's edge against its outline
# the most a side of the screen found so far may turn off the body's outline for the panel's edge to be
# looked for along it: as far as the panel's edge is tilted against the outline when looked for
PANEL_ALONG_MAX = float(_LINE_TILTS.max())


class _PanelEdge(NamedTuple):
    """A panel's edge seen across one side: ``width`` px inside the body's outline, a thin dark line
    (the glass over the panel's unlit border) or a ``step`` down into a UI darker than its bezel."""

    width: float
    step: bool
    inside: float  # the level 1.5-3.5 px inside it (the UI's, or the bezel's beside a line)
    outside: float  # the level 1.5-3.5 px outside it (the bezel's)


def _outline_aligned_profile(
    scan: _SideScan, outline: _Line, rel: NDArray[np.float64]
) -> NDArray[np.float64]:
    """The median along the side of its profiles, at ``rel`` px outward of ``outline`` (which may be
    tilted against the scanned side)."""
    rows = [
        np.interp(outline.offset + outline.slope * scan.u[r] + rel, scan.offsets, scan.profiles[r])
        for r in range(len(scan.u))
    ]
    return np.asarray(np.median(np.asarray(rows), axis=0), np.float64)


def _beside(profile: NDArray[np.float64], rel: NDArray[np.float64], p: float) -> tuple[float, float]:
    """The mean levels 1.5-3.5 px inside and outside of ``p``."""
    inner = float(profile[(rel >= p - 3.5) & (rel <= p - 1.5)].mean())
    outer = float(profile[(rel >= p + 1.5) & (rel <= p + 3.5)].mean())
    return inner, outer


def _panel_edges(profile: NDArray[np.float64], rel: NDArray[np.float64], limit: float) -> list[_PanelEdge]:
    """The panel's edges in ``profile`` (px inside the outline, up to ``limit``, outermost first), each
    with a flat band (the bezel) from it to the outline: a thin line ``PANEL_LINE_DEPTH`` under the
    levels either side, those two alike (a line, not a lit screen's edge); or a step down into a
    screen ``PANEL_STEP_DEPTH`` darker than the bezel (a lit screen is brighter than its bezel)."""
    # the levels beside each position, 2 samples further either way than edges are looked for (a
    # step is where the difference peaks)
    levels = np.full((len(rel), 2), np.nan)
    for j, p in enumerate(rel):
        if -limit - 2.0 <= p <= -_PANEL_LINE_RIM - 1.5:
            levels[j] = _beside(profile, rel, float(p))
    steps = np.where(np.isnan(levels[:, 0]), -np.inf, levels[:, 1] - levels[:, 0])
    found: list[_PanelEdge] = []
    for j in range(len(rel) - 1, -1, -1):
        p = float(rel[j])
        if p > -_PANEL_LINE_RIM - 3.5:
            continue  # too close to the outline for a bezel band between the two
        if p < -limit:
            break
        band = profile[(rel >= p + 2.0) & (rel <= -_PANEL_LINE_RIM)]
        if band.size < 4 or float(band.max() - band.min()) > 4.0:
            continue
        inner, outer = (float(v) for v in levels[j])
        depth = min(inner, outer) - float(profile[j])
        if (
            depth >= PANEL_LINE_DEPTH
            and profile[j] <= profile[max(0, j - 2) : j + 3].min()
            and abs(inner - outer) <= max(3.0, depth)
        ):
            found.append(_PanelEdge(-p, False, inner, outer))
        elif steps[j] >= PANEL_STEP_DEPTH and steps[j] >= steps[max(0, j - 2) : j + 3].max():
            found.append(_PanelEdge(-p, True, inner, outer))
    # a line's outer flank steps down into it: the line is the edge
    return [
        e
        for e in found
        if not (e.step and any(not f.step and e.width < f.width <= e.width + PANEL_STEP_FOOT for f in found))
    ]


def panel_edge_quad(
    value_f: NDArray[np.float32], body: Quad, current: Quad | None, samples: int
) -> Quad | None:
    """The screen in a device ``body`` told by the panel's own edge (see ``_panel_edge_fit``)."""
    fit = _panel_edge_fit(value_f, body, current, samples)
    return None if fit is None else fit[0]


def _panel_edge_fit(
    value_f: NDArray[np.float32], body: Quad, current: Quad | None, samples: int
) -> tuple[Quad, int] | None:
    """The screen in a device ``body`` told by the panel's own edge. Between the bezel and the
    screen's light runs the glass over the panel's unlit border: a thin line a level or two darker
    than both, parallel to the outline one bezel width inside it; a UI darker than its bezel steps
    down there (a step counts beside a ``current`` screen only: a panel that is off steps down too).
    A dark UI as dark as its bezel, or darker, has no other edge there, and its own boundaries
    further in pass for the screen's. The edge must show on three or four sides at widths that agree
    (``PANEL_LINE_AGREE``). A side without it keeps ``current``'s side (the screen found so far)
    where that lies a housing's width inside the outline (``HOUSING_WIDTHS``) or unlit glass lies
    between the two, else lies as far in as the others. The edge is looked for along the outline,
    and along ``current``'s sides where they turn at most ``PANEL_ALONG_MAX`` off it; the search that
    shows it on more sides stands, the outline's where both show as many. Returns the quad and how
    many sides show the edge; None if fewer than three."""
    size = math.sqrt(abs(polygon_area(body)))
    limit = 0.2 * size
    rel = np.arange(-limit - 4.0, 4.0, 0.5)
    kept = body if current is None else _in_order_of(current, body)
    insets = np.zeros(4) if current is None else _insets(body, current) * size
    scans: list[_SideScan] = []
    outlines: list[_Line] = []
    for i in range(4):
        scan = _scan_side(value_f, body[i], body[(i + 1) % 4], limit + 8.0, samples, 0.5, 1.0)
        near = [ln for ln in scan.lines if abs(ln.offset) <= _PANEL_LINE_RIM]
        if not near:
            return None
        scans.append(scan)
        outlines.append(max(near, key=lambda ln: ln.strength))
    alignments = [outlines]
    if current is not None:
        # the panel's edge runs along the screen found so far (its sides lie on the UI's, square to
        # the screen); the body's outline, at another depth and rounded at its corners, may run a
        # degree off it, which smears a faint line over px along a long side
        alongs = []
        for i, (scan, outline) in enumerate(zip(scans, outlines, strict=True)):
            slope = _slope_in(scan, kept[i], kept[(i + 1) % 4])
            turned = abs(slope - outline.slope) <= PANEL_ALONG_MAX
            alongs.append(
                _Line(outline.offset, slope, outline.strength, outline.polarity) if turned else outline
            )
        if alongs != outlines:
            alignments.append(alongs)

    def fit_along(lines: list[_Line]) -> tuple[Quad, int] | None:
        profiles = [
            _outline_aligned_profile(scan, line, rel) for scan, line in zip(scans, lines, strict=True)
        ]
        # a panel that is off steps down from its bezel too: a step marks the edge of a screen found
        # lit (``current``), not of a dark slab
        options: list[list[_PanelEdge | None]] = []
        for profile in profiles:
            edges = [e for e in _panel_edges(profile, rel, limit) if current is not None or not e.step]
            options.append([*edges[:_PANEL_LINES_PER_SIDE], None])
        best: tuple[tuple[int, int, float], tuple[_PanelEdge | None, ...]] | None = None
        for combo in map(_stepping_into_the_ui, itertools.product(*options)):
            widths = [e.width for e in combo if e is not None]
            if len(widths) < 3 or max(widths) > PANEL_LINE_AGREE * min(widths):
                continue
            # the most sides, then the most lines (a step may be a UI's boundary, glare over its
            # bezel), then the outermost edges
            key = (len(widths), sum(e is not None and not e.step for e in combo), -sum(widths))
            if best is None or key > best[0]:
                best = (key, combo)
        if best is None:
            return None
        chosen = best[1]
        seen = [e for e in chosen if e is not None]
        typical = float(np.median([e.width for e in seen]))
        low, high = HOUSING_WIDTHS
        unlit_under = min(
            float(np.median([e.inside for e in seen])), float(np.median([e.outside for e in seen]))
        )
        fits = []
        for i, edge_seen in enumerate(chosen):
            if edge_seen is None and (
                low * typical <= insets[i] <= high * typical
                or (current is not None and _unlit_between(profiles[i], rel, insets[i], unlit_under))
            ):
                p, q = kept[i], kept[(i + 1) % 4]
            else:
                o = outlines[i] if edge_seen is None else lines[i]
                width = typical if edge_seen is None else edge_seen.width
                edge = _Line(o.offset - width, o.slope, o.strength, 1)
                if edge_seen is not None:
                    edge = _tilted_to_edge(scans[i], edge, edge_seen.step)
                p, q = _line_points(scans[i], edge)
            fits.append(_SideFit(p, (q - p) / float(np.linalg.norm(q - p)), 1.0, 1.0, 0.0))
        quad = _intersect_fits(fits)
        return None if quad is None else (quad, len(seen))

    found: tuple[Quad, int] | None = None
    for lines in alignments:
        fit = fit_along(lines)
        if fit is not None and (found is None or fit[1] > found[1]):
            found = fit
    return found


def _stepping_into_the_ui(combo: tuple[_PanelEdge | None, ...]) -> tuple[_PanelEdge | None, ...]:
    """``combo`` without its steps that do not step from the bezel down into the UI the other sides
    show: from a level ``PANEL_STEP_BEZEL`` off the bezel's elsewhere (glare over a UI's boundary, a
    housing of another finish), or into glass ``PANEL_STEP_DEPTH`` darker than the UI elsewhere (a
    housing's edge over unlit glass). Those sides do not show the panel's edge."""
    if sum(e is not None for e in combo) < 2 or not any(e is not None and e.step for e in combo):
        return combo

    def into_the_ui(i: int, e: _PanelEdge) -> bool:
        others = [o for k, o in enumerate(combo) if o is not None and k != i]
        bezel = float(np.median([o.outside for o in others]))
        ui_level = float(np.median([o.inside for o in others]))
        return abs(e.outside - bezel) <= PANEL_STEP_BEZEL and e.inside >= ui_level - PANEL_STEP_DEPTH

    return tuple(
        None if e is not None and e.step and not into_the_ui(i, e) else e for i, e in enumerate(combo)
    )


def _unlit_between(
    profile: NDArray[np.float64], rel: NDArray[np.float64], inset: float, under: float
) -> bool:
    """Whether the band from a side ``inset`` px inside the outline out to the outline's rim (of an
    outline-aligned ``profile``) is unlit glass, ``PANEL_STEP_DEPTH`` darker than ``under`` (the
    bezel's and the UI's levels where the panel's edge shows): a housing over the panel's edge, which
    hides it there, and the screen found ends where the light does."""
    band = profile[(rel >= -inset + 2.0) & (rel <= -_PANEL_LINE_RIM)]
    return band.size >= 4 and float(np.median(band)) < under - PANEL_STEP_DEPTH


def _slope_in(scan: _SideScan, p: NDArray[np.float64], q: NDArray[np.float64]) -> float:
    """The slope of the line through ``p`` and ``q`` in ``scan``'s frame (offset per along-side px)."""
    (up, op), (uq, oq) = (((x - scan.base) @ scan.tangent, (x - scan.base) @ scan.normal) for x in (p, q))
    return float((oq - op) / (uq - up)) if abs(uq - up) > 1e-9 else 0.0


def _tilted_to_edge(scan: _SideScan, edge: _Line, step: bool) -> _Line:
    """``edge`` (at a panel edge found parallel to the outline, or to a side found) turned and moved to
    where the line lies darkest, or the ``step`` is steepest: the panel's edge is at another depth than
    the body's outline, so perspective may tilt the two apart a little."""
    rel = np.arange(-8.0, 6.01, 0.25)
    near = np.flatnonzero(np.abs(rel) <= 2.0)
    tried: list[tuple[float, float, float, NDArray[np.float64]]] = []  # contrast, offset, slope, profile
    for tilt in _LINE_TILTS:
        slope = edge.slope + float(tilt)
        profile = _outline_aligned_profile(scan, _Line(edge.offset, slope, edge.strength, edge.polarity), rel)
        if step:
            contrast = np.array(
                [outer - inner for inner, outer in (_beside(profile, rel, rel[j]) for j in near)]
            )
        else:
            contrast = min(profile[near[0]], profile[near[-1]]) - profile[near]
        k = int(np.argmax(contrast))
        tried.append((float(contrast[k]), float(rel[near[k]]), slope, profile))
    _, at, slope, profile = max(tried, key=lambda t: t[0])
    if step:
        # a blurred step's middle is the edge, unless the panel's unlit border shows at its foot (a
        # line darker than the UI further in): the screen begins at that line, as where no step is
        foot = (rel >= at - PANEL_STEP_FOOT) & (rel <= at)
        ui_level = float(profile[(rel >= at - PANEL_STEP_FOOT - 2.5) & (rel <= at - PANEL_STEP_FOOT)].mean())
        darkest = int(np.argmin(profile[foot]))
        if float(profile[foot][darkest]) <= ui_level - PANEL_BORDER_DEPTH:
            at = float(rel[foot][darkest])
    return _Line(edge.offset + at, slope, edge.strength, edge.polarity)


def _within(outer: Quad, inner: Quad, tolerance: float = 2.0) -> bool:
    """Every corner of ``inner`` lies inside ``outer``, up to ``tolerance`` px outside it."""
    contour = outer.astype(np.float32).reshape(-1, 1, 2)
    return all(cv2.pointPolygonTest(contour, (float(x), float(y)), True) >= -tolerance for x, y in inner)


def _out_to_panel_edge(
    value_f: NDArray[np.float32], quad: Quad, bodies: list[Quad], image_area: float, config: ScreenConfig
) -> Quad:
    """``quad``, or the panel's edge in the smallest body holding it where that edge holds it and
    runs further out (a dark UI's own boundary taken for the screen's). A larger panel whose edge
    shows on all four sides may leave ``quad`` up to half a bezel width out: a side fitted where the
    bezel is lighter than a dark UI lies out in the bezel."""
    holding = [b for b in bodies if _within(b, quad)]
    if not holding:
        return quad
    body = min(holding, key=lambda b: abs(polygon_area(b)))
    fit = _panel_edge_fit(value_f, body, quad, config.side_samples)
    if fit is None or not _plausible(fit[0], image_area, config):
        return quad
    panel, sides_seen = fit
    bezel = float(np.median(_insets(body, panel))) * math.sqrt(abs(polygon_area(body)))
    larger = abs(polygon_area(panel)) > abs(polygon_area(quad))
    if not _within(panel, quad, 0.5 * bezel if larger and sides_seen == 4 else 2.0):
        return quad
    moved = float(np.linalg.norm(_in_order_of(panel, quad) - quad, axis=1).max())
    return panel if moved > 3.0 else quad


def _narrowest_agreed(gaps: list[float], ratio: float = 1.3) -> float | None:
    """The narrowest of ``gaps`` that another agrees with (within ``ratio``): a bezel width two sides
    show, not one side's stray edge."""
    for g in sorted(gaps):
        if sum(max(g, h) <= ratio * min(g, h) for h in gaps) >= 2:
            return g
    return None


def _edge_threshold(bright: float) -> float:
    """The weakest gradient (grey levels per px) taken for an edge near a screen whose light reaches
    ``bright``: a screen's edge is as sharp as the screen is bright, 2 for a lit UI, down to 1.2 (the
    noise floor of the averaged profiles) for a dark one."""
    return float(np.clip(bright / 50.0, 1.2, 2.0))


UNLIT_STRIP_MIN_WIDTH = 0.65  # of the bezel's width: the narrowest band of unlit glass


def _row_means(scan: _SideScan, mask: NDArray[np.bool_]) -> NDArray[np.float64]:
    """The mean of the profiles within ``mask`` at each sample along the side (0 where it is empty)."""
    return np.asarray(
        np.where(mask, scan.profiles, 0.0).sum(axis=1) / np.maximum(mask.sum(axis=1), 1), np.float64
    )


def _unlit_strip(scan: _SideScan, bezel: _Bezel, bezel_width: float | None) -> _Line | None:
    """The inner edge of a uniform band along the whole side just inside the screen's edge, darker
    than the bezel: unlit glass (a housing covering the panel's edge), not part of the lit screen.
    Where the arm crosses the side it covers the bezel as well: those samples are not judged.
    A housing covers about as much of the panel as the bezel is wide (0.75 to 1.25 of its width
    on the framed devices); a band much narrower (``UNLIT_STRIP_MIN_WIDTH`` of ``bezel_width``,
    the width the sides agree on) is a dark UI's own margin or bar, and the screen's edge stays."""
    lines = list(scan.lines)
    j = lines.index(bezel.screen)
    edge = bezel.screen.offset + bezel.screen.slope * scan.u
    outline = edge + bezel.gap if bezel.gap is not None else np.full_like(edge, scan.offsets[-1])
    bezel_means = _row_means(scan, _band_mask(scan, bezel.screen, outline))
    # along the side the bezel's level changes only smoothly (glare): far off it, something lies over it
    uncovered = np.abs(bezel_means - bezel.level) <= 6.0
    if uncovered.mean() < 0.6:  # the strip is judged on at least 60 % of the side
        return None
    found: _Line | None = None
    for inner in reversed(lines[:j]):
        if edge[0] - inner.offset - inner.slope * scan.u[0] < 3.0:
            continue
        band = _band_stats(scan, inner, edge, whole_side=True, rows=uncovered)
        if band is None or not band.uniform:
            break
        # a few levels under the bezel, a band may be a dark UI's own margin; inside a light UI's
        # clear edge a band as dark as the bezel (up to glare's 2 levels over it) is unlit glass
        inside = _beyond_level(scan, inner, -6.0, -2.0)
        lit = inside is not None and inside >= bezel.level + 40.0
        # glare lifts strip and bezel unevenly along the side, and the strip is judged on the rows where
        # the bezel is steady, which may leave out the reflection's ends: the strip is dark enough if
        # it is by its level or beside the bezel, row by row
        strip = _band_mask(scan, inner, edge)
        paired = uncovered & strip.any(axis=1)
        beside = float(np.median((bezel_means - _row_means(scan, strip))[paired]))
        least = -2.0 if lit else 4.0
        if bezel.level - band.level < least and beside < least:
            break
        # the lit screen inside is brighter than the strip; a dark UI may continue the strip's level
        # past the screen's edge, whose step is the clearest
        if inner.polarity < 0 and (found is None or inner.strength > found.strength):
            found = inner
    if found is not None and bezel_width is not None:
        width = float(np.median(edge - found.offset - found.slope * scan.u))
        if width < UNLIT_STRIP_MIN_WIDTH * bezel_width:
            return None
    return found


def _outline(scan: _SideScan, gap: float, level: float) -> _Line | None:
    """The strongest edge with a uniform band ``gap`` px inside it as dark as the bezel seen elsewhere
    (``level``) or darker (glare lifts the bezel on some sides only), moved in by ``gap``."""
    best: _Line | None = None
    for line in scan.lines:
        inner = _Line(line.offset - gap, line.slope, line.strength, line.polarity)
        band = _band_stats(scan, inner, line.offset + line.slope * scan.u)
        if band is None or not band.uniform or band.level - level > 15.0:
            continue
        if best is None or line.strength > best.strength:
            best = _Line(inner.offset, line.slope, line.strength, line.polarity)
    return best


def _prefer_outermost(bezels: list[_Bezel]) -> list[_Bezel]:
    """The screen's edge is the first edge inside the bezel: of two hypotheses on one side, the one
    with the wider band (more of a dark screen counted as bezel) is the less likely."""
    gaps = [b.gap for b in bezels if b.gap is not None]
    if not gaps:
        return bezels
    narrowest = min(gaps)
    return [
        b if b.gap is None else replace(b, penalty=b.penalty + min(1.0, 0.05 * (b.gap - narrowest)))
        for b in bezels
    ]


def _bezel_quality(bezel: _Bezel, bright: float) -> float:
    """A clear screen edge, a bezel much darker than the screen's light, ending at the side's strongest
    edge (the body against the desk)."""
    return (
        min(1.0, bezel.strength / 10.0)
        + 2.0 * (bright - bezel.level) / max(bright, 1.0)
        + bezel.outline
        + bezel.darkest
        - bezel.penalty
    )


# a side's best hypotheses by their own quality that are combined: a dark UI's edge, the true one, may
# rank fourth under the UI's own stronger lines, and only the other sides' agreeing widths lift it
HYPOTHESES_PER_SIDE = 4


def _combinations(options: list[list[_Bezel]], bright: float) -> list[list[_Bezel | None]]:
    per_side: list[list[_Bezel | None]] = [
        [*sorted(o, key=lambda b: -_bezel_quality(b, bright))[:HYPOTHESES_PER_SIDE], None] for o in options
    ]
    combos: list[list[_Bezel | None]] = [[]]
    for side in per_side:
        combos = [[*c, o] for c in combos for o in side]
    return combos


# ---------------------------------------------------------------------------------------------- orientation


def rectified_size_for(quad: Quad, config: ScreenConfig) -> tuple[int, int]:
    """(width, height) of the rectified image for a TL,TR,BR,BL quad: the quad's (or the known
    physical) aspect, long side ``config.rectified_long_side``."""
    lengths = side_lengths(quad)
    width = (lengths[0] + lengths[2]) / 2
    height = (lengths[1] + lengths[3]) / 2
    if config.screen_size_mm is not None:
        mm_w, mm_h = config.screen_size_mm
        if (width >= height) != (mm_w >= mm_h):
            mm_w, mm_h = mm_h, mm_w
        width, height = mm_w, mm_h
    scale = config.rectified_long_side / max(width, height)
    return max(16, round(width * scale)), max(16, round(height * scale))


def homography_for(quad: Quad, size: tuple[int, int]) -> NDArray[np.float64]:
    """Undistorted camera px -> rectified px, in continuous coordinates (a pixel i spans [i, i+1])."""
    w, h = size
    dst = np.array([[0, 0], [w, 0], [w, h], [0, h]], np.float32)
    return np.asarray(cv2.getPerspectiveTransform(quad.astype(np.float32), dst), dtype=np.float64)


def text_axis_score(rectified: BgrImage) -> float:
    """Evidence that text lines run horizontally: blank rows between text lines are common,
    blank columns are not. Positive = horizontal, negative = vertical."""
    grey = cv2.cvtColor(cv2.resize(rectified, (160, 160), interpolation=cv2.INTER_AREA), cv2.COLOR_BGR2GRAY)
    edges = cv2.Canny(grey, 40, 120) > 0
    inner = edges[8:-8, 8:-8]
    rows = inner.mean(axis=1)
    cols = inner.mean(axis=0)
    return float((rows < 0.01).mean() - (cols < 0.01).mean())


def text_line_mass(rectified: BgrImage) -> float:
    """Total width of text-line-like blobs (short, wide runs of strokes along a row) per image width:
    large when text runs along the rows, near 0 when the image is turned by 90 degrees."""
    grey = cv2.cvtColor(rectified, cv2.COLOR_BGR2GRAY)
    h, w = grey.shape
    grad = cv2.morphologyEx(grey, cv2.MORPH_GRADIENT, np.ones((3, 3), np.uint8))
    _, binary = cv2.threshold(grad, 0, 255, cv2.THRESH_BINARY | cv2.THRESH_OTSU)
    joined = cv2.morphologyEx(
        binary, cv2.MORPH_CLOSE, cv2.getStructuringElement(cv2.MORPH_RECT, (max(3, w // 40), 1))
    )
    _, _, stats, _ = cv2.connectedComponentsWithStats(joined)
    widths = stats[1:, cv2.CC_STAT_WIDTH]
    heights = stats[1:, cv2.CC_STAT_HEIGHT]
    areas = stats[1:, cv2.CC_STAT_AREA]
    lines = (heights >= 3) & (heights < h // 10) & (widths >= 3 * heights) & (widths < 0.95 * w)
    lines &= areas > 0.3 * widths * heights
    return float(np.sum(widths[lines]) / w)


def alignment_score(rectified: BgrImage) -> float:
    """Evidence that the image is upright rather than upside down, for left-to-right UIs: text rows
    start at a common left margin and end ragged; a status bar sits in a thin band at the top."""
    grey = cv2.cvtColor(cv2.resize(rectified, (240, 240), interpolation=cv2.INTER_AREA), cv2.COLOR_BGR2GRAY)
    edges = (cv2.Canny(grey, 40, 120) > 0)[4:-4, 4:-4]
    rows = np.flatnonzero(edges.any(axis=1))
    if len(rows) < 8:
        return 0.0
    starts = np.array([np.argmax(edges[r]) for r in rows], float)
    ends = np.array([len(edges[r]) - 1 - np.argmax(edges[r][::-1]) for r in rows], float)
    left_margin = float(np.abs(starts - np.median(starts)).mean())
    right_margin = float(np.abs(ends - np.median(ends)).mean())
    return (right_margin - left_margin) / max(1.0, right_margin + left_margin)


def top_heaviness(rectified: BgrImage) -> float:
    """Evidence that the image is upright rather than upside down: a UI fills from the top (status and
    app bars, the first rows of a list, a dialog's title) and leaves its blank space at the bottom.
    The share of edge mass in the top half minus that in the bottom half, -1..1."""
    grey = cv2.cvtColor(cv2.resize(rectified, (240, 240), interpolation=cv2.INTER_AREA), cv2.COLOR_BGR2GRAY)
    rows = (cv2.Canny(grey, 40, 120) > 0)[4:-4, 4:-4].sum(axis=1)
    top, bottom = float(rows[: len(rows) // 2].sum()), float(rows[len(rows) // 2 :].sum())
    return (top - bottom) / max(top + bottom, 1.0)


CUTOUT_BAND = 0.06  # of a rectified screen's height: a notch or a punch hole lies within this of its top
CUTOUT_DARK = 15.0  # grey levels: a cutout is within this of the screen's darkest, this much under beside it


def camera_cutout_at_top(rectified: BgrImage) -> bool:
    """Whether the front camera's cutout (a notch, a punch hole) shows at the top edge: a blob as dark
    as the screen's darkest, centred on the edge, darker than what lies on either side of it by far.
    A phone that has one shows its UI upright with it at the top (it does not turn its UI upside down)."""
    h, w = rectified.shape[:2]
    grey = cv2.cvtColor(rectified, cv2.COLOR_BGR2GRAY)
    band = grey[: max(2, round(CUTOUT_BAND * h))]
    unlit = float(np.percentile(grey, 0.1))
    dark = np.asarray(band <= unlit + CUTOUT_DARK, np.uint8)
    count, labels, stats, _ = cv2.connectedComponentsWithStats(dark, connectivity=8)
    near, far = max(2, w // 80), max(5, w // 30)  # the ring beside it, clear of its blurred rim
    for k in range(1, count):
        x, y, bw, bh, _ = (int(v) for v in stats[k])
        centred = abs(x + bw / 2 - w / 2) <= 0.05 * w
        if not centred or not 0.03 * w <= bw <= 0.5 * w or bh < 0.01 * h or x < far or x + bw > w - far:
            continue
        rows = band[y : y + bh]
        beside = np.concatenate(
            [rows[:, x - far : x - near].ravel(), rows[:, x + bw + near : x + bw + far].ravel()]
        )
        inside = grey[y : y + bh, x : x + bw][labels[y : y + bh, x : x + bw] == k]
        if float(np.median(beside)) - float(np.median(inside)) >= CUTOUT_DARK:
            return True
    return False


def _rotations(quad: Quad) -> list[Quad]:
    return [np.roll(quad, -k, axis=0) for k in range(4)]


def choose_orientation(
    image: BgrImage,
    quad: Quad,
    config: ScreenConfig,
    previous: Quad | None = None,
    up_scorer: UpScorer | None = None,
) -> Quad:
    """Pick which corner is the screen's top-left among the 4 cyclic orderings of a clockwise quad."""
    options = _rotations(quad)
    if previous is not None:
        return min(options, key=lambda q: float(np.linalg.norm(q - previous, axis=1).sum()))

    def is_portrait(q: Quad) -> bool:
        lengths = side_lengths(q)
        return bool(lengths[0] + lengths[2] < lengths[1] + lengths[3])

    rects = []
    for q in options:
        size = rectified_size_for(q, ScreenConfig(rectified_long_side=480))
        rects.append(warp(image, homography_for(q, size), size))
    cutouts = [camera_cutout_at_top(r) for r in rects]
    if config.orientation != "auto":
        want_portrait = config.orientation == "portrait"
        axis = 0 if is_portrait(options[0]) == want_portrait else 1
    else:
        # text runs along rows: the axis whose rows hold text lines, else the camera's cutout at one
        # of the four edges (a phone's UI with little text: a lock screen, the arm over it), else the
        # blank-row layout cue
        masses = [text_line_mass(r) for r in rects[:2]]
        cutout_axes = {k % 2 for k in range(4) if cutouts[k]}
        if max(masses) > 0 and max(masses) >= 1.3 * min(masses):
            axis = int(np.argmax(masses))
        elif len(cutout_axes) == 1:
            axis = cutout_axes.pop()
        else:
            axis = int(np.argmax([text_axis_score(r) for r in rects[:2]]))
    kept = (axis, axis + 2)
    if up_scorer is None:  # the layout's alignment (-1..1) decides, unless the cutout marks the top
        return options[max(kept, key=lambda k: alignment_score(rects[k]) + 2.0 * cutouts[k])]
    # the reading of its text lines decides, unless the camera's cutout marks the top (as surely as a
    # reading all one way); where the UI's weight lies tips a reading the scorer is unsure of (small
    # text, the arm over it): the two ways up differ by twice a rect's heaviness
    return options[max(kept, key=lambda k: up_scorer(rects[k]) + 0.25 * top_heaviness(rects[k]) + cutouts[k])]


def warp(image: BgrImage, homography: NDArray[np.float64], size: tuple[int, int]) -> BgrImage:
    # warpPerspective samples at integer pixel centres; shift so pixel i's centre is at i + 0.5
    shift = np.array([[1, 0, -0.5], [0, 1, -0.5], [0, 0, 1]], np.float64)
    return np.asarray(
        cv2.warpPerspective(
            image, shift @ homography, size, flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT
        ),
        dtype=np.uint8,
    )


# ---------------------------------------------------------------------------------------------- public API


def _build_detection(
    quad: Quad, config: ScreenConfig, score: float, size: tuple[int, int] | None
) -> ScreenDetection:
    size = size if size is not None else rectified_size_for(quad, config)
    top = quad[1] - quad[0]
    deflection = math.degrees(math.atan2(top[1], top[0]))
    px_per_mm = 0.0
    if config.screen_size_mm is not None:
        px_per_mm = size[0] / (
            config.screen_size_mm[0]
            if size[0] <= size[1] or config.screen_size_mm[0] >= config.screen_size_mm[1]
            else config.screen_size_mm[1]
        )
    return ScreenDetection(
        True,
        tuple((float(x), float(y)) for x, y in quad),
        homography_for(quad, size),
        size,
        deflection,
        px_per_mm,
        float(min(1.0, max(0.0, score))),
    )


def _edge_density(edges: GreyImage, quad: Quad) -> float:
    """Share of edge pixels inside ``quad`` (shrunk a little: its own border is not texture)."""
    centre = quad.mean(axis=0)
    inner = centre + (quad - centre) * 0.9
    mask = np.zeros(edges.shape, np.uint8)
    cv2.fillConvexPoly(mask, np.round(inner).astype(np.int32), 1)
    inside = mask > 0
    return float((edges[inside] > 0).mean()) if inside.any() else 0.0


def _ui_texture(edges: GreyImage, quad: Quad) -> float:
    """0..1: a screen shows a UI, whose edges cover 2 % of it at least; a blank sheet of paper or a
    sticky note framed by the desk is no screen (0)."""
    return min(1.0, _edge_density(edges, quad) / 0.02)


# |interior angle - 90 deg| of a rectangle photographed up to ~35 degrees off the camera's axis (the
# bench's 12 degrees give at most 9)
MAX_CORNER_DEVIATION_DEG = 15.0
MAX_SCREEN_ASPECT = 2.6  # long side / short side: 21:9 phones are 2.33, and a tilt adds a little


def _grown(quad: Quad) -> list[Quad]:
    """``quad`` with one side moved outward by the quad's extent across it, for each side."""
    out = []
    for i in range(4):
        j, k, m = (i + 1) % 4, (i + 2) % 4, (i + 3) % 4
        grown = quad.copy()
        # side i->j moves away from the opposite side m<-k
        grown[i] = quad[i] + (quad[i] - quad[m])
        grown[j] = quad[j] + (quad[j] - quad[k])
        out.append(grown)
    return out


@dataclass(frozen=True, slots=True)
class _Rise:
    """An edge outside a scanned side across which brightness rises outward: a body's outline (the
    desk beyond the housing) or a light UI element's edge (beyond a dark UI's background)."""

    line: _Line
    inside: float  # level 2..6 px inside it
    beyond: float  # level 2..6 px beyond it


def extend_to_body(value_f: NDArray[np.float32], quad: Quad, samples: int) -> Quad | None:
    """A dark UI cut short at its own boundary (an app bar, a card on a black background) passes for the
    screen, its bezel invisible against it. The body around it tells: the screen ends one bezel width
    inside the body's outline on every side. Sides whose outline is a bezel width away stay; a side
    whose outline is much further out moves out to one bezel width inside it, if what it takes in shows
    a UI (a chin or unlit glass is as dark and uniform as the housing) or is too wide for a chin and
    not as black as unlit glass (a dark UI's empty part). None if no side moves."""
    sides = side_lengths(quad)
    size = math.sqrt(abs(polygon_area(quad)))
    scans: list[_SideScan] = []
    rises: list[list[_Rise]] = []  # per side, inner to outer
    for i in range(4):
        across = float(max(sides[(i + 1) % 4], sides[(i + 3) % 4]))
        # the screen may go on for three times the part seen (a dark UI's light card at one end of it)
        scan = _scan_side(value_f, quad[i], quad[(i + 1) % 4], max(10.0, 4.0 * across), samples, 1.0)
        scans.append(scan)
        rises.append(_rising_edges(scan))
    nearest = [r[0].inside for r in rises if r]
    if len(nearest) < 2:
        return None
    # an outline rises from the housing, darker than a UI's background (glare may lighten one side)
    housing = min(nearest) + 20.0
    outlines = [[r for r in side if r.inside <= housing] for side in rises]
    if sum(bool(o) for o in outlines) < 2:
        return None
    # and beyond it lies the desk, as beyond the other sides' outlines (a UI's light text or card
    # rises from a dark background too)
    desk = float(np.median([o[0].beyond for o in outlines if o]))
    on_desk = [[r for r in o if abs(r.beyond - desk) <= 50.0] for o in outlines]
    firsts = [o[0] for o in on_desk if o]
    if not firsts:
        return None
    # a side at the screen's edge has the outline a bezel width out (a thick HMI bezel may be a
    # quarter of the part seen); a side left inside the screen a little has it a little further
    reach_near = max(0.15 * size, 1.6 * min(r.line.offset for r in firsts))
    near = [r for r in firsts if r.line.offset <= reach_near]
    if len(near) < 2:
        return None
    bezel = min(r.line.offset for r in near)
    clear = 0.5 * float(np.median([r.line.strength for r in firsts]))
    lines, moved = [], False
    for scan, desk_side, any_side, side_rises in zip(scans, on_desk, outlines, rises, strict=True):
        # a side whose outline borders on something else (a sheet of paper, the arm) may move only
        # over lit screen, which no dark UI's light card rising from its background shows, to an
        # outline about as clear as the others (not a faint dark UI's text)
        o = desk_side or [r for r in any_side if r.line.strength >= clear]
        # a clear rise a bezel width out, from a dark band onto something as bright as the desk (the
        # desk, a sheet of paper on it), is the body's outline: the side is at the screen's edge, and
        # a dark object further out is no housing (its outline filtered as too light, by glare, or
        # not on the desk)
        at_body = any(
            r.line.offset <= reach_near
            and r.line.strength >= clear
            and r.inside <= housing + 20.0
            and r.beyond >= desk - 50.0
            for r in side_rises
        )
        if o and not at_body and o[0].line.offset > max(reach_near, 2.0 * bezel + 4.0):
            # the first outline out, or a stronger one just beyond it (the faint edge of a dark bar):
            # nothing beyond the body is the device
            first = o[0].line.offset
            body = max((r for r in o if r.line.offset <= first + 3.0 * bezel), key=lambda r: r.line.strength)
            edge = body.line.offset - bezel
            if _shows_ui(scan, edge, body.inside, bezel, lit_only=not desk_side):
                lines.append(_Line(edge, body.line.slope, body.line.strength, -1))
                moved = True
                continue
        lines.append(_Line(0.0, 0.0, 1.0, 1))
    return _quad_of_lines(scans, lines) if moved else None


def _rising_edges(scan: _SideScan) -> list[_Rise]:
    """The edges outside a scanned side that could be a body's outline: brightness rises outward
    across them, clearly."""
    found = []
    for line in scan.lines:
        if line.polarity < 0 or line.offset < 1.0 or line.strength < 4.0:
            continue
        inside = _beyond_level(scan, line, -6.0, -2.0)
        beyond = _beyond_level(scan, line)
        # the desk goes on beyond an outline; a row of text or a thin bar ends a few px beyond
        further = _beyond_level(scan, line, 8.0, 16.0)
        if inside is None or beyond is None or further is None:
            continue
        if min(beyond, further) >= inside + 8.0:
            found.append(_Rise(line, inside, beyond))
    return found


def _outline_around(value_f: NDArray[np.float32], screen: Quad, samples: int) -> Quad | None:
    """The body's outline around a screen, found from the screen itself: per side, the nearest edge
    outside it across which the brightness rises from the housing to the desk. The arm's shadow may
    hide one side's; it is put as far out as the other three are (None if fewer are seen)."""
    reach = max(10.0, _MAX_BEZEL * math.sqrt(abs(polygon_area(screen))))
    scans = [_scan_side(value_f, screen[i], screen[(i + 1) % 4], reach, samples, 1.0) for i in range(4)]
    rises = [_rising_edges(scan) for scan in scans]
    seen = [r[0].line for r in rises if r]
    if len(seen) < 3:
        return None
    typical = replace(seen[0], offset=float(np.median([line.offset for line in seen])), slope=0.0)
    return _quad_of_lines(scans, [r[0].line if r else typical for r in rises])


def _to_body(value_f: NDArray[np.float32], quad: Quad, image_area: float, config: ScreenConfig) -> Quad:
    """``quad`` extended to the body around it (:func:`extend_to_body`), or as it is."""
    extended = extend_to_body(value_f, quad, config.side_samples)
    if extended is None or not _plausible(extended, image_area, config):
        return quad
    # the moved sides' corners lean on the kept sides' angles, fitted on a short stretch: fit the bezel
    # again, unless that takes back what was added (the UI's boundary was the stronger edge)
    refit = fit_screen_in_body(value_f, extended, config.side_samples)
    if refit is None or not _plausible(refit[0], image_area, config):
        return extended
    return refit[0] if polygon_area(refit[0]) >= 0.85 * polygon_area(extended) else extended


EDGE_RUN_CONTRAST = 0.5  # of a side's screen-to-bezel contrast: where its edge still runs past a corner
BEZEL_AS_SEEN = 25.0  # grey levels the bezel beyond an edge may lie off its level along the side
MIN_LIT_EDGE = 15.0  # grey levels a lit screen lies over its bezel: a dark UI's faint edge is not traced
RUN_END_BLUR = 2.0  # px short of the screen's end that an edge's run along it may end (its blur)
END_BEFORE_CORNER = 6.0  # px before a corner that the edge beside it is followed from
# px outward a side moved to a run's end is tried at, the nearest first
_END_SHIFTS = sorted(np.arange(-RUN_END_BLUR, 6.01, 0.5), key=abs)
_EDGE_DEPTHS = np.array([2.0, 3.0, 4.0, 5.0])  # px either side of an edge where its two levels are read
_ALONG_SIDE = np.linspace(0.1, 0.9, 24)  # where along a side its edge is read (clear of the corners)


def _points_along(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    return a[None, :] + _ALONG_SIDE[:, None] * (b - a)[None, :]


def _levels_across(
    value_f: NDArray[np.float32],
    points: NDArray[np.float64],
    tangent: NDArray[np.float64],
    normal: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Per point on an edge, the brightness just inside and just outside it (``normal`` outward)."""
    offsets = np.concatenate([-_EDGE_DEPTHS[::-1], _EDGE_DEPTHS])
    profiles = _sampled_profiles(value_f, points, tangent, normal, offsets, (-1.0, 0.0, 1.0))
    inside, outside = np.split(profiles.astype(np.float64), 2, axis=1)
    return inside.mean(axis=1), outside.mean(axis=1)


class _LitEdge(NamedTuple):
    """A lit screen's edge against its bezel, along one side."""

    tangent: NDArray[np.float64]
    normal: NDArray[np.float64]  # outward
    contrast: float  # grey levels the screen inside lies over the bezel outside
    bezel: float


def _outward(
    a: NDArray[np.float64], b: NDArray[np.float64], centre: NDArray[np.float64]
) -> NDArray[np.float64]:
    tangent = (b - a) / float(np.linalg.norm(b - a))
    normal = np.array([tangent[1], -tangent[0]])
    return normal if float(np.dot((a + b) / 2 - centre, normal)) >= 0 else -normal


def _lit_edge(
    value_f: NDArray[np.float32],
    start: NDArray[np.float64],
    end: NDArray[np.float64],
    centre: NDArray[np.float64],
) -> _LitEdge | None:
    """The side ``start``->``end`` as a lit screen's edge, if along most of it the screen inside stands
    out from the bezel outside (None: a dark UI's faint edge, or the side is no edge)."""
    tangent = (end - start) / float(np.linalg.norm(end - start))
    normal = _outward(start, end, centre)
    inside, outside = _levels_across(value_f, _points_along(start, end), tangent, normal)
    lit = inside - outside >= MIN_LIT_EDGE
    if lit.sum() < 0.5 * len(lit):
        return None
    return _LitEdge(
        tangent, normal, float(np.median((inside - outside)[lit])), float(np.median(outside[lit]))
    )


def _holds_edge(
    value_f: NDArray[np.float32], points: NDArray[np.float64], edge: _LitEdge
) -> NDArray[np.bool_]:
    """Per point, whether ``edge`` runs through it: the screen inside stands out from the bezel outside."""
    inside, outside = _levels_across(value_f, points, edge.tangent, edge.normal)
    held = (inside - outside >= EDGE_RUN_CONTRAST * edge.contrast) & (
        np.abs(outside - edge.bezel) <= BEZEL_AS_SEEN
    )
    return np.asarray(held, dtype=np.bool_)


def _run_past(
    value_f: NDArray[np.float32], corner: NDArray[np.float64], edge: _LitEdge, reach: float
) -> float:
    """Px past ``corner`` that ``edge`` goes on along its line, up to where it is broken for 3 px (not
    by noise): negative where it ends before the corner (a corner set past the screen's end), 0 where
    it is broken before the corner already (by the arm or a UI's dark bar: where it ends is not seen)."""
    steps = np.arange(-END_BEFORE_CORNER, reach + 1e-6)
    held = _holds_edge(value_f, corner[None, :] + steps[:, None] * edge.tangent[None, :], edge)
    if held[:3].sum() < 2:
        return 0.0
    end, broken = float(steps[0]), 0
    for step, on in zip(steps, held, strict=True):
        if on:
            end, broken = float(step), 0
        elif (broken := broken + 1) >= 3:
            break
    return end


def past_occluded_ends(value_f: NDArray[np.float32], quad: Quad) -> Quad:
    """``quad`` with each side the arm or a UI's bar cut short moved out to where the screen ends: the
    two sides beside it are a lit screen's edges, and one runs on past its corner (the other may end
    under the arm, or a little before its corner where that was set past the screen's end). The side
    moves to both edges' ends at least, along the line that the edge runs along most of those through
    an end: as the side was, as the opposite side is, or through both."""
    out = quad.copy()
    centre = quad.mean(axis=0)
    for i in range(4):
        j, before, after = (i + 1) % 4, (i + 3) % 4, (i + 2) % 4
        a, b = out[i], out[j]
        edge_a = _lit_edge(value_f, out[before], a, centre)
        edge_b = _lit_edge(value_f, out[after], b, centre)
        if edge_a is None or edge_b is None:
            continue
        edges = (edge_a, edge_b)
        runs = [
            _run_past(value_f, corner, edge, 0.5 * float(np.linalg.norm(corner - start)))
            for corner, edge, start in ((a, edges[0], out[before]), (b, edges[1], out[after]))
        ]
        if max(runs) < 4.0:
            continue
        ends = (a + runs[0] * edges[0].tangent, b + runs[1] * edges[1].tangent)
        side = _LitEdge(
            (b - a) / float(np.linalg.norm(b - a)),
            _outward(a, b, centre),
            float(np.mean([e.contrast for e in edges])),
            float(np.mean([e.bezel for e in edges])),
        )
        opposite = out[before] - out[after]
        # not the side itself again, through a corner where its edge ends
        lines = [
            (end, d)
            for end, run in zip(ends, runs, strict=True)
            for d in ((b - a, opposite) if abs(run) >= 1.0 else (opposite,))
        ]
        best: tuple[int, NDArray[np.float64], NDArray[np.float64]] | None = None
        # a run ends a blur short of the screen's end: each line is tried a few px either way
        for (through, direction), shift in itertools.product(
            [*lines, (ends[0], ends[1] - ends[0])], _END_SHIFTS
        ):
            moved = through + shift * side.normal
            new_a = _line_intersection(out[before], a, moved, moved + direction)
            new_b = _line_intersection(out[after], b, moved, moved + direction)
            if (
                new_a is None
                or new_b is None
                or float(np.dot(new_a - a, edges[0].tangent)) < runs[0] - RUN_END_BLUR
                or float(np.dot(new_b - b, edges[1].tangent)) < runs[1] - RUN_END_BLUR
            ):
                continue
            support = int(_holds_edge(value_f, _points_along(new_a, new_b), side).sum())
            if best is None or support > best[0]:
                best = (support, new_a, new_b)
        if best is not None:
            out[i], out[j] = best[1], best[2]
    return out


def _ended(value_f: NDArray[np.float32], quad: Quad, image_area: float, config: ScreenConfig) -> Quad:
    """``quad`` with the sides cut short moved out (:func:`past_occluded_ends`) if that is a screen."""
    ended = past_occluded_ends(value_f, quad)
    return ended if _plausible(ended, image_area, config) else quad


UNLIT_GLASS = 6.0  # grey levels under the housing: unlit glass is black, a dark UI's background is not


def _shows_ui(scan: _SideScan, width: float, housing: float, bezel: float, lit_only: bool = False) -> bool:
    """The band ``width`` px wide outside the scanned side is part of a screen: lit (brighter than the
    housing) or, unless ``lit_only``, holding a UI (texts, icons: contrast along the side), where a
    chin or unlit glass is as dark and as uniform as the housing; or wider than a housing's widest
    bezel (``HOUSING_WIDTHS``, of the ``bezel`` seen elsewhere) and not as black as unlit glass: the
    empty part of a dark UI, which is as uniform as a chin, but no chin is that wide."""
    at = scan.offsets
    values = scan.profiles[:, (at > 1.0) & (at < width - 1.0)]
    if values.size == 0:
        return False
    level = float(np.median(values))
    if level >= housing + 6.0:
        return True
    if lit_only:
        return False
    along = np.std(values, axis=0)  # per offset: how much the band varies along the side
    wide = width > HOUSING_WIDTHS[1] * bezel and level > housing - UNLIT_GLASS
    return wide or float(np.percentile(along, 90)) >= 8.0


def _plausible(quad: Quad, image_area: float, config: ScreenConfig) -> bool:
    """A screen's size in the photo, nearly right angles, and no more elongated than a display."""
    area = polygon_area(quad)
    if not config.min_area_fraction * image_area <= area <= config.max_area_fraction * image_area:
        return False
    if _off_square_deg(quad) > MAX_CORNER_DEVIATION_DEG:
        return False
    sides = side_lengths(quad)
    across, along = sorted((float(sides[0] + sides[2]), float(sides[1] + sides[3])))
    # no display is that elongated: a screen grown across the desk to a decoy
    return along <= MAX_SCREEN_ASPECT * across


def _completed(quad: Quad) -> list[Quad]:
    """A quad with a corner no photographed rectangle has (pulled off by the arm across the screen):
    each corner replaced by the one completing the parallelogram the other three span."""
    if _off_square_deg(quad) <= MAX_CORNER_DEVIATION_DEG:
        return []
    out = []
    for i in range(4):
        completed = quad.copy()
        completed[i] = quad[(i + 1) % 4] + quad[(i + 3) % 4] - quad[(i + 2) % 4]
        out.append(completed)
    return out


def _contains(outer: Quad, inner: Quad) -> bool:
    """Every corner of ``inner`` lies inside ``outer`` (a pixel of tolerance), and it is much smaller
    (not the same screen with a strip more or less)."""
    return abs(polygon_area(inner)) < 0.67 * abs(polygon_area(outer)) and _within(outer, inner, 1.0)


def _desk_between(value: GreyImage, edges: GreyImage, outer: Quad, inner: Quad) -> bool:
    """What lies between ``outer`` and ``inner`` (a screen grown across the desk to a dark object, or a
    UI element inside its screen) is the desk: brighter than a device body and bare of UI."""
    mask = np.zeros(value.shape, np.uint8)
    cv2.fillConvexPoly(mask, np.round(outer).astype(np.int32), 1)
    centre = inner.mean(axis=0)
    cv2.fillConvexPoly(mask, np.round(centre + (inner - centre) * 1.15).astype(np.int32), 0)
    ring = mask > 0
    if not ring.any():
        return False
    return float(np.median(value[ring])) > _DARK_BODY and float((edges[ring] > 0).mean()) < 0.02


def _value(image: BgrImage) -> GreyImage:
    """The HSV value channel (max of B, G, R), as robotest.perception._image.value_channel but ~20x faster."""
    b, g, r = cv2.split(image)
    return np.asarray(cv2.max(cv2.max(b, g), r), dtype=np.uint8)


def _value_float(image: BgrImage) -> NDArray[np.float32]:
    return np.asarray(cv2.GaussianBlur(_value(image), (3, 3), 0), dtype=np.float32)


def detect_screen(
    image: BgrImage,
    config: ScreenConfig | None = None,
    previous: ScreenDetection | None = None,
    up_scorer: UpScorer | None = None,
) -> ScreenDetection:
    """Find the screen in an undistorted photo. Never raises for a photo without a screen: returns
    ``ScreenDetection.not_found``. ``previous`` (a detection of the same device) fixes which side is up."""
    config = config or ScreenConfig()
    bgr = as_bgr(image, "photo")
    h, w = bgr.shape[:2]
    scale = min(1.0, config.work_long_side / max(h, w))
    small = (
        bgr
        if scale == 1.0
        else cv2.resize(bgr, (round(w * scale), round(h * scale)), interpolation=cv2.INTER_AREA)
    )
    v_small = _value(np.asarray(small, dtype=np.uint8))
    if int(v_small.max()) - int(v_small.min()) < 12:
        return ScreenDetection.not_found()
    candidates = _candidates(v_small, config)
    if not candidates:
        return ScreenDetection.not_found()
    edges_small = np.asarray(cv2.Canny(cv2.GaussianBlur(v_small, (3, 3), 0), 40, 120), dtype=np.uint8)
    scored = sorted(((_score(v_small, edges_small, c), c) for c in candidates), key=lambda sc: -sc[0])
    # a device body (dark frame, low border contrast) stands for the screen inside it
    v_small_f = v_small.astype(np.float32)
    for _, cand in scored[:12]:
        inner = inner_screen(v_small_f, cand.quad, 32, min_inset=1.0)
        if inner is not None:
            inner_cand = _Candidate(inner, 1.0)  # the frame itself bounds it
            scored.append((_score(v_small, edges_small, inner_cand), inner_cand))
    scored.sort(key=lambda sc: -sc[0])
    value_f = _value_float(bgr)
    best_score = scored[0][0]
    settled: tuple[float, Quad] | None = None
    image_area = float(h * w)

    def judged(rough: Quad) -> tuple[float, float, Quad] | None:
        fitted = fit_screen_in_body(value_f, rough, config.side_samples)
        if fitted is None:
            return None
        quad, evidence = fitted
        if not _plausible(quad, image_area, config):
            return None
        look = _score(v_small, edges_small, _Candidate(quad * scale, 1.0))
        texture = _ui_texture(edges_small, quad * scale)
        return (0.6 * evidence + 0.4 * look) * texture, evidence * texture, quad

    fits = [f for _, cand in scored[: config.fit_candidates] if (f := judged(cand.quad / scale))]
    bodies = [outline / scale for outline in _outline_quads(v_small, config)]
    # a body's outline traced wrong (a dark desk's darker parts or the arm merged with it) holds the
    # screen unevenly, but the screen fitted in it may still be right: the outline found around the
    # screen tells. That fit leaned on a wrong outline, so it may be a few px off: it stands in for a
    # screen no other way finds, and beside the others for one elsewhere, not for a better fit of one
    by_own_outline: list[tuple[float, float, Quad]] = []
    for body in bodies:
        fit = judged(body)
        if fit is None or fit[0] <= 0:
            continue
        if _bezel_inside(body, fit[2]):
            fits.append(fit)
        elif (outline := _outline_around(value_f, fit[2], config.side_samples)) is not None and _bezel_inside(
            outline, fit[2]
        ):
            by_own_outline.append(fit)
    fits = [f for f in fits if f[0] > 0]
    if fits:
        found = list(fits)
        fits += [f for f in by_own_outline if all(_quad_distance(f[2], g[2]) > SAME_SCREEN_PX for g in found)]
    if not fits:
        # the arm may have cut a corner off every candidate: the other three corners span the screen;
        # or cut the light off a part of it (a candidate ends at a UI's bar): the body tells the rest
        roughs = [
            rough
            for _, cand in scored[:3]
            for rough in (
                *_completed(cand.quad / scale),
                extend_to_body(value_f, cand.quad / scale, config.side_samples),
            )
            if rough is not None
        ]
        fits = [f for rough in roughs if (f := judged(rough)) and f[0] > 0]
    old_settled: Quad | None = None
    if not fits:
        # no bezel around any candidate: the edge-settled best candidate, or a quad grown from it. A
        # candidate was scored at its rough outline, so each is re-scored where it settled (a sheet of
        # paper settles onto its own edges and loses its frame; a screen keeps its bezel)
        settled_looks = []
        for score, cand in scored[:3]:
            if score < config.min_score:
                break
            on_edges = _settle(value_f, cand.quad / scale, max(6.0, 3.0 / scale), config.side_samples)
            if on_edges is not None and (texture := _ui_texture(edges_small, on_edges * scale)) > 0:
                look = _score(v_small, edges_small, _Candidate(on_edges * scale, 1.0))
                settled_looks.append((look * texture, score, on_edges))
        if settled_looks:
            _, score, old_settled = max(settled_looks, key=lambda sl: sl[0])
            fits = [f for r in (old_settled, *_completed(old_settled)) if (f := judged(r)) and f[0] > 0]
            settled = (score, old_settled)
    if not fits and settled is None:
        fits = list(by_own_outline)
    fits.sort(key=lambda f: -f[0])
    seed = fits[0][2] if fits else old_settled
    if seed is not None:
        # the best may be a part of the screen (its light region cut by a button, the arm or a sheet
        # of paper beside it): try it grown across each side
        fits.extend(f for grown in _grown(seed) if (f := judged(grown)) and f[0] > 0)
        fits.sort(key=lambda f: -f[0])
    if fits:
        best_total, best_evidence, best_quad = fits[0]
        # a UI element framed by a dark background looks like a screen in its bezel, but the screen
        # holds its elements, never the other way round: a nearly as good quad around it wins (its
        # look suffers from what it holds: the arm, a dialog's shadow), unless what it adds is bare
        # desk (the screen grown to a dark object beside its device). Its bezel must be nearly as
        # clear too, one side unseen at most: grown across a textured desk to the arm, the look
        # holds up but the bezel evidence drops (0.99 -> 0.74)
        for total, evidence, quad in fits[1:]:
            nearly = evidence >= best_evidence - 0.05 or (
                total >= 0.75 * best_total and evidence >= best_evidence - 0.15
            )
            if (
                nearly
                and _contains(quad, best_quad)
                and not _desk_between(v_small, edges_small, quad * scale, best_quad * scale)
            ):
                best_total, best_evidence, best_quad = total, evidence, quad
        best_quad = _settled_fit(best_quad, judged, [f[2] for f in fits])
        best_quad = _ended(value_f, _to_body(value_f, best_quad, image_area, config), image_area, config)
        # sub-pixel, and the sides' exact angles (the bezel search tries them in 1-degree steps): the
        # strongest edge right at each side (the outline is further out than this)
        for _ in range(2):
            refined = refine_quad(value_f, best_quad, 2.0, config.side_samples, outermost=False)
            if refined is None or np.linalg.norm(refined[0] - best_quad, axis=1).max() > 3.0:
                break
            best_quad = refined[0]
        settled = (best_total, best_quad)
    elif settled is not None:
        settled = (
            settled[0],
            _ended(value_f, _to_body(value_f, settled[1], image_area, config), image_area, config),
        )
        if not _plausible(settled[1], image_area, config):
            settled = None  # no screen has that shape (the arm cut a corner off): none is found
    if settled is None:
        # no candidate held up, but a body may still show its panel's edge (a dark UI on its bezel)
        panels = [
            panel
            for body in bodies
            if (panel := panel_edge_quad(value_f, body, None, config.side_samples)) is not None
            and _plausible(panel, image_area, config)
        ]
        if not panels:
            return ScreenDetection.not_found(best_score)
        settled = (best_score, max(panels, key=lambda q: abs(polygon_area(q))))
    else:
        settled = (settled[0], _out_to_panel_edge(value_f, settled[1], bodies, image_area, config))
    score, quad = settled
    quad = _to_unlit_line(value_f, quad, config.side_samples)
    prev_quad = (
        np.asarray(previous.corners_px, np.float64) if previous is not None and previous.found else None
    )
    oriented = choose_orientation(bgr, quad, config, prev_quad, up_scorer)
    size = previous.rectified_size if previous is not None and previous.found else None
    if size is not None and (size[0] >= size[1]) != (side_lengths(oriented)[0] >= side_lengths(oriented)[1]):
        size = None
    return _build_detection(oriented, config, score, size)


UNLIT_LINE_DEPTH = 1.0  # grey levels the unlit line at a dark UI's edge lies under the UI, at least
UNLIT_LINE_REACH = 3.0  # px from a side that the unlit line may lie
UNLIT_LINE_ALONG = 1.5  # px around the line's place in the side's median profile: each sample's darkest
UNLIT_LINE_SKEW = 1.5  # px the samples' line may lie off their median at the side's ends
# A dark UI may leave a margin unlit but for its background, as dark as the bezel (an HMI app's 15
# px strip above its title bar): the strongest edge is then the title bar's, and the unlit line lies
# out past the margin. It is looked for this far out, where the profile falls from the side to it
# without rising by more than UNLIT_MARGIN_RISE (noise: nothing lit lies between), the margin just
# inside it lies no more than UNLIT_MARGIN_DEPTH over it and falls by no more than that from 2 to 3
# px out (a margin, not a light UI's blurred step still falling), and the bezel beyond rises at
# least UNLIT_FAR_DEPTH over it within 4 px and stays within UNLIT_MARGIN_BEYOND of the margin for
# UNLIT_BEZEL_SPAN px (a wide bezel, not a phone's thin one, whose blur rises to the desk, or a
# bezel's gradual rise to it).
UNLIT_LINE_FAR = 10.0
UNLIT_MARGIN_RISE = 1.0
UNLIT_MARGIN_DEPTH = 3.0
UNLIT_FAR_DEPTH = 2.0
UNLIT_MARGIN_BEYOND = 6.0
UNLIT_BEZEL_SPAN = 8.0
FAR_OFFSETS = np.arange(0.0, UNLIT_LINE_FAR + UNLIT_BEZEL_SPAN + 1e-6, 0.25)  # px out from a side


def _to_unlit_line(value_f: NDArray[np.float32], quad: Quad, samples: int) -> Quad:
    """A dark UI: where the UI's light ends, the panel's unlit border shows as a thin line darker
    than the UI and the bezel beside it. The strongest edge near it is not the screen's: on a bezel
    brighter than the UI, the step up to the bezel a px or two outside the screen; on one about as
    bright as the UI, either flank of the line, whichever noise makes stronger; past a margin the UI
    leaves as dark as its bezel, the title bar's step (see UNLIT_LINE_FAR). A side near such a line
    is fitted to it (its darkest along each sample: the line is thin)."""
    offsets = np.arange(-UNLIT_LINE_REACH - 1.0, UNLIT_LINE_REACH + 1.0 + 1e-6, 0.25)
    window = np.flatnonzero(np.abs(offsets) < UNLIT_LINE_REACH)
    fits: list[_SideFit] = []
    moved = False
    for i in range(4):
        a, b = quad[i], quad[(i + 1) % 4]
        base, tangent, normal, prof = _profiles(value_f, a, b, offsets, samples)
        profile = np.median(prof, axis=0).astype(np.float64)
        ui = float(np.median(profile[offsets <= -UNLIT_LINE_REACH]))
        bezel = float(np.median(profile[offsets >= UNLIT_LINE_REACH]))
        if np.interp(1.0, offsets, profile) > np.interp(-1.0, offsets, profile):  # a step up outward
            inward = window[offsets[window] <= 0.5]
            k = int(inward[np.argmin(profile[inward])])
            line = ui - profile[k] >= UNLIT_LINE_DEPTH
        else:  # a step down: a line the bezel rises from again to about the UI's level
            k = int(window[np.argmin(profile[window])])
            depth = min(ui, bezel) - profile[k]
            line = depth >= UNLIT_LINE_DEPTH and abs(ui - bezel) <= 0.5 * depth
        fit = _SideFit((a + b) / 2, tangent, 1.0, 0.0, 0.0)
        near, samples_at = float(offsets[k]), offsets
        # still falling at the reach, but levelled off as a margin does (a light UI's blurred step
        # falls far more steeply there): the line may lie past the margin
        if (
            not line
            and profile[window].argmin() == len(window) - 1
            and np.interp(2.0, offsets, profile) - np.interp(3.0, offsets, profile) <= UNLIT_MARGIN_DEPTH
        ):
            far_prof = _profiles(value_f, a, b, FAR_OFFSETS, samples)[3]
            far = _line_past_margin(np.median(far_prof, axis=0).astype(np.float64))
            if far is not None:
                line, near, samples_at, prof = True, far, FAR_OFFSETS, far_prof
        if line:
            at, weights = _darkest_near(np.asarray(prof, np.float64), samples_at, near)
            centre, direction, inliers = robust_line(base + at[:, None] * normal[None, :], weights)
            if np.dot(direction, tangent) < 0:
                direction = -direction
            # where the line meets the side's ends: a notch or a bar's end along the side may pull
            # the samples' line askew; then the line is taken parallel to the side, at its median
            ends = [_cross(centre - end, direction) / _cross(normal, direction) for end in (a, b)]
            line_at = float(np.median(at))
            if inliers.mean() >= 0.5 and max(abs(e - line_at) for e in ends) <= UNLIT_LINE_SKEW:
                fit = _SideFit(centre, direction, float(inliers.mean()), 0.0, line_at)
            else:
                fit = _SideFit((a + b) / 2 + line_at * normal, tangent, 1.0, 0.0, line_at)
            moved = True
        fits.append(fit)
    if not moved:
        return quad
    fitted = _intersect_fits(fits)
    reach = max(UNLIT_LINE_REACH, *(abs(f.offset) for f in fits))
    if fitted is None or np.linalg.norm(fitted - quad, axis=1).max() > reach + 1.0:
        return quad
    return fitted


def _line_past_margin(profile: NDArray[np.float64]) -> float | None:
    """The offset of the unlit line past a dark margin in ``profile`` (at ``FAR_OFFSETS``, outward
    from a side), or None where there is none (see UNLIT_LINE_FAR)."""
    offsets = FAR_OFFSETS
    search = np.flatnonzero((offsets > UNLIT_LINE_REACH) & (offsets <= UNLIT_LINE_FAR))
    k = int(search[np.argmin(profile[search])])
    at = float(offsets[k])
    out = profile[: k + 1]
    rise = float(np.max(out - np.minimum.accumulate(out)))
    beside = profile[(offsets >= at + 1.5) & (offsets <= at + 4.0)]
    bezel = profile[(offsets >= at + 1.5) & (offsets <= at + UNLIT_BEZEL_SPAN)]
    margin = float(np.median(profile[(offsets >= at - 2.5) & (offsets <= at - 1.5)]))
    if (
        rise <= UNLIT_MARGIN_RISE
        and margin - profile[k] <= UNLIT_MARGIN_DEPTH
        and float(np.median(beside)) - profile[k] >= UNLIT_FAR_DEPTH
        and float(bezel.max()) <= margin + UNLIT_MARGIN_BEYOND
    ):
        return at
    return None


def _darkest_near(
    profiles: NDArray[np.float64], offsets: NDArray[np.float64], near: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Per profile, the sub-sample offset of its darkest within ``UNLIT_LINE_ALONG`` px of ``near``,
    and a weight: how much darker that is than the shallower end of the span (a line, not a slope)."""
    span = np.flatnonzero(np.abs(offsets - near) <= UNLIT_LINE_ALONG)
    rows = profiles[:, span]
    j = np.clip(np.argmin(rows, axis=1), 1, len(span) - 2)
    left, mid, right = (rows[np.arange(len(rows)), j + d] for d in (-1, 0, 1))
    curvature = left - 2 * mid + right  # not positive where the darkest is at the span's end
    vertex = np.clip(0.5 * (left - right) / np.maximum(curvature, 1e-9), -0.5, 0.5)
    sub = np.where(curvature > 1e-9, vertex, 0.0)
    step = float(offsets[1] - offsets[0])
    weights = np.maximum(np.minimum(rows[:, 0], rows[:, -1]) - mid, 0.0) + 0.1
    return offsets[span][j] + sub * step, weights


REFIT_STILL_PX = 1.0  # a fit that moves no corner further than this when fitted again from itself is settled
REFIT_MOVE_PX = 10.0  # the furthest a corner of the best fit is moved to the settled one
REFIT_FAR_PX = 20.0  # ... where a fit from another rough found the settled one too


def _settled_fit(
    quad: Quad, judged: Callable[[Quad], tuple[float, float, Quad] | None], others: Sequence[Quad] = ()
) -> Quad:
    """A fit from a rough quad (a part of the screen, the arm's edge across it, a wrong outline) may
    keep a side of the rough's turned further than the tilts tried, or a band the rough's reach cut:
    fitted again from itself, it moves. Where that refit is settled (fitted from itself once more, it
    stays) and near, it stands; a fit that moves on each time found no one screen and stays as it was,
    as does one settled already (moved by a sub-pixel, the OCR of the screen may read differently).
    A refit further off stands only where a fit from another rough (``others``) lies less than half as
    far from it as from the fit it moved from: two roughs found it; a side moved that far on its own
    may have slid onto a UI's bar."""
    again = judged(quad)
    if again is None:
        return quad
    move = _corner_move(again[2], quad)
    if not REFIT_STILL_PX < move <= REFIT_FAR_PX:
        return quad
    if move > REFIT_MOVE_PX and not any(
        _corner_move(other, again[2]) < 0.5 * _corner_move(other, quad) for other in others
    ):
        return quad
    settled = judged(again[2])
    if settled is None or _corner_move(settled[2], again[2]) > REFIT_STILL_PX:
        return quad
    return again[2]


def _corner_move(quad: Quad, reference: Quad) -> float:
    return float(np.linalg.norm(_in_order_of(quad, reference) - reference, axis=1).max())


def _settle(value_f: NDArray[np.float32], quad: Quad, radius: float, samples: int) -> Quad | None:
    """Refine a candidate at full resolution, move its sides onto the screen's edge against the
    bezel (the body's outline is often the strongest edge, and a UI boundary can pass for a screen's
    edge), and refine again to sub-pixel."""
    refined = refine_quad(value_f, quad, radius=radius, samples=samples)
    if refined is None:
        return None
    quad = refined[0]
    second = refine_quad(value_f, quad, radius=3.0, samples=samples)
    if second is not None:
        quad = second[0]
    snapped = snap_to_bezel(value_f, quad, samples)
    if snapped is not None:
        quad = snapped
        second = refine_quad(value_f, quad, radius=3.0, samples=samples)
        if second is not None:
            quad = second[0]
    return quad


def rectify(image: BgrImage, detection: ScreenDetection) -> BgrImage:
    """The rectified screen image of a found detection (``detection.rectified_size``)."""
    if not detection.found or detection.homography is None:
        raise PerceptionError("cannot rectify: the detection says the screen was not found")
    return warp(as_bgr(image, "photo"), detection.homography, detection.rectified_size)


def camera_to_screen(detection: ScreenDetection, points_px: NDArray[np.float64]) -> NDArray[np.float64]:
    """Undistorted camera px (N x 2) -> normalised screen coordinates (N x 2)."""
    if not detection.found or detection.homography is None:
        raise PerceptionError("cannot map points: the screen was not found")
    pts = cv2.perspectiveTransform(np.asarray(points_px, np.float64).reshape(-1, 1, 2), detection.homography)
    w, h = detection.rectified_size
    return np.asarray(pts.reshape(-1, 2) / np.array([w, h], np.float64), dtype=np.float64)


def screen_to_camera(detection: ScreenDetection, points: NDArray[np.float64]) -> NDArray[np.float64]:
    """Normalised screen coordinates (N x 2) -> undistorted camera px (N x 2)."""
    if not detection.found or detection.homography is None:
        raise PerceptionError("cannot map points: the screen was not found")
    w, h = detection.rectified_size
    pts = np.asarray(points, np.float64).reshape(-1, 1, 2) * np.array([w, h], np.float64)
    inverse = np.linalg.inv(detection.homography)
    return np.asarray(cv2.perspectiveTransform(pts, inverse).reshape(-1, 2), dtype=np.float64)


_RING_SHIFTS = np.arange(-3.0, 3.01, 0.25)  # px a side may move between two frames for the ring to follow


@dataclass(frozen=True, slots=True)
class _Ring:
    """What lies just outside each side of a quad in one frame (the bezel, the body's outline, the
    desk): per side, the median brightness profile across the side at ``offsets`` px outward. The
    screen's content is left out, so it does not change when the UI does."""

    offsets: NDArray[np.float64]
    profiles: NDArray[np.float32]  # 4 x offsets


def _ring_offsets(quad: Quad) -> NDArray[np.float64]:
    reach = max(12.0, 0.08 * math.sqrt(abs(polygon_area(quad))))
    return np.arange(1.0, reach + 1e-6, 0.5)


def _side_profile(
    value_f: NDArray[np.float32], quad: Quad, side: int, offsets: NDArray[np.float64], samples: int
) -> NDArray[np.float32]:
    a, b = quad[side], quad[(side + 1) % 4]
    _, _, _, prof = _profiles(value_f, a, b, offsets, samples)
    # the median along the side: the arm or a glare spot over a part of it does not count
    return np.asarray(np.median(prof, axis=0), dtype=np.float32)


def ring_of(value_f: NDArray[np.float32], quad: Quad, samples: int) -> _Ring:
    offsets = _ring_offsets(quad)
    return _Ring(offsets, np.stack([_side_profile(value_f, quad, i, offsets, samples) for i in range(4)]))


def follow_ring(
    value_f: NDArray[np.float32], quad: Quad, ring: _Ring, samples: int, tolerance: float
) -> Quad | None:
    """``quad`` moved with what surrounds it: each side shifted along its normal (by at most 3 px) to
    where the profile outside it matches the previous frame's ``ring`` within ``tolerance`` grey
    levels (after a common change of exposure); the same quad if nothing moved. A device is rigid:
    three sides that followed fix where the fourth is, so one side whose surroundings changed (the
    arm over it, a new screen's light spilling onto a thin bezel) does not count. None if two sides
    changed (the device moved further, turned, or is gone)."""
    # one profile per side over every offset any shift needs, read at each shift by slicing
    step = float(_RING_SHIFTS[1] - _RING_SHIFTS[0])
    stride = round(float(ring.offsets[1] - ring.offsets[0]) / step)
    count = round(float(ring.offsets[-1] - ring.offsets[0] + _RING_SHIFTS[-1] - _RING_SHIFTS[0]) / step) + 1
    wide_offsets = ring.offsets[0] + _RING_SHIFTS[0] + step * np.arange(count)
    shifts: list[float | None] = []
    for side in range(4):
        wide = _side_profile(value_f, quad, side, wide_offsets, samples)
        best: tuple[float, float] | None = None
        for shift in sorted(_RING_SHIFTS, key=abs):  # of equally good shifts, the smallest
            start = round(float(shift - _RING_SHIFTS[0]) / step)
            diff = wide[start : start + stride * len(ring.offsets) : stride] - ring.profiles[side]
            exposure = float(np.median(diff))
            residual = float(np.abs(diff - exposure).max())
            if abs(exposure) <= 25.0 and (best is None or residual < best[0] - 0.5):
                best = (residual, float(shift))
        shifts.append(best[1] if best is not None and best[0] <= tolerance else None)
    lost = [side for side, shift in enumerate(shifts) if shift is None]
    if len(lost) > 1:
        return None
    # under a translation opposite sides move by opposite amounts along their outward normals
    final = [
        -(shifts[(side + 2) % 4] or 0.0) if shift is None else shift for side, shift in enumerate(shifts)
    ]
    if max(abs(v) for v in final) == 0.0:
        return quad.copy()
    return _shifted(quad, final)


@dataclass
class ScreenTracker:
    """Follows the screen across frames. A device that barely moved keeps its quad: the surroundings
    of each side (bezel, outline, desk) are matched against the last frame's, shifted a little if
    they moved; otherwise the sides are refined from the last quad's edges; only when both fail is
    the screen re-detected (which may pick another quad, so it is the last resort). Keeps the
    orientation and the rectified size stable."""

    config: ScreenConfig = field(default_factory=ScreenConfig)
    up_scorer: UpScorer | None = None
    min_inlier_fraction: float = 0.45
    ring_tolerance: float = 8.0  # grey levels the surroundings of a still device may differ by (noise)
    last: ScreenDetection | None = None  # last found detection
    lost_frames: int = 0
    _ring: _Ring | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if self.ring_tolerance <= 0:
            raise PerceptionError(
                f"ScreenTracker.ring_tolerance must be > 0 grey levels, got {self.ring_tolerance}"
            )

    def update(self, image: BgrImage) -> ScreenDetection:
        bgr = as_bgr(image, "frame")
        value_f = _value_float(bgr)
        samples = self.config.side_samples
        if self.last is not None and self.last.found:
            previous = np.asarray(self.last.corners_px, np.float64)
            followed = (
                follow_ring(value_f, previous, self._ring, samples, self.ring_tolerance)
                if self._ring is not None
                else None
            )
            if followed is not None:
                return self._keep(value_f, followed, self.last)
            # between two frames the device barely moves: the strongest edge near the last quad is
            # the screen's (a wider search would jump to the body's outline just outside)
            refined = refine_quad(value_f, previous, 3.0, samples, outermost=False)
            if refined is not None and refined[1] >= self.min_inlier_fraction:
                return self._keep(value_f, _to_unlit_line(value_f, refined[0], samples), self.last)
        detection = detect_screen(bgr, self.config, self.last, self.up_scorer)
        if detection.found:
            self.last, self.lost_frames = detection, 0
            self._ring = ring_of(value_f, np.asarray(detection.corners_px, np.float64), samples)
        else:
            self.lost_frames += 1
        return detection

    def _keep(self, value_f: NDArray[np.float32], quad: Quad, last: ScreenDetection) -> ScreenDetection:
        detection = _build_detection(quad, self.config, last.score, last.rectified_size)
        self.last, self.lost_frames = detection, 0
        self._ring = ring_of(value_f, quad, self.config.side_samples)
        return detection

    def reset(self) -> None:
        self.last, self.lost_frames, self._ring = None, 0, None

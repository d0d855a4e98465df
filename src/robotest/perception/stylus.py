"""The stylus tip in a photo: where the arm's pen ends, to sub-pixel accuracy, or None.

Pure: a photo of the arm in view, a background photo of the same scene without it, and optional
hints give a :class:`TipObservation` in the photo's own (raw, distorted) pixels, or None when the
tip cannot be told apart. The arm is the largest region that differs from the background; it is a
chain of links hanging from where it enters the picture (or from its thickest part, the base, if
it is all in view), so the stylus end is the point of that region farthest from its root along
the region itself. A pen ends in a round cap as wide as the pen; the tip is the centre of that cap,
so a circle is fitted to the cap's outline and its centre, not the outline's extreme point, is
returned: that removes the pen's width. The outline is located to sub-pixel accuracy where half of
each pixel is pen: the photo is unmixed, pixel by pixel, into the pen's colour and the background's
(the background photo shows what lies under the pen), so the edge does not move with the contrast
of whatever the pen passes over (a white screen, a black bezel, a grey desk, a boundary between).

A result is refused (None) when the cap does not look like a pen end: the fitted radius outside the
expected range (the end seen is a wider link hiding the pen), a poor circle fit, too short an arc,
or the end outside the hinted search window.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import cv2
import numpy as np
from numpy.typing import NDArray

from robotest.errors import PerceptionError
from robotest.perception._image import BgrImage, as_bgr

FloatImage = NDArray[np.float32]
_GEODESIC_CELLS = 200  # the geodesic search runs on a copy whose long side has at most this many cells
_SEARCH_LONG_SIDE = 320  # the arm is looked for on a copy this large
_MAX_RADIUS_PX = 40.0  # the largest pen cap looked for when the caller gives no radius range
_FRONT_DEG = 70.0  # the cap outline used for the fit: this far either side of the pen's axis
_FRONT_RAYS = 29
_RAY_STEP_PX = 0.1


def _outermost_crossing(profile: NDArray[np.float32], level: float) -> float | None:
    """Fractional index where ``profile`` last falls below ``level`` (walking outward), or None."""
    above = np.nonzero(profile >= level)[0]
    if len(above) == 0 or above[-1] >= len(profile) - 1:
        return None
    k = int(above[-1])
    a, b = float(profile[k]), float(profile[k + 1])
    return k + ((a - level) / (a - b) if a != b else 0.0)


@dataclass(frozen=True, slots=True)
class TipHints:
    """What the caller already knows about where the tip should be (all optional)."""

    near_px: tuple[float, float] | None = None  # expected tip, raw photo px
    search_radius_px: float = 60.0  # the tip must lie this close to ``near_px``
    radius_px: tuple[float, float] | None = None  # accepted pen-cap radius range, px
    min_contrast: float = 20.0  # grey levels a change must exceed to count as the arm
    max_fit_rms_px: float = 0.6  # circle fit residual above which the cap is refused
    min_arc_deg: float = 90.0  # the cap's outline must be seen over at least this much of the circle

    def __post_init__(self) -> None:
        if not self.search_radius_px > 0:
            raise PerceptionError(f"TipHints.search_radius_px must be > 0, got {self.search_radius_px}")
        if self.radius_px is not None and not 0 < self.radius_px[0] < self.radius_px[1]:
            raise PerceptionError(
                f"TipHints.radius_px must be (low, high) with 0 < low < high, got {self.radius_px}"
            )
        if not self.min_contrast > 0:
            raise PerceptionError(f"TipHints.min_contrast must be > 0, got {self.min_contrast}")
        if not self.max_fit_rms_px > 0:
            raise PerceptionError(f"TipHints.max_fit_rms_px must be > 0, got {self.max_fit_rms_px}")
        if not 0 < self.min_arc_deg <= 360:
            raise PerceptionError(f"TipHints.min_arc_deg must be in (0, 360], got {self.min_arc_deg}")


@dataclass(frozen=True, slots=True)
class TipObservation:
    """The tip found in a photo."""

    tip_px: tuple[float, float]  # raw photo px (OpenCV convention, pixel centres at integers)
    radius_px: float  # the pen cap's radius as seen
    fit_rms_px: float  # how well the cap's outline fits a circle
    arc_deg: float  # how much of the cap's outline was seen


def difference_image(photo: BgrImage, background: BgrImage) -> FloatImage:
    """Per-pixel largest channel difference, lightly smoothed (the arm is any colour change)."""
    delta = cv2.absdiff(cv2.GaussianBlur(photo, (3, 3), 0), cv2.GaussianBlur(background, (3, 3), 0))
    b, g, r = cv2.split(delta)
    return np.asarray(cv2.max(cv2.max(b, g), r), dtype=np.float32)


def find_tip(photo: object, background: object, hints: TipHints | None = None) -> TipObservation | None:
    """The stylus tip in ``photo`` (the arm in view) against ``background`` (the same view without it).

    The arm and its far end are found on a reduced copy (cheap, and the chain of links is the same at
    any scale); the cap is then fitted at full resolution in a small window around that end."""
    hints = hints or TipHints()
    image = as_bgr(photo, "photo")
    empty = as_bgr(background, "background")
    if image.shape != empty.shape:
        raise PerceptionError(
            f"the photo is {image.shape[1]}x{image.shape[0]} but the background is "
            f"{empty.shape[1]}x{empty.shape[0]}; take both with the same camera and resolution"
        )
    h, w = image.shape[:2]
    scale = min(1.0, _SEARCH_LONG_SIDE / max(h, w))
    size = (max(16, round(w * scale)), max(16, round(h * scale)))
    small_diff = difference_image(
        np.asarray(cv2.resize(image, size, interpolation=cv2.INTER_AREA), dtype=np.uint8),
        np.asarray(cv2.resize(empty, size, interpolation=cv2.INTER_AREA), dtype=np.uint8),
    )
    sx, sy = size[0] / w, size[1] / h
    small_hints = (
        hints
        if hints.near_px is None
        else replace(
            hints,
            near_px=(hints.near_px[0] * sx, hints.near_px[1] * sy),
            search_radius_px=hints.search_radius_px * sx,
        )
    )
    # Most of the view is unchanged: the median difference measures the noise.
    small_level = max(hints.min_contrast, 6.0 * float(np.median(small_diff)))
    arm_small = _arm_region(small_diff > small_level, small_hints)
    if arm_small is None:
        return None
    end_small = _far_end(arm_small)
    if end_small is None:
        return None
    end = ((end_small[0] + 0.5) / sx - 0.5, (end_small[1] + 0.5) / sy - 0.5)
    r_max = hints.radius_px[1] if hints.radius_px is not None else _MAX_RADIUS_PX
    half = math.ceil(3.0 * r_max) + 4 + math.ceil(1.0 / scale)
    x0, y0 = max(0, int(end[0]) - half), max(0, int(end[1]) - half)
    x1, y1 = min(w, int(end[0]) + half + 1), min(h, int(end[1]) + half + 1)
    diff = difference_image(image[y0:y1, x0:x1], empty[y0:y1, x0:x1])
    raw = cv2.absdiff(image[::8, ::8], empty[::8, ::8]).max(axis=2)
    level = max(hints.min_contrast, 3.0 * float(np.median(raw)))
    arm = _region_at(diff > level, (end[0] - x0, end[1] - y0))
    if arm is None:
        return None
    window = (image[y0:y1, x0:x1], empty[y0:y1, x0:x1])
    fit = _fit_cap(arm, window, (end[0] - x0, end[1] - y0), r_max, hints.min_contrast)
    if fit is None:
        return None
    (cx, cy), radius, rms, arc = fit
    centre = (cx + x0, cy + y0)
    if hints.near_px is not None and math.dist(centre, hints.near_px) > hints.search_radius_px:
        return None
    if hints.radius_px is not None and not hints.radius_px[0] <= radius <= hints.radius_px[1]:
        return None
    if rms > hints.max_fit_rms_px or arc < hints.min_arc_deg:
        return None
    return TipObservation(centre, radius, rms, arc)


def _region_at(changed: NDArray[np.bool_], point: tuple[float, float]) -> NDArray[np.uint8] | None:
    """The connected changed region nearest ``point`` (full-resolution window around the far end)."""
    mask = cv2.morphologyEx(changed.astype(np.uint8), cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
    count, labels = cv2.connectedComponents(mask, connectivity=8)
    if count <= 1:
        return None
    ys, xs = np.nonzero(labels)
    nearest = int(np.argmin(np.hypot(xs - point[0], ys - point[1])))
    if math.hypot(xs[nearest] - point[0], ys[nearest] - point[1]) > 6.0:
        return None
    return np.asarray(labels == labels[ys[nearest], xs[nearest]], dtype=np.uint8)


def _arm_region(changed: NDArray[np.bool_], hints: TipHints) -> NDArray[np.uint8] | None:
    """The connected changed region that is the arm: the largest one, or with a hint, the one with
    most pixels near the expected tip."""
    mask = changed.astype(np.uint8)
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (3, 3))
    mask = np.asarray(cv2.morphologyEx(mask, cv2.MORPH_OPEN, kernel), dtype=np.uint8)  # sensor speckle
    mask = np.asarray(
        cv2.morphologyEx(mask, cv2.MORPH_CLOSE, kernel), dtype=np.uint8
    )  # pinholes at highlights
    count, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    if count <= 1:
        return None
    areas = stats[1:, cv2.CC_STAT_AREA].astype(np.float64)
    if hints.near_px is not None:
        h, w = mask.shape
        x, y = hints.near_px
        r = hints.search_radius_px
        x0, x1 = max(0, int(x - r)), min(w, int(x + r) + 1)
        y0, y1 = max(0, int(y - r)), min(h, int(y + r) + 1)
        if x0 >= x1 or y0 >= y1:
            return None
        near = np.bincount(labels[y0:y1, x0:x1].ravel(), minlength=count)[1:]
        if near.max() == 0:
            return None
        areas = near.astype(np.float64)
    best = int(np.argmax(areas)) + 1
    if stats[best, cv2.CC_STAT_AREA] < 30:  # a few noisy pixels are not an arm
        return None
    return np.asarray(labels == best, dtype=np.uint8)


def _far_end(arm: NDArray[np.uint8]) -> tuple[float, float] | None:
    """The region's point farthest from its root, measured inside the region (grown cell by cell on
    a reduced copy), in full-resolution px."""
    h, w = arm.shape
    scale = min(1.0, _GEODESIC_CELLS / max(h, w))
    small = np.asarray(
        cv2.resize(arm, (max(1, round(w * scale)), max(1, round(h * scale))), interpolation=cv2.INTER_AREA),
        dtype=np.uint8,
    )
    small = np.asarray(small > 0, dtype=np.uint8)
    if not small.any():
        return None
    root = np.zeros_like(small)
    root[0, :], root[-1, :], root[:, 0], root[:, -1] = small[0, :], small[-1, :], small[:, 0], small[:, -1]
    if not root.any():  # the whole arm is in view: grow from its thickest part, the base
        distance = cv2.distanceTransform(small, cv2.DIST_L2, 3)
        yx = np.unravel_index(int(np.argmax(distance)), distance.shape)
        root[yx] = 1
    reached = root
    kernels = (np.ones((3, 3), np.uint8), cv2.getStructuringElement(cv2.MORPH_CROSS, (3, 3)))
    newest = root
    for step in range(small.size):
        # Alternating kernels: an octagonal metric, closer to Euclidean than either alone.
        grown = np.asarray(cv2.dilate(reached, kernels[step % 2]), dtype=np.uint8) & small
        added = grown & (1 - reached)
        if not added.any():
            break
        reached, newest = grown, added
    ys, xs = np.nonzero(newest)
    return (float(xs.mean() + 0.5) / scale - 0.5, float(ys.mean() + 0.5) / scale - 0.5)


def _kasa_circle(points: NDArray[np.float64]) -> tuple[tuple[float, float], float, float]:
    """Least-squares circle (algebraic fit): centre, radius, RMS distance of the points from it."""
    x, y = points[:, 0], points[:, 1]
    a = np.stack([x, y, np.ones_like(x)], axis=1)
    b = x * x + y * y
    sol, *_ = np.linalg.lstsq(a, b, rcond=None)
    cx, cy = sol[0] / 2, sol[1] / 2
    radius = math.sqrt(max(0.0, float(sol[2] + cx * cx + cy * cy)))
    rms = float(np.sqrt(np.mean((np.hypot(x - cx, y - cy) - radius) ** 2)))
    return (float(cx), float(cy)), radius, rms


def _arc_span_deg(points: NDArray[np.float64], centre: tuple[float, float]) -> tuple[float, float]:
    """(middle angle, span) in degrees of the points seen from ``centre``: the largest gap is outside."""
    angles = np.sort(np.degrees(np.arctan2(points[:, 1] - centre[1], points[:, 0] - centre[0])))
    gaps = np.diff(np.concatenate([angles, angles[:1] + 360.0]))
    k = int(np.argmax(gaps))
    start = angles[(k + 1) % len(angles)]
    span = 360.0 - float(gaps[k])
    return float(start + span / 2), span


def _fit_cap(
    arm: NDArray[np.uint8],
    window: tuple[BgrImage, BgrImage],
    end: tuple[float, float],
    r_max: float,
    min_contrast: float,
) -> tuple[tuple[float, float], float, float, float] | None:
    """Fit the pen's round end near ``end``: outline points along the region's contour, growing the
    arc while it stays circular, then the same arc re-located on the pen's coverage of each pixel
    (``window``: the photo and the background around the end)."""
    half = math.ceil(3.0 * r_max) + 4
    h, w = arm.shape
    ex, ey = end
    x0, y0 = max(0, int(ex) - half), max(0, int(ey) - half)
    x1, y1 = min(w, int(ex) + half + 1), min(h, int(ey) + half + 1)
    roi = np.ascontiguousarray(arm[y0:y1, x0:x1])
    contours, _ = cv2.findContours(roi, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    if not contours:
        return None
    contour = max(contours, key=len).reshape(-1, 2).astype(np.float64)
    on_cut = (
        (contour[:, 0] <= 0)
        | (contour[:, 1] <= 0)
        | (contour[:, 0] >= x1 - x0 - 1)
        | (contour[:, 1] >= y1 - y0 - 1)
    )
    contour += np.array([x0, y0], dtype=np.float64)
    n = len(contour)
    if n < 8:
        return None
    start = int(np.argmin(np.hypot(contour[:, 0] - ex, contour[:, 1] - ey)))
    best: tuple[tuple[float, float], float, float] | None = None
    best_points: NDArray[np.float64] | None = None
    for reach in range(3, n // 2):
        index = np.arange(start - reach, start + reach + 1) % n
        if on_cut[index].any():
            break
        points = contour[index]
        centre, radius, rms = _kasa_circle(points)
        _, span = _arc_span_deg(points, centre)
        if rms > 0.75 or span > 220.0 or radius > r_max * 1.5:
            break
        best, best_points = (centre, radius, rms), points
    if best is None or best_points is None:
        return None
    centre, radius, _ = best
    axis = _pen_axis_deg(arm, centre, radius)
    if axis is None:
        return None
    coverage = _pen_coverage(window[0], window[1], centre, radius, min_contrast)
    if coverage is None:
        return None
    refined = _subpixel_outline(coverage, centre, radius, axis)
    if refined is None:
        return None
    return _robust_circle(refined)


def _pen_axis_deg(arm: NDArray[np.uint8], centre: tuple[float, float], radius: float) -> float | None:
    """The direction the pen points at its end: from the middle of the region around the cap (the
    pen's body behind it) to the cap's centre."""
    reach = 2.5 * radius
    h, w = arm.shape
    x0, y0 = max(0, int(centre[0] - reach)), max(0, int(centre[1] - reach))
    x1, y1 = min(w, int(centre[0] + reach) + 1), min(h, int(centre[1] + reach) + 1)
    ys, xs = np.nonzero(arm[y0:y1, x0:x1])
    xs, ys = xs + x0, ys + y0
    inside = np.hypot(xs - centre[0], ys - centre[1]) <= reach
    if inside.sum() < 8:
        return None
    dx, dy = centre[0] - float(xs[inside].mean()), centre[1] - float(ys[inside].mean())
    if math.hypot(dx, dy) < 0.05 * radius:  # a lone disc: no body, no direction
        return None
    return math.degrees(math.atan2(dy, dx))


def _robust_circle(points: NDArray[np.float64]) -> tuple[tuple[float, float], float, float, float] | None:
    """Circle fit that drops outline points off the circle (where the cap meets another link)."""
    keep = np.ones(len(points), dtype=bool)
    for _ in range(3):
        if keep.sum() < 8:
            return None
        centre, radius, _ = _kasa_circle(points[keep])
        off = np.abs(np.hypot(points[:, 0] - centre[0], points[:, 1] - centre[1]) - radius)
        spread = 1.4826 * float(np.median(off[keep])) + 1e-3
        new_keep = off <= max(3.0 * spread, 0.25)
        if (new_keep == keep).all():
            break
        keep = new_keep
    if keep.sum() < 8:
        return None
    centre, radius, rms = _kasa_circle(points[keep])
    _, span = _arc_span_deg(points[keep], centre)
    return centre, radius, rms, span


def _pen_coverage(
    photo: BgrImage, background: BgrImage, centre: tuple[float, float], radius: float, min_contrast: float
) -> FloatImage | None:
    """Per pixel, the fraction of it the pen covers: the photo is ``a * pen + (1 - a) * background``
    in colour, solved for ``a`` by least squares over the channels. NaN where the background is too
    close to the pen's colour to tell them apart.

    The pen's colour is the largest group of similar colours inside the cap: a highlight along the
    pen (a round pen reflects the light) is a minority, and would otherwise tint the estimate and
    move the edge by how much the background differs from it."""
    image = cv2.GaussianBlur(photo, (3, 3), 0).astype(np.float32)
    ground = cv2.GaussianBlur(background, (3, 3), 0).astype(np.float32)
    h, w = image.shape[:2]
    ys, xs = np.mgrid[0:h, 0:w]
    inside = np.hypot(xs - centre[0], ys - centre[1]) <= 0.75 * radius
    if inside.sum() < 5:
        return None
    colours = image[inside]
    pen = np.median(colours, axis=0)
    for _ in range(3):
        distance = np.linalg.norm(colours - pen, axis=1)
        pen = np.median(colours[distance <= max(6.0, float(np.median(distance)))], axis=0)
    contrast = pen[None, None, :] - ground
    power = np.sum(contrast * contrast, axis=2)
    coverage = np.sum((image - ground) * contrast, axis=2) / np.maximum(power, 1e-6)
    coverage[power < min_contrast**2] = np.nan
    return np.asarray(coverage, dtype=np.float32)


def _subpixel_outline(
    coverage: FloatImage, centre: tuple[float, float], radius: float, axis_deg: float
) -> NDArray[np.float64] | None:
    """The cap's outline over the front of the pen (within ±70° of its axis, where the outline is a
    pure arc, away from the straight sides): along each ray from ``centre``, the outermost point
    where half the pixel is pen (bilinear samples of the coverage every 0.1 px). A ray counts only
    where the edge is clean: pen just inside, background just outside, and the background's colour
    distinct from the pen's around the crossing (another link continuing the region, or a patch of
    pen-coloured ground, is not the cap's edge)."""
    angles = np.radians(axis_deg + np.linspace(-_FRONT_DEG, _FRONT_DEG, _FRONT_RAYS))
    steps = np.arange(0.4 * radius, radius + 8.0, _RAY_STEP_PX, dtype=np.float64)
    xs = centre[0] + np.cos(angles)[:, None] * steps[None, :]
    ys = centre[1] + np.sin(angles)[:, None] * steps[None, :]
    samples = cv2.remap(
        coverage,
        xs.astype(np.float32),
        ys.astype(np.float32),
        cv2.INTER_LINEAR,
        borderMode=cv2.BORDER_CONSTANT,
        borderValue=float("nan"),
    )
    points: list[tuple[float, float]] = []
    for i, profile in enumerate(samples):
        filled = np.nan_to_num(profile, nan=0.0)
        crossing = _outermost_crossing(filled, 0.5)
        if crossing is None:
            continue
        k = int(crossing)  # samples are 0.1 px apart: check 1-2 px inside and 2-3.5 px outside
        if k < 20 or k + 35 > len(profile) or not np.isfinite(profile[k - 20 : k + 35]).all():
            continue
        if not (profile[k - 20 : k - 10].mean() > 0.7 and profile[k + 20 : k + 35].mean() < 0.3):
            continue
        dist = float(steps[0] + crossing * _RAY_STEP_PX)
        points.append((centre[0] + math.cos(angles[i]) * dist, centre[1] + math.sin(angles[i]) * dist))
    return np.array(points, dtype=np.float64) if len(points) >= 8 else None

"""GUI comparator: did an operation change the screen, and where?

Two rectified screens are aligned with SIFT (as the paper), at half size for speed, then compared
locally over a grid of cells with a diff that tolerates a pixel of misalignment, so a one-word change
is seen while camera noise and re-photographing are not. Near-identical frames take a fast path
(cheap pixel statistics, no SIFT).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from robotest.errors import PerceptionError
from robotest.geometry import ScreenBox
from robotest.perception._image import BgrImage, GreyImage, as_bgr
from robotest.perception.types import Comparison


@dataclass(frozen=True, slots=True)
class CompareConfig:
    work_long_side: int = 480  # SIFT and the diff run at this size (half of a 960 rectified screen)
    grid: tuple[int, int] = (12, 24)  # cells (columns, rows) along the short and long side
    cell_threshold: float = 8.0  # grey levels a cell's 95th-percentile tolerant diff must exceed
    min_matches: int = 12
    ratio_test: float = 0.75
    fast_path_threshold: float = 10.0  # max cell mean diff below which frames are the same (no SIFT)

    def __post_init__(self) -> None:
        if not 120 <= self.work_long_side <= 2048:
            raise PerceptionError(
                f"CompareConfig.work_long_side must be in 120..2048, got {self.work_long_side}"
            )
        if min(self.grid) < 2:
            raise PerceptionError(f"CompareConfig.grid needs at least 2x2 cells, got {self.grid}")
        if self.cell_threshold <= 0 or self.fast_path_threshold <= 0 or self.min_matches < 4:
            raise PerceptionError("CompareConfig: thresholds must be > 0 and min_matches >= 4")
        if not 0 < self.ratio_test < 1:
            raise PerceptionError(f"CompareConfig.ratio_test must be in (0, 1), got {self.ratio_test}")


_SIFT: cv2.SIFT | None = None


def _sift() -> cv2.SIFT:
    global _SIFT  # noqa: PLW0603 - one detector per process, created on first use
    if _SIFT is None:
        _SIFT = cv2.SIFT.create(nfeatures=1500)
    return _SIFT


def _prepare(image: BgrImage, size: tuple[int, int]) -> GreyImage:
    grey = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
    return np.asarray(cv2.resize(grey, size, interpolation=cv2.INTER_AREA), dtype=np.uint8)


def _blur(image: GreyImage) -> NDArray[np.float32]:
    return np.asarray(cv2.GaussianBlur(image.astype(np.float32), (5, 5), 1.2), dtype=np.float32)


def _normalise(reference: NDArray[np.float32], other: NDArray[np.float32]) -> NDArray[np.float32]:
    """Match ``other``'s brightness and contrast to ``reference`` (exposure changes between photos)."""
    ra, rs = float(reference.mean()), float(reference.std()) + 1e-3
    oa, os_ = float(other.mean()), float(other.std()) + 1e-3
    gain = float(np.clip(rs / os_, 0.7, 1.4))
    return np.asarray((other - oa) * gain + ra, dtype=np.float32)


def tolerant_diff(a: NDArray[np.float32], b: NDArray[np.float32]) -> NDArray[np.float32]:
    """|a - b| that forgives a one-pixel shift: how far a lies outside b's 3x3 range, and vice versa."""
    kernel = np.ones((3, 3), np.uint8)
    b_max, b_min = cv2.dilate(b, kernel), cv2.erode(b, kernel)
    a_max, a_min = cv2.dilate(a, kernel), cv2.erode(a, kernel)
    d_ab = np.maximum(np.maximum(a - b_max, b_min - a), 0)
    d_ba = np.maximum(np.maximum(b - a_max, a_min - b), 0)
    return np.asarray(np.minimum(d_ab, d_ba) + 0.5 * np.abs(d_ab - d_ba), dtype=np.float32)


def _interior_diff(af: NDArray[np.float32], bf: NDArray[np.float32]) -> NDArray[np.float32]:
    """The tolerant diff with a thin border zeroed: a pixel of disagreement between two detections
    puts bezel and rounded-corner pixels into the edge cells, which is not a change of the screen."""
    diff = tolerant_diff(af, bf)
    m = max(2, round(0.015 * max(diff.shape)))
    diff[:m], diff[-m:], diff[:, :m], diff[:, -m:] = 0, 0, 0, 0
    return diff


def _grid_for(size: tuple[int, int], grid: tuple[int, int]) -> tuple[int, int]:
    w, h = size
    short, long_ = min(grid), max(grid)
    return (short, long_) if w <= h else (long_, short)


def _cell_stat(diff: NDArray[np.float32], cells: tuple[int, int], q: float) -> NDArray[np.float64]:
    cols, rows = cells
    h, w = diff.shape
    ch, cw = h // rows, w // cols
    cropped = diff[: ch * rows, : cw * cols]
    blocks = cropped.reshape(rows, ch, cols, cw).transpose(0, 2, 1, 3).reshape(rows, cols, ch * cw)
    return np.asarray(np.percentile(blocks, q, axis=2), dtype=np.float64)


def align(a: GreyImage, b: GreyImage, config: CompareConfig) -> tuple[GreyImage, float]:
    """``b`` warped onto ``a`` by a SIFT homography, and the match ratio (0..1). Without enough matches
    the rectified screens are taken as already aligned."""
    sift = _sift()
    kp_a, des_a = sift.detectAndCompute(a, None)
    kp_b, des_b = sift.detectAndCompute(b, None)
    if des_a is None or des_b is None or len(kp_a) < config.min_matches or len(kp_b) < config.min_matches:
        return b, 0.0
    pairs = cv2.BFMatcher(cv2.NORM_L2).knnMatch(des_b, des_a, k=2)
    good = [m[0] for m in pairs if len(m) == 2 and m[0].distance < config.ratio_test * m[1].distance]
    if len(good) < config.min_matches:
        return b, len(good) / max(1, min(len(kp_a), len(kp_b)))
    src = np.array([kp_b[m.queryIdx].pt for m in good], dtype=np.float32).reshape(-1, 1, 2)
    dst = np.array([kp_a[m.trainIdx].pt for m in good], dtype=np.float32).reshape(-1, 1, 2)
    homography, inliers = cv2.findHomography(src, dst, cv2.RANSAC, 2.0)
    ratio = float(inliers.sum()) / max(1, min(len(kp_a), len(kp_b))) if inliers is not None else 0.0
    if homography is None or inliers is None or int(inliers.sum()) < config.min_matches:
        return b, ratio
    # a rectified screen can only be slightly off: refuse wild homographies (repeated patterns)
    corners = np.array(
        [[0, 0], [b.shape[1], 0], [b.shape[1], b.shape[0]], [0, b.shape[0]]], dtype=np.float32
    ).reshape(-1, 1, 2)
    moved = cv2.perspectiveTransform(corners, homography)
    if float(np.abs(moved - corners).max()) > 0.1 * max(b.shape):
        return b, ratio
    warped = cv2.warpPerspective(b, homography, (a.shape[1], a.shape[0]), borderMode=cv2.BORDER_REPLICATE)
    return np.asarray(warped, dtype=np.uint8), min(1.0, ratio)


def local_changes(
    before: BgrImage, after: BgrImage, config: CompareConfig | None = None
) -> NDArray[np.bool_]:
    """Changed cells (rows x columns) between two rectified screens of one size taken by a tracked
    camera, without alignment: the same noise-tolerant diff as :func:`compare_screens`."""
    config = config or CompareConfig()
    a_img = as_bgr(before, "screen before", min_side=16)
    b_img = as_bgr(after, "screen after", min_side=16)
    if a_img.shape != b_img.shape:
        raise PerceptionError(f"local_changes needs screens of one size, got {a_img.shape} and {b_img.shape}")
    h, w = a_img.shape[:2]
    scale = config.work_long_side / max(w, h)
    size = (max(16, round(w * scale)), max(16, round(h * scale)))
    af = _blur(_prepare(a_img, size))
    bf = _normalise(af, _blur(_prepare(b_img, size)))
    stat = _cell_stat(_interior_diff(af, bf), _grid_for(size, config.grid), 95)
    return np.asarray(stat > config.cell_threshold, dtype=np.bool_)


def compare_screens(before: BgrImage, after: BgrImage, config: CompareConfig | None = None) -> Comparison:
    """Whether ``after`` differs from ``before`` (two rectified screens of one device) and where."""
    config = config or CompareConfig()
    a_img = as_bgr(before, "screen before", min_side=16)
    b_img = as_bgr(after, "screen after", min_side=16)
    h, w = a_img.shape[:2]
    bh, bw = b_img.shape[:2]
    if abs(w / h - bw / bh) > 0.15 * (w / h):
        region = ScreenBox(0.0, 0.0, 1.0, 1.0)
        return Comparison(True, 0.0, (region,))
    scale = config.work_long_side / max(w, h)
    size = (max(16, round(w * scale)), max(16, round(h * scale)))
    a = _prepare(a_img, size)
    b = _prepare(b_img, size)
    cells = _grid_for(size, config.grid)
    af = _blur(a)
    bf = _normalise(af, _blur(b))
    quick = _cell_stat(np.abs(af - bf), cells, 98)
    if float(quick.max()) < config.fast_path_threshold:
        return Comparison(False, float(1.0 - np.abs(af - bf).mean() / 255.0), ())
    aligned, _ = align(a, b, config)
    bf = _normalise(af, _blur(aligned))
    stat = _cell_stat(_interior_diff(af, bf), cells, 95)
    changed_cells = stat > config.cell_threshold
    regions = _regions(changed_cells)
    fraction = float(changed_cells.mean())
    similarity = float(np.clip(1.0 - fraction, 0.0, 1.0))
    return Comparison(bool(changed_cells.any()), similarity, regions)


def _regions(cells: NDArray[np.bool_]) -> tuple[ScreenBox, ...]:
    rows, cols = cells.shape
    _, _, stats, _ = cv2.connectedComponentsWithStats(cells.astype(np.uint8), connectivity=8)
    out = []
    for x, y, cw, ch, _ in stats[1:]:
        out.append(ScreenBox(x / cols, y / rows, (x + cw) / cols, (y + ch) / rows))
    return tuple(sorted(out, key=lambda r: (r.y0, r.x0)))

"""Camera calibration (Zhang's method on chessboard photos) and undistortion.

A :class:`CameraCalibration` is a frozen value saved as YAML or JSON; an :class:`Undistorter` holds
the precomputed remap for one calibration so undistorting a frame is one ``cv2.remap``.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import yaml
from numpy.typing import NDArray

from robotest.errors import CalibrationError
from robotest.perception._image import BgrImage, as_bgr, to_grey

MIN_USABLE_VIEWS = 8  # Zhang's method is well conditioned from ~8 views at varied angles
_IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff")


@dataclass(frozen=True, slots=True)
class CameraCalibration:
    """Pinhole intrinsics with radial/tangential distortion for one image size."""

    camera_matrix: tuple[tuple[float, float, float], ...]  # 3x3 K
    dist_coeffs: tuple[float, ...]  # k1, k2, p1, p2[, k3, ...] as OpenCV orders them
    rms_px: float  # RMS reprojection error of the calibration views
    image_size: tuple[int, int]  # (width, height) the calibration is valid for
    views_used: int = 0

    def __post_init__(self) -> None:
        k = np.asarray(self.camera_matrix, dtype=np.float64)
        if k.shape != (3, 3) or not np.all(np.isfinite(k)) or k[0, 0] <= 0 or k[1, 1] <= 0:
            raise CalibrationError(f"camera_matrix must be a finite 3x3 with fx, fy > 0, got {k.tolist()}")
        if len(self.dist_coeffs) not in (0, 4, 5, 8, 12, 14):
            raise CalibrationError(
                f"dist_coeffs must have 0, 4, 5, 8, 12 or 14 values, got {len(self.dist_coeffs)}"
            )
        width, height = self.image_size
        if width <= 0 or height <= 0:
            raise CalibrationError(f"image_size must be positive (width, height), got {self.image_size}")
        if not (self.rms_px >= 0):
            raise CalibrationError(f"rms_px must be >= 0, got {self.rms_px}")

    @property
    def k(self) -> NDArray[np.float64]:
        return np.asarray(self.camera_matrix, dtype=np.float64)

    @property
    def dist(self) -> NDArray[np.float64]:
        return np.asarray(self.dist_coeffs, dtype=np.float64)

    @staticmethod
    def identity(image_size: tuple[int, int], focal_px: float | None = None) -> CameraCalibration:
        """A distortion-free pinhole for an uncalibrated camera (undistortion becomes a no-op)."""
        width, height = image_size
        f = float(focal_px if focal_px is not None else max(width, height))
        return CameraCalibration(
            ((f, 0.0, width / 2.0), (0.0, f, height / 2.0), (0.0, 0.0, 1.0)), (), 0.0, image_size
        )

    def check_size(self, image_size: tuple[int, int], where: str = "frame") -> None:
        if tuple(image_size) != tuple(self.image_size):
            raise CalibrationError(
                f"the calibration is for {self.image_size[0]}x{self.image_size[1]} images but the {where} "
                f"is {image_size[0]}x{image_size[1]}; recalibrate at this resolution "
                "(robotest calibrate camera) or set the camera to the calibrated resolution"
            )

    def to_dict(self) -> dict[str, object]:
        return {
            "camera_matrix": [list(row) for row in self.camera_matrix],
            "dist_coeffs": list(self.dist_coeffs),
            "rms_px": self.rms_px,
            "image_size": list(self.image_size),
            "views_used": self.views_used,
        }

    @staticmethod
    def from_dict(data: object, source: str = "calibration") -> CameraCalibration:
        if not isinstance(data, dict):
            raise CalibrationError(f"{source}: expected a mapping, got {type(data).__name__}")
        try:
            k = tuple(tuple(float(v) for v in row) for row in data["camera_matrix"])
            dist = tuple(float(v) for v in data.get("dist_coeffs", ()))
            size = tuple(int(v) for v in data["image_size"])
            rms = float(data.get("rms_px", 0.0))
            views = int(data.get("views_used", 0))
        except KeyError as err:
            raise CalibrationError(f"{source}: missing field {err.args[0]!r}") from err
        except (TypeError, ValueError) as err:
            raise CalibrationError(f"{source}: malformed value ({err})") from err
        if len(size) != 2:
            raise CalibrationError(f"{source}: image_size must be [width, height], got {list(size)}")
        return CameraCalibration(_matrix3(k), dist, rms, (size[0], size[1]), views)

    def save(self, path: Path) -> None:
        """Write as JSON if the suffix is ``.json``, else YAML."""
        text = (
            json.dumps(self.to_dict(), indent=2)
            if path.suffix.lower() == ".json"
            else yaml.safe_dump(self.to_dict(), sort_keys=False)
        )
        try:
            path.write_text(text, encoding="utf-8")
        except OSError as err:
            raise CalibrationError(f"cannot write the calibration to {path}: {err.strerror}") from err

    @staticmethod
    def load(path: Path) -> CameraCalibration:
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as err:
            raise CalibrationError(f"cannot read the calibration file {path}: {err.strerror}") from err
        try:
            data = json.loads(text) if path.suffix.lower() == ".json" else yaml.safe_load(text)
        except (json.JSONDecodeError, yaml.YAMLError) as err:
            raise CalibrationError(f"{path} is not valid {path.suffix.lstrip('.') or 'YAML'}: {err}") from err
        return CameraCalibration.from_dict(data, source=str(path))


def _matrix3(rows: object) -> tuple[tuple[float, float, float], ...]:
    """A 3x3 matrix as nested float tuples (frozen, comparable, serialisable)."""
    try:
        matrix = [[float(v) for v in row] for row in rows]  # type: ignore[attr-defined]
    except (TypeError, ValueError) as err:
        raise CalibrationError(f"camera_matrix must be 3 rows of 3 numbers, got {rows!r}") from err
    if len(matrix) != 3 or any(len(row) != 3 for row in matrix):
        raise CalibrationError(f"camera_matrix must be 3 rows of 3 numbers, got {rows!r}")
    return tuple((row[0], row[1], row[2]) for row in matrix)


def find_chessboard(image: BgrImage, pattern: tuple[int, int]) -> NDArray[np.float32] | None:
    """Sub-pixel inner corners of a chessboard with ``pattern`` = (columns, rows) inner corners."""
    grey = to_grey(as_bgr(image, "chessboard photo"))
    flags = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE
    found, corners = cv2.findChessboardCorners(grey, pattern, flags=flags)
    if not found or corners is None:
        return None
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 40, 1e-3)
    refined = cv2.cornerSubPix(grey, corners, (5, 5), (-1, -1), criteria)
    return np.asarray(refined, dtype=np.float32).reshape(-1, 1, 2)


def calibrate_camera(
    images: Iterable[BgrImage],
    pattern: tuple[int, int] = (9, 6),
    square_mm: float = 25.0,
    min_views: int = MIN_USABLE_VIEWS,
) -> CameraCalibration:
    """Zhang calibration from chessboard photos; refuses fewer than ``min_views`` usable views."""
    if pattern[0] < 3 or pattern[1] < 3:
        raise CalibrationError(f"pattern must have at least 3x3 inner corners, got {pattern}")
    if square_mm <= 0:
        raise CalibrationError(f"square_mm must be > 0, got {square_mm}")
    board = np.zeros((pattern[0] * pattern[1], 3), np.float32)
    board[:, :2] = np.mgrid[0 : pattern[0], 0 : pattern[1]].T.reshape(-1, 2) * square_mm
    object_points: list[NDArray[np.float32]] = []
    image_points: list[NDArray[np.float32]] = []
    size: tuple[int, int] | None = None
    seen = 0
    for index, image in enumerate(images):
        seen += 1
        bgr = as_bgr(image, f"calibration image {index}")
        this_size = (int(bgr.shape[1]), int(bgr.shape[0]))
        if size is None:
            size = this_size
        elif this_size != size:
            raise CalibrationError(
                f"calibration image {index} is {this_size[0]}x{this_size[1]} but the first was "
                f"{size[0]}x{size[1]}; take every view at one resolution"
            )
        corners = find_chessboard(bgr, pattern)
        if corners is not None:
            object_points.append(board)
            image_points.append(corners)
    if size is None or len(image_points) < min_views:
        raise CalibrationError(
            f"found the {pattern[0]}x{pattern[1]} chessboard in {len(image_points)} of {seen} images; "
            f"at least {min_views} usable views are needed: add photos of the whole board at varied angles"
        )
    rms, k, dist, _, _ = cv2.calibrateCamera(object_points, image_points, size, None, None)
    return CameraCalibration(
        _matrix3(np.asarray(k).tolist()),
        tuple(float(v) for v in np.asarray(dist).ravel()),
        float(rms),
        size,
        len(image_points),
    )


def load_images(directory: Path) -> list[BgrImage]:
    """Every image file in ``directory`` (sorted by name)."""
    if not directory.is_dir():
        raise CalibrationError(f"{directory} is not a directory of calibration photos")
    paths = sorted(p for p in directory.iterdir() if p.suffix.lower() in _IMAGE_SUFFIXES)
    images: list[BgrImage] = []
    for path in paths:
        image = cv2.imread(str(path), cv2.IMREAD_COLOR)
        if image is None:
            raise CalibrationError(f"cannot decode {path} as an image")
        images.append(np.asarray(image, dtype=np.uint8))
    return images


class Undistorter:
    """Undistorts frames (one precomputed remap) and points for one calibration.

    The undistorted image keeps the camera matrix K, so undistorted pixel coordinates are
    comparable across calibrations of the same camera.
    """

    def __init__(self, calibration: CameraCalibration) -> None:
        self.calibration = calibration
        self._k = calibration.k
        self._dist = calibration.dist
        self._identity = not np.any(self._dist)
        if not self._identity:
            self._map1, self._map2 = cv2.initUndistortRectifyMap(
                self._k, self._dist, None, self._k, calibration.image_size, cv2.CV_16SC2
            )

    def undistort(self, image: BgrImage) -> BgrImage:
        bgr = as_bgr(image, "frame")
        self.calibration.check_size((int(bgr.shape[1]), int(bgr.shape[0])))
        if self._identity:
            return bgr
        return np.asarray(cv2.remap(bgr, self._map1, self._map2, cv2.INTER_LINEAR), dtype=np.uint8)

    def undistort_points(
        self, points: Sequence[tuple[float, float]] | NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """Raw camera px (N x 2) -> undistorted camera px (N x 2)."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 1, 2)
        if self._identity or len(pts) == 0:
            return pts.reshape(-1, 2)
        criteria = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 30, 1e-9)
        out = cv2.undistortPoints(pts, self._k, self._dist, R=None, P=self._k, criteria=criteria)
        return np.asarray(out, dtype=np.float64).reshape(-1, 2)

    def distort_points(
        self, points: Sequence[tuple[float, float]] | NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """Undistorted camera px (N x 2) -> raw camera px: the inverse of :meth:`undistort_points`."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        if self._identity or len(pts) == 0:
            return pts
        normalised = cv2.undistortPoints(pts.reshape(-1, 1, 2), self._k, None).reshape(-1, 2)
        object_points = np.hstack([normalised, np.ones((len(normalised), 1))])
        projected, _ = cv2.projectPoints(object_points, np.zeros(3), np.zeros(3), self._k, self._dist)
        return np.asarray(projected, dtype=np.float64).reshape(-1, 2)

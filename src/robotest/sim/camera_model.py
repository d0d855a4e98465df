"""The simulated webcam: pinhole intrinsics with Brown–Conrady distortion, a pose above the desk, and
the photo pipeline that makes a rendered scene look like a decoded webcam JPEG.

Pixel convention: OpenCV's (the centre of pixel (0, 0) is at (0, 0)), for the photo and for every
canvas. Rendering happens in an *undistorted canvas* (a pinhole image, padded so the whole distorted
field of view is covered); :class:`DistortionMap` then resamples it into the distorted photo with
one precomputed ``cv2.remap``, and :class:`PhotoPipeline` adds what a cheap webcam adds: vignetting,
defocus and motion blur, sensor noise, JPEG.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import cv2
import numpy as np
from numpy.typing import NDArray

from robotest.errors import ConfigError
from robotest.geometry import DeskPoint

FloatArray = NDArray[np.float64]
ImageU8 = NDArray[np.uint8]

SUPPORTED_RESOLUTIONS: tuple[tuple[int, int], ...] = ((1280, 720), (1920, 1080))


@dataclass(frozen=True, slots=True)
class Intrinsics:
    """Pinhole camera matrix and OpenCV distortion ``(k1, k2, p1, p2, k3)`` for one resolution."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    k1: float = 0.0
    k2: float = 0.0
    p1: float = 0.0
    p2: float = 0.0
    k3: float = 0.0

    def __post_init__(self) -> None:
        if self.width < 160 or self.height < 120:
            raise ConfigError(
                f"Intrinsics: resolution must be at least 160x120, got {self.width}x{self.height}"
            )
        if not (self.fx > 0 and self.fy > 0):
            raise ConfigError(f"Intrinsics: focal lengths fx, fy must be > 0 px, got {self.fx}, {self.fy}")
        if not (0 <= self.cx < self.width and 0 <= self.cy < self.height):
            raise ConfigError(
                f"Intrinsics: principal point ({self.cx}, {self.cy}) must lie inside the "
                f"{self.width}x{self.height} image"
            )
        if max(abs(self.k1), abs(self.k2), abs(self.k3)) > 1.0 or max(abs(self.p1), abs(self.p2)) > 0.05:
            raise ConfigError(
                "Intrinsics: distortion too strong for a webcam model (|k| <= 1, |p| <= 0.05), got "
                f"k1={self.k1} k2={self.k2} p1={self.p1} p2={self.p2} k3={self.k3}"
            )

    @property
    def resolution(self) -> tuple[int, int]:
        return (self.width, self.height)

    def matrix(self) -> FloatArray:
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    def dist_coeffs(self) -> FloatArray:
        return np.array([self.k1, self.k2, self.p1, self.p2, self.k3])


def webcam_intrinsics(resolution: tuple[int, int], rng: np.random.Generator | None = None) -> Intrinsics:
    """A 1080p-class USB webcam (~70° horizontal field of view, mild barrel distortion).

    With ``rng`` the values vary per unit like real lenses do; without, the nominal lens.
    """
    width, height = resolution
    if (width, height) not in SUPPORTED_RESOLUTIONS:
        raise ConfigError(
            f"camera resolution {width}x{height} is not supported; choose one of "
            + ", ".join(f"{w}x{h}" for w, h in SUPPORTED_RESOLUTIONS)
        )
    scale = width / 1280.0

    def jitter(nominal: float, spread: float) -> float:
        return nominal + (float(rng.uniform(-spread, spread)) if rng is not None else 0.0)

    f = jitter(920.0, 40.0) * scale
    return Intrinsics(
        width=width,
        height=height,
        fx=f,
        fy=f * jitter(1.0, 0.004),
        cx=(width - 1) / 2 + jitter(0.0, 12.0) * scale,
        cy=(height - 1) / 2 + jitter(0.0, 9.0) * scale,
        k1=jitter(-0.09, 0.04),
        k2=jitter(0.08, 0.04),
        p1=jitter(0.0, 0.0012),
        p2=jitter(0.0, 0.0012),
        k3=0.0,
    )


@dataclass(frozen=True, slots=True)
class CameraPose:
    """Where the camera is: ``rotation`` maps desk-frame vectors to camera-frame vectors (OpenCV camera
    frame: x right, y down, z along the optical axis); ``position`` is the optical centre in desk mm."""

    rotation: FloatArray
    position: FloatArray

    def __post_init__(self) -> None:
        if self.rotation.shape != (3, 3) or self.position.shape != (3,):
            raise ConfigError(
                f"CameraPose needs a 3x3 rotation and a 3-vector, got {self.rotation.shape}, "
                f"{self.position.shape}"
            )

    def to_camera(self, points_desk: FloatArray) -> FloatArray:
        """Nx3 desk points → Nx3 camera-frame points."""
        return (points_desk - self.position) @ self.rotation.T

    @property
    def rvec_tvec(self) -> tuple[FloatArray, FloatArray]:
        """OpenCV ``(rvec, tvec)`` for ``cv2.projectPoints`` of desk points."""
        rvec, _ = cv2.Rodrigues(self.rotation)
        return np.asarray(rvec, dtype=np.float64).reshape(3), -self.rotation @ self.position


@dataclass(frozen=True, slots=True)
class CameraMount:
    """A camera on a stand above the desk, aimed at ``target``.

    ``distance_mm`` from the optical centre to the target; ``tilt_deg`` off the vertical, leaning the
    camera toward ``tilt_azimuth_deg`` (0 = the camera sits on the arm's side, +x of it is away);
    ``roll_deg`` turns the image about the optical axis. With no tilt and no roll the photo's up is
    desk +x (away from the arm) and its right is desk -y.
    """

    target: DeskPoint
    distance_mm: float
    tilt_deg: float = 0.0
    tilt_azimuth_deg: float = 180.0
    roll_deg: float = 0.0

    def __post_init__(self) -> None:
        if not 100.0 <= self.distance_mm <= 2000.0:
            raise ConfigError(f"CameraMount.distance_mm must be in [100, 2000] mm, got {self.distance_mm}")
        if not 0.0 <= self.tilt_deg <= 45.0:
            raise ConfigError(f"CameraMount.tilt_deg must be in [0, 45]°, got {self.tilt_deg}")
        if abs(self.roll_deg) > 45.0:
            raise ConfigError(f"CameraMount.roll_deg must be in [-45, 45]°, got {self.roll_deg}")

    def pose(self) -> CameraPose:
        tilt, az = math.radians(self.tilt_deg), math.radians(self.tilt_azimuth_deg)
        target = np.array([self.target.x, self.target.y, self.target.z])
        offset = np.array([math.sin(tilt) * math.cos(az), math.sin(tilt) * math.sin(az), math.cos(tilt)])
        eye = target + self.distance_mm * offset
        z_axis = -offset  # optical axis, toward the target
        up_hint = np.array([1.0, 0.0, 0.0])  # photo up = desk +x
        y_axis = -(up_hint - np.dot(up_hint, z_axis) * z_axis)  # image y points down
        y_axis /= np.linalg.norm(y_axis)
        x_axis = np.cross(y_axis, z_axis)
        rotation = np.stack([x_axis, y_axis, z_axis])
        roll = math.radians(self.roll_deg)
        roll_matrix = np.array(
            [[math.cos(roll), -math.sin(roll), 0.0], [math.sin(roll), math.cos(roll), 0.0], [0.0, 0.0, 1.0]]
        )
        return CameraPose(rotation=roll_matrix @ rotation, position=eye)


def project(
    intrinsics: Intrinsics, pose: CameraPose, points_desk: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Nx3 desk points → (Nx2 undistorted photo pixels, N depths in mm along the optical axis)."""
    cam = pose.to_camera(np.asarray(points_desk, dtype=np.float64).reshape(-1, 3))
    depth = cam[:, 2]
    safe = np.where(np.abs(depth) < 1e-9, 1e-9, depth)
    px = np.stack(
        [intrinsics.fx * cam[:, 0] / safe + intrinsics.cx, intrinsics.fy * cam[:, 1] / safe + intrinsics.cy],
        axis=1,
    )
    return px, depth


def distort_pixels(intrinsics: Intrinsics, undistorted_px: FloatArray) -> FloatArray:
    """Undistorted pixel coordinates → where the lens actually puts them in the photo (Brown–Conrady)."""
    pts = np.asarray(undistorted_px, dtype=np.float64).reshape(-1, 2)
    x = (pts[:, 0] - intrinsics.cx) / intrinsics.fx
    y = (pts[:, 1] - intrinsics.cy) / intrinsics.fy
    r2 = x * x + y * y
    radial = 1 + intrinsics.k1 * r2 + intrinsics.k2 * r2 * r2 + intrinsics.k3 * r2 * r2 * r2
    xd = x * radial + 2 * intrinsics.p1 * x * y + intrinsics.p2 * (r2 + 2 * x * x)
    yd = y * radial + intrinsics.p1 * (r2 + 2 * y * y) + 2 * intrinsics.p2 * x * y
    return np.stack([xd * intrinsics.fx + intrinsics.cx, yd * intrinsics.fy + intrinsics.cy], axis=1)


def undistort_pixels(intrinsics: Intrinsics, distorted_px: FloatArray) -> FloatArray:
    """Photo pixels → undistorted pixels (same camera matrix), iterated to ~1e-6 px."""
    pts = np.asarray(distorted_px, dtype=np.float64).reshape(-1, 1, 2)
    out = cv2.undistortPoints(
        pts,
        intrinsics.matrix(),
        intrinsics.dist_coeffs(),
        P=intrinsics.matrix(),
        criteria=(cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 40, 1e-10),
    )
    return np.asarray(out, dtype=np.float64).reshape(-1, 2)


def plane_homography(
    intrinsics: Intrinsics, pose: CameraPose, origin: FloatArray, axis_u: FloatArray, axis_v: FloatArray
) -> FloatArray:
    """Homography from plane coordinates (u, v), desk point ``origin + u*axis_u + v*axis_v``, to
    undistorted photo pixels."""
    r = pose.rotation
    columns = np.stack([r @ axis_u, r @ axis_v, r @ (origin - pose.position)], axis=1)
    h = intrinsics.matrix() @ columns
    return np.asarray(h / h[2, 2], dtype=np.float64)


@dataclass(frozen=True)
class DistortionMap:
    """Resamples the padded undistorted canvas into the distorted photo.

    ``offset`` is where undistorted pixel (0, 0) lies in the canvas (the padding), ``canvas_size`` the
    canvas (width, height). Built once per :class:`Intrinsics` (it is cached).
    """

    intrinsics: Intrinsics
    offset: tuple[int, int]
    canvas_size: tuple[int, int]
    map1: NDArray[np.int16] = field(repr=False)
    map2: NDArray[np.uint16] = field(repr=False)

    def canvas_translation(self) -> FloatArray:
        """3x3 matrix taking undistorted photo pixels to canvas pixels."""
        return np.array([[1.0, 0.0, self.offset[0]], [0.0, 1.0, self.offset[1]], [0.0, 0.0, 1.0]])


_MAP_STEP_PX = 4


@functools.lru_cache(maxsize=8)
def distortion_map(intrinsics: Intrinsics) -> DistortionMap:
    """For each distorted photo pixel, the undistorted source pixel (``cv2.undistortPoints`` on the grid)."""
    w, h = intrinsics.width, intrinsics.height
    # The map is smooth: solve it exactly on a coarse grid, then interpolate (error ~1e-3 px).
    step = _MAP_STEP_PX
    gx = np.arange(0, w + step, step, dtype=np.float64)
    gy = np.arange(0, h + step, step, dtype=np.float64)
    xs, ys = np.meshgrid(gx, gy)
    coarse = undistort_pixels(intrinsics, np.stack([xs.ravel(), ys.ravel()], axis=1)).reshape(
        len(gy), len(gx), 2
    )
    fine_x, fine_y = np.meshgrid(np.arange(w, dtype=np.float32) / step, np.arange(h, dtype=np.float32) / step)
    dense = cv2.remap(coarse.astype(np.float32), fine_x, fine_y, cv2.INTER_LINEAR)
    src = dense.reshape(-1, 2).astype(np.float64)
    pad = 2  # room for bilinear neighbours
    ox = max(0, math.ceil(-float(src[:, 0].min()))) + pad
    oy = max(0, math.ceil(-float(src[:, 1].min()))) + pad
    cw = max(w, math.ceil(float(src[:, 0].max()))) + ox + pad
    ch = max(h, math.ceil(float(src[:, 1].max()))) + oy + pad
    map_x = (src[:, 0] + ox).reshape(h, w).astype(np.float32)
    map_y = (src[:, 1] + oy).reshape(h, w).astype(np.float32)
    map1, map2 = cv2.convertMaps(map_x, map_y, cv2.CV_16SC2)
    return DistortionMap(intrinsics, (ox, oy), (cw, ch), np.asarray(map1), np.asarray(map2))


@dataclass(frozen=True, slots=True)
class PhotoEffects:
    """How the optics, the panel and the sensor degrade a photo. ``PhotoEffects.clean()`` turns all off
    except JPEG; :meth:`sample` draws a plausible webcam for a seed."""

    screen_gain: float = 1.0  # panel brightness as the camera sees it
    screen_gamma: float = 1.0  # > 1 darkens mid-tones (exposure set for the desk)
    colour_cast: tuple[float, float, float] = (1.0, 1.0, 1.0)  # B, G, R multipliers of the panel light
    black_level: int = 0  # ambient light reflected by the glass where the panel is black
    ambient_gain: float = 1.0  # desk illumination
    glare_strength: float = 0.0  # peak added grey level of the specular blob on the glass
    glare_sigma_frac: float = 0.15  # blob size relative to the device's size in the photo
    vignetting: float = 0.0  # fractional darkening in the photo corners
    defocus_sigma_px: float = 0.0
    motion_blur_px: float = 0.0  # length of the shake streak of a photo, when one happens
    motion_blur_probability: float = 0.0
    noise_sigma: float = 0.0  # grey levels, Gaussian
    jpeg_quality: int = 92

    def __post_init__(self) -> None:
        checks = (
            ("screen_gain", 0.2 <= self.screen_gain <= 2.0, "[0.2, 2]"),
            ("screen_gamma", 0.5 <= self.screen_gamma <= 2.0, "[0.5, 2]"),
            ("colour_cast", all(0.5 <= c <= 1.5 for c in self.colour_cast), "three values in [0.5, 1.5]"),
            ("black_level", 0 <= self.black_level <= 80, "[0, 80]"),
            ("ambient_gain", 0.3 <= self.ambient_gain <= 1.5, "[0.3, 1.5]"),
            ("glare_strength", 0 <= self.glare_strength <= 200, "[0, 200]"),
            ("glare_sigma_frac", 0.01 <= self.glare_sigma_frac <= 1.0, "[0.01, 1]"),
            ("vignetting", 0 <= self.vignetting <= 0.8, "[0, 0.8]"),
            ("defocus_sigma_px", 0 <= self.defocus_sigma_px <= 5, "[0, 5]"),
            ("motion_blur_px", 0 <= self.motion_blur_px <= 30, "[0, 30]"),
            ("motion_blur_probability", 0 <= self.motion_blur_probability <= 1, "[0, 1]"),
            ("noise_sigma", 0 <= self.noise_sigma <= 30, "[0, 30]"),
            ("jpeg_quality", 30 <= self.jpeg_quality <= 100, "[30, 100]"),
        )
        for name, ok, expected in checks:
            if not ok:
                raise ConfigError(f"PhotoEffects.{name} must be in {expected}, got {getattr(self, name)}")

    @classmethod
    def clean(cls) -> PhotoEffects:
        return cls()

    @classmethod
    def sample(cls, rng: np.random.Generator, severity: float = 1.0) -> PhotoEffects:
        """A webcam for one session; ``severity`` scales every degradation (0 = clean, 2 = a bad day)."""
        if not 0.0 <= severity <= 2.0:
            raise ConfigError(f"noise severity must be in [0, 2], got {severity}")
        s = severity

        def u(low: float, high: float) -> float:
            return float(rng.uniform(low, high))

        cast = tuple(1.0 + s * u(-0.06, 0.06) for _ in range(3))
        return cls(
            screen_gain=1.0 - s * u(0.0, 0.2),
            screen_gamma=1.0 + s * u(0.0, 0.25),
            colour_cast=(cast[0], cast[1], cast[2]),
            black_level=round(s * u(6, 22)),
            ambient_gain=1.0 - s * u(-0.1, 0.2),
            glare_strength=s * u(15, 60),
            glare_sigma_frac=u(0.1, 0.3),
            vignetting=s * u(0.08, 0.25),
            defocus_sigma_px=s * u(0.4, 1.0),
            motion_blur_px=s * u(2.0, 5.0),
            motion_blur_probability=min(1.0, s * 0.08),
            noise_sigma=s * u(1.5, 3.5),
            jpeg_quality=round(92 - s * u(0, 8)),
        )

    def panel_lut(self) -> ImageU8:
        """1x256x3 LUT: panel pixel value → light reaching the sensor (gain, gamma, cast, black level)."""
        levels = np.arange(256, dtype=np.float64) / 255.0
        lut = np.empty((1, 256, 3), dtype=np.uint8)
        for c in range(3):
            light = self.screen_gain * self.colour_cast[c] * levels**self.screen_gamma
            lut[0, :, c] = np.clip(self.black_level + (255.0 - self.black_level) * light, 0, 255).round()
        return lut


class PhotoPipeline:
    """Canvas → webcam photo: lens distortion, vignetting, blur, sensor noise, JPEG round trip.

    Deterministic for the ``rng`` it is handed: the noise comes from a bank drawn once from it, and
    each photo draws its offset into the bank (and its shake) from it.
    """

    _NOISE_PAD = 64

    def __init__(self, intrinsics: Intrinsics, effects: PhotoEffects, rng: np.random.Generator) -> None:
        self.intrinsics = intrinsics
        self.effects = effects
        self.distortion = distortion_map(intrinsics)
        self._rng = rng
        self._vignette = _vignette_image(intrinsics, effects.vignetting)
        shape = (intrinsics.height, intrinsics.width, 3)
        # Reused between photos: fresh multi-megabyte buffers cost page faults on every photo.
        self._buffers = (np.empty(shape, np.uint8), np.empty(shape, np.uint8))
        self._noise_pos: ImageU8 | None = None
        self._noise_neg: ImageU8 | None = None
        if effects.noise_sigma > 0:
            h, w = intrinsics.height + self._NOISE_PAD, intrinsics.width + self._NOISE_PAD
            bank = rng.normal(0.0, effects.noise_sigma, size=(h, w, 3))
            self._noise_pos = np.clip(bank, 0, 255).round().astype(np.uint8)
            self._noise_neg = np.clip(-bank, 0, 255).round().astype(np.uint8)

    def finish(self, canvas: ImageU8) -> ImageU8:
        """Distort the undistorted ``canvas`` into the photo and degrade it like the sensor would."""
        return decode_photo(self.finish_encoded(canvas))

    def finish_encoded(self, canvas: ImageU8) -> bytes:
        """:meth:`finish`, as the JPEG the webcam delivers."""
        photo, spare = self._buffers
        cv2.remap(
            canvas,
            self.distortion.map1,
            self.distortion.map2,
            cv2.INTER_LINEAR,
            dst=photo,
            borderMode=cv2.BORDER_REPLICATE,
        )
        if self._vignette is not None:
            cv2.multiply(photo, self._vignette, dst=photo, scale=1.0 / 255.0)
        fx = self.effects
        if fx.defocus_sigma_px > 0.05:
            cv2.GaussianBlur(photo, (0, 0), fx.defocus_sigma_px, dst=spare)
            photo, spare = spare, photo
        shake = self._rng.random() < fx.motion_blur_probability
        angle = float(self._rng.uniform(0.0, math.pi))
        if shake and fx.motion_blur_px >= 1.0:
            cv2.filter2D(photo, -1, _line_kernel(fx.motion_blur_px, angle), dst=spare)
            photo, spare = spare, photo
        if self._noise_pos is not None and self._noise_neg is not None:
            dy, dx = (int(v) for v in self._rng.integers(0, self._NOISE_PAD, size=2))
            h, w = self.intrinsics.height, self.intrinsics.width
            cv2.add(photo, self._noise_pos[dy : dy + h, dx : dx + w], dst=photo)
            cv2.subtract(photo, self._noise_neg[dy : dy + h, dx : dx + w], dst=photo)
        ok, buf = cv2.imencode(".jpg", photo, [cv2.IMWRITE_JPEG_QUALITY, fx.jpeg_quality])
        if not ok:
            raise ConfigError(f"JPEG encoding failed at quality {fx.jpeg_quality}")
        return bytes(buf.tobytes())


def decode_photo(data: bytes) -> ImageU8:
    """A webcam's JPEG as the BGR image a program reads from it."""
    return np.asarray(cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR), dtype=np.uint8)


def _vignette_image(intrinsics: Intrinsics, strength: float) -> ImageU8 | None:
    if strength <= 0:
        return None
    xs = (np.arange(intrinsics.width) - intrinsics.cx) / intrinsics.fx
    ys = (np.arange(intrinsics.height) - intrinsics.cy) / intrinsics.fy
    r2 = xs[None, :] ** 2 + ys[:, None] ** 2
    corner_r2 = float(r2.max())
    gain = 1.0 - strength * (r2 / corner_r2) ** 1.5  # cos^4-like falloff, `strength` darker in the corners
    single = np.clip(gain * 255.0, 0, 255).round().astype(np.uint8)
    return np.ascontiguousarray(np.repeat(single[:, :, None], 3, axis=2))


def _line_kernel(length_px: float, angle_rad: float) -> NDArray[np.float32]:
    size = math.ceil(length_px) | 1
    kernel = np.zeros((size, size), np.float32)
    c = (size - 1) / 2
    dx, dy = math.cos(angle_rad) * length_px / 2, math.sin(angle_rad) * length_px / 2
    cv2.line(kernel, (round(c - dx), round(c - dy)), (round(c + dx), round(c + dy)), 1.0, 1, cv2.LINE_AA)
    return kernel / float(kernel.sum())


# --- the chessboard calibration target -------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Chessboard:
    """A printed chessboard: ``inner_corners`` (columns, rows) as OpenCV counts them, ``square_mm``."""

    inner_corners: tuple[int, int] = (9, 6)
    square_mm: float = 20.0
    margin_mm: float = 12.0

    def __post_init__(self) -> None:
        if min(self.inner_corners) < 3:
            raise ConfigError(f"Chessboard.inner_corners must be at least 3x3, got {self.inner_corners}")
        if not 2.0 <= self.square_mm <= 100.0:
            raise ConfigError(f"Chessboard.square_mm must be in [2, 100] mm, got {self.square_mm}")

    @property
    def size_mm(self) -> tuple[float, float]:
        cols, rows = self.inner_corners
        return (
            (cols + 1) * self.square_mm + 2 * self.margin_mm,
            (rows + 1) * self.square_mm + 2 * self.margin_mm,
        )

    def object_points(self) -> NDArray[np.float32]:
        """Inner corners in board mm (z = 0), row by row as ``cv2.findChessboardCorners`` orders them."""
        cols, rows = self.inner_corners
        grid = np.mgrid[0:cols, 0:rows].T.reshape(-1, 2) * self.square_mm
        return np.hstack([grid, np.zeros((len(grid), 1))]).astype(np.float32)

    def image(self, px_per_mm: float) -> ImageU8:
        """The printed sheet; board mm (0, 0) = the first inner corner."""
        w_mm, h_mm = self.size_mm
        w, h = round(w_mm * px_per_mm), round(h_mm * px_per_mm)
        sheet = np.full((h, w, 3), 235, np.uint8)
        cols, rows = self.inner_corners
        shift = 4  # sub-pixel polygon vertices so square edges sit exactly where the mm say
        for r in range(rows + 1):
            for c in range(cols + 1):
                if (r + c) % 2 == 0:
                    x0 = self.margin_mm + c * self.square_mm
                    y0 = self.margin_mm + r * self.square_mm
                    x1, y1 = x0 + self.square_mm, y0 + self.square_mm
                    # mm → pixel-centre coordinates: pixel j spans [j, j+1) mm*ppm, its centre is j.
                    quad = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]]) * px_per_mm - 0.5
                    cv2.fillConvexPoly(
                        sheet,
                        np.round(quad * (1 << shift)).astype(np.int32),
                        (25, 25, 25),
                        cv2.LINE_AA,
                        shift,
                    )
        return sheet


@dataclass(frozen=True)
class ChessboardPhoto:
    """A calibration photo and its truth: inner corners in the distorted photo, row by row."""

    image: ImageU8
    corners_px: NDArray[np.float64]


def board_pose(
    centre_desk: FloatArray, tilt_x_deg: float, tilt_y_deg: float, spin_deg: float
) -> tuple[FloatArray, FloatArray]:
    """A board pose (rotation board→desk, centre of the sheet in desk mm): flat on the desk with its
    rows along the photo's x, tilted about its own x then y axis, then spun about the vertical."""

    def rot(axis: int, deg: float) -> FloatArray:
        a = math.radians(deg)
        c, s = math.cos(a), math.sin(a)
        m = np.eye(3)
        i, j = [k for k in range(3) if k != axis]
        m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
        return m

    # Flat on the desk, board x along photo right (desk -y), board y along photo down (desk -x).
    flat = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]).T
    rotation = rot(2, spin_deg) @ rot(0, tilt_x_deg) @ rot(1, tilt_y_deg) @ flat
    return rotation, np.asarray(centre_desk, dtype=np.float64)


def render_chessboard_photo(
    intrinsics: Intrinsics,
    pose: CameraPose,
    board: Chessboard,
    *,
    board_rotation: FloatArray,
    board_centre: FloatArray,
    background: ImageU8,
    pipeline: PhotoPipeline,
) -> ChessboardPhoto:
    """Photograph ``board`` held at (``board_rotation``, ``board_centre``) in front of ``background``
    (an undistorted canvas of ``pipeline``'s size), through the whole photo pipeline."""
    # Print the sheet at ~1.5x the photo's scale: enough detail, little aliasing in the bilinear warp.
    _, depth = project(intrinsics, pose, board_centre.reshape(1, 3))
    px_per_mm = max(2.0, 1.5 * intrinsics.fx / max(float(depth[0]), 1.0))
    sheet = board.image(px_per_mm)
    w_mm, h_mm = board.size_mm
    # Sheet pixel centres → board mm (first inner corner at 0), then → desk.
    corner0 = np.array([board.margin_mm + board.square_mm, board.margin_mm + board.square_mm])
    centre_offset = np.array([w_mm / 2, h_mm / 2]) - corner0
    origin = board_centre - board_rotation @ np.array([*centre_offset, 0.0])
    axis_u, axis_v = board_rotation[:, 0], board_rotation[:, 1]
    board_to_px = plane_homography(intrinsics, pose, origin, axis_u, axis_v)
    sheet_to_board = np.array(
        [
            [1 / px_per_mm, 0, 0.5 / px_per_mm - corner0[0]],
            [0, 1 / px_per_mm, 0.5 / px_per_mm - corner0[1]],
            [0, 0, 1],
        ]
    )
    to_canvas = pipeline.distortion.canvas_translation() @ board_to_px @ sheet_to_board
    canvas = background.copy()
    cw, ch = pipeline.distortion.canvas_size
    cv2.warpPerspective(
        sheet, to_canvas, (cw, ch), dst=canvas, flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_TRANSPARENT
    )
    obj = board.object_points().astype(np.float64)
    desk = origin + obj[:, :1] * axis_u + obj[:, 1:2] * axis_v
    undist, _ = project(intrinsics, pose, desk)
    return ChessboardPhoto(pipeline.finish(canvas), distort_pixels(intrinsics, undist))

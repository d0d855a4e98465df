"""Device profiles: the physical and behavioural facts of a simulated device, loaded from YAML.

A profile is data (bundled under ``sim/data/devices`` or any file a user passes), validated on
construction. Every malformed value raises :class:`~robotest.errors.ConfigError` naming the file, the
field and what was expected.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import cv2
import numpy as np
import yaml
from numpy.typing import NDArray

from robotest.errors import ConfigError
from robotest.sim.panel import PanelGeometry

CutoutKind = Literal["none", "notch", "waterdrop", "punch-hole"]
DeviceClass = Literal["phone", "hmi"]
_CUTOUT_KINDS: tuple[str, ...] = ("none", "notch", "waterdrop", "punch-hole")
_DEVICE_CLASSES: tuple[str, ...] = ("phone", "hmi")
DATA_DIR = Path(__file__).parent / "data" / "devices"


@dataclass(frozen=True, slots=True)
class Cutout:
    """A part of the panel that emits no light and senses no touch (camera notch, punch hole).

    ``center_x_px`` / ``top_px`` place it; a notch and a waterdrop hang from the top edge, a punch
    hole is a circle of ``width_px`` diameter whose top is at ``top_px``.
    """

    kind: CutoutKind = "none"
    width_px: int = 0
    height_px: int = 0
    center_x_px: int = 0
    top_px: int = 0


@dataclass(frozen=True, slots=True)
class Latency:
    """Response latency: lognormal with ``median_s`` and log-space ``sigma``, clipped to [min_s, max_s]."""

    median_s: float
    sigma: float
    min_s: float
    max_s: float

    def sample_ns(self, rng: np.random.Generator) -> int:
        seconds = float(rng.lognormal(math.log(self.median_s), self.sigma))
        return round(min(max(seconds, self.min_s), self.max_s) * 1e9)


@dataclass(frozen=True, slots=True)
class DeviceProfile:
    """Everything the simulator needs to know about one device model."""

    name: str
    device_class: DeviceClass
    resolution_px: tuple[int, int]
    size_mm: tuple[float, float]
    corner_radius_px: int
    bezel_mm: float
    body_thickness_mm: float
    cutout: Cutout
    frame_overlap_px: tuple[int, int, int, int]  # left, top, right, bottom covered by the housing
    status_bar_px: int
    nav_bar_px: int  # 0: no on-screen navigation bar
    latency: Latency
    animation_s: float
    source: str = "<bundled>"

    def __post_init__(self) -> None:
        where = f"device profile {self.source!r}"
        w, h = self.resolution_px
        if w < 100 or h < 100:
            raise ConfigError(f"{where}: field 'resolution_px' must be at least 100x100, got {w}x{h}")
        if self.size_mm[0] <= 0 or self.size_mm[1] <= 0:
            raise ConfigError(f"{where}: field 'size_mm' must be positive, got {self.size_mm}")
        if not 0 <= self.corner_radius_px <= min(w, h) // 2:
            raise ConfigError(f"{where}: field 'corner_radius_px' must be in [0, {min(w, h) // 2}]")
        if self.device_class not in _DEVICE_CLASSES:
            raise ConfigError(f"{where}: field 'device_class' must be one of {_DEVICE_CLASSES}")
        if self.cutout.kind not in _CUTOUT_KINDS:
            raise ConfigError(f"{where}: field 'cutout.kind' must be one of {_CUTOUT_KINDS}")
        c = self.cutout
        if c.kind != "none" and (c.width_px <= 0 or c.height_px <= 0 or c.width_px > w or c.height_px > h):
            raise ConfigError(f"{where}: field 'cutout' size must be positive and fit the panel")
        if any(v < 0 for v in self.frame_overlap_px) or len(self.frame_overlap_px) != 4:
            raise ConfigError(f"{where}: field 'frame_overlap_px' must be 4 non-negative integers")
        if not 0 <= self.status_bar_px < h // 4 or not 0 <= self.nav_bar_px < h // 4:
            raise ConfigError(f"{where}: fields 'status_bar_px'/'nav_bar_px' must be in [0, {h // 4})")
        lat = self.latency
        if not (0 < lat.min_s <= lat.median_s <= lat.max_s) or lat.sigma < 0:
            raise ConfigError(
                f"{where}: field 'latency' needs 0 < min_s <= median_s <= max_s and sigma >= 0, got {lat}"
            )
        if not 0 <= self.animation_s <= 5:
            raise ConfigError(f"{where}: field 'animation_s' must be in [0, 5] seconds")

    @property
    def geometry(self) -> PanelGeometry:
        return PanelGeometry(self.resolution_px, self.size_mm, self.bezel_mm, self.body_thickness_mm)

    @property
    def px_per_mm(self) -> float:
        return self.resolution_px[0] / self.size_mm[0]

    def emitting_mask(self) -> NDArray[np.bool_]:
        """HxW: True where the panel shows pixels and senses touches (not cutout, corner or frame)."""
        w, h = self.resolution_px
        canvas = np.full((h, w), 255, np.uint8)
        r = self.corner_radius_px
        if r > 0:
            for cx, cy in ((r, r), (w - 1 - r, r), (r, h - 1 - r), (w - 1 - r, h - 1 - r)):
                x0, x1 = (0, r) if cx == r else (w - r, w)
                y0, y1 = (0, r) if cy == r else (h - r, h)
                canvas[y0:y1, x0:x1] = 0
                cv2.circle(canvas, (cx, cy), r, 255, -1, cv2.LINE_8)
        c = self.cutout
        if c.kind == "notch":
            x0 = c.center_x_px - c.width_px // 2
            rad = min(c.height_px // 2, c.width_px // 4)
            cv2.rectangle(canvas, (x0, 0), (x0 + c.width_px, c.top_px + c.height_px - rad), 0, -1)
            cv2.rectangle(canvas, (x0 + rad, 0), (x0 + c.width_px - rad, c.top_px + c.height_px), 0, -1)
            for cx in (x0 + rad, x0 + c.width_px - rad):
                cv2.circle(canvas, (cx, c.top_px + c.height_px - rad), rad, 0, -1, cv2.LINE_8)
        elif c.kind == "waterdrop":
            rad = c.width_px // 2
            cy = c.top_px + c.height_px - rad
            cv2.rectangle(canvas, (c.center_x_px - rad // 2, 0), (c.center_x_px + rad // 2, cy), 0, -1)
            cv2.circle(canvas, (c.center_x_px, cy), rad, 0, -1, cv2.LINE_8)
        elif c.kind == "punch-hole":
            rad = c.width_px // 2
            cv2.circle(canvas, (c.center_x_px, c.top_px + rad), rad, 0, -1, cv2.LINE_8)
        left, top, right, bottom = self.frame_overlap_px
        canvas[:top, :] = 0
        canvas[h - bottom :, :] = 0
        canvas[:, :left] = 0
        canvas[:, w - right :] = 0
        return canvas > 0


def bundled_profiles() -> list[str]:
    """Names of the device profiles shipped with robotest."""
    return sorted(p.stem for p in DATA_DIR.glob("*.yaml"))


def load_profile(name_or_path: str | Path) -> DeviceProfile:
    """A bundled profile by name, or a profile YAML file by path."""
    path = Path(name_or_path)
    if not path.suffix and not path.exists():
        path = DATA_DIR / f"{name_or_path}.yaml"
        if not path.exists():
            raise ConfigError(
                f"unknown device profile {name_or_path!r}: bundled ones are {', '.join(bundled_profiles())};"
                " or pass the path of a profile YAML file"
            )
    try:
        raw = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as err:
        raise ConfigError(f"device profile {str(path)!r} cannot be read: {err}") from err
    except yaml.YAMLError as err:
        raise ConfigError(f"device profile {str(path)!r} is not valid YAML: {err}") from err
    return profile_from_mapping(raw, str(path))


def _field(
    raw: dict[str, Any], key: str, kind: type, source: str, default: Any = None, *, prefix: str = ""
) -> Any:
    """``raw[key]`` checked to be a ``kind``; ``prefix`` names the enclosing mapping in errors."""
    if key not in raw:
        if default is not None:
            return default
        raise ConfigError(f"device profile {source!r}: field {prefix + key!r} is missing")
    value = raw[key]
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if not isinstance(value, kind) or (isinstance(value, bool) and kind is not bool):
        raise ConfigError(
            f"device profile {source!r}: field {prefix + key!r} must be a {kind.__name__}, got {value!r}"
        )
    return value


def _pair(raw: dict[str, Any], key: str, kind: type, source: str) -> tuple[Any, Any]:
    value = _field(raw, key, list, source)
    if len(value) != 2:
        raise ConfigError(f"device profile {source!r}: field {key!r} must be [width, height]")
    return (_field({key: value[0]}, key, kind, source), _field({key: value[1]}, key, kind, source))


_PROFILE_KEYS = {
    "name", "device_class", "resolution_px", "size_mm", "corner_radius_px", "bezel_mm", "body_thickness_mm",
    "cutout", "frame_overlap_px", "status_bar_px", "nav_bar_px", "latency", "animation_s",
}  # fmt: skip


def profile_from_mapping(raw: object, source: str) -> DeviceProfile:
    """Validate a parsed profile document (``source`` names it in errors)."""
    if not isinstance(raw, dict):
        raise ConfigError(f"device profile {source!r}: expected a mapping at the top level")
    unknown = set(raw) - _PROFILE_KEYS
    if unknown:
        raise ConfigError(
            f"device profile {source!r}: field {sorted(unknown)[0]!r} is unknown;"
            f" expected one of {sorted(_PROFILE_KEYS)}"
        )
    cut_raw = _field(raw, "cutout", dict, source, {"kind": "none"})
    kind = _field(cut_raw, "kind", str, source, prefix="cutout.")
    res = _pair(raw, "resolution_px", int, source)
    cutout = Cutout(
        kind=kind,
        width_px=_field(cut_raw, "width_px", int, source, 0, prefix="cutout.") if kind != "none" else 0,
        height_px=_field(cut_raw, "height_px", int, source, 0, prefix="cutout.") if kind != "none" else 0,
        center_x_px=_field(cut_raw, "center_x_px", int, source, res[0] // 2, prefix="cutout."),
        top_px=_field(cut_raw, "top_px", int, source, 0, prefix="cutout."),
    )
    lat_raw = _field(raw, "latency", dict, source)
    latency = Latency(
        median_s=_field(lat_raw, "median_s", float, source, prefix="latency."),
        sigma=_field(lat_raw, "sigma", float, source, prefix="latency."),
        min_s=_field(lat_raw, "min_s", float, source, 0.1, prefix="latency."),
        max_s=_field(lat_raw, "max_s", float, source, 8.0, prefix="latency."),
    )
    overlap = _field(raw, "frame_overlap_px", list, source, [0, 0, 0, 0])
    if len(overlap) != 4 or not all(isinstance(v, int) and not isinstance(v, bool) for v in overlap):
        raise ConfigError(
            f"device profile {source!r}: field 'frame_overlap_px' must be [left, top, right, bottom] integers"
        )
    return DeviceProfile(
        name=_field(raw, "name", str, source),
        device_class=_field(raw, "device_class", str, source),
        resolution_px=res,
        size_mm=_pair(raw, "size_mm", float, source),
        corner_radius_px=_field(raw, "corner_radius_px", int, source, 0),
        bezel_mm=_field(raw, "bezel_mm", float, source),
        body_thickness_mm=_field(raw, "body_thickness_mm", float, source),
        cutout=cutout,
        frame_overlap_px=(overlap[0], overlap[1], overlap[2], overlap[3]),
        status_bar_px=_field(raw, "status_bar_px", int, source),
        nav_bar_px=_field(raw, "nav_bar_px", int, source),
        latency=latency,
        animation_s=_field(raw, "animation_s", float, source),
        source=source,
    )

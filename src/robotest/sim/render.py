"""Panel renderer: a list of views (what the device shows) → a BGR frame.

OpenCV 5 TrueType text (``cv2.FontFace('sans')``), anti-aliased shapes, simple drawn icon glyphs,
light and dark themes. The same view list is the ground truth of the frame, so pixels and truth
cannot drift apart.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from robotest.errors import ConfigError

Color = tuple[int, int, int]  # BGR
Box = tuple[int, int, int, int]
Frame = NDArray[np.uint8]
SLIDER_INSET_PX = 12  # the slider track starts and ends this far inside the widget box


@dataclass(frozen=True, slots=True)
class Theme:
    background: Color
    surface: Color
    primary: Color
    on_primary: Color
    text: Color
    text_dim: Color
    divider: Color
    bar: Color
    bar_text: Color
    track_off: Color


THEMES: dict[str, Theme] = {
    "light": Theme(
        (250, 250, 250),
        (255, 255, 255),
        (181, 81, 63),
        (255, 255, 255),
        (33, 33, 33),
        (117, 117, 117),
        (224, 224, 224),
        (181, 81, 63),
        (255, 255, 255),
        (189, 189, 189),
    ),
    "dark": Theme(
        (18, 18, 18),
        (40, 40, 40),
        (250, 160, 144),
        (20, 20, 20),
        (235, 235, 235),
        (160, 160, 160),
        (66, 66, 66),
        (48, 48, 48),
        (235, 235, 235),
        (97, 97, 97),
    ),
}


def theme_named(name: str) -> Theme:
    try:
        return THEMES[name]
    except KeyError as err:
        raise ConfigError(f"unknown theme {name!r}: expected one of {sorted(THEMES)}") from err


@dataclass(frozen=True, slots=True)
class View:
    """One drawn element. ``truth`` views are reported as widgets; ``operable`` ones react to touch."""

    widget_id: str
    kind: str
    text: str
    box: Box
    operable: bool = False
    truth: bool = True
    icon: str = ""
    on: bool = False  # switch/checkbox checked, tab selected, input focused
    fraction: float = 0.0  # slider position
    clip: Box | None = None  # draw only inside (scrolled list rows)
    secret: bool = False
    subtitle: str = ""


_FONT: cv2.FontFace | None = None


def _font() -> cv2.FontFace:
    global _FONT  # noqa: PLW0603 - the font face is loaded once per process
    if _FONT is None:
        _FONT = cv2.FontFace("sans")
    return _FONT


def put_text(
    img: Frame,
    text: str,
    org: tuple[int, int],
    color: Color,
    size: int,
    *,
    weight: int = 400,
    align: str = "left",
) -> None:
    """TrueType text with its baseline at ``org``; ``align`` centre/right shifts by the text width."""
    if not text:
        return
    x, y = org
    if align != "left":
        _, _, w, _ = cv2.getTextSize((img.shape[1], img.shape[0]), text, (0, 0), _font(), size, weight)
        x -= w // 2 if align == "center" else w
    cv2.putText(img, text, (x, y), color, _font(), size, weight)


def rounded_rect(img: Frame, box: Box, color: Color, radius: int, thickness: int = -1) -> None:
    x0, y0, x1, y1 = box
    r = max(0, min(radius, (x1 - x0) // 2, (y1 - y0) // 2))
    if r == 0:
        cv2.rectangle(img, (x0, y0), (x1 - 1, y1 - 1), color, thickness, cv2.LINE_AA)
        return
    if thickness < 0:
        cv2.rectangle(img, (x0 + r, y0), (x1 - 1 - r, y1 - 1), color, -1)
        cv2.rectangle(img, (x0, y0 + r), (x1 - 1, y1 - 1 - r), color, -1)
        for cx, cy in (
            (x0 + r, y0 + r),
            (x1 - 1 - r, y0 + r),
            (x0 + r, y1 - 1 - r),
            (x1 - 1 - r, y1 - 1 - r),
        ):
            cv2.circle(img, (cx, cy), r, color, -1, cv2.LINE_AA)
        return
    for p, q in (
        ((x0 + r, y0), (x1 - 1 - r, y0)),
        ((x0 + r, y1 - 1), (x1 - 1 - r, y1 - 1)),
        ((x0, y0 + r), (x0, y1 - 1 - r)),
        ((x1 - 1, y0 + r), (x1 - 1, y1 - 1 - r)),
    ):
        cv2.line(img, p, q, color, thickness, cv2.LINE_AA)
    for (cx, cy), start in (
        ((x0 + r, y0 + r), 180),
        ((x1 - 1 - r, y0 + r), 270),
        ((x1 - 1 - r, y1 - 1 - r), 0),
        ((x0 + r, y1 - 1 - r), 90),
    ):
        cv2.ellipse(img, (cx, cy), (r, r), 0, start, start + 90, color, thickness, cv2.LINE_AA)


def draw_icon(img: Frame, name: str, box: Box, color: Color) -> None:
    """A simple glyph per icon name; unknown names get a ringed initial (still recognisable)."""
    x0, y0, x1, y1 = box
    cx, cy = (x0 + x1) // 2, (y0 + y1) // 2
    s = max(4, min(x1 - x0, y1 - y0) // 2 - 2)
    t = max(2, s // 6)
    aa = cv2.LINE_AA

    def poly(points: list[tuple[float, float]], fill: bool = False) -> None:
        pts = np.array([[cx + px * s, cy + py * s] for px, py in points], np.int32)
        if fill:
            cv2.fillPoly(img, [pts], color, aa)
        else:
            cv2.polylines(img, [pts], True, color, t, aa)

    if name in ("home", "house"):
        poly([(-0.8, -0.1), (0, -0.8), (0.8, -0.1), (0.6, -0.1), (0.6, 0.8), (-0.6, 0.8), (-0.6, -0.1)])
    elif name == "back":
        poly([(0.5, -0.7), (-0.5, 0), (0.5, 0.7)], fill=True)
    elif name == "arrow":
        cv2.line(img, (cx + s * 7 // 10, cy), (cx - s * 7 // 10, cy), color, t, aa)
        poly([(-0.7, 0), (-0.2, -0.5), (-0.2, 0.5)], fill=True)
    elif name in ("play", "next"):
        poly([(-0.5, -0.7), (0.6, 0), (-0.5, 0.7)], fill=True)
        if name == "next":
            cv2.rectangle(
                img, (cx + s * 6 // 10, cy - s * 7 // 10), (cx + s * 8 // 10, cy + s * 7 // 10), color, -1
            )
    elif name == "prev":
        poly([(0.5, -0.7), (-0.6, 0), (0.5, 0.7)], fill=True)
        cv2.rectangle(
            img, (cx - s * 8 // 10, cy - s * 7 // 10), (cx - s * 6 // 10, cy + s * 7 // 10), color, -1
        )
    elif name == "pause":
        for dx in (-0.45, 0.2):
            cv2.rectangle(
                img,
                (int(cx + dx * s), cy - s * 7 // 10),
                (int(cx + (dx + 0.25) * s), cy + s * 7 // 10),
                color,
                -1,
            )
    elif name in ("cart", "bag"):
        poly([(-0.9, -0.7), (-0.6, -0.7), (-0.4, 0.4), (0.7, 0.4), (0.85, -0.4), (-0.5, -0.4)])
        for dx in (-0.3, 0.5):
            cv2.circle(img, (int(cx + dx * s), int(cy + 0.7 * s)), max(2, s // 7), color, -1, aa)
    elif name in ("star", "favorite"):
        pts = [
            (
                0.9 * np.sin(k * np.pi / 5) * (1 if k % 2 == 0 else 0.45),
                -0.9 * np.cos(k * np.pi / 5) * (1 if k % 2 == 0 else 0.45),
            )
            for k in range(10)
        ]
        poly(pts, fill=True)
    elif name == "heart":
        cv2.circle(img, (cx - s * 4 // 10, cy - s * 2 // 10), s * 4 // 10, color, -1, aa)
        cv2.circle(img, (cx + s * 4 // 10, cy - s * 2 // 10), s * 4 // 10, color, -1, aa)
        poly([(-0.78, 0.0), (0.78, 0.0), (0, 0.8)], fill=True)
    elif name in ("user", "person", "profile"):
        cv2.circle(img, (cx, cy - s * 3 // 10), s * 35 // 100, color, t, aa)
        cv2.ellipse(img, (cx, cy + s * 8 // 10), (s * 7 // 10, s * 6 // 10), 0, 180, 360, color, t, aa)
    elif name in ("settings", "gear"):
        cv2.circle(img, (cx, cy), s * 55 // 100, color, t, aa)
        cv2.circle(img, (cx, cy), s * 2 // 10, color, -1, aa)
        for k in range(8):
            a = k * np.pi / 4
            p = (int(cx + 0.6 * s * np.cos(a)), int(cy + 0.6 * s * np.sin(a)))
            q = (int(cx + 0.9 * s * np.cos(a)), int(cy + 0.9 * s * np.sin(a)))
            cv2.line(img, p, q, color, t + 1, aa)
    elif name == "search":
        cv2.circle(img, (cx - s // 5, cy - s // 5), s // 2, color, t, aa)
        cv2.line(img, (cx + s // 5, cy + s // 5), (cx + s * 8 // 10, cy + s * 8 // 10), color, t + 1, aa)
    elif name in ("plus", "add"):
        cv2.line(img, (cx - s * 7 // 10, cy), (cx + s * 7 // 10, cy), color, t + 1, aa)
        cv2.line(img, (cx, cy - s * 7 // 10), (cx, cy + s * 7 // 10), color, t + 1, aa)
    elif name in ("check", "done"):
        cv2.polylines(
            img,
            [
                np.array(
                    [[cx - s * 6 // 10, cy], [cx - s // 8, cy + s // 2], [cx + s * 7 // 10, cy - s // 2]],
                    np.int32,
                )
            ],
            False,
            color,
            t + 1,
            aa,
        )
    elif name in ("trash", "delete"):
        cv2.rectangle(img, (cx - s // 2, cy - s // 3), (cx + s // 2, cy + s * 8 // 10), color, t, aa)
        cv2.line(img, (cx - s * 7 // 10, cy - s // 2), (cx + s * 7 // 10, cy - s // 2), color, t, aa)
    elif name in ("music", "note"):
        cv2.circle(img, (cx - s // 3, cy + s // 2), s // 4, color, -1, aa)
        cv2.line(img, (cx - s // 10, cy + s // 2), (cx - s // 10, cy - s * 7 // 10), color, t, aa)
        cv2.line(img, (cx - s // 10, cy - s * 7 // 10), (cx + s // 2, cy - s // 2), color, t, aa)
    elif name in ("bell", "alarm"):
        cv2.ellipse(img, (cx, cy), (s // 2, s * 6 // 10), 0, 180, 360, color, -1, aa)
        cv2.rectangle(img, (cx - s // 2, cy), (cx + s // 2, cy + s // 3), color, -1)
        cv2.circle(img, (cx, cy + s // 2), s // 6, color, -1, aa)
    elif name in ("lock", "bank", "coin"):
        cv2.rectangle(img, (cx - s // 2, cy - s // 10), (cx + s // 2, cy + s * 7 // 10), color, -1, aa)
        cv2.ellipse(img, (cx, cy - s // 10), (s // 3, s // 2), 0, 180, 360, color, t, aa)
    elif name in ("chart", "gauge"):
        for k, hgt in enumerate((0.4, 0.9, 0.6)):
            xa = int(cx + (-0.7 + k * 0.5) * s)
            cv2.rectangle(
                img, (xa, int(cy + (0.8 - hgt * 1.5) * s)), (xa + s * 3 // 10, cy + s * 8 // 10), color, -1
            )
    elif name in ("leaf", "food"):
        cv2.ellipse(img, (cx, cy), (s * 7 // 10, s * 4 // 10), -45, 0, 360, color, -1, aa)
    elif name in ("building", "city"):
        cv2.rectangle(img, (cx - s * 7 // 10, cy - s // 5), (cx - s // 10, cy + s * 8 // 10), color, -1)
        cv2.rectangle(img, (cx, cy - s * 8 // 10), (cx + s * 7 // 10, cy + s * 8 // 10), color, -1)
    elif name in ("factory", "machine"):
        poly(
            [
                (-0.9, 0.8),
                (-0.9, -0.2),
                (-0.3, 0.2),
                (-0.3, -0.2),
                (0.3, 0.2),
                (0.3, -0.8),
                (0.9, -0.8),
                (0.9, 0.8),
            ],
            fill=True,
        )
    else:
        cv2.circle(img, (cx, cy), int(s * 0.9), color, t, aa)
        put_text(
            img,
            (name or "?")[:1].upper(),
            (cx, cy + s * 4 // 10),
            color,
            max(8, s),
            weight=600,
            align="center",
        )


def _text_size(box: Box, scale: float = 0.5, cap: int = 40) -> int:
    return max(10, min(cap, round((box[3] - box[1]) * scale)))


def draw_view(img: Frame, v: View, th: Theme) -> None:
    """Draw one view onto ``img`` (a full frame or a clipped sub-view)."""
    x0, y0, x1, y1 = v.box
    h = y1 - y0
    base = y0 + h // 2
    kind = v.kind
    if kind == "scrim":
        img[y0:y1, x0:x1] = (img[y0:y1, x0:x1] * 0.4).astype(np.uint8)
    elif kind in ("app_bar", "status_bar", "nav_bar", "keyboard_panel"):
        cv2.rectangle(img, (x0, y0), (x1 - 1, y1 - 1), th.bar if kind == "app_bar" else th.surface, -1)
        if kind != "app_bar":
            cv2.line(img, (x0, y0), (x1 - 1, y0), th.divider, 1)
    elif kind == "title":
        put_text(img, v.text, (x0, base + h // 5), th.bar_text, _text_size(v.box, 0.42, 44), weight=600)
    elif kind in ("status_text", "clock"):
        put_text(
            img,
            v.text,
            (x0, base + h // 4),
            th.text if kind == "status_text" else (255, 255, 255),
            _text_size(v.box, 0.55, 120),
            weight=500,
        )
    elif kind == "text":
        put_text(img, v.text, (x0, base + h // 5), th.text, _text_size(v.box, 0.55, 36))
    elif kind in ("button", "dialog_button"):
        fill, ink = (th.primary, th.on_primary) if kind == "button" else (th.surface, th.primary)
        rounded_rect(img, v.box, fill, h // 4)
        if v.icon:
            draw_icon(img, v.icon, (x0 + h // 6, y0 + h // 6, x0 + h * 5 // 6, y1 - h // 6), ink)
        put_text(
            img,
            v.text,
            ((x0 + x1) // 2, base + h // 7),
            ink,
            _text_size(v.box, 0.38, 34),
            weight=600,
            align="center",
        )
    elif kind in ("icon", "nav_button"):
        draw_icon(img, v.icon, v.box, th.text if kind == "nav_button" else th.primary)
    elif kind == "appbar_icon":
        draw_icon(img, v.icon, v.box, th.bar_text)
    elif kind == "image":
        rounded_rect(img, v.box, th.divider, 12)
        draw_icon(img, v.icon or "star", (x0 + h // 4, y0 + h // 4, x1 - h // 4, y1 - h // 4), th.primary)
    elif kind == "launcher_icon":
        side = min(x1 - x0, h) * 7 // 10
        ix = (x0 + x1 - side) // 2
        rounded_rect(img, (ix, y0, ix + side, y0 + side), (181, 81, 63), side // 4)
        draw_icon(
            img,
            v.icon,
            (ix + side // 5, y0 + side // 5, ix + side * 4 // 5, y0 + side * 4 // 5),
            (255, 255, 255),
        )
        put_text(
            img,
            v.text,
            ((x0 + x1) // 2, y1 - h // 20),
            (255, 255, 255),
            max(12, h // 7),
            weight=500,
            align="center",
        )
    elif kind == "input":
        rounded_rect(img, v.box, th.surface, 10)
        rounded_rect(img, v.box, th.primary if v.on else th.text_dim, 10, 2 if v.on else 1)
        shown = "*" * len(v.text) if v.secret else v.text
        color = th.text
        if not shown and not v.on:
            shown, color = v.icon, th.text_dim  # placeholder text travels in ``icon`` for inputs
        put_text(
            img,
            shown + ("|" if v.on else ""),
            (x0 + h // 4, base + h // 6),
            color,
            _text_size(v.box, 0.38, 34),
        )
    elif kind in ("switch", "checkbox"):
        put_text(img, v.text, (x0, base + h // 6), th.text, _text_size(v.box, 0.4, 34))
        if kind == "switch":
            tw, tr = h, h // 5
            track = (x1 - tw - 4, base - tr, x1 - 4, base + tr)
            rounded_rect(img, track, th.primary if v.on else th.track_off, tr)
            kx = track[2] - tr if v.on else track[0] + tr
            cv2.circle(img, (kx, base), tr * 14 // 10, th.primary if v.on else th.surface, -1, cv2.LINE_AA)
            cv2.circle(img, (kx, base), tr * 14 // 10, th.text_dim, 1, cv2.LINE_AA)
        else:
            side = h // 2
            cb = (x1 - side - 8, base - side // 2, x1 - 8, base + side // 2)
            rounded_rect(img, cb, th.primary if v.on else th.text_dim, 6, -1 if v.on else 2)
            if v.on:
                draw_icon(img, "check", cb, th.on_primary)
    elif kind == "slider":
        put_text(img, v.text, (x0, y0 + h * 4 // 10), th.text, _text_size(v.box, 0.3, 30))
        ty = y0 + h * 7 // 10
        inset = SLIDER_INSET_PX
        kx = int(x0 + inset + v.fraction * (x1 - x0 - 2 * inset))
        cv2.line(img, (x0 + inset, ty), (x1 - inset, ty), th.track_off, max(3, h // 16), cv2.LINE_AA)
        cv2.line(img, (x0 + inset, ty), (kx, ty), th.primary, max(3, h // 16), cv2.LINE_AA)
        cv2.circle(img, (kx, ty), max(6, h // 7), th.primary, -1, cv2.LINE_AA)
    elif kind == "list_item":
        cv2.rectangle(img, (x0, y0), (x1 - 1, y1 - 1), th.surface, -1)
        cv2.line(img, (x0 + 16, y1 - 1), (x1 - 16, y1 - 1), th.divider, 1)
        tx = x0 + 24
        if v.icon:
            draw_icon(img, v.icon, (x0 + 16, y0 + h // 5, x0 + 16 + h * 3 // 5, y1 - h // 5), th.primary)
            tx = x0 + 32 + h * 3 // 5
        size = _text_size(v.box, 0.28 if v.subtitle else 0.34, 34)
        put_text(img, v.text, (tx, base + (0 if v.subtitle else size // 3)), th.text, size)
        if v.subtitle:
            put_text(img, v.subtitle, (tx, base + size), th.text_dim, size * 3 // 4)
    elif kind == "tab":
        cv2.rectangle(img, (x0, y0), (x1 - 1, y1 - 1), th.surface, -1)
        ink = th.primary if v.on else th.text_dim
        draw_icon(
            img, v.icon, ((x0 + x1) // 2 - h // 5, y0 + h // 8, (x0 + x1) // 2 + h // 5, y0 + h // 2), ink
        )
        put_text(
            img,
            v.text,
            ((x0 + x1) // 2, y1 - h // 6),
            ink,
            _text_size(v.box, 0.26, 26),
            weight=500,
            align="center",
        )
    elif kind == "dialog":
        rounded_rect(img, v.box, th.surface, max(8, h // 12))
    elif kind == "dialog_title":
        put_text(img, v.text, (x0, base + h // 5), th.text, _text_size(v.box, 0.5, 40), weight=600)
    elif kind == "key":
        rounded_rect(img, (x0 + 3, y0 + 4, x1 - 3, y1 - 4), th.background, 8)
        put_text(
            img,
            v.text,
            ((x0 + x1) // 2, base + h // 6),
            th.text,
            _text_size(v.box, 0.42, 36),
            weight=500,
            align="center",
        )
    elif kind == "wallpaper":
        pass  # drawn by the device's cached wallpaper
    else:
        raise ValueError(f"no drawing for view kind {kind!r}")


def compose(views: tuple[View, ...], th: Theme, background: Frame) -> Frame:
    """Draw ``views`` in order onto a copy of ``background`` (the theme colour or a wallpaper)."""
    img = background.copy()
    for v in views:
        if v.clip is None:
            draw_view(img, v, th)
            continue
        cx0, cy0, cx1, cy1 = v.clip
        sub = img[cy0:cy1, cx0:cx1]
        x0, y0, x1, y1 = v.box
        draw_view(
            sub,
            View(
                v.widget_id,
                v.kind,
                v.text,
                (x0 - cx0, y0 - cy0, x1 - cx0, y1 - cy0),
                icon=v.icon,
                on=v.on,
                fraction=v.fraction,
                secret=v.secret,
                subtitle=v.subtitle,
            ),
            th,
        )
    return img


def wallpaper(size: tuple[int, int], dark: bool) -> Frame:
    """A vertical two-tone gradient behind the launcher."""
    w, h = size
    top = np.array((120, 60, 30) if not dark else (60, 30, 15), np.float32)
    bottom = np.array((200, 140, 90) if not dark else (90, 50, 30), np.float32)
    ramp = np.linspace(0, 1, h, dtype=np.float32)[:, None]
    column = (top[None, :] * (1 - ramp) + bottom[None, :] * ramp).astype(np.uint8)
    return np.repeat(column[:, None, :], w, axis=1)

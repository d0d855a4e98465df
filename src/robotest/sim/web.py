"""A device whose panel shows a real web app, running in headless Chromium (optional extra ``robotest[web]``).

:class:`WebDevice` implements :class:`~robotest.sim.panel.SimPanel` like the built-in
:class:`~robotest.sim.device.SimDevice`, but the panel content is a page in Debian's Chromium driven by
``playwright`` (``executable_path``, no browser download): the viewport is the profile's resolution at
device scale 1, so CSS pixels are panel pixels. The device's "OS" is only the glass:

- **Pixels.** :meth:`WebDevice.render` is a screenshot of the page with the profile's cutout, rounded
  corners and frame blacked out (:meth:`~robotest.sim.profiles.DeviceProfile.emitting_mask`). Screenshots
  are cached and retaken only after an injected gesture or once device time has moved on by
  ``refresh_ns`` (the page's own timers and animations run on wall time).
- **Touch.** Stylus samples feed the same :class:`~robotest.sim.gestures.GestureRecognizer` as the
  SimDevice; samples in the cutout, corners or frame are not sensed. Recognised gestures become CDP touch
  events at the same panel pixels: a tap is touchStart+touchEnd (Chromium turns it into a click), a long
  press is a held touch plus a ``contextmenu`` event at the point and a touchCancel on release (what
  Chrome on a phone does), a drag is touchStart/touchMove…/touchEnd (it scrolls the page like a finger).
- **OS.** Where the profile has a navigation bar, the device draws one (back, home) over the page's
  bottom ``nav_bar_px`` rows, edge to edge like an Android app under a 3-button bar, and takes the
  touches there: back goes back in the page's history while that stays in the app and otherwise leaves
  to the launcher, as Android's back does at an app's root; home shows the launcher (wallpaper and the
  app's icon labelled with the page title), and tapping the icon returns to the page as it was. There is
  no status bar: the page reaches under the cutout, which is what a careless web app does.
- **Confinement.** The app is its origin (``scheme://host:port`` for http(s), the page's directory for
  ``file://``). Requests to any other origin are aborted (network navigations included), a main-frame
  navigation that still leaves (``file://``, ``data:``) is undone by going back, and popups are closed.
- **Coverage.** V8 precise coverage (``Profiler.startPreciseCoverage`` with ``callCount`` and
  ``detailed``) over the app's own scripts, in the :class:`~robotest.sim.apps.Coverage` shape:

  * a *line* is a non-blank source line inside a range V8 reported; it is *covered* once any of its
    non-blank characters lies in a range with a count > 0 (JaCoCo counts a partly run line as covered).
    Ranges nest; each take paints them outer to inner so the innermost count decides a character.
  * a *branch* is each function and each block range V8 reported (the script's top-level body
    excluded); it is *covered* once its first character has been painted with a count > 0.
  * V8 resets counts at every take and reports only functions it has seen, so takes are united:
    a character, line or block once covered stays covered. Functions V8 has not compiled yet are
    reported whole, and their inner blocks join the totals once they run — so totals can grow.

- **Truth** (evaluation only): the DOM's buttons, links, inputs, images and text elements with their
  bounding boxes, ``visible`` where any of the box emits light through the mask, ``touchable`` where the
  box centre is sensed and the element itself is what is hit there. ``screen_id`` is the URL below the
  origin (path and hash). ``crashed`` is a dead renderer; :meth:`WebDevice.crash_log` lists uncaught
  page exceptions, the web app's crash bugs.

``Math.random`` is replaced by a generator seeded from ``seed`` before any page script runs, so a
page's randomness repeats; its timers still run on wall time, so frames are not byte-identical
across runs the way SimDevice frames are.
"""

from __future__ import annotations

import atexit
import hashlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Final
from urllib.parse import urlsplit

import cv2
import numpy as np
from numpy.typing import NDArray

from robotest.errors import ConfigError, DeviceError
from robotest.sim.apps import Coverage
from robotest.sim.apps.spec import Gesture
from robotest.sim.gestures import GestureConfig, GestureEvent, GestureRecognizer, swipe_trace
from robotest.sim.panel import PanelGeometry, PanelTruth, TruthWidget
from robotest.sim.profiles import DeviceProfile
from robotest.sim.render import View, compose, theme_named, wallpaper

CHROMIUM: Final = "/usr/bin/chromium"
CHROMIUM_ARGS: Final = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
)
DEFAULT_REFRESH_NS: Final = 250_000_000
URL_PREFIX: Final = "url:"
_LOAD_TIMEOUT_MS: Final = 15_000

# Seeded Math.random (mulberry32), installed before any page script runs.
_SEEDED_RANDOM_JS: Final = """
(() => {
  let s = %d >>> 0;
  Math.random = function () {
    s = (s + 0x6D2B79F5) >>> 0;
    let t = s;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
})();
"""

# Widgets of the page as the truth sees them: interactive elements, images, and elements with own text.
_TRUTH_JS: Final = """
() => {
  const interactive = "button, a[href], input, select, textarea, [role=button], [onclick]";
  const out = [];
  const seen = new Set();
  const all = document.body ? document.body.querySelectorAll("*") : [];
  let index = 0;
  for (const el of all) {
    index += 1;
    const tag = el.tagName.toLowerCase();
    if (["script", "style", "noscript", "template"].includes(tag)) continue;
    const isInteractive = el.matches(interactive);
    const ownText = Array.from(el.childNodes)
      .filter((n) => n.nodeType === Node.TEXT_NODE).map((n) => n.textContent).join(" ").trim();
    if (!isInteractive && tag !== "img" && !ownText) continue;
    if (!isInteractive && el.closest(interactive)) continue;  // text inside a button is the button's
    const r = el.getBoundingClientRect();
    const style = getComputedStyle(el);
    if (r.width < 1 || r.height < 1 || style.visibility === "hidden" || style.display === "none") continue;
    let kind = "text";
    if (tag === "input") {
      const type = (el.getAttribute("type") || "text").toLowerCase();
      kind = ["checkbox", "radio"].includes(type) ? "switch" : type === "range" ? "slider"
        : ["button", "submit", "reset"].includes(type) ? "button" : "input";
    } else if (tag === "textarea" || tag === "select") kind = "input";
    else if (tag === "img") kind = "image";
    else if (isInteractive) kind = "button";
    const cx = r.left + r.width / 2, cy = r.top + r.height / 2;
    const hitEl = document.elementFromPoint(cx, cy);
    const label = el.labels && el.labels.length ? el.labels[0].innerText : "";
    const text = kind === "input" ? (el.value || el.placeholder || label || "")
      : kind === "switch" ? label : kind === "image" ? (el.alt || "")
      : isInteractive ? (el.innerText || el.value || "") : ownText;
    let id = el.id ? "#" + el.id : tag + ":" + index;
    while (seen.has(id)) id += "'";
    seen.add(id);
    out.push({
      id, kind, text: text.trim().replace(/\\s+/g, " "),
      box: [Math.floor(r.left), Math.floor(r.top), Math.ceil(r.right), Math.ceil(r.bottom)],
      operable: isInteractive && !el.disabled,
      hit: hitEl !== null && (el.contains(hitEl) || Array.from(el.labels || []).some(l => l.contains(hitEl))),
    });
  }
  return out;
}
"""

# Resolves after the tasks queued so far have run and the next frame has been painted.
_SETTLE_JS: Final = (
    "() => new Promise((done) => setTimeout(() => requestAnimationFrame(() => done(null)), 0))"
)

# Chrome on a phone fires ``contextmenu`` at the element under a long press.
_CONTEXTMENU_JS: Final = """
([x, y]) => {
  const el = document.elementFromPoint(x, y);
  const init = {bubbles: true, cancelable: true, clientX: x, clientY: y};
  if (el) el.dispatchEvent(new MouseEvent("contextmenu", init));
}
"""


def strip_url_arg(app_arg: str) -> str:
    """``url:http://…`` (the CLI's ``--app`` form) or a bare URL → the URL."""
    return app_arg[len(URL_PREFIX) :] if app_arg.startswith(URL_PREFIX) else app_arg


def is_web_app_arg(app_arg: str) -> bool:
    """Whether an ``--app`` value names a web app (``url:…``, or an http(s)/file URL)."""
    return app_arg.startswith(URL_PREFIX) or urlsplit(app_arg).scheme in ("http", "https", "file")


def app_origin(url: str) -> str:
    """The prefix every URL of the app starts with: ``scheme://host[:port]/`` for http(s), the page's
    directory for ``file://``. Raises ConfigError for anything else."""
    parts = urlsplit(url)
    if parts.scheme in ("http", "https"):
        if not parts.netloc:
            raise ConfigError(f"web app URL {url!r} has no host; pass e.g. url:http://127.0.0.1:8000/")
        return f"{parts.scheme}://{parts.netloc}/"
    if parts.scheme == "file":
        directory = parts.path if parts.path.endswith("/") else parts.path.rsplit("/", 1)[0] + "/"
        return f"file://{directory}"
    raise ConfigError(
        f"web app URL {url!r} must be http://, https:// or file://; pass it as --app url:http://host:port/page"
    )


def url_allowed(url: str, origin: str) -> bool:
    """Same app: under the origin (or one of the browser's inert internal pages)."""
    return url.startswith(origin) or url == origin.rstrip("/") or url in ("about:blank", "")


class _SharedBrowser:
    """One Chromium per process, shared by every WebDevice (each gets its own browser context):
    playwright's sync API allows a single driver per thread."""

    def __init__(self) -> None:
        self._playwright: Any = None
        self._browser: Any = None
        self._executable = ""

    def get(self, executable: str) -> Any:
        if self._browser is not None and self._browser.is_connected():
            if executable != self._executable:
                raise ConfigError(
                    f"a WebDevice already runs Chromium from {self._executable!r}; all web devices of a "
                    f"process share one browser, so {executable!r} cannot be used at the same time"
                )
            return self._browser
        if not Path(executable).exists():
            raise DeviceError(
                f"Chromium not found at {executable!r}: install Debian's 'chromium' package or pass "
                "the browser's path as WebDevice(..., executable=...)"
            )
        try:
            from playwright.sync_api import sync_playwright
        except ImportError as err:
            raise DeviceError(
                "the web device needs playwright: pip install 'robotest[web]' (no browser download is "
                "needed, Chromium is used from the system)"
            ) from err
        if self._playwright is None:
            self._playwright = sync_playwright().start()
            atexit.register(self.stop)
        try:
            self._browser = self._playwright.chromium.launch(
                executable_path=executable, args=list(CHROMIUM_ARGS)
            )
        except Exception as err:
            raise DeviceError(f"Chromium at {executable!r} failed to start: {err}") from err
        self._executable = executable
        return self._browser

    def stop(self) -> None:
        if self._browser is not None:
            self._browser.close()
            self._browser = None
        if self._playwright is not None:
            self._playwright.stop()
            self._playwright = None


_BROWSER = _SharedBrowser()


@dataclass(slots=True)
class _ScriptCoverage:
    """United V8 coverage of one app script (one URL with one source text)."""

    url: str
    source: str
    nonblank: NDArray[np.bool_]  # per character: not whitespace
    line_of: NDArray[np.int64]  # per character: its 0-based line
    known: NDArray[np.bool_] = field(init=False)  # per character: inside some reported range
    covered: NDArray[np.bool_] = field(init=False)  # per character: ran (innermost count > 0) in a take
    blocks: set[tuple[int, int]] = field(default_factory=set)

    def __post_init__(self) -> None:
        self.known = np.zeros(len(self.nonblank), np.bool_)
        self.covered = np.zeros(len(self.nonblank), np.bool_)

    @staticmethod
    def of(url: str, source: str) -> _ScriptCoverage:
        # V8 offsets count UTF-16 code units
        chars = np.frombuffer(source.encode("utf-16-le"), np.uint16)
        whitespace = np.isin(chars, np.array([ord(c) for c in " \t\r\n\f\v"], np.uint16))
        line_of = np.cumsum(chars == ord("\n")) - (chars == ord("\n"))
        return _ScriptCoverage(url, source, ~whitespace, line_of.astype(np.int64))

    def add_take(self, functions: list[dict[str, Any]]) -> None:
        """Unite one ``takePreciseCoverage`` result for this script."""
        size = len(self.nonblank)
        ranges: list[tuple[int, int, int]] = []
        for fn in functions:
            for r in fn["ranges"]:
                start, end = max(0, int(r["startOffset"])), min(size, int(r["endOffset"]))
                if end > start:
                    ranges.append((start, end, int(r["count"])))
                    if (start, end) != (0, size):  # the top-level body is not a branch
                        self.blocks.add((start, end))
        ranges.sort(key=lambda r: (r[0], -r[1]))  # outer before inner: the innermost count wins
        painted = np.full(size, -1, np.int8)
        for start, end, count in ranges:
            painted[start:end] = 1 if count > 0 else 0
        self.known |= painted >= 0
        self.covered |= painted == 1

    def lines(self) -> tuple[set[int], set[int]]:
        """(covered lines, all lines), 1-based."""
        total = {int(n) + 1 for n in np.unique(self.line_of[self.known & self.nonblank])}
        covered = {int(n) + 1 for n in np.unique(self.line_of[self.covered & self.nonblank])}
        return covered, total

    def covered_blocks(self) -> set[tuple[int, int]]:
        return {b for b in self.blocks if self.covered[b[0]]}


class WebDevice:
    """A device whose panel shows the web app at ``url`` in headless Chromium. Implements SimPanel."""

    def __init__(
        self,
        profile: DeviceProfile,
        url: str,
        seed: int = 0,
        start_ns: int = 0,
        *,
        theme: str = "light",
        refresh_ns: int = DEFAULT_REFRESH_NS,
        executable: str = CHROMIUM,
    ) -> None:
        url = strip_url_arg(url)
        self._origin = app_origin(url)
        if refresh_ns <= 0:
            raise ConfigError(f"WebDevice.refresh_ns must be > 0 ns, got {refresh_ns}")
        if theme not in ("light", "dark"):
            raise ConfigError(f"WebDevice theme must be 'light' or 'dark', got {theme!r}")
        if seed < 0:
            raise ConfigError(f"WebDevice seed must be >= 0, got {seed}")
        self.profile = profile
        self.url = url
        self._refresh_ns = refresh_ns
        self._theme = theme_named(theme)
        self._mode = "app"  # app | launcher
        self._nav_views = _nav_bar_views(profile)
        self._mask = profile.emitting_mask()
        self._page_mask = self._mask.copy()  # where the page itself senses touches (not under the nav bar)
        if profile.nav_bar_px:
            self._page_mask[-profile.nav_bar_px :, :] = False
        self._page_integral: NDArray[np.int32] = np.asarray(
            cv2.integral(self._page_mask.astype(np.uint8)), np.int32
        )
        self._wallpaper = wallpaper(profile.resolution_px, theme == "dark")
        self._mask_bgr = np.repeat(self._mask.astype(np.uint8)[:, :, None] * 255, 3, axis=2)
        self._integral = cv2.integral(self._mask.astype(np.uint8))
        self._gestures = GestureRecognizer(GestureConfig.for_density(profile.px_per_mm))
        self._now = start_ns
        self._shot_ns = start_ns
        self._frame: NDArray[np.uint8] | None = None
        self._touching = False  # a CDP touch is down (drag or long press in progress)
        self._long_held = False
        self._left_app = False  # set by the navigation guard; undone after the gesture that caused it
        self._crashed = False
        self._page_errors: list[str] = []
        self._blocked: list[str] = []
        self._sources: dict[str, tuple[str, str]] = {}  # scriptId -> (url, source)
        self._scripts: dict[tuple[str, str], _ScriptCoverage] = {}  # (url, source digest) -> coverage
        w, h = profile.resolution_px
        browser = _BROWSER.get(executable)
        self._context = browser.new_context(
            viewport={"width": w, "height": h},
            device_scale_factor=1,
            has_touch=True,
            color_scheme=theme,
            service_workers="block",
        )
        try:
            self._context.add_init_script(_SEEDED_RANDOM_JS % (seed & 0xFFFFFFFF))
            self._context.route("**/*", self._route)
            self._page = self._context.new_page()
            self._context.on("page", self._close_popup)
            self._page.on("framenavigated", self._on_navigated)
            self._page.on("pageerror", lambda err: self._page_errors.append(str(err)))
            self._page.on("crash", lambda _page: self._on_crash())
            self._cdp = self._context.new_cdp_session(self._page)
            self._cdp.send("Debugger.enable")
            self._cdp.send("Debugger.setSkipAllPauses", {"skip": True})  # a `debugger;` must not hang us
            self._cdp.send("Profiler.enable")
            self._cdp.send("Profiler.startPreciseCoverage", {"callCount": True, "detailed": True})
            self._page.goto(url, wait_until="load", timeout=_LOAD_TIMEOUT_MS)
        except DeviceError:
            self.close()
            raise
        except Exception as err:
            self.close()
            raise DeviceError(f"web device cannot load {url!r}: {err}") from err

    # ---- SimPanel ---------------------------------------------------------------------------
    @property
    def geometry(self) -> PanelGeometry:
        return self.profile.geometry

    def advance_to(self, now_ns: int) -> None:
        if now_ns < self._now:
            return
        self._now = now_ns
        for event in self._gestures.poll(now_ns):
            self._on_gesture(event)
        if now_ns - self._shot_ns >= self._refresh_ns:
            self._frame = None

    def touch(self, stamp_ns: int, x_px: float, y_px: float, down: bool) -> None:
        self.advance_to(stamp_ns)
        sensed = down and self._senses(x_px, y_px)
        for event in self._gestures.feed(stamp_ns, x_px, y_px, sensed):
            self._on_gesture(event)
        if self._long_held and not self._gestures.pressed:
            self._long_held = False
            self._end_touch(cancel=True)  # a long press does not also click (as on a phone)

    def render(self) -> NDArray[np.uint8]:
        if self._frame is None:
            page = self._screenshot() if self._mode == "app" else self._wallpaper
            frame = compose(self._os_views(), self._theme, page) if self._os_views() else page.copy()
            cv2.bitwise_and(frame, self._mask_bgr, dst=frame)  # cutout, corners and frame emit no light
            self._frame = frame
            self._shot_ns = self._now
        return self._frame

    def truth(self) -> PanelTruth:
        widgets = [
            TruthWidget(
                v.widget_id,
                v.kind,
                v.text,
                v.box,
                self._visible(v.box),
                v.operable,
                self._senses((v.box[0] + v.box[2]) / 2, (v.box[1] + v.box[3]) / 2),
            )
            for v in self._os_views()
            if v.truth
        ]
        if self._mode == "launcher":
            return PanelTruth("launcher", tuple(widgets), self._crashed, False)
        if self._crashed:  # a dead renderer has no DOM to ask
            return PanelTruth(self._screen_id(), tuple(widgets), True, False)
        page_widgets = []
        for item in self._evaluate(_TRUTH_JS):
            x0, y0, x1, y1 = (int(v) for v in item["box"])
            centre = ((x0 + x1) / 2, (y0 + y1) / 2)
            page_widgets.append(
                TruthWidget(
                    str(item["id"]),
                    str(item["kind"]),
                    str(item["text"]),
                    (x0, y0, x1, y1),
                    self._visible((x0, y0, x1, y1), self._page_integral),
                    bool(item["operable"]),
                    bool(item["hit"]) and self._page_senses(*centre),
                )
            )
        return PanelTruth(self._screen_id(), (*page_widgets, *widgets), self._crashed, False)

    # ---- evaluation-only API ----------------------------------------------------------------
    def coverage(self) -> Coverage:
        """V8 precise coverage of the app's scripts so far (see the module docstring for the mapping)."""
        if not self._crashed:  # what a dead renderer ran before it died was taken at the last call
            self._take_coverage()
        lines_covered = lines_total = branches_covered = branches_total = 0
        ids: set[str] = set()
        for script in self._scripts.values():
            covered, total = script.lines()
            blocks = script.covered_blocks()
            lines_covered += len(covered)
            lines_total += len(total)
            branches_covered += len(blocks)
            branches_total += len(script.blocks)
            name = script.url[len(self._origin) :] if script.url.startswith(self._origin) else script.url
            ids |= {f"{name}:L{n}" for n in covered} | {f"{name}:B{a}-{b}" for a, b in blocks}
        return Coverage(lines_covered, lines_total, branches_covered, branches_total, frozenset(ids))

    def crash_log(self) -> list[str]:
        """Uncaught page exceptions so far (and a renderer crash), in order."""
        return list(self._page_errors) + (["renderer crashed"] if self._crashed else [])

    def blocked_urls(self) -> list[str]:
        """URLs outside the app's origin that were blocked, in order (evaluation/tests)."""
        return list(self._blocked)

    def inject_touch_event(self, kind: Gesture, x_px: float, y_px: float, at_ns: int | None = None) -> None:
        """INTRUSIVE (Monkey baseline only): a gesture straight to the page, bypassing stylus traces."""
        self.advance_to(self._now if at_ns is None else at_ns)
        if not self._senses(x_px, y_px):
            return
        if self._mode == "launcher" or not self._page_senses(x_px, y_px):
            if kind != "long":
                self._os_tap(x_px, y_px)
        elif self._crashed:
            return  # a dead renderer takes no input
        elif kind == "long":
            self._long_press(x_px, y_px)
            self._end_touch(cancel=True)
        else:
            for _ in range(2 if kind == "double" else 1):
                self._tap(x_px, y_px)
        self._after_input()

    def inject_swipe(
        self,
        start_px: tuple[float, float],
        end_px: tuple[float, float],
        *,
        duration_ns: int = 300_000_000,
        at_ns: int | None = None,
    ) -> None:
        """INTRUSIVE: a synthetic straight swipe as 100 Hz touch samples (Monkey baseline only)."""
        t0 = self._now if at_ns is None else at_ns
        for stamp, x, y, down in swipe_trace(start_px, end_px, t0, duration_ns):
            self.touch(stamp, x, y, down)

    def close(self) -> None:
        """Close this device's browser context (the shared Chromium stays for other devices)."""
        try:
            self._context.close()
        except Exception:  # already gone with the browser: nothing left to release
            return

    # ---- input ----------------------------------------------------------------------------
    def _on_gesture(self, ev: GestureEvent) -> None:
        if ev.kind == "down":
            return  # not yet known whether it becomes a tap, a long press or a drag
        if self._mode == "launcher" or not self._page_senses(ev.start_x, ev.start_y):
            if ev.kind == "tap":  # the OS's bar and launcher react to taps only
                self._os_tap(ev.x, ev.y)
            return
        if self._crashed:
            return  # a dead renderer takes no input
        if ev.kind in ("tap", "double_tap"):
            self._tap(ev.x, ev.y)
        elif ev.kind == "long_press":
            self._long_press(ev.x, ev.y)
            self._long_held = True
        elif ev.kind == "drag":
            if not self._touching:
                self._touch_event("touchStart", ev.start_x, ev.start_y)
                self._touching = True
            self._touch_event("touchMove", ev.x, ev.y)
            self._after_input(settle=False)
            return
        elif ev.kind == "swipe":
            if self._touching:
                self._touch_event("touchMove", ev.x, ev.y)
            self._end_touch(cancel=False)
        self._after_input()

    def _tap(self, x: float, y: float) -> None:
        self._touch_event("touchStart", x, y)
        self._cdp_send("Input.dispatchTouchEvent", {"type": "touchEnd", "touchPoints": []})

    def _long_press(self, x: float, y: float) -> None:
        self._touch_event("touchStart", x, y)
        self._touching = True
        self._evaluate(_CONTEXTMENU_JS, [x, y])

    def _end_touch(self, *, cancel: bool) -> None:
        if self._touching:
            kind = "touchCancel" if cancel else "touchEnd"
            self._cdp_send("Input.dispatchTouchEvent", {"type": kind, "touchPoints": []})
            self._touching = False
            self._after_input()

    def _touch_event(self, kind: str, x: float, y: float) -> None:
        self._cdp_send("Input.dispatchTouchEvent", {"type": kind, "touchPoints": [{"x": x, "y": y}]})

    def _after_input(self, *, settle: bool = True) -> None:
        """The page changed (or may have): drop the screenshot; unless mid-drag, let the page run what
        the input queued (a hashchange, a timer at 0 ms) and paint a frame, so a photo shows it."""
        self._frame = None
        if settle and not self._crashed:
            self._evaluate(_SETTLE_JS)
        if self._left_app:
            self._left_app = False
            self._return_to_app()

    def _senses(self, x: float, y: float) -> bool:
        w, h = self.profile.resolution_px
        xi, yi = int(x), int(y)
        return 0 <= xi < w and 0 <= yi < h and bool(self._mask[yi, xi])

    def _page_senses(self, x: float, y: float) -> bool:
        w, h = self.profile.resolution_px
        xi, yi = int(x), int(y)
        return 0 <= xi < w and 0 <= yi < h and bool(self._page_mask[yi, xi])

    def _visible(self, box: tuple[int, int, int, int], integral: NDArray[np.int32] | None = None) -> bool:
        w, h = self.profile.resolution_px
        x0, y0 = max(0, box[0]), max(0, box[1])
        x1, y1 = min(w, box[2]), min(h, box[3])
        if x1 <= x0 or y1 <= y0:
            return False
        ii = self._integral if integral is None else integral
        return int(ii[y1, x1] - ii[y0, x1] - ii[y1, x0] + ii[y0, x0]) > 0

    # ---- OS: navigation bar and launcher --------------------------------------------------
    def _os_views(self) -> tuple[View, ...]:
        if self._mode == "app":
            return self._nav_views
        w, h = self.profile.resolution_px
        side = min(w, h) // 4
        icon = View(
            "launcher.app",
            "launcher_icon",
            self._page_title(),
            (w // 2 - side // 2, h // 2 - side // 2, w // 2 + side // 2, h // 2 + side // 2 + side // 3),
            operable=True,
            icon="star",
        )
        return (icon, *self._nav_views)

    def _os_tap(self, x: float, y: float) -> None:
        hit = next(
            (
                v
                for v in self._os_views()
                if v.operable and v.box[0] <= x < v.box[2] and v.box[1] <= y < v.box[3]
            ),
            None,
        )
        if hit is None:
            return
        if hit.widget_id == "nav.home":
            self._mode = "launcher"
        elif hit.widget_id == "launcher.app":
            self._mode = "app"
        elif hit.widget_id == "nav.back" and self._mode == "app":
            self._back()
        self._frame = None

    def _back(self) -> None:
        """History back while the previous entry is the app's; at the app's first page, leave it."""
        history = self._cdp_send("Page.getNavigationHistory", {})
        index = int(history["currentIndex"])
        if index > 0 and str(history["entries"][index - 1]["url"]).startswith(self._origin):
            try:
                self._page.go_back(wait_until="commit", timeout=_LOAD_TIMEOUT_MS)
            except Exception as err:
                raise DeviceError(f"web device could not go back on {self._page.url!r}: {err}") from err
            self._settle()
            self._evaluate(_SETTLE_JS)
        else:
            self._mode = "launcher"

    def _page_title(self) -> str:
        try:
            return str(self._page.title()) or "Web app"
        except Exception as err:
            raise DeviceError(f"web device cannot read the title of {self._page.url!r}: {err}") from err

    # ---- confinement ----------------------------------------------------------------------
    def _route(self, route: Any) -> None:
        request = route.request
        url = request.url
        if url_allowed(url, self._origin) or url.startswith(("data:", "blob:")):
            route.continue_()
            return
        self._blocked.append(url)
        if request.is_navigation_request():
            route.fulfill(status=204)  # "No Content": the browser stays on the current document
        else:
            route.abort("blockedbyclient")

    def _on_navigated(self, frame: Any) -> None:
        # Handlers run inside playwright's dispatcher: only note it; the next input step goes back.
        if frame == self._page.main_frame and not url_allowed(frame.url, self._origin):
            self._blocked.append(frame.url)
            self._left_app = True

    def _close_popup(self, page: Any) -> None:
        self._blocked.append(page.url or "popup")
        page.close()

    def _return_to_app(self) -> None:
        try:
            self._page.go_back(wait_until="load", timeout=_LOAD_TIMEOUT_MS)
            if not url_allowed(self._page.url, self._origin):
                self._page.goto(self.url, wait_until="load", timeout=_LOAD_TIMEOUT_MS)
        except Exception as err:
            raise DeviceError(f"web device could not return to {self.url!r} after leaving it: {err}") from err

    def _on_crash(self) -> None:
        self._crashed = True

    # ---- browser plumbing -----------------------------------------------------------------
    def _screen_id(self) -> str:
        url = str(self._page.url)
        return url[len(self._origin) - 1 :] if url.startswith(self._origin) else url

    def _screenshot(self) -> NDArray[np.uint8]:
        w, h = self.profile.resolution_px
        try:
            png = self._page.screenshot(type="png", timeout=_LOAD_TIMEOUT_MS)
        except Exception as err:
            if self._crashed:  # a dead renderer shows nothing, like a dead panel process
                return np.zeros((h, w, 3), np.uint8)
            raise DeviceError(f"web device screenshot of {self.url!r} failed: {err}") from err
        image = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)
        if image is None or image.shape != (h, w, 3):
            raise DeviceError(
                f"web device screenshot is {None if image is None else image.shape}, expected {(h, w, 3)}"
            )
        frame: NDArray[np.uint8] = np.asarray(image, np.uint8)
        return frame

    def _take_coverage(self) -> None:
        result = self._cdp_send("Profiler.takePreciseCoverage", {})
        for script in result["result"]:
            url = str(script["url"])
            if not url_allowed(url, self._origin) or not url:
                continue  # playwright's own evaluate() snippets and other origins
            script_id = str(script["scriptId"])
            if script_id not in self._sources:
                source = self._cdp_send("Debugger.getScriptSource", {"scriptId": script_id})["scriptSource"]
                self._sources[script_id] = (url, str(source))
            url, source = self._sources[script_id]
            key = (url, hashlib.sha1(source.encode()).hexdigest())
            if key not in self._scripts:
                self._scripts[key] = _ScriptCoverage.of(url, source)
            self._scripts[key].add_take(script["functions"])

    def _cdp_send(self, method: str, params: dict[str, Any]) -> Any:
        try:
            return self._cdp.send(method, params)
        except Exception as err:
            raise DeviceError(f"web device CDP call {method} failed for {self.url!r}: {err}") from err

    def _evaluate(self, script: str, arg: Any = None) -> Any:
        for attempt in range(2):
            try:
                return self._page.evaluate(script, arg)
            except Exception as err:
                if attempt == 0 and "context was destroyed" in str(err):
                    self._settle()  # an in-app navigation replaced the document: ask the new one
                    continue
                raise DeviceError(f"web device page script failed on {self.url!r}: {err}") from err
        raise AssertionError("unreachable")

    def _settle(self) -> None:
        """Wait for a navigation under way to load (and undo one that left the app)."""
        try:
            self._page.wait_for_load_state("load", timeout=_LOAD_TIMEOUT_MS)
        except Exception as err:
            raise DeviceError(f"web device page {self._page.url!r} did not finish loading: {err}") from err
        if self._left_app:
            self._left_app = False
            self._return_to_app()


def _nav_bar_views(profile: DeviceProfile) -> tuple[View, ...]:
    """The OS navigation bar (back, home) where the profile has one; the same geometry as SimDevice's."""
    nb = profile.nav_bar_px
    if not nb:
        return ()
    w, h = profile.resolution_px
    side = nb * 6 // 10
    buttons = tuple(
        View(
            f"nav.{name}",
            "nav_button",
            "",
            (cx - side // 2, h - nb + (nb - side) // 2, cx + side // 2, h - (nb - side) // 2),
            operable=True,
            icon=name,
        )
        for name, cx in (("back", w // 4), ("home", w // 2))
    )
    return (View("nav", "nav_bar", "", (0, h - nb, w, h), truth=False), *buttons)

"""A simulated device: profile + app engine + device OS, implementing :class:`~robotest.sim.panel.SimPanel`.

The OS part: launcher (relaunch by tapping the app icon), crash dialog (``<App> has stopped`` /
``Close app``), app-not-responding (frozen screen, then ``<App> isn't responding`` / ``Wait``),
soft keyboard for text inputs, back/home on the navigation bar, gesture recognition from touch
traces. Reactions happen after a latency sampled from the profile with a seeded generator, and
screen changes cross-fade over the profile's animation time, so a photo taken meanwhile is not settled.
"""

from __future__ import annotations

import heapq
from collections.abc import Callable
from dataclasses import dataclass, field

import cv2
import numpy as np
from numpy.typing import NDArray

from robotest.sim.apps import AppEngine, AppSpec, AppState, Coverage, Outcome, coverage_of
from robotest.sim.apps.spec import MAX_INPUT_LEN, Freeze, Gesture, Widget
from robotest.sim.gestures import GestureConfig, GestureEvent, GestureRecognizer, swipe_trace
from robotest.sim.panel import PanelGeometry, PanelTruth, TruthWidget
from robotest.sim.profiles import DeviceProfile
from robotest.sim.render import SLIDER_INSET_PX, Box, Frame, View, compose, theme_named, wallpaper

KEY_ROWS = ("1234567890", "qwertyuiop", "asdfghjkl", "zxcvbnm")  # plus "@ space . DEL Done"
IME_LATENCY_NS = 40_000_000
NS_PER_MIN = 60_000_000_000
CLOCK_START_MIN = 9 * 60 + 41  # the status bar shows 09:41 at session start


@dataclass(slots=True)
class _Drag:
    view: View
    widget: Widget | None
    start_offset: int = 0


@dataclass(order=True, slots=True)
class _Pending:
    due_ns: int
    seq: int
    apply: Callable[[], None] = field(compare=False)


class SimDevice:
    """A virtual device running one app. Implements SimPanel (see robotest.sim.panel)."""

    def __init__(
        self, profile: DeviceProfile, app: AppSpec, theme: str = "light", seed: int = 0, start_ns: int = 0
    ) -> None:
        self.profile = profile
        self.app = app
        self.theme_name = theme
        self._theme = theme_named(theme)
        self._rng = np.random.default_rng(seed)
        self._engine = AppEngine(app)
        self._mask = profile.emitting_mask()
        self._mask_bgr = np.repeat(self._mask.astype(np.uint8)[:, :, None] * 255, 3, axis=2)
        self._integral = cv2.integral(self._mask.astype(np.uint8))
        w, h = profile.resolution_px
        dw, dh = app.layout.size
        self._sx, self._sy = w / dw, h / dh
        self._gestures = GestureRecognizer(GestureConfig.for_density(profile.px_per_mm))
        self._start_ns = start_ns
        self._now = start_ns
        self._mode = "app"  # app | launcher | crash | anr
        launch = self._engine.launch()
        self._state: AppState | None = launch.state
        self._covered: set[str] = set(launch.covered)
        self._crashes: list[str] = []
        self._focus: str | None = None  # widget id of the focused text input
        self._scroll: dict[tuple[str, str], int] = {}
        self._slider_live: dict[str, float] = {}
        self._drag: _Drag | None = None
        self._pending: list[_Pending] = []
        self._seq = 0
        self._last_due = start_ns
        self._frozen_until: int | None = None
        self._freeze_outcome: tuple[Outcome, Freeze] | None = None
        self._views: tuple[View, ...] | None = None
        self._views_minute = -1  # the status bar clock's minute the views were built for
        self._frame_key: tuple[View, ...] | None = None
        self._frame: Frame | None = None
        self._fade: tuple[int, tuple[View, ...], Frame | None] | None = None  # start, old views, old frame
        self._wallpaper = wallpaper(profile.resolution_px, theme == "dark")
        self._plain = np.empty((h, w, 3), np.uint8)
        self._plain[:] = self._theme.background

    # ---- SimPanel ---------------------------------------------------------------------------
    @property
    def geometry(self) -> PanelGeometry:
        return self.profile.geometry

    def advance_to(self, now_ns: int) -> None:
        if now_ns < self._now:
            return
        while True:
            if self._frozen_until is not None:
                if self._frozen_until > now_ns:
                    break  # the UI thread is blocked: due reactions wait for it
                self._now = self._frozen_until
                self._end_freeze()
            elif self._pending and self._pending[0].due_ns <= now_ns:
                item = heapq.heappop(self._pending)
                self._now = max(self._now, item.due_ns)
                item.apply()
            else:
                break
        self._now = now_ns
        for event in self._gestures.poll(now_ns):
            self._on_gesture(event)
        if self._fade is not None and now_ns - self._fade[0] >= self._anim_ns:
            self._fade = None

    def touch(self, stamp_ns: int, x_px: float, y_px: float, down: bool) -> None:
        self.advance_to(stamp_ns)
        sensed = down and self._senses(x_px, y_px)
        for event in self._gestures.feed(stamp_ns, x_px, y_px, sensed):
            self._on_gesture(event)

    def render(self) -> NDArray[np.uint8]:
        views = self._current_views()
        frame = self._compose(views)
        if self._fade is not None:
            start, old_views, old_frame = self._fade
            if old_frame is None:
                old_frame = self._compose_uncached(old_views)
                self._fade = (start, old_views, old_frame)
            alpha = min(1.0, (self._now - start) / self._anim_ns) if self._anim_ns else 1.0
            if alpha < 1.0:
                blended: Frame = cv2.addWeighted(frame, alpha, old_frame, 1.0 - alpha, 0.0).astype(
                    np.uint8, copy=False
                )
                return blended
        return frame

    def truth(self) -> PanelTruth:
        widgets = []
        for v in self._current_views():
            if not v.truth:
                continue
            box, text = v.box, v.text
            if v.clip is not None:  # a row scrolled part-way out: its text shows only if its middle does
                box = _intersect(v.box, v.clip)
                if not box[1] <= (v.box[1] + v.box[3]) // 2 < box[3]:
                    text = ""
            centre = ((box[0] + box[2]) / 2, (box[1] + box[3]) / 2)
            widgets.append(
                TruthWidget(
                    v.widget_id, v.kind, text, box, self._visible(box), v.operable, self._senses(*centre)
                )
            )
        screen = {"launcher": "launcher", "crash": "crash_dialog", "anr": "anr_dialog"}.get(self._mode)
        if screen is None:
            assert self._state is not None
            screen = self._state.screen
        return PanelTruth(screen, tuple(widgets), self._mode == "crash", self._frozen_until is not None)

    # ---- evaluation-only API ----------------------------------------------------------------
    def coverage(self) -> Coverage:
        return coverage_of(self.app, self._covered)

    def crash_log(self) -> list[str]:
        """Ids of the injected crash (and freeze) bugs hit so far, in order."""
        return list(self._crashes)

    def show_state(self, state: AppState) -> None:
        """EVALUATION/TOOLING ONLY: put the app in ``state`` at once (no latency, no coverage), e.g. to
        render documentation screenshots. Exploration must never call this."""
        self._state, self._mode, self._focus = state, "app", None
        self._changed(animate=False)

    @property
    def app_state(self) -> AppState | None:
        """EVALUATION/TOOLING ONLY: the app's navigation stack and values (None when it is not
        running)."""
        return self._state

    @property
    def settled(self) -> bool:
        """No reaction pending and no animation running (evaluation/tests only)."""
        return not self._pending and self._fade is None and self._frozen_until is None

    def inject_touch_event(self, kind: Gesture, x_px: float, y_px: float, at_ns: int | None = None) -> None:
        """INTRUSIVE: deliver a gesture straight to the OS, bypassing stylus traces (like Android's
        ``input tap``). Only the Monkey baseline may use it; robotest's own exploration must not."""
        t = self._now if at_ns is None else at_ns
        self.advance_to(t)
        mapping = {"tap": "tap", "long": "long_press", "double": "double_tap"}
        if self._senses(x_px, y_px):
            self._on_gesture(GestureEvent(mapping[kind], t, x_px, y_px, x_px, y_px))  # type: ignore[arg-type]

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

    # ---- physics ----------------------------------------------------------------------------
    @property
    def _anim_ns(self) -> int:
        return round(self.profile.animation_s * 1e9)

    def _senses(self, x: float, y: float) -> bool:
        w, h = self.profile.resolution_px
        xi, yi = int(x), int(y)
        return 0 <= xi < w and 0 <= yi < h and bool(self._mask[yi, xi])

    def _visible(self, box: Box) -> bool:
        w, h = self.profile.resolution_px
        x0, y0 = max(0, box[0]), max(0, box[1])
        x1, y1 = min(w, box[2]), min(h, box[3])
        if x1 <= x0 or y1 <= y0:
            return False
        ii = self._integral
        return int(ii[y1, x1] - ii[y0, x1] - ii[y1, x0] + ii[y0, x0]) > 0

    # ---- scheduling -------------------------------------------------------------------------
    def _schedule(self, apply: Callable[[], None], latency_ns: int | None = None) -> None:
        delay = self.profile.latency.sample_ns(self._rng) if latency_ns is None else latency_ns
        due = max(self._now + delay, self._last_due)  # reactions keep their order
        self._last_due = due
        self._seq += 1
        heapq.heappush(self._pending, _Pending(due, self._seq, apply))

    def _changed(self, animate: bool) -> None:
        old = self._views
        self._views = None
        if animate and self._anim_ns > 0 and old is not None:
            old_frame = self._frame if self._frame_key == old else None
            self._fade = (self._now, old, old_frame)

    # ---- gestures -------------------------------------------------------------------------
    def _on_gesture(self, ev: GestureEvent) -> None:
        if self._frozen_until is not None:
            return  # the UI thread is blocked: input is dropped
        if ev.kind == "down":
            self._drag = self._drag_target(ev.x, ev.y)
            return
        if ev.kind == "drag":
            self._on_drag(ev)
            return
        if ev.kind == "swipe":
            self._on_swipe(ev)
            return
        view = self._hit(ev.x, ev.y)
        if view is None:
            return
        gesture: Gesture = {"tap": "tap", "double_tap": "double", "long_press": "long"}[ev.kind]  # type: ignore[assignment]
        self._activate(view, gesture, ev)

    def _hit(self, x: float, y: float) -> View | None:
        for v in reversed(self._current_views()):
            x0, y0, x1, y1 = v.box
            clip = v.clip or v.box
            if x0 <= x < x1 and y0 <= y < y1 and clip[0] <= x < clip[2] and clip[1] <= y < clip[3]:
                if v.kind == "scrim":
                    return None  # a modal layer swallows touches outside its dialog
                if v.operable:
                    return v
        return None

    def _widget(self, view: View) -> Widget | None:
        if self._mode != "app" or self._state is None:
            return None
        base = view.widget_id.split("[", 1)[0]
        try:
            return self._engine.screen(self._state).widget(base)
        except KeyError:
            return None

    def _drag_target(self, x: float, y: float) -> _Drag | None:
        view = self._hit(x, y)
        if view is None:
            return None
        widget = self._widget(view)
        if widget is not None and widget.kind == "list" and self._state is not None:
            return _Drag(view, widget, self._scroll.get((self._state.screen, widget.id), 0))
        return _Drag(view, widget)

    def _on_drag(self, ev: GestureEvent) -> None:
        d = self._drag
        if d is None or d.widget is None or self._state is None:
            return
        if d.widget.kind == "list":
            key = (self._state.screen, d.widget.id)
            new = min(max(0, d.start_offset - round(ev.y - ev.start_y)), self._max_scroll(d.widget))
            if new != self._scroll.get(key, 0):
                self._scroll[key] = new
                self._changed(animate=False)
        elif d.widget.kind == "slider":
            self._slider_live[d.widget.id] = self._slider_fraction(d.view.box, ev.x)
            self._changed(animate=False)

    def _on_swipe(self, ev: GestureEvent) -> None:
        d, self._drag = self._drag, None
        if d is None or d.widget is None:
            return
        w = d.widget
        if w.kind == "slider":
            self._slider_live.pop(w.id, None)
            frac = self._slider_fraction(d.view.box, ev.x)
            value = round(w.min_value + frac * (w.max_value - w.min_value))
            self._schedule(lambda: self._fire(w.id, "tap", value=value))
        # the switch track is as wide as the widget is tall: dragging half of it flips the knob
        elif w.kind == "switch" and abs(ev.x - ev.start_x) > (d.view.box[3] - d.view.box[1]) / 2:
            assert self._state is not None and w.bind is not None
            turning_on = ev.x > ev.start_x
            if bool(self._engine.value(self._state, w.bind)) != turning_on:
                self._schedule(lambda: self._fire(w.id, "tap"))

    def _slider_fraction(self, box: Box, x: float) -> float:
        return min(
            1.0, max(0.0, (x - box[0] - SLIDER_INSET_PX) / max(1.0, box[2] - box[0] - 2 * SLIDER_INSET_PX))
        )

    def _max_scroll(self, w: Widget) -> int:
        _, y0, _, y1 = self._scale(w.box)
        return max(0, round(len(w.rows) * w.row_height * self._sy) - (y1 - y0))

    def _activate(self, view: View, gesture: Gesture, ev: GestureEvent) -> None:
        wid = view.widget_id
        widget = self._widget(view)
        if gesture == "long" and (widget is None or widget.long_action is None):
            return  # nothing listens for a long press here
        if gesture == "double" and (widget is None or widget.double_action is None):
            gesture = "tap"  # without a double-tap handler the second tap is just a tap
        if wid == "nav.back":
            self._schedule(self._os_back)
        elif wid == "nav.home":
            self._schedule(self._os_home)
        elif wid == "launcher.app":
            self._schedule(self._launch)
        elif wid in ("crash.close", "anr.close"):
            self._schedule(self._kill_to_launcher)
        elif wid == "anr.wait":
            self._schedule(self._anr_wait)
        elif view.kind == "key" and gesture == "tap":
            self._schedule(lambda: self._key(view.text), IME_LATENCY_NS)
        elif wid == "appbar.back":
            self._schedule(self._os_back)
        elif widget is not None:
            if widget.kind == "input" and gesture == "tap":
                self._schedule(lambda: self._focus_input(widget.id))
                return
            if widget.kind == "slider" and gesture == "tap":  # a tap on the track jumps there
                frac = self._slider_fraction(view.box, ev.x)
                value = round(widget.min_value + frac * (widget.max_value - widget.min_value))
                self._schedule(lambda: self._fire(widget.id, "tap", value=value))
                return
            item = int(wid.split("[", 1)[1].rstrip("]")) if "[" in wid else None
            self._schedule(lambda: self._fire(widget.id, gesture, item=item))

    # ---- reactions (run at their due time) ---------------------------------------------------
    def _fire(
        self, widget_id: str, gesture: Gesture, item: int | None = None, value: int | None = None
    ) -> None:
        if self._mode != "app" or self._state is None:
            return
        try:
            self._engine.screen(self._state).widget(widget_id)
        except KeyError:
            return  # the screen changed before this reaction came due
        outcome = self._engine.fire(self._state, widget_id, gesture, item=item, value=value)
        if outcome is not None:
            self._apply(outcome)

    def _apply(self, outcome: Outcome) -> None:
        self._covered |= outcome.covered
        if outcome.crash is not None:
            self._crashes.append(outcome.crash.id)
            self._mode, self._focus = "crash", None
            self._changed(animate=False)
            return
        if outcome.freeze is not None:
            self._crashes.append(outcome.freeze.id)
            self._frozen_until = self._now + round(outcome.freeze.seconds * 1e9)
            self._freeze_outcome = (outcome, outcome.freeze)
            return
        self._settle(outcome)

    def _settle(self, outcome: Outcome) -> None:
        if outcome.left_app:
            self._state, self._mode, self._focus = None, "launcher", None
            self._changed(animate=True)
            return
        self._state = outcome.state
        if outcome.navigated:
            self._focus = None
        self._changed(animate=outcome.navigated)

    def _end_freeze(self) -> None:
        self._frozen_until = None
        if self._freeze_outcome is None:
            return
        outcome, freeze = self._freeze_outcome
        if freeze.dialog:
            self._mode = "anr"
            self._changed(animate=False)
        else:
            self._freeze_outcome = None
            self._settle(outcome)

    def _anr_wait(self) -> None:
        if self._mode != "anr" or self._freeze_outcome is None:
            return
        outcome, _ = self._freeze_outcome
        self._freeze_outcome, self._mode = None, "app"
        self._settle(outcome)

    def _kill_to_launcher(self) -> None:
        if self._mode in ("crash", "anr"):
            self._state, self._freeze_outcome, self._mode = None, None, "launcher"
            self._scroll.clear()
            self._changed(animate=True)

    def _launch(self) -> None:
        if self._mode != "launcher":
            return
        if self._state is None:
            launch = self._engine.launch()
            self._state = launch.state
            self._covered |= launch.covered
            self._scroll.clear()
        self._mode = "app"
        self._changed(animate=True)

    def _os_back(self) -> None:
        if self._mode != "app" or self._state is None:
            return
        if self._focus is not None:
            self._focus = None
            self._changed(animate=False)
            return
        self._settle(self._engine.back(self._state))

    def _os_home(self) -> None:
        if self._mode == "app":
            self._mode, self._focus = "launcher", None
            self._changed(animate=True)

    def _focus_input(self, widget_id: str) -> None:
        if self._mode == "app":
            self._focus = widget_id
            self._changed(animate=False)

    def _key(self, key: str) -> None:
        if self._mode != "app" or self._state is None or self._focus is None:
            return
        widget = self._engine.screen(self._state).widget(self._focus)
        assert widget.bind is not None
        text = str(self._engine.value(self._state, widget.bind))
        if key == "Done":
            self._focus = None
        elif key == "DEL":
            self._state = self._engine.with_value(self._state, widget.bind, text[:-1])
        else:
            char = " " if key == "space" else key
            if len(text) < MAX_INPUT_LEN:
                self._state = self._engine.with_value(self._state, widget.bind, text + char)
        self._changed(animate=False)

    # ---- views ----------------------------------------------------------------------------
    def _scale(self, box: tuple[int, int, int, int]) -> Box:
        return (
            round(box[0] * self._sx),
            round(box[1] * self._sy),
            round(box[2] * self._sx),
            round(box[3] * self._sy),
        )

    def _current_views(self) -> tuple[View, ...]:
        minute = (self._now - self._start_ns) // NS_PER_MIN
        if self._views is None or self._views_minute != minute:
            self._views_minute = minute
            self._views = tuple(self._build_views())
        return self._views

    def _build_views(self) -> list[View]:
        w, h = self.profile.resolution_px
        views: list[View] = []
        if self._mode == "launcher" or self._state is None:
            views.append(View("wallpaper", "wallpaper", "", (0, 0, w, h), truth=False))
            views.append(
                View(
                    "launcher.clock",
                    "clock",
                    self._clock(),
                    (w // 10, h // 8, w * 9 // 10, h // 8 + h // 10),
                    operable=False,
                )
            )
            side = min(w, h) // 4
            views.append(
                View(
                    "launcher.app",
                    "launcher_icon",
                    self.app.title,
                    (
                        w // 2 - side // 2,
                        h // 2 - side // 2,
                        w // 2 + side // 2,
                        h // 2 + side // 2 + side // 3,
                    ),
                    operable=True,
                    icon=self.app.icon,
                )
            )
        else:
            views += self._app_views(self._state)
        if self._mode == "crash":
            views = [_inert(v) for v in views]
            views += self._dialog(f"{self.app.title} has stopped", [("crash.close", "Close app")])
        elif self._mode == "anr":
            views = [_inert(v) for v in views]
            views += self._dialog(
                f"{self.app.title} isn't responding", [("anr.close", "Close app"), ("anr.wait", "Wait")]
            )
        views += self._system_bars()
        return views

    def _app_views(self, state: AppState) -> list[View]:
        views: list[View] = []
        under = self._engine.under(state)
        if under is not None:
            below = AppState(state.stack[:-1], state.values)
            views += [_inert(v) for v in self._screen_views(below)]
            w, h = self.profile.resolution_px
            views.append(View("scrim", "scrim", "", (0, 0, w, h), truth=False))
        views += self._screen_views(state)
        if self._focus is not None:
            views += self._keyboard()
        return views

    def _screen_views(self, state: AppState) -> list[View]:
        screen = self._engine.screen(state)
        lay = self.app.layout
        w, _ = self.profile.resolution_px
        views: list[View] = []
        app_bar: Box | None = None
        if screen.modal:
            boxes = [self._scale(wd.box) for wd in screen.widgets]
            pad = round(32 * lay.unit * self._sx)
            top = min(b[1] for b in boxes)
            band = round(96 * lay.unit * self._sy)
            card = (
                min(b[0] for b in boxes) - pad,
                top - pad - band,
                max(b[2] for b in boxes) + pad,
                max(b[3] for b in boxes) + pad,
            )
            views.append(View(f"{screen.id}.dialog", "dialog", "", card))
            title_box = (card[0] + pad, card[1] + pad // 2, card[2] - pad, top - pad // 2)
            title = self._engine.fill(screen.title, state)
            views.append(View(f"{screen.id}.title", "dialog_title", title, title_box))
        elif screen.title:
            bar = app_bar = self._scale((0, lay.status_bar, lay.size[0], lay.content_top))
            views.append(View("appbar", "app_bar", "", bar, truth=False))
            pad = round(24 * lay.unit * self._sx)
            tx = bar[0] + pad
            if screen.back_button:
                side = bar[3] - bar[1]
                views.append(
                    View(
                        "appbar.back",
                        "appbar_icon",
                        "",
                        (
                            bar[0] + pad // 2,
                            bar[1] + side // 4,
                            bar[0] + pad // 2 + side // 2,
                            bar[3] - side // 4,
                        ),
                        operable=True,
                        icon="arrow",
                    )
                )
                tx += side // 2 + pad
            title = self._engine.fill(screen.title, state)
            views.append(View("appbar.title", "title", title, (tx, bar[1], w * 2 // 3, bar[3])))
        focus = self._focus
        for wd in self._engine.visible_widgets(state):
            box = self._scale(wd.box)
            text = self._engine.text(wd, state)
            if wd.kind == "list":
                views += self._list_views(state, wd, box)
            elif wd.kind == "tabbar":
                n = len(wd.tabs)
                for k, tab in enumerate(wd.tabs):
                    tb = (
                        box[0] + (box[2] - box[0]) * k // n,
                        box[1],
                        box[0] + (box[2] - box[0]) * (k + 1) // n,
                        box[3],
                    )
                    views.append(
                        View(
                            f"{wd.id}[{k}]",
                            "tab",
                            tab.text,
                            tb,
                            operable=True,
                            icon=tab.icon,
                            on=tab.action.then.goto == state.screen,
                        )
                    )
            elif wd.kind in ("switch", "checkbox"):
                assert wd.bind is not None
                views.append(
                    View(wd.id, wd.kind, text, box, True, on=bool(self._engine.value(state, wd.bind)))
                )
            elif wd.kind == "slider":
                assert wd.bind is not None
                val = self._engine.value(state, wd.bind)
                frac = (int(val) - wd.min_value) / (wd.max_value - wd.min_value)
                frac = self._slider_live.get(wd.id, frac)
                views.append(
                    View(wd.id, "slider", f"{text} {val}" if text else str(val), box, True, fraction=frac)
                )
            elif wd.kind == "input":
                assert wd.bind is not None
                views.append(
                    View(
                        wd.id,
                        "input",
                        str(self._engine.value(state, wd.bind)),
                        box,
                        True,
                        icon=text,
                        on=focus == wd.id,
                        secret=wd.secret,
                    )
                )
            else:
                icon = wd.icon or (wd.kind if wd.kind in ("icon", "image") else "")
                # An icon placed in the app bar is inked like the bar's own icons, not in the bar's colour.
                kind = "appbar_icon" if wd.kind == "icon" and _inside(box, app_bar) else wd.kind
                views.append(View(wd.id, kind, text, box, wd.operable, icon=icon))
        return views

    def _list_views(self, state: AppState, wd: Widget, box: Box) -> list[View]:
        views: list[View] = []
        offset = self._scroll.get((state.screen, wd.id), 0)
        row_h = round(wd.row_height * self._sy)
        first = offset // row_h
        for k in range(first, min(len(wd.rows), first + (box[3] - box[1]) // row_h + 2)):
            y0 = box[1] + k * row_h - offset
            row_box = (box[0], y0, box[2], y0 + row_h)
            if row_box[3] <= box[1] or row_box[1] >= box[3]:
                continue
            row = wd.rows[k]
            views.append(
                View(
                    f"{wd.id}[{k}]",
                    "list_item",
                    row.text,
                    row_box,
                    wd.row_action is not None,
                    icon=row.icon,
                    clip=box,
                    subtitle=row.subtitle,
                )
            )
        return views

    def _keyboard(self) -> list[View]:
        w, h = self.profile.resolution_px
        nav = self.profile.nav_bar_px
        rows = [*KEY_ROWS, "@ space . DEL Done"]
        key_h = round(min(96.0, h * 0.085))
        top = h - nav - key_h * len(rows) - 8
        views = [View("keyboard", "keyboard_panel", "", (0, top, w, h - nav), truth=False)]
        for r, row in enumerate(rows):
            keys = row.split(" ") if " " in row else list(row)
            weights = [4 if k == "space" else 2 if k in ("DEL", "Done") else 1 for k in keys]
            unit = w / max(10, sum(weights))
            x = (w - unit * sum(weights)) / 2
            y = top + 4 + r * key_h
            for k, wt in zip(keys, weights, strict=True):
                views.append(View(f"key.{k}", "key", k, (round(x), y, round(x + unit * wt), y + key_h), True))
                x += unit * wt
        return views

    def _dialog(self, title: str, buttons: list[tuple[str, str]]) -> list[View]:
        """An OS dialog: a card with a title and right-aligned text buttons, over a scrim."""
        w, h = self.profile.resolution_px
        side = min(w, h)
        dw, dh = round(min(w * 0.85, side * 1.1)), round(side * 0.42)
        x0, y0 = (w - dw) // 2, (h - dh) // 2
        pad = side // 24
        views = [
            View("scrim", "scrim", "", (0, 0, w, h), truth=False),
            View("dialog", "dialog", "", (x0, y0, x0 + dw, y0 + dh)),
            View(
                "dialog.title", "dialog_title", title, (x0 + pad, y0 + pad, x0 + dw - pad, y0 + dh * 2 // 5)
            ),
        ]
        bw, bh = dw * 3 // 10, dh // 4
        for k, (bid, text) in enumerate(reversed(buttons)):
            bx = x0 + dw - pad - (k + 1) * bw - k * pad
            by = y0 + dh - pad - bh
            views.append(View(bid, "dialog_button", text, (bx, by, bx + bw, by + bh), True))
        return views

    def _system_bars(self) -> list[View]:
        w, h = self.profile.resolution_px
        p = self.profile
        views: list[View] = []
        if p.status_bar_px:
            sb = p.status_bar_px
            views.append(View("status", "status_bar", "", (0, 0, w, sb), truth=False))
            views.append(View("status.time", "status_text", self._clock(), (w // 12, 0, w // 3, sb)))
            views.append(
                View("status.battery", "status_text", f"{self._battery()}%", (w * 4 // 5, 0, w - w // 16, sb))
            )
        if p.nav_bar_px:
            nb = p.nav_bar_px
            views.append(View("nav", "nav_bar", "", (0, h - nb, w, h), truth=False))
            side = nb * 6 // 10
            for name, cx in (("back", w // 4), ("home", w // 2)):
                views.append(
                    View(
                        f"nav.{name}",
                        "nav_button",
                        "",
                        (cx - side // 2, h - nb + (nb - side) // 2, cx + side // 2, h - (nb - side) // 2),
                        operable=True,
                        icon=name,
                    )
                )
        return views

    def _clock(self) -> str:
        minutes = CLOCK_START_MIN + (self._now - self._start_ns) // NS_PER_MIN
        return f"{minutes // 60 % 24:02d}:{minutes % 60:02d}"

    def _battery(self) -> int:
        return max(5, 87 - int((self._now - self._start_ns) // (10 * NS_PER_MIN)))

    # ---- frames --------------------------------------------------------------------------------
    def _compose(self, views: tuple[View, ...]) -> Frame:
        if self._frame is None or self._frame_key != views:
            self._frame = self._compose_uncached(views)
            self._frame_key = views
        return self._frame

    def _compose_uncached(self, views: tuple[View, ...]) -> Frame:
        background = self._wallpaper if views and views[0].kind == "wallpaper" else self._plain
        img = compose(views, self._theme, background)
        cv2.bitwise_and(img, self._mask_bgr, dst=img)  # cutout, corners and frame emit no light
        return img


def _inert(v: View) -> View:
    return View(
        v.widget_id,
        v.kind,
        v.text,
        v.box,
        False,
        v.truth,
        v.icon,
        v.on,
        v.fraction,
        v.clip,
        v.secret,
        v.subtitle,
    )


def _intersect(a: Box, b: Box) -> Box:
    return (max(a[0], b[0]), max(a[1], b[1]), min(a[2], b[2]), min(a[3], b[3]))


def _inside(box: Box, outer: Box | None) -> bool:
    return outer is not None and _intersect(box, outer) == box

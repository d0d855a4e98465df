"""Drive a SimDevice like the arm does: 100 Hz stylus traces, aimed with the simulator truth (tests only)."""

from __future__ import annotations

from robotest.sim.apps import Step
from robotest.sim.device import SimDevice
from robotest.sim.panel import TruthWidget

SAMPLE_NS = 10_000_000  # 100 Hz stylus samples
SETTLE_NS = 9_000_000_000  # longer than the clipped latency maximum plus any animation


class Driver:
    """Stylus-level helper over a device; tracks simulated time."""

    def __init__(self, device: SimDevice, start_ns: int = 0) -> None:
        self.device = device
        self.now = start_ns

    def press(self, x: float, y: float, hold_ns: int = 60_000_000) -> None:
        for k in range(hold_ns // SAMPLE_NS + 1):
            self.device.touch(self.now + k * SAMPLE_NS, x, y, True)
        self.now += hold_ns + SAMPLE_NS
        self.device.touch(self.now, x, y, False)
        self.now += SAMPLE_NS

    def drag(self, x0: float, y0: float, x1: float, y1: float, duration_ns: int = 600_000_000) -> None:
        steps = duration_ns // SAMPLE_NS
        for k in range(steps + 1):
            f = k / steps
            self.device.touch(self.now + k * SAMPLE_NS, x0 + (x1 - x0) * f, y0 + (y1 - y0) * f, True)
        self.now += duration_ns + SAMPLE_NS
        self.device.touch(self.now, x1, y1, False)
        self.now += SAMPLE_NS

    def settle(self, ns: int = SETTLE_NS) -> None:
        self.now += ns
        self.device.advance_to(self.now)

    def find(self, widget_id: str) -> TruthWidget | None:
        for w in self.device.truth().widgets:
            if w.widget_id == widget_id:
                return w
        return None

    def tap_widget(self, widget_id: str, hold_ns: int = 60_000_000) -> None:
        w = self.find(widget_id)
        assert w is not None, f"{widget_id} not on screen {self.device.truth().screen_id}"
        x0, y0, x1, y1 = w.box_px
        self.press((x0 + x1) / 2, (y0 + y1) / 2, hold_ns)

    def reveal_row(self, list_id: str, item: int) -> None:
        """Scroll the list (content follows the finger) until row ``item`` is shown whole."""
        spec_list = self.device.app.screen(self.device.truth().screen_id).widget(list_id)
        full = round(
            spec_list.row_height * self.device.profile.resolution_px[1] / self.device.app.layout.size[1]
        )
        for _ in range(30):
            rows = [w for w in self.device.truth().widgets if w.widget_id.startswith(f"{list_id}[")]
            assert rows, f"list {list_id} shows no rows"
            shown = {int(w.widget_id.split("[")[1][:-1]): w for w in rows}
            if item in shown and shown[item].box_px[3] - shown[item].box_px[1] >= full - 1:
                return
            top = min(w.box_px[1] for w in rows)
            bottom = max(w.box_px[3] for w in rows)
            x = (rows[0].box_px[0] + rows[0].box_px[2]) / 2
            span = (bottom - top) * 0.4
            if item >= max(shown):
                self.drag(x, bottom - 20, x, bottom - 20 - span)
            else:
                self.drag(x, top + 20, x, top + 20 + span)
            self.settle(100_000_000)
        raise AssertionError(f"row {item} of {list_id} never came into view")

    def step(self, step: Step) -> None:
        if step.kind == "back":
            target = "nav.back" if self.find("nav.back") is not None else "appbar.back"
            self.tap_widget(target)
        elif step.kind == "type":
            assert isinstance(step.value, str)
            self.tap_widget(step.widget)
            self.settle()
            current = next(w.text for w in self.device.truth().widgets if w.widget_id == step.widget)
            for _ in current:
                self.tap_widget("key.DEL")
            for ch in step.value:
                self.tap_widget("key.space" if ch == " " else f"key.{ch}")
            self.tap_widget("key.Done")
        elif step.item is not None:
            if self.device.app.screen(step.screen).widget(step.widget).kind == "list":
                self.reveal_row(step.widget, step.item)
            self.tap_widget(f"{step.widget}[{step.item}]")
        elif step.value is not None:  # slider: tap the track where the value lies
            w = self.find(step.widget)
            assert w is not None
            spec_w = self.device.app.screen(step.screen).widget(step.widget)
            frac = (int(step.value) - spec_w.min_value) / (spec_w.max_value - spec_w.min_value)
            x0, y0, x1, y1 = w.box_px
            self.press(x0 + 12 + frac * (x1 - x0 - 24), y0 + (y1 - y0) * 0.7)
        elif step.kind == "long":
            self.tap_widget(step.widget, hold_ns=700_000_000)
        elif step.kind == "double":
            self.tap_widget(step.widget)
            self.now += 80_000_000
            self.tap_widget(step.widget)
        else:
            self.tap_widget(step.widget)
        self.settle()

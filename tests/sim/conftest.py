"""Fixtures for the world-side tests: an honest stand-in panel and a ready-made world.

``FakePanel`` implements :class:`~robotest.sim.panel.SimPanel` with a synthetic GUI (a bright app
bar, cards, a button, text) and a black notch cutout, and records every touch it is sent, so the
scene can be tested apart from the device engine.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import cv2
import numpy as np
import pytest
from numpy.typing import NDArray

from robotest.clock import SimClock
from robotest.sim.camera_model import PhotoEffects
from robotest.sim.panel import PanelGeometry, PanelTruth, TruthWidget
from robotest.sim.scene import PlacementOptions, layout_scene
from robotest.sim.world import SimWorld

PHONE = PanelGeometry(resolution_px=(720, 1560), size_mm=(64.0, 139.0), bezel_mm=4.0, body_thickness_mm=8.0)
NOTCH_BOX = (210, 0, 510, 100)  # x0, y0, x1, y1 of the fake panel's cutout, panel px


@dataclass
class Touch:
    stamp_ns: int
    x_px: float
    y_px: float
    down: bool


@dataclass
class FakePanel:
    """A panel with a fixed synthetic GUI; ``fill`` replaces it with one flat colour."""

    geometry: PanelGeometry = PHONE
    fill: tuple[int, int, int] | None = None
    notch: bool = True
    touches: list[Touch] = field(default_factory=list)
    now_ns: int = SimClock.DEFAULT_START_NS

    def advance_to(self, now_ns: int) -> None:
        assert now_ns >= self.now_ns, "devices must only be advanced forward"
        self.now_ns = now_ns

    def render(self) -> NDArray[np.uint8]:
        w, h = self.geometry.resolution_px
        if self.fill is not None:
            img = np.empty((h, w, 3), np.uint8)
            img[:] = self.fill
        else:
            img = np.full((h, w, 3), 245, np.uint8)
            cv2.rectangle(img, (0, 0), (w, 200), (180, 90, 30), -1)  # app bar
            for i in range(4):
                y0 = 260 + i * 280
                cv2.rectangle(img, (40, y0), (w - 40, y0 + 220), (225, 225, 225), -1)
                cv2.putText(
                    img, f"Item {i + 1}", (80, y0 + 120), cv2.FONT_HERSHEY_SIMPLEX, 2.0, (40, 40, 40), 4
                )
            cv2.rectangle(img, (200, 1400), (520, 1500), (60, 160, 60), -1)  # a button
        if self.notch:
            x0, y0, x1, y1 = NOTCH_BOX
            img[y0:y1, x0:x1] = 0
        return img

    def touch(self, stamp_ns: int, x_px: float, y_px: float, down: bool) -> None:
        self.touches.append(Touch(stamp_ns, x_px, y_px, down))

    def truth(self) -> PanelTruth:
        button = TruthWidget("ok", "button", "OK", (200, 1400, 520, 1500), True, True)
        return PanelTruth("fake", (button,), crashed=False, frozen=False)


WorldFactory = Callable[..., SimWorld]


@pytest.fixture
def make_world() -> WorldFactory:
    """Build a world: ``make_world(seed, panels={"dut": FakePanel()}, effects=..., options=...)``."""

    def build(
        seed: int = 1,
        panels: dict[str, FakePanel] | None = None,
        effects: PhotoEffects | None = None,
        options: PlacementOptions | None = None,
        resolution: tuple[int, int] = (1280, 720),
    ) -> SimWorld:
        devices = panels if panels is not None else {"dut": FakePanel()}
        layout = layout_scene({r: d.geometry for r, d in devices.items()}, resolution, seed, options)
        fx = effects if effects is not None else PhotoEffects.sample(np.random.default_rng(seed))
        return SimWorld(SimClock(), layout, devices, dict.fromkeys(devices, fx), seed=seed)

    return build

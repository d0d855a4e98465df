"""Fixtures: tiny hand-built session logs (written with the schema's own writer) and one real
simulated session, recorded once per test run."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np
import pytest
import yaml

from robotest.geometry import ScreenBox
from robotest.perception.calibration import CameraCalibration
from robotest.recorder.loop import Budget
from robotest.recorder.record import RecordConfig, record
from robotest.schema import messages as msg
from robotest.schema import topics
from robotest.schema.session import Attachment, SessionMetadata
from robotest.schema.writer import SessionWriter

START_NS = 1_767_225_600_000_000_000
PHOTO_SIZE = (64, 128)  # width, height of the tiny photos
STEP_NS = 100_000_000


def tiny_jpeg(shade: int) -> bytes:
    image = np.full((PHOTO_SIZE[1], PHOTO_SIZE[0], 3), shade, np.uint8)
    cv2.rectangle(image, (8, 8), (56, 120), (255 - shade, 128, shade), 2)
    ok, data = cv2.imencode(".jpg", image)
    assert ok
    return bytes(data.tobytes())


def widget(text: str, x0: float, y0: float, x1: float, y1: float, kind: str = "button") -> msg.Widget:
    return msg.Widget(f"w-{text or kind}-{x0:.2f}-{y0:.2f}", kind, text, ScreenBox(x0, y0, x1, y1), 0.9)


@dataclass
class TinySession:
    """Writes a small session log message by message; the clock advances 0.1 s per message."""

    writer: SessionWriter
    now: int = START_NS
    shades: dict[str, int] = field(default_factory=dict)

    def tick(self) -> int:
        self.now += STEP_NS
        return self.now

    def photo(
        self, role: str, fingerprint: str, widgets: tuple[msg.Widget, ...] = (), settled: bool = True
    ) -> int:
        """A photo of ``role``; a settled one also gets its detection and widgets (same stamp)."""
        stamp = self.tick()
        shade = self.shades[role] = (self.shades.get(role, 40) + 37) % 200
        self.writer.write(
            topics.camera_image(role), msg.CompressedImage(stamp, f"{role}_camera", tiny_jpeg(shade)), stamp
        )
        if settled:
            w, h = PHOTO_SIZE
            corners = (0.0, 0.0, float(w), 0.0, float(w), float(h), 0.0, float(h))
            identity = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
            detection = msg.ScreenDetection(stamp, True, corners, identity, w, h, 0.0, 0.0, 0.9)
            self.writer.write(topics.screen(role), detection, stamp)
            self.writer.write(topics.widgets(role), msg.WidgetArray(stamp, widgets, fingerprint), stamp)
        return stamp

    def op(self, step: int, kind: str, x: float, y: float, target: str = "", recovery_role: str = "") -> int:
        stamp = self.tick()
        target_widget = (
            widget(target, max(0.0, x - 0.05), max(0.0, y - 0.02), x + 0.05, y + 0.02) if target else None
        )
        strategy = "recovery" if recovery_role else "pop-center"
        state = json.dumps({"recovery": True, "role": recovery_role}) if recovery_role else "{}"
        record = msg.Operation(stamp, step, kind, x, y, x, y, strategy, "", target_widget, b"", state)
        self.writer.write(topics.OPERATION, record, stamp)
        return stamp

    def step(self, role: str, step: int, changed: bool, before: str, after: str, travel_mm: float) -> int:
        stamp = self.tick()
        record = msg.StepResult(
            stamp,
            step,
            "click",
            changed,
            0.5 if changed else 1.0,
            before,
            after,
            travel_mm,
            60_000_000,
            100_000_000 + step,
            1_000_000,
            2_000_000_000,
            300_000_000,
            "changed" if changed else "no_change",
        )
        self.writer.write(topics.step(role), record, stamp)
        return stamp

    def event(self, step: int, kind: str, message: str = "", **data: object) -> int:
        stamp = self.tick()
        self.writer.write(topics.EVENTS, msg.Event(stamp, step, kind, message, json.dumps(data)), stamp)
        return stamp

    def truth(
        self, role: str, stamp: int, screen_id: str, widgets: tuple[msg.TruthWidget, ...], lines: int
    ) -> None:
        record = msg.SimTruth(stamp, screen_id, False, False, widgets, lines, 100, lines // 4, 25)
        self.writer.write(topics.sim_truth(role), record, stamp)

    def joints(self, yaw: float) -> None:
        stamp = self.tick()
        record = msg.JointState(stamp, ("yaw", "shoulder", "elbow", "wrist"), (yaw, 0.6, -0.9, 0.3))
        self.writer.write(topics.ARM_JOINT_STATES, record, stamp)


def tiny_metadata(roles: tuple[str, ...] = ("dut",)) -> SessionMetadata:
    profiles = {"dut": "phone-notch", "ref": "phone-regular"}
    return SessionMetadata(
        rig="sim",
        devices={r: profiles[r] for r in roles},
        app="shopping",
        strategy="pop-center",
        seed=7,
        clock="sim",
        started_ns=START_NS,
        extra={"app_label": "ShopNow"},
    )


def calibration_attachments(roles: tuple[str, ...]) -> list[Attachment]:
    calibration = CameraCalibration.identity(PHOTO_SIZE)
    return [
        Attachment(f"calibration/{r}_camera.yaml", yaml.safe_dump(calibration.to_dict()).encode())
        for r in roles
    ]


HOME = (widget("Buy", 0.1, 0.2, 0.4, 0.25), widget("Cart", 0.1, 0.3, 0.4, 0.35))
CART = (widget("Pay", 0.1, 0.5, 0.4, 0.55),)
CRASH = (widget("ShopNow has stopped", 0.1, 0.4, 0.9, 0.45, "text"), widget("Close app", 0.6, 0.5, 0.9, 0.55))


def write_crash_session(path: Path) -> None:
    """Five steps: the same crash twice (Buy on the home screen), then another one (Pay on the cart)."""
    with SessionWriter(path, tiny_metadata(), calibration_attachments(("dut",))) as writer:
        s = TinySession(writer)
        s.photo("dut", "home", HOME)
        travel = 0.0

        def crash_and_recover(step: int, before: str) -> None:
            nonlocal travel
            travel += 50
            crash = s.photo("dut", "crash", CRASH)
            s.step("dut", step, True, before, "crash", travel)
            s.event(step + 1, "crash", "ShopNow has stopped", role="dut", frame_ns=crash)
            s.op(step + 1, "click", 0.75, 0.52, "Close app", recovery_role="dut")
            s.photo("dut", "home", HOME)

        s.op(1, "click", 0.25, 0.22, "Buy")
        crash_and_recover(1, "home")
        s.op(2, "click", 0.25, 0.32, "Cart")
        s.photo("dut", "cart", CART)
        travel += 40
        s.step("dut", 2, True, "home", "cart", travel)
        s.op(3, "back", 0.25, 0.97)
        s.photo("dut", "home", HOME)
        travel += 40
        s.step("dut", 3, True, "cart", "home", travel)
        s.op(4, "click", 0.25, 0.22, "Buy")
        crash_and_recover(4, "home")
        s.op(5, "click", 0.25, 0.32, "Cart")
        s.photo("dut", "cart", CART)
        travel += 40
        s.step("dut", 5, True, "home", "cart", travel)
        s.op(6, "click", 0.25, 0.52, "Pay")
        crash_and_recover(6, "cart")
        for yaw in (0.0, 0.1, 0.2):
            s.joints(yaw)


def write_mirrored_crash_session(path: Path) -> None:
    """A mirrored session of target-less taps (as Monkey's): two taps at two places of the home
    screen's Buy button crash both devices each time; a tap on Cart does not."""
    roles = ("dut", "ref")
    with SessionWriter(path, tiny_metadata(roles), calibration_attachments(roles)) as writer:
        s = TinySession(writer)
        for role in roles:
            s.photo(role, "home", HOME)
        for step, (x, y) in enumerate([(0.15, 0.22), (0.25, 0.32), (0.36, 0.24)], start=1):
            s.op(step, "click", x, y)
            if y > 0.3:  # Cart
                for role in roles:
                    s.photo(role, "cart", CART)
                    s.step(role, step, True, "home", "cart", 30.0 * step)
                s.op(step, "back", 0.5, 0.97, recovery_role="dut")
                for role in roles:
                    s.photo(role, "home", HOME)
                continue
            for role in roles:
                crash = s.photo(role, "crash", CRASH)
                s.step(role, step, True, "home", "crash", 30.0 * step)
                s.event(step, "crash", "ShopNow has stopped", role=role, frame_ns=crash)
            for role in roles:
                s.op(step, "click", 0.75, 0.52, "Close app", recovery_role=role)
                s.photo(role, "home", HOME)


def write_compat_session(path: Path) -> None:
    """A mirrored session: the same tap on the same screen misses on the device under test twice."""
    roles = ("dut", "ref")
    with SessionWriter(path, tiny_metadata(roles), calibration_attachments(roles)) as writer:
        s = TinySession(writer)
        for role in roles:
            s.photo(role, "home", HOME)
        for step in (1, 2, 3):
            s.op(step, "click", 0.05, 0.02)  # under the notch
            dut_after = s.photo("dut", "home", HOME)
            s.step("dut", step, False, "home", "home", 30.0 * step)
            ref_after = s.photo("ref", "menu", CART)
            s.step("ref", step, True, "home", "menu", 30.0 * step)
            if step != 2:  # step 2 is out of sync: no candidate
                s.event(
                    step,
                    "compat_candidate",
                    "only the reference changed",
                    operation="click",
                    x=0.05,
                    y=0.02,
                    target_text="",
                    dut_frame_ns=dut_after,
                    ref_frame_ns=ref_after,
                )
            s.op(step, "back", 0.25, 0.97, recovery_role="ref")
            s.photo("ref", "home", HOME)


@pytest.fixture(scope="session")
def recorded_session(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A short real session on the simulated rig: shopping on phone-notch mirrored on phone-regular."""
    path = tmp_path_factory.mktemp("recorded") / "shopping.mcap"
    config = RecordConfig(
        app="shopping",
        device="phone-notch",
        output=path,
        budget=Budget(steps=3),
        reference="phone-regular",
        seed=1,
    )
    record(config)
    return path

"""The assembled simulated rig: hardware interfaces outside, truth kept apart, taps through the arm."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from robotest.arm.base import Arm
from robotest.camera.base import Camera
from robotest.errors import ConfigError
from robotest.geometry import DeskPoint
from robotest.sim.apps import AppState
from robotest.sim.camera_model import project
from robotest.sim.rig import SimRig, SimRigConfig, build_sim_rig


def _tap_widget(rig: SimRig, widget_id: str) -> None:
    truth = rig.truth.station("dut")
    widget = next(w for w in truth.panel.widgets if w.widget_id == widget_id)
    x0, y0, x1, y1 = widget.box_px
    p = truth.panel_frame.panel_to_desk((x0 + x1) / 2, (y0 + y1) / 2)
    rig.arm.move_to(p.with_z(p.z + 8.0), 120.0)
    rig.arm.move_to(p.with_z(p.z - 0.5), 30.0)
    rig.arm.dwell(60_000_000)
    rig.arm.move_to(p.with_z(p.z + 8.0), 30.0)
    rig.arm.dwell(3_000_000_000)


def test_the_rig_hands_out_cameras_and_an_arm_and_a_tap_through_the_arm_works() -> None:
    with build_sim_rig(SimRigConfig(app="shopping", dut="phone-notch", ref="phone-regular", seed=2)) as rig:
        assert set(rig.cameras) == {"dut", "ref"}
        assert all(isinstance(c, Camera) for c in rig.cameras.values()) and isinstance(rig.arm, Arm)
        before = rig.truth.panel("dut").screen_id
        candidates = [w.widget_id for w in rig.truth.panel("dut").widgets if w.operable and w.touchable]
        for widget_id in candidates[:6]:
            _tap_widget(rig, widget_id)
            rig.cameras["dut"].capture()
            if rig.truth.panel("dut").screen_id != before:
                break
        assert rig.truth.panel("dut").screen_id != before, f"no tap among {candidates[:6]} changed the screen"
        assert rig.truth.coverage("dut").lines_covered > 0
        assert rig.truth.panel("ref").screen_id == before  # the reference device was not touched
        assert rig.arm.travel_mm > 0


def test_the_same_config_gives_the_same_photos() -> None:
    config = SimRigConfig(app="notes", dut="phone-punch-hole", seed=4)
    shots = []
    for _ in range(2):
        with build_sim_rig(config) as rig:
            shots.append(rig.cameras["dut"].capture().image.tobytes())
    assert shots[0] == shots[1]


def test_an_app_state_can_be_staged_for_evaluation_photos() -> None:
    with build_sim_rig(SimRigConfig(app="shopping", seed=1)) as rig:
        state = rig.app_state("dut")
        assert state is not None and state.screen == rig.truth.panel("dut").screen_id
        rig.show_state("dut", AppState((*state.stack, "confirm_clear"), state.values))  # a modal dialog
        rig.clock.advance_ns(500_000_000)
        assert rig.truth.panel("dut").screen_id == "confirm_clear"
        with pytest.raises(ConfigError, match="'ref' has no device"):
            rig.app_state("ref")


def test_the_monkey_door_reaches_the_device_without_the_arm() -> None:
    with build_sim_rig(SimRigConfig(app="settings", seed=1)) as rig:
        truth = rig.truth.panel("dut")
        button = next(w for w in truth.widgets if w.operable and w.touchable)
        x0, y0, x1, y1 = button.box_px
        monkey = rig.monkey_injector("dut")
        assert monkey.resolution_px == (720, 1560)
        monkey.gesture("tap", (x0 + x1) / 2, (y0 + y1) / 2)
        rig.clock.advance_ns(5_000_000_000)
        rig.cameras["dut"].capture()
        assert rig.truth.coverage("dut").lines_covered > 0
        assert rig.arm.travel_mm == 0
        with pytest.raises(ConfigError, match="'ref'"):
            rig.monkey_injector("ref")


def test_a_slow_device_is_not_settled_until_its_reaction_and_cross_fade_are_over() -> None:
    with build_sim_rig(SimRigConfig(app="settings", dut="hmi-7in", seed=1)) as rig:
        rig.clock.advance_ns(2_000_000_000)
        assert rig.settled("dut")
        start = rig.truth.panel("dut").screen_id
        button = next(w for w in rig.truth.panel("dut").widgets if w.operable and w.touchable)
        x0, y0, x1, y1 = button.box_px
        rig.monkey_injector("dut").gesture("tap", (x0 + x1) / 2, (y0 + y1) / 2)
        assert not rig.settled("dut")  # at least 0.1 s of latency, then 0.5 s of cross-fade
        rig.clock.advance_ns(10_000_000_000)
        assert rig.settled("dut") and rig.truth.panel("dut").screen_id != start
        with pytest.raises(ConfigError, match="'ref' has no device"):
            rig.settled("ref")


def test_the_arm_mask_is_empty_with_the_arm_swung_aside_and_covers_the_stylus_over_the_screen() -> None:
    with build_sim_rig(SimRigConfig(app="settings", seed=1)) as rig:  # the phone lies at +y of the base
        truth = rig.truth.station("dut")
        photo_shape = rig.cameras["dut"].capture().image.shape[:2]
        home = rig.arm.position()
        rig.arm.move_to(DeskPoint(0.0, -200.0, 100.0), 150.0)  # the -y side: out of the camera's view
        aside = rig.truth.arm_mask("dut")
        assert aside.shape == photo_shape and aside.dtype == np.bool_
        assert not aside.any()

        w, h = truth.panel_frame.geometry.resolution_px
        centre = truth.panel_frame.panel_to_desk(w / 2, h / 2)
        tip = DeskPoint(centre.x, centre.y, centre.z + 15.0)  # hovering over the middle of the screen
        rig.arm.move_to(home, 150.0)  # round the base, not over it (out of the arm's reach)
        rig.arm.move_to(tip, 150.0)
        over = rig.truth.arm_mask("dut")
        assert over.shape == photo_shape
        assert 0 < over.mean() < 0.5
        px, _ = project(truth.intrinsics, truth.camera_pose, np.array([[tip.x, tip.y, tip.z]]))
        x, y = (float(v) for v in px[0])
        screen = truth.corners_undistorted_px.astype(np.float32)
        assert cv2.pointPolygonTest(screen, (x, y), False) > 0  # the camera sees the tip over the screen
        assert over[round(y), round(x)]  # and the mask covers it there


def test_calibration_photos_show_the_whole_board() -> None:
    with build_sim_rig(SimRigConfig(app="hmi", dut="hmi-7in", seed=3)) as rig:
        frames = rig.calibration_photos("dut", count=2)
        for frame in frames:
            grey = cv2.cvtColor(frame.image, cv2.COLOR_BGR2GRAY)
            found, _ = cv2.findChessboardCorners(grey, (9, 6))
            assert found
        assert not np.array_equal(frames[0].image, frames[1].image)


def test_bad_configs_name_the_field() -> None:
    with pytest.raises(ConfigError, match="resolution"):
        SimRigConfig(app="shopping", resolution=(800, 600))
    with pytest.raises(ConfigError, match="theme"):
        SimRigConfig(app="shopping", theme="blue")  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="noise"):
        SimRigConfig(app="shopping", noise=5.0)

"""Stylus-tip samples become touches on the right device at the right panel pixels."""

from __future__ import annotations

import pytest

from robotest.errors import ConfigError
from robotest.sim.camera_model import PhotoEffects
from robotest.sim.panel import PanelGeometry
from robotest.sim.world import SimWorld
from tests.sim.conftest import FakePanel, WorldFactory


def test_a_press_and_lift_map_to_the_panel_pixel_under_the_tip(make_world: WorldFactory) -> None:
    dut, ref = FakePanel(), FakePanel(notch=False)
    world = make_world(seed=3, panels={"dut": dut, "ref": ref})
    frame = world.truth("dut").panel_frame
    target = frame.panel_to_desk(300.0, 800.0)
    world.on_tip(1_000, target.with_z(target.z + 10.0))  # hovering: nothing
    world.on_tip(2_000, target.with_z(target.z - 0.1))  # pressing the glass
    world.on_tip(3_000, target.with_z(target.z + 10.0))  # lifted
    assert [(t.stamp_ns, t.down) for t in dut.touches] == [(2_000, True), (3_000, False)]
    assert dut.touches[0].x_px == pytest.approx(300.0, abs=1e-6)
    assert dut.touches[0].y_px == pytest.approx(800.0, abs=1e-6)
    assert ref.touches == []
    assert dut.now_ns >= 3_000  # the device was advanced to each sample before it was touched


def test_a_drag_streams_every_sample_and_the_other_device_gets_its_own(make_world: WorldFactory) -> None:
    dut, ref = FakePanel(), FakePanel(notch=False)
    world = make_world(seed=4, panels={"dut": dut, "ref": ref})
    frames = {role: world.truth(role).panel_frame for role in ("dut", "ref")}
    for i, y in enumerate(range(600, 1001, 100)):
        p = frames["dut"].panel_to_desk(360.0, float(y))
        world.on_tip(10_000 + i, p)
    p = frames["ref"].panel_to_desk(100.0, 200.0)
    world.on_tip(20_000, p)
    world.on_tip(20_001, p.with_z(p.z + 5))
    assert [round(t.y_px) for t in dut.touches] == [600, 700, 800, 900, 1000, 1000]
    assert [t.down for t in dut.touches] == [True] * 5 + [False]
    assert [(round(t.x_px), round(t.y_px), t.down) for t in ref.touches] == [
        (100, 200, True),
        (100, 200, False),
    ]


def test_the_bezel_and_the_air_sense_nothing(make_world: WorldFactory) -> None:
    dut = FakePanel()
    world = make_world(seed=5, panels={"dut": dut})
    frame = world.truth("dut").panel_frame
    on_bezel = frame.panel_to_desk(-20.0, 400.0)  # 20 px left of the active area, on the body
    world.on_tip(1, on_bezel.with_z(on_bezel.z - 0.5))
    inside = frame.panel_to_desk(360.0, 400.0)
    world.on_tip(2, inside.with_z(inside.z + 1.0))  # 1 mm above the glass
    assert dut.touches == []


def test_the_glass_follows_the_device_tilt(make_world: WorldFactory) -> None:
    world = make_world(seed=6)
    frame = world.truth("dut").panel_frame
    assert frame.placement.tilt_deg > 0
    for x_px, y_px in ((0.0, 0.0), (720.0, 1560.0), (100.0, 1200.0)):
        p = frame.panel_to_desk(x_px, y_px)
        assert frame.glass_z_at(p.x, p.y) == pytest.approx(p.z, abs=1e-9)
        assert frame.desk_to_panel(p.x, p.y) == pytest.approx((x_px, y_px), abs=1e-6)


def test_a_device_that_does_not_match_its_layout_is_refused(make_world: WorldFactory) -> None:
    world = make_world(seed=1)
    hmi = FakePanel(geometry=PanelGeometry((800, 480), (152.4, 91.4), 12.0, 30.0))
    clean = PhotoEffects.clean()
    with pytest.raises(ConfigError, match="'dut' has geometry"):
        SimWorld(world.clock, world.layout, {"dut": hmi}, {"dut": clean}, seed=1)
    with pytest.raises(ConfigError, match="do not match the desk layout's roles"):
        SimWorld(world.clock, world.layout, {"ref": hmi}, {"ref": clean}, seed=1)
    assert world.roles == ("dut",)

"""Seeded desk layouts: reproducible, inside the arm's reach, devices apart, decoys present."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robotest.errors import ConfigError
from robotest.sim.panel import PanelGeometry
from robotest.sim.scene import PanelFrame, PlacementOptions, layout_scene

PHONE = PanelGeometry((720, 1560), (64.0, 139.0), 4.0, 8.0)
HMI = PanelGeometry((800, 480), (152.4, 91.4), 12.0, 30.0)


def test_the_same_seed_gives_the_same_layout_and_another_seed_another() -> None:
    a = layout_scene({"dut": PHONE, "ref": PHONE}, (1280, 720), 42)
    b = layout_scene({"dut": PHONE, "ref": PHONE}, (1280, 720), 42)
    c = layout_scene({"dut": PHONE, "ref": PHONE}, (1280, 720), 43)
    assert a.placements == b.placements and a.stations == b.stations and a.decor == b.decor
    assert a.placements != c.placements


@pytest.mark.parametrize("pair", [(PHONE, PHONE), (HMI, HMI), (PHONE, HMI)])
def test_reachable_layouts_keep_every_body_corner_in_reach_and_apart(pair: tuple[PanelGeometry, ...]) -> None:
    opts = PlacementOptions()
    for seed in range(8):
        layout = layout_scene({"dut": pair[0], "ref": pair[1]}, (1280, 720), seed, opts)
        outlines = [layout.frame(role).footprint_xy() for role in ("dut", "ref")]
        for outline in outlines:
            radii = np.hypot(outline[:, 0], outline[:, 1])
            assert radii.min() >= opts.reach_mm[0] and radii.max() <= opts.reach_mm[1]
            assert np.degrees(np.abs(np.arctan2(outline[:, 1], outline[:, 0]))).max() <= opts.max_base_yaw_deg
        # Separated: no vertex of one body inside (or within the gap of) the other.
        gap = min(np.linalg.norm(p - q) for p in outlines[0] for q in outlines[1])
        assert gap > opts.gap_mm * 0.9


def test_free_layouts_spread_yaw_over_the_whole_circle() -> None:
    yaws = [
        layout_scene({"dut": PHONE}, (1280, 720), s, PlacementOptions(mode="free")).placements["dut"].yaw_deg
        for s in range(40)
    ]
    assert min(yaws) < -120 and max(yaws) > 120


def test_each_camera_sees_its_whole_device_and_a_dark_decoy_is_on_the_desk() -> None:
    for seed in range(6):
        layout = layout_scene({"dut": PHONE, "ref": PHONE}, (1280, 720), seed)
        assert any(d.kind == "dark_slab" for d in layout.decor.decoys)
        for role in ("dut", "ref"):
            st = layout.stations[role]
            from robotest.sim.camera_model import project

            px, depth = project(st.intrinsics, st.pose(), layout.frame(role).body_outline_desk())
            assert (depth > 0).all()
            assert (
                (px[:, 0] > 0).all()
                and (px[:, 0] < 1279).all()
                and (px[:, 1] > 0).all()
                and (px[:, 1] < 719).all()
            )
            assert st.mount.target.z + st.mount.distance_mm >= PlacementOptions().camera_min_height_mm - 1e-9


def test_panel_frame_has_the_panel_physical_size_and_orientation() -> None:
    layout = layout_scene({"dut": PHONE}, (1280, 720), 9)
    frame: PanelFrame = layout.frame("dut")
    tl, tr, br, bl = frame.screen_corners_desk()
    assert np.linalg.norm(tr - tl) == pytest.approx(64.0)
    assert np.linalg.norm(bl - tl) == pytest.approx(139.0)
    assert frame.normal[2] > math.cos(math.radians(PlacementOptions().max_tilt_deg)) - 1e-9  # glass faces up
    # Yaw 0 convention: the panel's top edge points away from the arm (toward +x), rotated by the yaw.
    up = (tl + tr) / 2 - (bl + br) / 2
    heading = math.degrees(math.atan2(up[1], up[0]))
    yaw = frame.placement.yaw_deg
    assert abs((heading - yaw + 180) % 360 - 180) < PlacementOptions().max_tilt_deg + 0.5


def test_impossible_requests_are_refused_with_what_to_change() -> None:
    huge = PanelGeometry((1000, 1000), (400.0, 400.0), 10.0, 10.0)
    with pytest.raises(ConfigError, match=r"could not place device 'dut'.*reach_mm"):
        layout_scene({"dut": huge}, (1280, 720), 1)
    with pytest.raises(ConfigError, match=r"PlacementOptions\.mode"):
        PlacementOptions(mode="anywhere")  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="at least one device"):
        layout_scene({}, (1280, 720), 1)

"""The screen -> desk map: placement, corner solving, deflection and scale."""

from __future__ import annotations

import pytest

from robotest.arm.screen_map import SCREEN_CORNERS, ScreenToDesk
from robotest.errors import CalibrationError, ConfigError
from robotest.geometry import DeskPoint, ScreenPoint


def test_placement_puts_the_top_forward_and_the_right_edge_to_the_arms_right() -> None:
    mapping = ScreenToDesk.from_placement((220.0, 0.0), (64.0, 139.0), 0.0, 8.0)
    top_left, top_right, bottom_right, bottom_left = mapping.corners
    assert (top_left.x, top_left.y) == pytest.approx((289.5, 32.0))
    assert (top_right.x, top_right.y) == pytest.approx((289.5, -32.0))
    assert (bottom_right.x, bottom_right.y) == pytest.approx((150.5, -32.0))
    assert bottom_left.z == 8.0
    assert mapping.to_desk(ScreenPoint(0.5, 0.5), 10.0) == pytest.approx(DeskPoint(220.0, 0.0, 18.0))


def test_deflection_and_scale_come_back_from_the_map() -> None:
    mapping = ScreenToDesk.from_placement((200.0, 10.0), (154.0, 86.0), 17.5, 25.0)
    assert mapping.deflection_deg == pytest.approx(17.5)
    assert mapping.scale_mm == pytest.approx((154.0, 86.0))


def test_corners_solve_the_same_map_and_invert() -> None:
    placed = ScreenToDesk.from_placement((215.0, 35.0), (64.0, 139.0), 12.0, 8.0)
    solved = ScreenToDesk.from_corners(tuple((c.x, c.y) for c in placed.corners), 8.0)
    for u in (0.0, 0.3, 1.0):
        for v in (0.0, 0.8, 1.0):
            p = ScreenPoint(u, v)
            assert solved.to_desk(p).distance_to(placed.to_desk(p)) < 1e-9
            back = solved.to_screen(solved.to_desk(p))
            assert (back.x, back.y) == pytest.approx((u, v), abs=1e-12)


def test_a_perspective_quad_is_fitted_exactly_at_its_corners() -> None:
    quad = ((300.0, 40.0), (295.0, -30.0), (160.0, -35.0), (158.0, 30.0))
    mapping = ScreenToDesk.from_corners(quad, 8.0)
    for corner, (x, y) in zip(SCREEN_CORNERS, quad, strict=True):
        point = mapping.to_desk(corner)
        assert (point.x, point.y) == pytest.approx((x, y), abs=1e-9)


def test_more_than_four_pairs_fit_by_least_squares() -> None:
    placed = ScreenToDesk.from_placement((220.0, 0.0), (64.0, 139.0), 5.0, 8.0)
    screen = [ScreenPoint(u, v) for u in (0.0, 0.5, 1.0) for v in (0.0, 0.5, 1.0)]
    desk = [(placed.to_desk(p).x, placed.to_desk(p).y) for p in screen]
    fitted = ScreenToDesk.from_correspondences(screen, desk, 8.0)
    assert fitted.to_desk(ScreenPoint(0.25, 0.75)).distance_to(placed.to_desk(ScreenPoint(0.25, 0.75))) < 1e-9


def test_bad_inputs_are_refused() -> None:
    with pytest.raises(CalibrationError, match=">= 4"):
        ScreenToDesk.from_correspondences([ScreenPoint(0, 0)], [(0.0, 0.0)], 8.0)
    with pytest.raises(CalibrationError, match="degenerate"):
        ScreenToDesk.from_corners(((0.0, 0.0), (1.0, 1.0), (2.0, 2.0), (3.0, 3.0)), 8.0)
    with pytest.raises(ConfigError, match="singular"):
        ScreenToDesk(((1.0, 2.0, 0.0), (2.0, 4.0, 0.0), (0.0, 0.0, 1.0)), 8.0)
    with pytest.raises(ConfigError, match="glass_z_mm"):
        ScreenToDesk.from_placement((220.0, 0.0), (64.0, 139.0), 0.0, -1.0)

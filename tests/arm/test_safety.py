"""The safety envelope: every operation over whole screens passes; unsafe motions are refused whole."""

from __future__ import annotations

import pytest

from robotest.arm.drivers.sim import SimArm
from robotest.arm.motion import (
    Motion,
    MotionParams,
    Waypoint,
    back,
    click,
    double_click,
    home,
    input_text,
    long_click,
    scroll,
    slide,
)
from robotest.arm.safety import DeviceSurface, SafetyEnvelope, check, execute
from robotest.clock import SimClock
from robotest.errors import ConfigError, SafetyError
from robotest.geometry import DeskPoint, ScreenPoint

from .conftest import Placement

PARAMS = MotionParams()
GRID = [ScreenPoint(i / 6, j / 6) for i in range(7) for j in range(7)]  # corners and edges included


def _all_operations(placement: Placement) -> list[Motion]:
    mapping = placement.mapping()
    motions: list[Motion] = []
    for target in GRID:
        motions += [
            click(mapping, PARAMS, target),
            double_click(mapping, PARAMS, target),
            long_click(mapping, PARAMS, target),
        ]
        mirrored = ScreenPoint(1.0 - target.x, 1.0 - target.y)
        motions.append(slide(mapping, PARAMS, target, mirrored))
    motions += [
        scroll(mapping, PARAMS, "up"),
        scroll(mapping, PARAMS, "down"),
        back(mapping, PARAMS),
        home(mapping, PARAMS),
    ]
    keyboard = {c: ScreenPoint(0.05 + 0.09 * i, 0.75 + 0.05 * (i % 3)) for i, c in enumerate("abcdefghij")}
    motions += list(input_text(mapping, PARAMS, ScreenPoint(0.5, 0.2), "badge", keyboard.get))
    return motions


def test_every_operation_over_the_whole_screen_stays_in_the_envelope(placement: Placement) -> None:
    envelope = placement.envelope()
    arm_home = DeskPoint(180.0, 0.0, 80.0)
    motions = _all_operations(placement)
    previous_end = arm_home
    for motion in motions:
        check(envelope, motion, arm_home)  # from the arm's rest pose
        check(envelope, motion, previous_end)  # and straight on from the previous operation
        previous_end = motion.waypoints[-1].point


def test_executed_touches_land_only_on_the_screen(placement: Placement) -> None:
    envelope = placement.envelope()
    mapping = placement.mapping()
    pressed: list[DeskPoint] = []

    def record_press(_stamp: int, tip: DeskPoint) -> None:
        if tip.z < mapping.glass_z_mm:
            pressed.append(tip)

    arm = SimArm(SimClock(), tip_listener=record_press)
    for target in (ScreenPoint(0.0, 0.0), ScreenPoint(1.0, 1.0), ScreenPoint(0.3, 0.6)):
        result = execute(arm, click(mapping, PARAMS, target), envelope)
        assert result.path_mm > 2 * PARAMS.hover_height_mm
    execute(arm, scroll(mapping, PARAMS, "up"), envelope)
    assert pressed
    device = envelope.devices[0]
    assert all(device.over_screen(p) for p in pressed)
    assert min(p.z for p in pressed) == pytest.approx(mapping.glass_z_mm - PARAMS.touch_depth_mm)


def _hand_written(*legs: tuple[DeskPoint, bool]) -> Motion:
    return Motion("hand_written", tuple(Waypoint(p, 50.0, contact) for p, contact in legs))


def test_refusals_name_the_waypoint_and_the_limit(placement: Placement) -> None:
    envelope = placement.envelope()
    mapping = placement.mapping()
    glass = mapping.glass_z_mm
    start = mapping.to_desk(ScreenPoint(0.5, 0.5), 10.0)
    on_screen = mapping.to_desk(ScreenPoint(0.5, 0.5), -0.5)
    bezel = mapping.to_desk(ScreenPoint(0.5, -0.03), -0.5)
    edge = mapping.to_desk(ScreenPoint(0.5, 0.0), -0.5)
    cases = [
        (_hand_written((DeskPoint(400.0, 0.0, 20.0), False)), "waypoint 0", "radius"),
        (_hand_written((DeskPoint(0.0, 250.0, 20.0), False)), "waypoint 0", "yaw"),
        (_hand_written((DeskPoint(start.x, start.y, 200.0), False)), "waypoint 0", "height"),
        (_hand_written((on_screen.with_z(glass - 5.0), True)), "waypoint 0", "deeper"),
        (_hand_written((bezel, True)), "waypoint 0", "outside every device's screen"),
        (_hand_written((on_screen, True), (bezel, True)), "waypoint 1", "outside every device's screen"),
        # Coming down at a slant from above the bezel onto the screen's edge crosses the body too low.
        (
            _hand_written((bezel.with_z(glass + 10.0), False), (edge, True)),
            "waypoint 1",
            "outside its screen area",
        ),
        (_hand_written((start.with_z(glass + 1.0), False)), "waypoint 0", "clearance outside a touch"),
        (
            _hand_written((DeskPoint(150.0, 120.0, 30.0), False), (DeskPoint(150.0, 120.0, 1.0), False)),
            "waypoint 1",
            "above the desk",
        ),
        (Motion("fast", (Waypoint(start, 400.0, False),)), "waypoint 0", "speed"),
        (Motion("fast_touch", (Waypoint(on_screen, 200.0, True),)), "waypoint 0", "contact limit"),
    ]
    for motion, where, limit in cases:
        with pytest.raises(SafetyError) as caught:
            check(envelope, motion, start)
            pytest.fail(f"not refused: {motion}")
        assert where in str(caught.value) and limit in str(caught.value), str(caught.value)


def test_execute_refuses_before_anything_moves(placement: Placement) -> None:
    envelope = placement.envelope()
    mapping = placement.mapping()
    clock = SimClock()
    arm = SimArm(clock)
    # Legal first waypoints, then a press on the desk beside the device: nothing may move at all.
    motion = Motion(
        "tap_beside",
        (
            *click(mapping, PARAMS, ScreenPoint(0.5, 0.5)).waypoints,
            Waypoint(DeskPoint(150.0, 110.0, 0.0), 50.0, True),
        ),
    )
    before = clock.now_ns()
    with pytest.raises(SafetyError, match="waypoint 3"):
        execute(arm, motion, envelope)
    assert clock.now_ns() == before and arm.telemetry.exchanges == [] and arm.travel_mm == 0.0


def test_envelope_config_is_validated(placement: Placement) -> None:
    with pytest.raises(ConfigError, match="radius_range_mm"):
        SafetyEnvelope(radius_range_mm=(300.0, 100.0))
    device = DeviceSurface("a", placement.mapping())
    with pytest.raises(ConfigError, match="repeated"):
        SafetyEnvelope(devices=(device, device))

"""``fit_screen_map`` on sightings made up from a known rig: what the model gets right, and when it
must refuse. No simulator: the sightings are where the camera's rays through the tip meet a tilted
glass plane, plus the sighting noise measured on the simulated rig (0.3 px, ~0.1 mm)."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from robotest.arm.screen_map import ScreenToDesk
from robotest.errors import CalibrationError, ConfigError
from robotest.geometry import DeskPoint, ScreenPoint
from robotest.recorder.armcal import ArmCalibrationParams, CalibrationPoint, fit_screen_map

SIZE = (64.0, 139.0)
GLASS_Z = 8.0
CAMERA = np.array([235.0, 12.0, 420.0])
TRUE_MAP = ScreenToDesk.from_placement((220.0, 5.0), SIZE, 8.0, GLASS_Z)
SLOPE = (math.tan(math.radians(1.2)), -math.tan(math.radians(0.8)))  # dz/dx, dz/dy of the glass


def _on_glass(tip: np.ndarray) -> np.ndarray:
    """Where the camera's ray through ``tip`` meets the true glass plane (desk XY)."""
    centre = TRUE_MAP.to_desk(ScreenPoint(0.5, 0.5))
    direction = tip - CAMERA
    # CAMERA + t * direction lies on z = GLASS_Z + a (x - cx) + b (y - cy)
    a, b = SLOPE
    num = GLASS_Z + a * (CAMERA[0] - centre.x) + b * (CAMERA[1] - centre.y) - CAMERA[2]
    den = direction[2] - a * direction[0] - b * direction[1]
    return np.asarray(CAMERA[:2] + num / den * direction[:2])


def _screen_of(desk_xy: np.ndarray) -> tuple[float, float]:
    s = TRUE_MAP.to_screen(DeskPoint(float(desk_xy[0]), float(desk_xy[1]), GLASS_Z))
    return (s.x, s.y)


def sightings(seed: int, noise_mm: float = 0.1) -> list[CalibrationPoint]:
    """Points as ``calibrate arm`` finds them: only on the arm's side of the camera's nadir (the
    screen's lower part and around it; the pen hides under its holder beyond), two hover heights."""
    rng = np.random.default_rng(seed)
    points = []
    for u in np.linspace(-1.0, 2.2, 9):
        for v in np.linspace(0.8, 1.55, 4):
            desk = TRUE_MAP.to_desk(ScreenPoint(float(u), float(v)))
            seen = []
            for height in (5.0, 25.0):
                hit = _on_glass(np.array([desk.x, desk.y, GLASS_Z + height]))
                seen.append(_screen_of(hit + rng.normal(0.0, noise_mm, 2)))
            points.append(CalibrationPoint((desk.x, desk.y), seen[0], seen[1], 5.0, 25.0))
    return points


def landing_errors(mapping: ScreenToDesk) -> np.ndarray:
    """Over a grid on the screen: how far the fitted map's press lands from the true one (mm)."""
    errors = []
    for u in np.linspace(0.0, 1.0, 9):
        for v in np.linspace(0.0, 1.0, 9):
            fitted, true = mapping.to_desk(ScreenPoint(u, v)), TRUE_MAP.to_desk(ScreenPoint(u, v))
            errors.append(math.hypot(fitted.x - true.x, fitted.y - true.y))
    return np.array(errors)


LENIENT = ArmCalibrationParams(max_predicted_error_mm=5.0)


def test_without_noise_the_model_is_exact() -> None:
    fit = fit_screen_map(sightings(0, noise_mm=0.0), ArmCalibrationParams(), GLASS_Z, SIZE)
    assert landing_errors(fit.screen_map).max() < 0.02
    assert math.dist(fit.camera_position_mm, CAMERA) < 1.0
    # The fitted glass plane rises like the true one across the screen.
    rise_x = SLOPE[0] * TRUE_MAP.homography[0][0] + SLOPE[1] * TRUE_MAP.homography[1][0]
    assert fit.screen_map.glass_slope_mm[0] == pytest.approx(rise_x, abs=0.1)


def test_the_published_screen_size_holds_the_map_to_it() -> None:
    """The size is a prior as certain as the specification: the map keeps it, and stays right."""
    fit = fit_screen_map(sightings(3, noise_mm=0.15), LENIENT, GLASS_Z, SIZE)
    assert fit.screen_map.scale_mm == pytest.approx(SIZE, abs=0.15)
    assert landing_errors(fit.screen_map).max() < 0.3


def test_the_predicted_error_bounds_the_real_one() -> None:
    for seed in range(6):
        for size in (None, SIZE):
            fit = fit_screen_map(sightings(seed), LENIENT, GLASS_Z, size)
            predicted = LENIENT.error_sigmas * fit.corner_sigma_mm
            assert landing_errors(fit.screen_map).max() <= predicted


def test_an_uncertain_fit_is_refused_with_the_taps_it_would_miss() -> None:
    few = sightings(1, noise_mm=0.15)[:10]
    with pytest.raises(CalibrationError, match=r"may miss their targets by up to \d\.\d\d mm") as refusal:
        fit_screen_map(few, ArmCalibrationParams(), GLASS_Z, SIZE)
    assert "max_points" in str(refusal.value)


def test_a_screen_quad_of_the_wrong_size_is_refused() -> None:
    """The screen detector took a UI boundary for the screen's top edge: the sightings measure the
    quad on the desk, and it is not the device's screen."""
    wrong_size = r"measures 64\.\d x 139\.\d mm .* screen is 64 x 108 mm"
    with pytest.raises(CalibrationError, match=wrong_size) as refusal:
        fit_screen_map(sightings(2), ArmCalibrationParams(), GLASS_Z, (64.0, 108.0))
    # where the sightings were (3 of the grid's points lie under the screen's lower edge, and parallax
    # takes one beside it), and the camera height they imply (the true one: 412 mm above the glass)
    message = str(refusal.value)
    assert re.search(r"\b2 of 36 were over the screen .* the camera 41\d mm above the glass", message)
    with pytest.raises(CalibrationError, match="turned a quarter"):
        fit_screen_map(sightings(2), ArmCalibrationParams(), GLASS_Z, (139.0, 64.0))
    with pytest.raises(ConfigError, match="screen_size_mm"):
        fit_screen_map(sightings(2), ArmCalibrationParams(), GLASS_Z, (64.0, -1.0))

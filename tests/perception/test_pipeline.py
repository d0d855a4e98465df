from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from robotest.cli import main
from robotest.errors import CalibrationError
from robotest.perception.calibration import CameraCalibration
from robotest.perception.pipeline import PerceptionState, perceive
from tests.perception.conftest import ScriptedBackend
from tests.perception.synth import Gui, Photo, chessboard_views, photograph, render_gui


def test_perceive_a_photo(
    light_gui: Gui, light_photo: Photo, scripted: Callable[..., ScriptedBackend]
) -> None:
    state = PerceptionState(light_photo.calibration, backend=scripted(light_gui))
    result = perceive(light_photo.raw, state)
    assert result.detection.found and result.rectified is not None
    texts = {x.text for x in result.widgets}
    assert {"Cancel", "Done"} <= texts
    assert result.fingerprint is not None and "cancel" in result.fingerprint.words
    assert {"undistort", "screen", "rectify", "widgets", "total"} <= set(result.timings_ms)


def test_screen_not_found_is_a_result(light_photo: Photo, scripted: Callable[..., ScriptedBackend]) -> None:
    state = PerceptionState(light_photo.calibration, backend=scripted())
    result = perceive(np.zeros((720, 1280, 3), np.uint8), state)
    assert not result.detection.found and result.widgets == () and result.rectified is None


def test_ocr_failure_is_a_result_not_a_crash(
    light_photo: Photo, scripted: Callable[..., ScriptedBackend]
) -> None:
    state = PerceptionState(light_photo.calibration, backend=scripted(fail=True))
    result = perceive(light_photo.raw, state)
    assert result.detection.found and result.widgets == () and "OCR engine failed" in result.error


def test_calibration_for_another_resolution(scripted: Callable[..., ScriptedBackend]) -> None:
    state = PerceptionState(CameraCalibration.identity((1920, 1080)), backend=scripted())
    with pytest.raises(CalibrationError, match="1920x1080"):
        perceive(photograph(render_gui(seed=1).image, seed=1).raw, state)


def test_cli_calibrates_from_a_directory(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import cv2

    for i, view in enumerate(chessboard_views(9, seed=5)):
        cv2.imwrite(str(tmp_path / f"view{i:02d}.png"), view)
    out = tmp_path / "calib.yaml"
    with pytest.raises(SystemExit) as exit_info:
        main(["calibrate", "camera", "--images", str(tmp_path), "-o", str(out), "--square-mm", "27"])
    assert exit_info.value.code == 0
    assert "calibrated from 9 views" in capsys.readouterr().out
    assert CameraCalibration.load(out).image_size == (1280, 720)


def test_cli_reports_too_few_views(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import cv2

    for i, view in enumerate(chessboard_views(3, seed=5)):
        cv2.imwrite(str(tmp_path / f"view{i}.png"), view)
    with pytest.raises(SystemExit) as exit_info:
        main(["calibrate", "camera", "--images", str(tmp_path), "-o", str(tmp_path / "c.yaml")])
    assert exit_info.value.code == 1
    assert "found the 9x6 chessboard in 3 of 3 images; at least 8 usable views" in capsys.readouterr().err

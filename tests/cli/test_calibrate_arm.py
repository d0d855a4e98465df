"""``robotest calibrate arm`` as a user types it."""

from __future__ import annotations

from pathlib import Path

import pytest

from robotest.cli import main
from robotest.recorder.armcal import ArmCalibration


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    with pytest.raises(SystemExit) as exc:
        main(list(argv))
    out, err = capsys.readouterr()
    code = exc.value.code
    return (code if isinstance(code, int) else 1), out, err


def test_calibrates_the_simulated_rig_and_prints_the_residual(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    output = tmp_path / "arm.yaml"
    argv = (
        "calibrate",
        "arm",
        "--rig",
        "sim",
        "--app",
        "notes",
        "--device",
        "phone-regular",
        "--seed",
        "6",
        "--theme",
        "light",
        "-o",
        str(output),
    )
    code, out, err = run(capsys, *argv)
    assert code == 0, err
    result = ArmCalibration.load(output)
    assert f"RMS residual {result.residual_mm:.3f} mm" in out
    assert result.screen_map.scale_mm == pytest.approx((64.0, 139.0), abs=1.0)


def test_refuses_a_rig_it_cannot_drive(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, _, err = run(capsys, "calibrate", "arm", "--rig", "lab.toml", "-o", str(tmp_path / "arm.yaml"))
    assert code == 1
    assert "--rig 'lab.toml'" in err and "sim" in err

from pathlib import Path

import pytest

from robotest.errors import ConfigError
from robotest.recorder.rigfile import load_rig_file

GOOD = """
[arm]
driver = "uarm"
port = "/dev/ttyACM0"

[[device]]
role = "dut"
profile = "phone-notch"
camera = 0
camera_calibration = "cam.yaml"

[[device]]
role = "ref"
profile = "phone-regular"
camera = "rtsp://127.0.0.1/ref"
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "rig.toml"
    path.write_text(text)
    return path


def test_a_good_rig_file_loads_with_paths_resolved(tmp_path: Path) -> None:
    (tmp_path / "cam.yaml").write_text("{}")
    rig = load_rig_file(write(tmp_path, GOOD))
    assert rig.arm.driver == "uarm" and rig.arm.baudrate == 115200
    assert rig.device("dut").camera == 0
    assert rig.device("dut").camera_calibration == tmp_path / "cam.yaml"
    assert rig.device("ref").camera == "rtsp://127.0.0.1/ref"


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (lambda s: s.replace('driver = "uarm"\n', ""), "arm.driver"),
        (lambda s: s.replace("camera = 0", "camera = -1"), "device[0].camera"),
        (lambda s: s.replace('role = "ref"', 'role = "spare"'), "device[1].role"),
        (
            lambda s: s.replace('camera_calibration = "cam.yaml"', 'camera_calibration = "gone.yaml"'),
            "device[0].camera_calibration",
        ),
        (lambda s: s.replace('port = "/dev/ttyACM0"', "port = 3"), "arm.port"),
    ],
)
def test_a_wrong_field_is_named(tmp_path: Path, edit: object, field: str) -> None:
    (tmp_path / "cam.yaml").write_text("{}")
    assert callable(edit)
    path = write(tmp_path, edit(GOOD))
    with pytest.raises(ConfigError) as err:
        load_rig_file(path)
    assert f"'{field}'" in str(err.value) and str(path) in str(err.value)


def test_broken_toml_and_missing_files_are_clear(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_rig_file(write(tmp_path, "[arm\n"))
    with pytest.raises(ConfigError, match="cannot read rig file"):
        load_rig_file(tmp_path / "absent.toml")

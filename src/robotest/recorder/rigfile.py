"""Hardware rigs described in a TOML file.

```toml
[arm]
driver = "uarm"              # a registered arm driver: uarm, dexarm, dobot
port = "/dev/ttyACM0"
baudrate = 115200            # optional
timeout_s = 5.0              # optional: longest wait for a reply

[[device]]
role = "dut"                 # "dut", and "ref" for a reference device
profile = "phone-notch"      # a bundled device profile or a path to one
camera = 0                   # OpenCV index, stream URL or video file
camera_calibration = "calib/dut-camera.yaml"
arm_calibration = "calib/dut-arm.yaml"
```

Relative paths are resolved against the rig file's folder. Every error names the file and the field.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from robotest.errors import ConfigError

ROLES = ("dut", "ref")


@dataclass(frozen=True)
class ArmConfig:
    driver: str
    port: str
    baudrate: int = 115200
    timeout_s: float = 5.0

    def __post_init__(self) -> None:
        if self.baudrate <= 0:
            raise ConfigError(f"arm.baudrate must be positive, got {self.baudrate}")
        if self.timeout_s <= 0:
            raise ConfigError(f"arm.timeout_s must be positive, got {self.timeout_s}")


@dataclass(frozen=True)
class DeviceConfig:
    role: str
    profile: str
    camera: int | str
    camera_calibration: Path | None
    arm_calibration: Path | None


@dataclass(frozen=True)
class RigFile:
    path: Path
    arm: ArmConfig
    devices: tuple[DeviceConfig, ...]

    def device(self, role: str) -> DeviceConfig:
        for device in self.devices:
            if device.role == role:
                return device
        raise ConfigError(f"{self.path}: no [[device]] with role = {role!r}; add one to the rig file")


def load_rig_file(path: Path) -> RigFile:
    """Parse and validate a rig file; a missing or wrong field gets a message naming it."""
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as err:
        raise ConfigError(f"cannot read rig file {path}: {err.strerror}") from err
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as err:
        raise ConfigError(f"{path} is not valid TOML: {err}") from err
    fields = _Fields(path)
    arm_table = fields.table(data, "arm")
    arm = ArmConfig(
        driver=fields.string(arm_table, "arm.driver"),
        port=fields.string(arm_table, "arm.port"),
        baudrate=fields.integer(arm_table, "arm.baudrate", default=115200),
        timeout_s=fields.number(arm_table, "arm.timeout_s", default=5.0),
    )
    raw_devices = data.get("device")
    if not isinstance(raw_devices, list) or not raw_devices:
        raise ConfigError(f"{path}: field 'device' is missing: add at least one [[device]] table")
    devices = []
    for index, raw in enumerate(raw_devices):
        where = f"device[{index}]"
        if not isinstance(raw, dict):
            raise ConfigError(f"{path}: field '{where}' must be a table")
        role = fields.string(raw, f"{where}.role")
        if role not in ROLES:
            raise ConfigError(f"{path}: field '{where}.role' must be one of {', '.join(ROLES)}, got {role!r}")
        devices.append(
            DeviceConfig(
                role=role,
                profile=fields.string(raw, f"{where}.profile"),
                camera=fields.camera_source(raw, f"{where}.camera"),
                camera_calibration=fields.optional_path(raw, f"{where}.camera_calibration"),
                arm_calibration=fields.optional_path(raw, f"{where}.arm_calibration"),
            )
        )
    roles = [d.role for d in devices]
    if len(set(roles)) != len(roles):
        raise ConfigError(f"{path}: two [[device]] tables share a role ({', '.join(roles)})")
    if "dut" not in roles:
        raise ConfigError(f"{path}: no [[device]] with role = 'dut' (the device under test)")
    return RigFile(path, arm, tuple(devices))


class _Fields:
    """Typed access to TOML fields with messages that name the file and the field."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def _leaf(self, dotted: str) -> str:
        return dotted.rsplit(".", 1)[-1]

    def table(self, data: dict[str, Any], name: str) -> dict[str, Any]:
        value = data.get(name)
        if not isinstance(value, dict):
            raise ConfigError(f"{self.path}: table [{name}] is missing or not a table")
        return value

    def string(self, table: dict[str, Any], dotted: str) -> str:
        value = table.get(self._leaf(dotted))
        if not isinstance(value, str) or not value:
            raise ConfigError(f"{self.path}: field '{dotted}' must be a non-empty string, got {value!r}")
        return value

    def integer(self, table: dict[str, Any], dotted: str, default: int) -> int:
        value = table.get(self._leaf(dotted), default)
        if not isinstance(value, int) or isinstance(value, bool):
            raise ConfigError(f"{self.path}: field '{dotted}' must be an integer, got {value!r}")
        return value

    def number(self, table: dict[str, Any], dotted: str, default: float) -> float:
        value = table.get(self._leaf(dotted), default)
        if not isinstance(value, int | float) or isinstance(value, bool):
            raise ConfigError(f"{self.path}: field '{dotted}' must be a number, got {value!r}")
        return float(value)

    def camera_source(self, table: dict[str, Any], dotted: str) -> int | str:
        value = table.get(self._leaf(dotted))
        if isinstance(value, int) and not isinstance(value, bool) and value >= 0:
            return value
        if isinstance(value, str) and value:
            if "://" in value:
                return value
            resolved = self._resolve(value)
            if not resolved.exists():
                raise ConfigError(f"{self.path}: field '{dotted}': video file {resolved} does not exist")
            return str(resolved)
        raise ConfigError(
            f"{self.path}: field '{dotted}' must be an OpenCV index (0, 1, ...), a URL or a video file, "
            f"got {value!r}"
        )

    def optional_path(self, table: dict[str, Any], dotted: str) -> Path | None:
        value = table.get(self._leaf(dotted))
        if value is None:
            return None
        if not isinstance(value, str) or not value:
            raise ConfigError(f"{self.path}: field '{dotted}' must be a file path, got {value!r}")
        resolved = self._resolve(value)
        if not resolved.is_file():
            raise ConfigError(f"{self.path}: field '{dotted}': {resolved} does not exist")
        return resolved

    def _resolve(self, value: str) -> Path:
        candidate = Path(value)
        return candidate if candidate.is_absolute() else self.path.parent / candidate

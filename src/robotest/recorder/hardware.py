"""``--rig RIG.toml``: a real camera per device (OpenCV) and a real arm (serial driver)."""

from __future__ import annotations

from pathlib import Path

from robotest.arm.drivers.registry import open_arm
from robotest.arm.kinematics import ArmGeometry
from robotest.arm.safety import SafetyEnvelope
from robotest.camera.opencv import OpenCVCamera
from robotest.clock import WallClock
from robotest.errors import ConfigError
from robotest.perception.calibration import CameraCalibration
from robotest.recorder.armcal import ArmCalibration
from robotest.recorder.rig import Rig, Station, four_dof_links
from robotest.recorder.rigfile import DeviceConfig, load_rig_file
from robotest.schema.session import Attachment


def _station(rig_path: Path, device: DeviceConfig, profile: str) -> Station:
    if device.camera_calibration is None:
        raise ConfigError(
            f"{rig_path}: device role {device.role!r} has no camera_calibration; run "
            "`robotest calibrate camera --images DIR -o camera.yaml` and name the file in the rig file"
        )
    if device.arm_calibration is None:
        raise ConfigError(
            f"{rig_path}: device role {device.role!r} has no arm_calibration; run `robotest calibrate arm` "
            "with this rig and name the file in the rig file"
        )
    calibration = CameraCalibration.load(device.camera_calibration)
    arm_calibration = ArmCalibration.load(device.arm_calibration)
    camera = OpenCVCamera(device.camera, resolution=calibration.image_size)
    return Station(
        device.role,
        profile,
        camera,
        calibration,
        arm_calibration.screen_map,
        f"file:{device.arm_calibration.name}",
    )


def open_hardware_rig(rig_path: Path, device_profile: str, reference_profile: str | None) -> Rig:
    """Open the cameras and the arm a rig file describes; the profiles given on the command line name the
    devices (they must match the rig file's, so a log never claims a device it did not test)."""
    rig_file = load_rig_file(rig_path)
    wanted = {"dut": device_profile} | ({"ref": reference_profile} if reference_profile else {})
    stations: dict[str, Station] = {}
    try:
        for role, profile in wanted.items():
            device = rig_file.device(role)
            if device.profile != profile:
                raise ConfigError(
                    f"{rig_path}: device role {role!r} is {device.profile!r} in the rig file but "
                    f"{profile!r} was asked for; fix one of them"
                )
            stations[role] = _station(rig_path, device, profile)
        arm = open_arm(
            rig_file.arm.driver,
            port=rig_file.arm.port,
            baudrate=rig_file.arm.baudrate,
            reply_timeout_s=rig_file.arm.timeout_s,
        )
    except BaseException:
        for station in stations.values():
            station.camera.close()
        raise

    envelope = SafetyEnvelope(devices=tuple(station.surface for station in stations.values()))
    attachments = [Attachment(f"rig/{rig_path.name}", rig_path.read_bytes(), "application/toml")]
    for role, device in ((r, rig_file.device(r)) for r in stations):
        for name, path in (("camera", device.camera_calibration), ("arm", device.arm_calibration)):
            if path is not None:
                attachments.append(Attachment(f"calibration/{role}_{name}{path.suffix}", path.read_bytes()))
    geometry = getattr(getattr(arm, "config", None), "geometry", None)
    links = four_dof_links(geometry if isinstance(geometry, ArmGeometry) else ArmGeometry())
    rig = Rig("hardware", WallClock(), arm, stations, envelope, str(rig_path), links, attachments=attachments)
    rig._closers.extend([station.camera.close for station in stations.values()])
    rig._closers.append(arm.close)
    return rig

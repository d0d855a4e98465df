"""Firmware emulators by the driver name they answer to."""

from __future__ import annotations

from robotest.arm.emulators.dexarm import DexArmEmulator
from robotest.arm.emulators.dobot import DobotEmulator
from robotest.arm.emulators.pty_port import PtyEmulator
from robotest.arm.emulators.uarm import UArmEmulator
from robotest.errors import ConfigError

EMULATORS: dict[str, type[PtyEmulator]] = {
    "uarm": UArmEmulator,
    "dexarm": DexArmEmulator,
    "dobot": DobotEmulator,
}


def open_emulator(name: str, time_scale: float = 1.0) -> PtyEmulator:
    """Create (not yet started) the emulator for driver ``name``."""
    cls = EMULATORS.get(name)
    if cls is None:
        raise ConfigError(f"no emulator for {name!r}; emulated firmwares: {', '.join(sorted(EMULATORS))}")
    return cls(time_scale=time_scale)

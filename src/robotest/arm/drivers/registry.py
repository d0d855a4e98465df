"""Arm drivers by name: ``open_arm("uarm", port="/dev/ttyACM0")``.

Each factory takes keyword settings (those of its config class) and returns an open
:class:`~robotest.arm.base.Arm`. A user can add a backend with :func:`register_driver`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from robotest.arm.base import Arm
from robotest.arm.drivers.dexarm import DexArmConfig, DexArmDriver
from robotest.arm.drivers.dobot import DobotConfig, DobotDriver
from robotest.arm.drivers.sim import GantryArm, SimArm
from robotest.arm.drivers.uarm import UArmConfig, UArmDriver
from robotest.clock import SimClock
from robotest.errors import ConfigError

ArmFactory = Callable[..., Arm]


def _sim(**settings: Any) -> Arm:
    clock = settings.pop("clock", None)
    return SimArm(clock if clock is not None else SimClock(), **settings)


def _gantry_sim(**settings: Any) -> Arm:
    clock = settings.pop("clock", None)
    return GantryArm(clock if clock is not None else SimClock(), **settings)


def _uarm(**settings: Any) -> Arm:
    clock = settings.pop("clock", None)
    return UArmDriver(UArmConfig(**settings), clock)


def _dexarm(**settings: Any) -> Arm:
    clock = settings.pop("clock", None)
    return DexArmDriver(DexArmConfig(**settings), clock)


def _dobot(**settings: Any) -> Arm:
    clock = settings.pop("clock", None)
    return DobotDriver(DobotConfig(**settings), clock)


_DRIVERS: dict[str, ArmFactory] = {
    "sim": _sim,
    "gantry-sim": _gantry_sim,
    "uarm": _uarm,
    "dexarm": _dexarm,
    "dobot": _dobot,
}


def driver_names() -> list[str]:
    return sorted(_DRIVERS)


def register_driver(name: str, factory: ArmFactory) -> None:
    """Add a backend; a name already taken is a ConfigError (pick another, or unregister it first)."""
    if name in _DRIVERS:
        raise ConfigError(f"an arm driver named {name!r} is already registered")
    _DRIVERS[name] = factory


def unregister_driver(name: str) -> None:
    _DRIVERS.pop(name, None)


def open_arm(name: str, **settings: Any) -> Arm:
    """Open the arm driver ``name`` with its settings (e.g. ``port=``, ``clock=``)."""
    factory = _DRIVERS.get(name)
    if factory is None:
        raise ConfigError(f"unknown arm driver {name!r}; known drivers: {', '.join(driver_names())}")
    try:
        return factory(**settings)
    except TypeError as err:
        raise ConfigError(f"arm driver {name!r}: bad settings {sorted(settings)}: {err}") from err

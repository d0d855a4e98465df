"""Device backends: what runs on a simulated device's panel, chosen by name.

A backend is a factory ``(profile, app_arg, theme, seed, start_ns) -> SimPanel``. Two are built in:

- ``"app"``: :class:`~robotest.sim.device.SimDevice` running a bundled app or an app spec file;
- ``"web"``: :class:`~robotest.sim.web.WebDevice`, a real web app in headless Chromium
  (``--app url:http://host:port/page``; any ``url:…`` or http(s)/file URL picks it).

A user plugs in any other off-screen GUI (Qt offscreen, an LVGL framebuffer) with
``--device-backend my.module:Factory``: a callable with the factory signature returning a SimPanel.
Panels that also offer ``coverage()``, ``crash_log()``, ``inject_touch_event()`` and
``inject_swipe()`` (like the built-in ones) are used as they are; a bare SimPanel is wrapped so
the Monkey baseline's injections become touch samples and it reports no coverage (0 of 0).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from robotest.errors import ConfigError
from robotest.sim.apps import Coverage, load_app
from robotest.sim.apps.spec import Gesture
from robotest.sim.gestures import LONG_PRESS_NS, swipe_trace
from robotest.sim.panel import PanelGeometry, PanelTruth, SimPanel
from robotest.sim.profiles import DeviceProfile

DeviceFactory = Callable[[DeviceProfile, str, str, int, int], SimPanel]
TAP_NS = 60_000_000  # stylus contact of a synthesized tap
DOUBLE_GAP_NS = 120_000_000  # lift between the taps of a synthesized double tap


@runtime_checkable
class RigDevice(SimPanel, Protocol):
    """A SimPanel plus what the rig's evaluation side and the Monkey baseline need of it."""

    def coverage(self) -> Coverage: ...

    def crash_log(self) -> list[str]: ...

    def inject_touch_event(
        self, kind: Gesture, x_px: float, y_px: float, at_ns: int | None = None
    ) -> None: ...

    def inject_swipe(
        self,
        start_px: tuple[float, float],
        end_px: tuple[float, float],
        *,
        duration_ns: int = 300_000_000,
        at_ns: int | None = None,
    ) -> None: ...


def _app_backend(profile: DeviceProfile, app_arg: str, theme: str, seed: int, start_ns: int) -> SimPanel:
    from robotest.sim.device import SimDevice

    return SimDevice(profile, load_app(app_arg), theme=theme, seed=seed, start_ns=start_ns)


def _web_backend(profile: DeviceProfile, app_arg: str, theme: str, seed: int, start_ns: int) -> SimPanel:
    from robotest.sim.web import WebDevice

    return WebDevice(profile, app_arg, seed, start_ns, theme=theme)


_BACKENDS: dict[str, DeviceFactory] = {"app": _app_backend, "web": _web_backend}


def register_backend(name: str, factory: DeviceFactory) -> None:
    """Make ``factory`` available as ``--device-backend name`` (names are unique)."""
    if not name or ":" in name:
        raise ConfigError(f"device backend name {name!r} must be non-empty and contain no ':'")
    if name in _BACKENDS:
        raise ConfigError(f"device backend {name!r} is already registered; pick another name")
    _BACKENDS[name] = factory


def backend_names() -> tuple[str, ...]:
    return tuple(sorted(_BACKENDS))


def load_factory(spec: str) -> DeviceFactory:
    """``my.module:Factory`` → the callable ``Factory`` of the importable module ``my.module``."""
    module_name, sep, attr = spec.partition(":")
    if not sep or not module_name or not attr:
        raise ConfigError(
            f"--device-backend {spec!r} must be a registered name ({', '.join(backend_names())}) "
            "or 'module.path:Factory'"
        )
    try:
        module = importlib.import_module(module_name)
    except ImportError as err:
        raise ConfigError(
            f"--device-backend {spec!r}: module {module_name!r} cannot be imported ({err}); "
            "check it is installed or on PYTHONPATH"
        ) from err
    factory = module
    for part in attr.split("."):
        if not hasattr(factory, part):
            raise ConfigError(f"--device-backend {spec!r}: module {module_name!r} has no {attr!r}")
        factory = getattr(factory, part)
    if not callable(factory):
        raise ConfigError(f"--device-backend {spec!r}: {attr!r} is not callable")
    return factory


def resolve_backend(app_arg: str, device_backend: str | None = None) -> DeviceFactory:
    """The factory for ``--app app_arg`` and an optional ``--device-backend``: a registered name, a
    ``module:Factory`` plug-in, or (None) ``"web"`` for a URL and ``"app"`` otherwise."""
    from robotest.sim.web import is_web_app_arg

    if device_backend is None:
        return _BACKENDS["web" if is_web_app_arg(app_arg) else "app"]
    if device_backend in _BACKENDS:
        return _BACKENDS[device_backend]
    return load_factory(device_backend)


def make_device(
    factory: DeviceFactory, profile: DeviceProfile, app_arg: str, theme: str, seed: int, start_ns: int
) -> RigDevice:
    """Run ``factory`` and check what it built; a bare SimPanel gets the rig-side extras."""
    panel = factory(profile, app_arg, theme, seed, start_ns)
    for attr in ("geometry", "advance_to", "render", "touch", "truth"):
        if not hasattr(panel, attr):
            raise ConfigError(
                f"device backend {factory!r} returned {type(panel).__name__}, which lacks SimPanel.{attr}"
            )
    if panel.geometry != profile.geometry:
        raise ConfigError(
            f"device backend {factory!r} built a panel with geometry {panel.geometry}, but profile "
            f"{profile.name!r} says {profile.geometry}; build it from the profile it is given"
        )
    if isinstance(panel, RigDevice):
        return panel
    return PanelOnly(panel)


class PanelOnly:
    """A bare SimPanel made a RigDevice: injected gestures become touch samples at the panel, and it
    reports no coverage (0 of 0: nothing measured) and no crashes."""

    def __init__(self, panel: SimPanel) -> None:
        self.panel = panel
        self._now = 0

    @property
    def geometry(self) -> PanelGeometry:
        return self.panel.geometry

    def advance_to(self, now_ns: int) -> None:
        self._now = max(self._now, now_ns)
        self.panel.advance_to(now_ns)

    def render(self) -> NDArray[np.uint8]:
        return self.panel.render()

    def touch(self, stamp_ns: int, x_px: float, y_px: float, down: bool) -> None:
        self._now = max(self._now, stamp_ns)
        self.panel.touch(stamp_ns, x_px, y_px, down)

    def truth(self) -> PanelTruth:
        return self.panel.truth()

    def coverage(self) -> Coverage:
        return Coverage(0, 0, 0, 0, frozenset())

    def crash_log(self) -> list[str]:
        return []

    def close(self) -> None:
        close = getattr(self.panel, "close", None)
        if callable(close):
            close()

    def inject_touch_event(self, kind: Gesture, x_px: float, y_px: float, at_ns: int | None = None) -> None:
        t = self._now if at_ns is None else at_ns
        hold = LONG_PRESS_NS + TAP_NS if kind == "long" else TAP_NS
        for _ in range(2 if kind == "double" else 1):
            self.touch(t, x_px, y_px, True)
            if kind == "long":
                self.advance_to(t + LONG_PRESS_NS)
            self.touch(t + hold, x_px, y_px, False)
            t += hold + DOUBLE_GAP_NS

    def inject_swipe(
        self,
        start_px: tuple[float, float],
        end_px: tuple[float, float],
        *,
        duration_ns: int = 300_000_000,
        at_ns: int | None = None,
    ) -> None:
        t0 = self._now if at_ns is None else at_ns
        for stamp, x, y, down in swipe_trace(start_px, end_px, t0, duration_ns):
            self.touch(stamp, x, y, down)

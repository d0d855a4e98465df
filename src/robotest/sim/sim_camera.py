"""A :class:`~robotest.camera.base.Camera` backed by the simulated world.

It returns photos and nothing else: the device, its truth and the scene stay private to the world
(non-intrusive rule). Each capture takes modelled time: the session clock advances by the exposure,
and the photo shows the scene at mid-exposure, which is also its stamp.
"""

from __future__ import annotations

from robotest.camera.base import Camera, Frame
from robotest.errors import CameraError
from robotest.sim.camera_model import decode_photo
from robotest.sim.world import SimWorld

DEFAULT_EXPOSURE_NS = 33_333_333  # a 30 fps webcam


class SimCamera(Camera):
    """The webcam of one station (``role``) of a :class:`SimWorld`."""

    def __init__(
        self, world: SimWorld, role: str, exposure_ns: int = DEFAULT_EXPOSURE_NS, name: str | None = None
    ) -> None:
        if role not in world.roles:
            raise CameraError(f"SimCamera: no station for role {role!r}; the world has {list(world.roles)}")
        if not 0 < exposure_ns <= 1_000_000_000:
            raise CameraError(f"SimCamera: exposure_ns must be in (0, 1 s], got {exposure_ns}")
        self.name = name or f"sim-{role}"
        self._world = world
        self._role = role
        self._exposure_ns = exposure_ns
        self._closed = False

    @property
    def resolution(self) -> tuple[int, int]:
        return self._world.layout.stations[self._role].intrinsics.resolution

    def capture(self) -> Frame:
        if self._closed:
            raise CameraError(f"camera {self.name!r} is closed; open a new SimCamera to take photos")
        clock = self._world.clock
        mid = clock.now_ns() + self._exposure_ns // 2
        encoded = self._world.photograph(self._role, mid)
        clock.advance_ns(self._exposure_ns)
        return Frame(image=decode_photo(encoded), stamp_ns=mid, encoded=encoded)

    def close(self) -> None:
        self._closed = True

"""Cameras: the :class:`Camera` interface and its backends, registered by name."""

from robotest.camera.base import Camera, Frame

__all__ = ["Camera", "Frame"]

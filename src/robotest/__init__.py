"""robotest: non-intrusive GUI exploration testing with a camera and a robotic arm."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("robotest")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0.0.0+source"

__all__ = ["__version__"]

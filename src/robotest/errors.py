"""One error type per subsystem, all under :class:`RobotestError`.

Messages say what was wrong, where (file, field, port, topic) and what to do about it. Lower-level
errors are converted with ``raise X(...) from err`` so the cause stays inspectable. The CLI prints a
``RobotestError`` as one line and exits 1; anything else is a bug.
"""


class RobotestError(Exception):
    """Base of every error robotest raises on purpose."""


class LogFormatError(RobotestError):
    """A session log (MCAP) is unreadable, truncated, foreign or of an unsupported schema version."""


class SchemaError(RobotestError):
    """A message does not fit its schema (wrong field, type or value) or does not (de)serialize."""


class ConfigError(RobotestError):
    """A configuration value or file (rig file, device profile, parameters) is missing or malformed."""


class AppSpecError(ConfigError):
    """A declarative app spec is malformed: the message names the file, the field and what was expected."""


class DeviceError(RobotestError):
    """A device (simulated or real) cannot do what was asked."""


class CameraError(RobotestError):
    """A camera cannot be opened or stopped delivering frames."""


class ArmError(RobotestError):
    """The arm cannot reach or perform a motion (unreachable target, joint limit)."""


class SafetyError(ArmError):
    """A motion would leave the safety envelope; it was refused before anything moved."""


class DriverError(ArmError):
    """An arm driver failed to talk to its controller (timeout, garbage, error code, vanished port)."""


class PerceptionError(RobotestError):
    """An image or calibration cannot be used by perception (wrong size, dtype, engine failure)."""


class CalibrationError(PerceptionError):
    """A calibration could not be computed or does not fit (too few views, bad residual, other size)."""


class ExploreError(RobotestError):
    """An exploration strategy is unknown or cannot continue."""


class RecorderError(RobotestError):
    """The recorder loop cannot start or continue."""


class AnalyzerError(RobotestError):
    """Offline analysis, reporting or export failed."""


class ReplayError(RobotestError):
    """A session cannot be replayed or two sessions cannot be diffed."""


class DatasetError(RobotestError):
    """A dataset directory or manifest is missing, malformed or inconsistent."""

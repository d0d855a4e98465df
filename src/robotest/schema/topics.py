"""Topic names of a session log, and the message type each one carries.

Per-device topics live under ``/<role>/`` (``dut``: the device under test; ``ref``: the reference
device of a compatibility run). Simulator truth lives only under ``/sim/<role>/``: it is for
evaluation, and nothing in perception, exploration or bug detection may read it (see
:func:`is_sim`).
"""

from __future__ import annotations

import re

from robotest.errors import SchemaError

ROLE_DUT = "dut"
ROLE_REF = "ref"
ROLES = (ROLE_DUT, ROLE_REF)

OPERATION = "/explore/operation"
ARM_COMMAND = "/arm/command"
ARM_JOINT_STATES = "/arm/joint_states"
EVENTS = "/events"
ROSOUT = "/rosout"

SIM_PREFIX = "/sim/"

# A role is one ROS name token, so every derived topic is a valid ROS 2 topic name.
_ROLE_PATTERN = re.compile(r"[a-z][a-z0-9_]*")


def _role(role: str) -> str:
    if not _ROLE_PATTERN.fullmatch(role) or role == "sim":
        raise SchemaError(
            f"device role {role!r} is not a valid topic name token: use lowercase letters, digits and "
            f"'_', starting with a letter, not 'sim' (e.g. {ROLE_DUT!r} or {ROLE_REF!r})"
        )
    return role


def camera_image(role: str) -> str:
    """JPEG photos of the device's screen (``sensor_msgs/msg/CompressedImage``)."""
    return f"/{_role(role)}/camera/image/compressed"


def camera_info(role: str) -> str:
    """Intrinsics of the camera looking at the device (``sensor_msgs/msg/CameraInfo``)."""
    return f"/{_role(role)}/camera/camera_info"


def screen(role: str) -> str:
    """Where the screen is in each photo (``robotest_msgs/msg/ScreenDetection``)."""
    return f"/{_role(role)}/perception/screen"


def widgets(role: str) -> str:
    """Widgets found on each rectified screen (``robotest_msgs/msg/WidgetArray``)."""
    return f"/{_role(role)}/perception/widgets"


def step(role: str) -> str:
    """What each operation did on the device (``robotest_msgs/msg/StepResult``)."""
    return f"/{_role(role)}/step"


def sim_truth(role: str) -> str:
    """Simulator truth after each step (``robotest_msgs/msg/SimTruth``); evaluation only."""
    return f"{SIM_PREFIX}{_role(role)}/truth"


def sim_touch(role: str) -> str:
    """Touch samples of the simulated panel (``robotest_msgs/msg/TouchSample``); evaluation only."""
    return f"{SIM_PREFIX}{_role(role)}/touch"


def is_sim(topic: str) -> bool:
    """Whether ``topic`` carries simulator truth, which only evaluation may read."""
    return topic.startswith(SIM_PREFIX)


_GLOBAL_TYPES = {
    OPERATION: "robotest_msgs/msg/Operation",
    ARM_COMMAND: "robotest_msgs/msg/ArmCommand",
    ARM_JOINT_STATES: "sensor_msgs/msg/JointState",
    EVENTS: "robotest_msgs/msg/Event",
    ROSOUT: "rcl_interfaces/msg/Log",
}

_ROLE_TYPES = {
    "camera/image/compressed": "sensor_msgs/msg/CompressedImage",
    "camera/camera_info": "sensor_msgs/msg/CameraInfo",
    "perception/screen": "robotest_msgs/msg/ScreenDetection",
    "perception/widgets": "robotest_msgs/msg/WidgetArray",
    "step": "robotest_msgs/msg/StepResult",
}

_SIM_TYPES = {
    "truth": "robotest_msgs/msg/SimTruth",
    "touch": "robotest_msgs/msg/TouchSample",
}

_PER_ROLE = re.compile(r"/(?P<sim>sim/)?(?P<role>[a-z][a-z0-9_]*)/(?P<rest>.+)")


def role_of(topic: str) -> str | None:
    """The device role a per-device topic belongs to, ``None`` for global or unknown topics."""
    match = _PER_ROLE.fullmatch(topic)
    if match is None:
        return None
    table = _SIM_TYPES if match["sim"] else _ROLE_TYPES
    return match["role"] if match["rest"] in table else None


def expected_type(topic: str) -> str | None:
    """The ROS 2 message type a known topic carries, ``None`` for a topic robotest does not define."""
    if topic in _GLOBAL_TYPES:
        return _GLOBAL_TYPES[topic]
    match = _PER_ROLE.fullmatch(topic)
    if match is None:
        return None
    table = _SIM_TYPES if match["sim"] else _ROLE_TYPES
    return table.get(match["rest"])

import pytest

from robotest.errors import SchemaError
from robotest.schema import topics


def test_per_device_topics_follow_the_documented_names() -> None:
    assert topics.camera_image(topics.ROLE_DUT) == "/dut/camera/image/compressed"
    assert topics.camera_info(topics.ROLE_REF) == "/ref/camera/camera_info"
    assert topics.screen("dut") == "/dut/perception/screen"
    assert topics.widgets("dut") == "/dut/perception/widgets"
    assert topics.step("ref") == "/ref/step"
    assert topics.sim_truth("dut") == "/sim/dut/truth"
    assert topics.sim_touch("ref") == "/sim/ref/touch"


def test_only_sim_topics_count_as_simulator_truth() -> None:
    assert topics.is_sim(topics.sim_truth("dut"))
    assert topics.is_sim(topics.sim_touch("ref"))
    for topic in (
        topics.camera_image("dut"),
        topics.OPERATION,
        topics.EVENTS,
        topics.ROSOUT,
        topics.step("ref"),
    ):
        assert not topics.is_sim(topic)


def test_expected_types_and_roles_of_known_topics() -> None:
    assert topics.expected_type(topics.camera_image("dut")) == "sensor_msgs/msg/CompressedImage"
    assert topics.expected_type(topics.OPERATION) == "robotest_msgs/msg/Operation"
    assert topics.expected_type(topics.sim_truth("ref")) == "robotest_msgs/msg/SimTruth"
    assert topics.expected_type("/dut/unknown") is None
    assert topics.expected_type("/custom") is None
    assert topics.role_of(topics.widgets("ref")) == "ref"
    assert topics.role_of(topics.sim_touch("dut")) == "dut"
    assert topics.role_of(topics.OPERATION) is None


@pytest.mark.parametrize("role", ["", "Dut", "du t", "1dut", "sim", "dut/x"])
def test_invalid_roles_are_refused_with_the_rule(role: str) -> None:
    with pytest.raises(SchemaError, match="lowercase letters"):
        topics.camera_image(role)

"""A node that never receives a measurement says so once, with what its graph shows
(actuator_sim.ros.main.SilentInput): a DDS match without data told from no discovery."""

from __future__ import annotations

from actuator_sim.ros.main import SilentInput


class _Node:
    def __init__(self, publishers: int) -> None:
        self.publishers, self.warnings = publishers, []

    def count_publishers(self, topic: str) -> int:
        return self.publishers

    def get_logger(self):
        return self

    def warning(self, text: str) -> None:
        self.warnings.append(text)


def test_no_frame_after_the_wait_is_said_once_with_the_publishers_seen():
    node = _Node(publishers=1)
    silent = SilentInput(node, "/actuator/measurements", after=0.0)
    silent.check(0)
    silent.check(0)
    assert len(node.warnings) == 1
    assert "the graph shows 1 publisher(s) of /actuator/measurements" in node.warnings[0]
    assert "discovered, no data" in node.warnings[0]


def test_a_node_that_takes_frames_or_waits_says_nothing():
    node = _Node(publishers=0)
    SilentInput(node, "/actuator/measurements", after=0.0).check(5)
    SilentInput(node, "/actuator/measurements", after=60.0).check(0)
    assert node.warnings == []
    SilentInput(node, "/actuator/measurements", after=0.0).check(0)
    assert "none discovered" in node.warnings[0]

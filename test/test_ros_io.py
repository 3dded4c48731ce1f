"""ros_io.spin_node: a SIGINT that pybind11 turns into a RuntimeError inside take_message is a clean stop."""
from __future__ import annotations

import random

import pytest
import rclpy

from nao_walk.nodes import ros_io

PYBIND11_TEXT = ('Unable to convert function return value to a Python type! The signature was\n'
                 '\t(self: rclpy._rclpy_pybind11.Subscription, arg0: object, arg1: bool) -> object')


@pytest.fixture
def local_ros(monkeypatch):
    monkeypatch.setenv('ROS_DOMAIN_ID', str(random.randint(1, 100)))
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    yield
    if rclpy.ok():
        rclpy.shutdown()


def _spin_raising(exc: BaseException, monkeypatch) -> tuple[list, object]:
    nodes = []

    def spin(node, *a, **k):
        raise exc
    monkeypatch.setattr(rclpy, 'spin', spin)

    def factory():
        nodes.append(rclpy.create_node('spin_probe'))
        return nodes[-1]
    return nodes, lambda: ros_io.spin_node(factory, [])


def test_interrupt_inside_take_message_exits_0_and_cleans_up(local_ros, monkeypatch):
    nodes, run = _spin_raising(RuntimeError(PYBIND11_TEXT), monkeypatch)
    assert run() == 0
    assert not rclpy.ok()                                   # context shut down
    with pytest.raises(Exception):
        nodes[0].get_name()                                 # node destroyed


def test_other_runtime_errors_still_fail(local_ros, monkeypatch):
    _, run = _spin_raising(RuntimeError('a real bug'), monkeypatch)
    with pytest.raises(RuntimeError, match='a real bug'):
        run()

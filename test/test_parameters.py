"""Run-time parameter changes are refused with a reason, through the real parameter service."""
from __future__ import annotations

import os
import random

import pytest

rclpy = pytest.importorskip('rclpy')
from rclpy.parameter import Parameter                      # noqa: E402
from rclpy.parameter_client import AsyncParameterClient   # noqa: E402

from nao_walk.nodes.walking_engine_node import WalkingEngineNode   # noqa: E402


@pytest.fixture
def engine_and_client():
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=random.randint(120, 220))
    engine = WalkingEngineNode(context=context, parameter_overrides=[
        Parameter('use_sim_time', value=True)])
    user = rclpy.create_node('param_user', context=context)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(engine)
    executor.add_node(user)
    client = AsyncParameterClient(user, 'walking_engine')
    try:
        yield engine, client, executor
    finally:
        executor.shutdown()
        engine.destroy_node()
        user.destroy_node()
        rclpy.shutdown(context=context)


def _set(client, executor, *params):
    assert client.wait_for_services(timeout_sec=20.0)
    future = client.set_parameters(list(params))
    executor.spin_until_future_complete(future, timeout_sec=20.0)
    assert future.done()
    return future.result().results


def test_a_walking_parameter_set_live_is_refused_with_a_reason(engine_and_client):
    engine, client, executor = engine_and_client
    before = engine.get_parameter('gait.max_forward_speed_mps').value
    (result,) = _set(client, executor, Parameter('gait.max_forward_speed_mps', value=before + 0.1))
    assert not result.successful
    assert 'gait.max_forward_speed_mps' in result.reason and 'restart' in result.reason
    assert engine.get_parameter('gait.max_forward_speed_mps').value == before


def test_use_sim_time_cannot_be_switched_off_mid_walk(engine_and_client):
    engine, client, executor = engine_and_client
    (result,) = _set(client, executor, Parameter('use_sim_time', value=False))
    assert not result.successful and 'use_sim_time' in result.reason
    assert engine.get_parameter('use_sim_time').value is True
    assert engine.get_clock().ros_time_is_active

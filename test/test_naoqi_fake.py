"""fake_naoqi: a qi session whose DCM and ALMemory behave like the robot's (layouts, modes,
errors), backed by the MuJoCo NAO; NaoqiLink errors for a missing NAOqi or service."""
from __future__ import annotations

import numpy as np
import pytest

from nao_walk.description.robot_model import JOINT_NAMES
from nao_sim_bridge.dcm_engine import Channel
from nao_sim_bridge.naoqi import protocol as nq
from nao_sim_bridge.naoqi.bridge_node import NaoqiLink, NaoqiLinkError
from nao_sim_bridge.naoqi.fake import FakeNaoqi


@pytest.fixture(scope='module')
def fake():
    f = FakeNaoqi('tcp://127.0.0.1:0')
    f.start()
    yield f
    f.stop()


@pytest.fixture(scope='module')
def link(fake):
    lk = NaoqiLink(fake.url)
    lk.connect()
    yield lk
    lk.close()


def test_sample_keys_and_time(fake, link):
    values = link.memory.getListData(list(nq.SENSOR_KEYS))
    s = nq.decode_sample(values)
    assert s['time_s'] * 1e3 >= 100_000                  # DCM time, not sim time
    assert s['joint_position'].shape == (26,) and s['fsr'].shape == (8,)
    assert 20.0 < s['fsr'].sum() < 60.0                  # the standing robot's weight [N]
    t1 = link.dcm.getTime(0)
    assert abs(t1 - s['time_s'] * 1e3) < 2000


def test_timed_command_moves_the_joint_through_the_dcm(fake, link):
    key = nq.actuator_key('HeadYaw', Channel.POSITION)
    link.dcm.createAlias(['test_head', [key]])
    t = link.dcm.getTime(0)
    link.dcm.setAlias(['test_head', 'ClearAll', 'time-separate', 0, [t + 100, t + 300],
                       [[0.2, 0.4]]])
    i = JOINT_NAMES.index('HeadYaw')
    deadline = t + 800
    q = 0.0
    while link.dcm.getTime(0) < deadline:
        q = nq.decode_sample(link.memory.getListData(list(nq.SENSOR_KEYS)))['joint_position'][i]
    assert q == pytest.approx(0.4, abs=0.03)
    link.dcm.setAlias(['test_head', 'ClearAll', 'time-mixed', [[[0.0, link.dcm.getTime(0) + 50]]]])


@pytest.mark.parametrize('arg, message', [
    (['no_alias', 'ClearAll', 'time-separate', 0, [1], [[0.0]]], 'unknown alias'),
    (['test_head', 'Replace', 'time-separate', 0, [1], [[0.0]]], 'unknown mode'),
    (['test_head', 'ClearAll', 'time-separate', 0, [1, 2], [[0.0]]], 'needs 2 values'),
    (['test_head', 'ClearAll', 'time-separate', 0, [1], [[0.0], [1.0]]], '2 value lists for 1'),
    (['test_head', 'ClearAll', 'time-warp', [[0.0]]], 'unknown command type'),
    ('setAlias please', 'expects'),
])
def test_malformed_set_alias_is_refused(fake, link, arg, message):
    link.dcm.createAlias(['test_head', [nq.actuator_key('HeadYaw', Channel.POSITION)]])
    with pytest.raises(RuntimeError, match=message):
        link.dcm.setAlias(arg)


def test_malformed_memory_and_alias_requests_are_refused(link):
    with pytest.raises(RuntimeError, match='unknown keys'):
        link.memory.getListData(['Device/SubDeviceList/Nose/Position/Sensor/Value'])
    with pytest.raises(RuntimeError, match='unknown actuator key'):
        link.dcm.createAlias(['bad', ['Device/SubDeviceList/RHipYawPitch/Position/Actuator/Value']])
    with pytest.raises(RuntimeError, match='mixes Position and Hardness'):
        link.dcm.createAlias(['bad', [nq.actuator_key('HeadYaw', Channel.POSITION),
                                      nq.actuator_key('HeadYaw', Channel.STIFFNESS)]])


def test_missing_naoqi_and_missing_service_are_clear_errors():
    import qi
    with pytest.raises(NaoqiLinkError, match='cannot connect'):
        NaoqiLink('tcp://127.0.0.1:1').connect()
    s = qi.Session()
    s.listenStandalone('tcp://127.0.0.1:0')
    try:
        with pytest.raises(NaoqiLinkError, match="Cannot find service 'DCM'"):
            NaoqiLink(s.endpoints()[0]).connect()
    finally:
        s.close()

"""nao_scenario --bridge: the fake + bridge pair replaces sim_bridge, with a shared link."""
from __future__ import annotations

from pathlib import Path

from nao_walk.scenario import launch, spec
from nao_walk.scenario.cli import parse_args


def test_bridge_choice_replaces_sim_bridge():
    sc = spec.load_scenario('demo')
    names = [e.name for e in launch.select_nodes(sc, bridge='lola')]
    assert names[:2] == ['fake_lola', 'lola_bridge'] and 'sim_bridge' not in names
    assert [e.name for e in launch.select_nodes(sc)][0] == 'sim_bridge'
    assert parse_args(['demo', '--bridge', 'naoqi']).bridge == 'naoqi'


def test_fake_and_bridge_share_the_link_and_lockstep():
    sc = spec.load_scenario('demo')
    run = Path('/tmp/runs/20260101T000000Z_demo')
    fake, bridge = launch.select_nodes(sc, bridge='lola')[:2]
    pf, pb = (launch.node_parameters(e, sc, run) for e in (fake, bridge))
    assert pf['socket_path'] == pb['socket_path'] and len(pf['socket_path']) < 100
    assert pf['pace'] == 'lockstep' and pf['start_on_request'] and pb['publish_clock']
    fake, bridge = launch.select_nodes(sc, bridge='naoqi')[:2]
    pf, pb = (launch.node_parameters(e, sc, run) for e in (fake, bridge))
    assert pf['url'] == pb['url'] and pf['url'].startswith('tcp://127.0.0.1:')
    assert 'socket_path' not in pb

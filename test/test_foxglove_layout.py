"""config/foxglove_layout.json: valid Foxglove layout whose panels read topics and fields the bags really have."""
from __future__ import annotations

import json
import re
from pathlib import Path

from nao_walk.interfaces import topics as W
from nao_walk.interfaces.records import LipmRecord

LAYOUT = Path(__file__).resolve().parents[1] / 'config' / 'foxglove_layout.json'


def _panels(node) -> list[str]:
    if isinstance(node, str):
        return [node]
    return _panels(node['first']) + _panels(node['second'])


def test_layout_panels_and_message_paths():
    doc = json.loads(LAYOUT.read_text())
    cfg = doc['configById']
    assert sorted(_panels(doc['layout'])) == sorted(cfg)                # every panel placed, none dangling
    three_d = cfg['3D!nao']
    assert three_d['followTf'] == 'base_link'
    assert three_d['layers']['urdf']['topic'] == '/robot_description'  # the URDF the logger writes
    paths = [p['value'] for k, c in cfg.items() if k.startswith(('Plot!', 'StateTransitions!')) for p in c['paths']]
    known = set(W.TOPIC_TYPES)
    for path in paths:
        topic = path.split('.')[0]
        assert topic in known, path
        m = re.fullmatch(r'/walk/lipm\.position\[(\d+)\]', path)
        if m:                                                          # a record: JointState name/position
            assert int(m.group(1)) < len(LipmRecord.names())
    origin_y = LipmRecord.names().index('origin_y')
    assert f'/walk/lipm.position[{origin_y}]' in paths                 # Fig. 8.4's pendulum origin
    for c in cfg.values():
        if 'yAxisLabel' in c:
            assert c['title'].endswith(']') or '[' in c['title']           # units in every plot title

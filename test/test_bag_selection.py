"""Topic globs (nao_logger.selection) and field paths (nao_logger.fields)."""
from __future__ import annotations

import pytest

from nao_logger import fields as F
from nao_walk.interfaces.records import LipmRecord
from nao_logger.selection import SelectionError, TopicSelection, split_patterns
from nao_logger.synthetic import sample_messages

TOPICS = ['/clock', '/joint_states', '/imu', '/sim/ground_truth/torso', '/sim/ground_truth/com', '/sim/push',
          '/walk/lipm', '/rosout', '/parameter_events']


def test_globs_include_exclude():
    sel = TopicSelection.from_lists(['/sim/*', 'imu'], ['*/com'])
    assert sel.filter(TOPICS) == ['/imu', '/sim/ground_truth/torso', '/sim/push']
    assert TopicSelection.from_lists(None, ['/rosout', '/parameter_events']).filter(TOPICS) == TOPICS[:7]
    assert TopicSelection.from_lists(['/walk/l?pm']).filter(TOPICS) == ['/walk/lipm']
    assert split_patterns('/a, /b /c') == ['/a', '/b', '/c'] and split_patterns(['/a,/b']) == ['/a', '/b']


def test_require_reports_unmatched_pattern():
    with pytest.raises(SelectionError, match="no topic matches '/nope'"):
        TopicSelection.from_lists(['/imu', '/nope']).require(TOPICS)
    assert TopicSelection.from_lists([' ', '']).include == ('*',)      # blank patterns = record all
    with pytest.raises(SelectionError, match='empty topic pattern'):
        TopicSelection.from_lists(['/imu']).matches('/imu') and normalize_pattern('  ')


def normalize_pattern(p):
    from nao_logger.selection import normalize_pattern as norm
    return norm(p)


def test_field_paths_resolve_by_name_index_and_layout():
    s = {k: m for k, (_, m) in sample_messages().items()}
    assert F.resolve(s['/imu'], F.parse('/imu.angular_velocity.y')) == pytest.approx(-0.2)
    assert F.resolve(s['/joint_states'], F.parse('/joint_states.position[RKneePitch]')) == pytest.approx(0.6)
    assert F.resolve(s['/joint_states'], F.parse('joint_states.effort[0]')) == pytest.approx(3.0)
    assert F.resolve(s['/joint_commands'], F.parse('/joint_commands.points[0].positions[RKneePitch]')) == \
        pytest.approx(0.2)
    assert F.resolve(s['/walk/lipm'], F.parse('/walk/lipm.position[origin_y]')) == 4.0
    assert F.parse('/fsr.effort[LFsrFL]').tokens == (('attr', 'effort'), ('index', 'LFsrFL'))
    assert F.parse('/a/b.c[2].d').text == '/a/b.c[2].d'


def test_field_expansion():
    s = {k: m for k, (_, m) in sample_messages().items()}
    names = [p.text for p in F.expand(s['/joint_states'], F.parse('/joint_states.position[*]'))]
    assert names == ['/joint_states.position[LKneePitch]', '/joint_states.position[RKneePitch]']
    assert [p.text for p in F.expand(s['/imu'], F.parse('/imu.angular_velocity'))] == \
        ['/imu.angular_velocity.x', '/imu.angular_velocity.y', '/imu.angular_velocity.z']
    twist = [p.text for p in F.expand(s['/cmd_vel'], F.parse('/cmd_vel'))]
    assert twist[0] == '/cmd_vel.linear.x' and len(twist) == 6
    odom = [p.text for p in F.expand(s['/sim/ground_truth/torso'], F.parse('/sim/ground_truth/torso'))]
    assert '/sim/ground_truth/torso.pose.pose.position.x' in odom and not any('covariance' in n for n in odom)
    lipm = [p.text for p in F.expand(s['/walk/lipm'], F.parse('/walk/lipm'))]
    assert lipm == [f'/walk/lipm.position[{n}]' for n in LipmRecord.names()]


@pytest.mark.parametrize('path, msg', [
    ('/imu.angular_velocity.w', "no field 'w'"),
    ('/joint_states.position[LHand]', "name 'LHand' not in"),
    ('/joint_states.position[7]', 'out of range'),
    ('/imu.angular_velocity[0]', 'non-array'),
    ('/imu.header.frame_id', 'string field'),
    ('/imu..x', 'bad field path'),
])
def test_field_errors_are_clear(path, msg):
    s = {k: m for k, (_, m) in sample_messages().items()}
    with pytest.raises(F.FieldError, match=msg):
        F.expand(s[F.parse(path).topic], F.parse(path))

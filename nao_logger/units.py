"""SI units of message fields for axis labels (REP-103: m, rad, s, N, N m).

``unit(topic, msgtype, field_text)`` returns e.g. 'rad/s' for ``/imu.angular_velocity.x``; '' if unknown.
"""
from __future__ import annotations

import re

from nao_walk.interfaces import topics as walk_topics
from nao_walk.interfaces.records import RECORD_TOPICS

# record topics (sensor_msgs/JointState name/value pairs): unit of each named field
_RECORD_UNITS = {topic: cls.units() for topic, cls in RECORD_TOPICS.items()}

# (message type regex, field regex on the part after the topic) -> unit; first match wins
_RULES: list[tuple[str, str, str]] = [
    (r'sensor_msgs/msg/JointState', r'\.position\b', 'rad'),
    (r'sensor_msgs/msg/JointState', r'\.velocity\b', 'rad/s'),
    (r'sensor_msgs/msg/JointState', r'\.effort\b', 'N m'),
    (r'sensor_msgs/msg/Imu', r'\.angular_velocity\b', 'rad/s'),
    (r'sensor_msgs/msg/Imu', r'\.linear_acceleration\b', 'm/s^2'),
    (r'sensor_msgs/msg/Imu', r'\.orientation\b', '1'),
    (r'trajectory_msgs/msg/JointTrajectory', r'\.positions\b', 'rad'),
    (r'trajectory_msgs/msg/JointTrajectory', r'\.velocities\b', 'rad/s'),
    (r'trajectory_msgs/msg/JointTrajectory', r'\.accelerations\b', 'rad/s^2'),
    (r'trajectory_msgs/msg/JointTrajectory', r'\.effort\b', 'N m'),
    (r'.*', r'\.pose\.pose\.position\b|\.pose\.position\b|\.point\b', 'm'),
    (r'.*', r'\.orientation\b', '1'),
    (r'nav_msgs/msg/Odometry', r'\.twist\.twist\.linear\b', 'm/s'),
    (r'nav_msgs/msg/Odometry', r'\.twist\.twist\.angular\b', 'rad/s'),
    (r'geometry_msgs/msg/Twist.*', r'\.linear\b', 'm/s'),
    (r'geometry_msgs/msg/Twist.*', r'\.angular\b', 'rad/s'),
    (r'geometry_msgs/msg/Wrench.*', r'\.force\b', 'N'),
    (r'geometry_msgs/msg/Wrench.*', r'\.torque\b', 'N m'),
    (r'rosgraph_msgs/msg/Clock', r'\.clock\.sec\b', 's'),
    (r'rosgraph_msgs/msg/Clock', r'\.clock\.nanosec\b', 'ns'),
    (r'.*', r'\.stamp\.sec\b', 's'),
    (r'.*', r'\.stamp\.nanosec\b', 'ns'),
]

_TOPIC_UNITS = {
    '/fsr.effort': 'N',                       # FSR JointState: effort = force per cell
    walk_topics.TORSO_TILT + '.data': 'rad',
    walk_topics.GT_COM_VELOCITY + '.vector': 'm/s',
    walk_topics.SUPPORT_FOOT + '.data': '1',
}


def unit(topic: str, msgtype: str, field_text: str) -> str:
    """Unit string of a leaf (``field_text`` is the full path text, e.g. '/imu.angular_velocity.x')."""
    rest = field_text[len(topic):] if field_text.startswith(topic) else field_text
    for prefix, u in _TOPIC_UNITS.items():
        if field_text.startswith(prefix):
            return u
    if topic in _RECORD_UNITS:
        m = re.search(r'\.position\[(\w+)\]', rest)
        return _RECORD_UNITS[topic].get(m.group(1), '') if m else ''
    for type_re, field_re, u in _RULES:
        if re.fullmatch(type_re, msgtype) and re.search(field_re, rest):
            return u
    return ''


def label(name: str, u: str) -> str:
    """'name [unit]' (no brackets for unknown units)."""
    return f'{name} [{u}]' if u else name

"""nao_walk.interfaces.rejections: counts every rejection, logs at most one line per second."""
from __future__ import annotations

from nao_walk.interfaces.rejections import RejectionLog


def test_rejection_log_writes_at_most_one_line_per_second_and_counts_all():
    log = RejectionLog()
    lines = [log.record('stiffness_range', 'bad', 100.0 + i * 1e-4) for i in range(2000)]   # 0.2 s
    assert sum(line is not None for line in lines) == 1 and log.total == 2000
    line = log.record('push_force', 'huge push', 101.0)
    assert line == 'huge push (+1999 more since the last line)'
    assert log.values() == {'rejected_push_force': '1', 'rejected_stiffness_range': '2000'}


def test_prefix_names_the_counters():
    log = RejectionLog(prefix='clamped')
    assert log.record('cmd_vel', 'too fast', 0.0) == 'too fast'
    assert log.record('cmd_vel', 'too fast', 0.5) is None
    assert log.values() == {'clamped_cmd_vel': '2'}

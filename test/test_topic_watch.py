"""Missing-topic warnings (nao_logger.topic_watch)."""
from nao_logger.topic_watch import MissingTopics, requested_topics


def test_requested_topics_literal_else_expected():
    assert requested_topics(['/count', 'imu', '/walk/*'], ['/clock']) == ['/count', '/imu']
    assert requested_topics(['*'], ['/clock', 'joint_states']) == ['/clock', '/joint_states']


def test_reported_once_then_found_once():
    w = MissingTopics(['*'], ['/clock', '/joint_states'], timeout_s=5.0)
    assert w.check(4.9, []) == ([], [])                                  # not before the timeout
    assert w.check(5.0, ['/clock']) == (['/joint_states'], [])
    assert w.check(6.0, ['/clock']) == ([], [])                          # one warning, not one per check
    assert w.check(7.0, ['/clock', '/joint_states']) == ([], ['/joint_states'])
    assert w.check(8.0, ['/clock', '/joint_states']) == ([], [])

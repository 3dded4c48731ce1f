"""The recorder's /diagnostics status: OK idle or clean, WARN after drops, ERROR while writes fail."""
from __future__ import annotations

from diagnostic_msgs.msg import DiagnosticStatus

from nao_logger.health import recorder_status
from nao_logger.recorder import Recorder


def _values(status) -> dict[str, str]:
    return {kv.key: kv.value for kv in status.values}


def test_levels_follow_the_recorder_state(tmp_path):
    rec = Recorder(tmp_path, max_queue=2)
    tid = rec.add_topic('/x', 'std_msgs/msg/Int8')
    idle = recorder_status(rec)
    assert idle.level == DiagnosticStatus.OK and idle.message == 'not recording' and idle.name == 'nao_logger'
    rec.start()
    with rec._lock:                               # writer stuck: the third message is dropped
        for i in range(3):
            rec.push(tid, i, b'\x00\x01\x00\x00\x05')
        warn = recorder_status(rec)
    assert warn.level == DiagnosticStatus.WARN and _values(warn)['dropped'] == '1'
    assert _values(warn)['queue_messages'] == '2' and _values(warn)['queue_mb'] == '0.000'
    rec._report('cannot write metadata.yaml: No space left on device')
    error = recorder_status(rec)
    assert error.level == DiagnosticStatus.ERROR and 'No space left' in error.message
    assert _values(error)['error_episodes'] == '1'
    rec.close()

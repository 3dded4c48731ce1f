"""The recorder's health as a diagnostic_msgs/DiagnosticStatus (message classes only, no rclpy).

Level OK while recording without losses (or idle), WARN once messages were dropped (queue full) or lost
on write errors, ERROR while writes fail; values recording, bag, written, dropped, lost_on_error,
error_episodes, queue_messages, queue_mb [MB], last_error.
"""
from __future__ import annotations

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue

from nao_logger.recorder import Recorder


def recorder_status(recorder: Recorder) -> DiagnosticStatus:
    """Status ``nao_logger`` of ``recorder`` now."""
    st = recorder.stats
    if recorder.failing:
        level, text = DiagnosticStatus.ERROR, f'write errors: {recorder.last_error}'
    elif st.dropped or st.lost_on_error:
        level, text = DiagnosticStatus.WARN, f'recording; {st.dropped} dropped, {st.lost_on_error} lost on write errors'
    else:
        level, text = DiagnosticStatus.OK, 'recording' if recorder.recording else 'not recording'
    values = {'recording': str(recorder.recording), 'bag': str(st.bag or ''), 'written': str(st.written),
              'dropped': str(st.dropped), 'lost_on_error': str(st.lost_on_error),
              'error_episodes': str(st.error_episodes), 'queue_messages': str(recorder.queue_messages),
              'queue_mb': f'{recorder.queue_bytes / 1e6:.3f}', 'last_error': recorder.last_error}
    return DiagnosticStatus(level=level, name='nao_logger', hardware_id='nao_logger', message=text,
                            values=[KeyValue(key=k, value=v) for k, v in values.items()])

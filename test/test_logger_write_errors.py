"""Write-error episodes: one error line at the start, one info line when writes work again, callbacks that
raise never propagate."""
from __future__ import annotations

import time

from nao_logger.write_errors import WriteErrors, emit


def test_one_line_per_episode_and_one_when_writes_work_again():
    errors, infos = [], []
    we = WriteErrors(backoff_s=0.05)
    for k in range(50):
        we.report(f'No space left on device ({k})', lost_so_far=10 + k, on_error=errors.append)
    assert errors == ['No space left on device (0); messages are dropped (counted) until writes succeed '
                      'again, retrying every 0.05 s']
    assert we.failing and we.episodes == 1 and len(we.recent) == 20 and we.last_error.endswith('(49)')
    we.written(lost_so_far=100, on_info=infos.append)          # too soon after the last error
    assert infos == [] and we.failing
    time.sleep(0.06)
    we.written(lost_so_far=100, on_info=infos.append)
    assert not we.failing and len(infos) == 1
    assert infos[0].endswith('of write errors: 90 messages lost, 49 further errors')
    we.report('again', lost_so_far=100, on_error=errors.append)
    assert len(errors) == 2 and we.episodes == 2


def test_a_raising_log_callback_does_not_propagate(capsys):
    def broken(msg):
        raise ValueError('Logger severity cannot be changed between calls.')
    emit(broken, 'disk full')
    WriteErrors(0.1).report('disk full', 0, broken)
    assert 'disk full (log callback failed' in capsys.readouterr().err

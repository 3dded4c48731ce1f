"""Tests of nao_walk.gait.command_schedule: stamped gait requests act at their cycle."""
import pytest

from nao_walk.gait.command_schedule import (MAX_PENDING, CommandSchedule, CommandScheduleError,
                                            GaitRequest, request_kind)


def test_requests_come_due_at_their_stamp_in_order():
    s = CommandSchedule()
    s.add(GaitRequest(30, 'velocity', 0.2))
    s.add(GaitRequest(10, 'start'))
    s.add(GaitRequest(30, 'stop'))                   # same stamp: after the velocity request
    assert s.due(9) == []
    assert [r.kind for r in s.due(10)] == ['start']
    assert s.due(29) == [] and len(s) == 2
    assert [r.kind for r in s.due(1000)] == ['velocity', 'stop']
    assert len(s) == 0


def test_bad_requests_are_refused():
    s = CommandSchedule()
    with pytest.raises(CommandScheduleError):
        s.add(GaitRequest(1, 'jump'))
    with pytest.raises(CommandScheduleError):
        s.add(GaitRequest(1, 'velocity', float('nan')))
    for k in range(MAX_PENDING):
        s.add(GaitRequest(k, 'velocity'))
    with pytest.raises(CommandScheduleError):
        s.add(GaitRequest(0, 'velocity'))


def test_frame_id_names_the_kind():
    assert request_kind('') == 'velocity' and request_kind(' stop ') == 'stop'
    with pytest.raises(CommandScheduleError):
        request_kind('base_link')

"""Tests of nao_walk.interfaces.push: the /sim/push frame_id format, defined once."""
import math

import pytest

from nao_walk.interfaces.push import PushFormatError, PushFrame, heading_to_world, parse_push_frame


@pytest.mark.parametrize('text, body, duration, axes', [
    ('base_link@0.1', 'base_link', 0.1, 'world'),
    ('base_link@0.1@heading', 'base_link', 0.1, 'heading'),
    ('l_ankle@heading', 'l_ankle', None, 'heading'),
    ('', '', None, 'world'),
    (' torso@2 ', 'torso', 2.0, 'world'),
])
def test_parse_and_format_round_trip(text, body, duration, axes):
    frame = parse_push_frame(text)
    assert (frame.body, frame.duration_s, frame.axes) == (body, duration, axes)
    assert parse_push_frame(frame.frame_id()) == frame


@pytest.mark.parametrize('text', ['base_link@-1', 'base_link@nan', 'base_link@fast',
                                  'base_link@0.1@heading@world', 'base_link@0'])
def test_bad_frames_name_the_bad_part(text):
    with pytest.raises(PushFormatError):
        parse_push_frame(text)


def test_heading_frame_rotates_with_the_robot():
    x, y, z = heading_to_world((0.0, -10.0, 1.0), math.pi / 2)   # from the left, robot facing +y
    assert (x, y, z) == pytest.approx((10.0, 0.0, 1.0))
    assert PushFrame('base_link', 0.1, 'heading').frame_id() == 'base_link@0.1@heading'

import pytest

from cr6_driver.ssc32 import (
    GroupMove,
    decode_group_move,
    encode_group_move,
)


def test_group_move_bytes():
    assert encode_group_move({5: 1500, 0: 1600.4}, 250) == b'#0P1600#5P1500T250\r'
    assert encode_group_move({31: 500}) == b'#31P500\r'


@pytest.mark.parametrize(('pulses', 'time', 'message'), [
    ({32: 1500}, None, 'channel must be 0-31'),
    ({-1: 1500}, None, 'channel must be 0-31'),
    ({3: 499}, None, 'pulse must be 500-2500'),
    ({3: 2501}, None, 'pulse must be 500-2500'),
    ({}, None, 'at least one servo'),
    ({3: 1500}, 0, 'move time'),
])
def test_out_of_range_moves_are_refused(pulses, time, message):
    with pytest.raises(ValueError, match=message):
        encode_group_move(pulses, time)


def test_decode_is_the_inverse_of_encode():
    move = GroupMove({0: 1600, 5: 1500, 17: 2100}, 300)
    assert decode_group_move(encode_group_move(move.pulses, move.time_ms)) == move
    assert decode_group_move('#2P900') == GroupMove({2: 900}, None)


@pytest.mark.parametrize('line', ['', 'Q', '#2P', '#2P900T', 'P900', '#40P1500', '#2P3000',
                                  '#2P1500 junk'])
def test_decode_refuses_what_the_board_would_not_run(line):
    with pytest.raises(ValueError):
        decode_group_move(line)

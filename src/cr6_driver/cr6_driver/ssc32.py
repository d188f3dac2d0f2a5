"""The Lynxmotion SSC-32 servo controller's ASCII protocol (ROS-free).

A group move `#<ch>P<pulse_us>...T<ms>\\r` starts every listed servo together and
ends them together after T milliseconds. It has no checksum and no reply; the query
`Q\\r` answers `.` when the move is done and `+` while it runs, so it is the heartbeat.
"""

import re
from dataclasses import dataclass

CHANNELS = range(32)
PULSE_US = (500, 2500)
QUERY = b'Q\r'
DONE, MOVING = b'.', b'+'


@dataclass(frozen=True)
class GroupMove:
    pulses: dict  # channel -> pulse width in microseconds
    time_ms: int | None = None


def encode_group_move(pulses, time_ms=None):
    """bytes of one group move; ValueError names a bad channel, pulse or time."""
    if not pulses:
        raise ValueError('a group move needs at least one servo')
    parts = []
    for ch, us in sorted(pulses.items()):
        if ch not in CHANNELS:
            raise ValueError(f'SSC-32 channel must be 0-31, got {ch}')
        us = round(us)
        if not PULSE_US[0] <= us <= PULSE_US[1]:
            raise ValueError(f'channel {ch}: pulse must be {PULSE_US[0]}-{PULSE_US[1]} us, '
                             f'got {us}')
        parts.append(f'#{ch}P{us}')
    if time_ms is not None:
        if not 1 <= time_ms <= 65535:
            raise ValueError(f'move time must be 1-65535 ms, got {time_ms}')
        parts.append(f'T{round(time_ms)}')
    return (''.join(parts) + '\r').encode('ascii')


_SERVO = re.compile(r'#(\d+)P(\d+)')
_MOVE = re.compile(r'(?:#\d+P\d+)+(?:T\d+)?')


def decode_group_move(line):
    """A GroupMove from one command line (without or with its \\r), as the board reads it.

    Raises ValueError for anything that is not a valid group move.
    """
    text = line.decode('ascii').strip() if isinstance(line, bytes) else line.strip()
    if not _MOVE.fullmatch(text):
        raise ValueError(f'not an SSC-32 group move: {text!r}')
    pulses = {int(ch): int(us) for ch, us in _SERVO.findall(text)}
    for ch, us in pulses.items():
        if ch not in CHANNELS or not PULSE_US[0] <= us <= PULSE_US[1]:
            raise ValueError(f'servo out of range in {text!r}: channel {ch}, pulse {us}')
    time = text.rpartition('T')[2] if 'T' in text else None
    return GroupMove(pulses, int(time) if time else None)

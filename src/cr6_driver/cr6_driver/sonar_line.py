"""The sonar board's line protocol, and a packetizer that never raises (ROS-free).

One scan per line, NMEA style:

    $SONAR,<left>,<front>,<right>*<XX>\\r\\n

Each reading is a whole number of centimetres (0-999), `N` for no echo (nothing in
range: +inf) or `E` for a sensor fault (NaN: the scan is invalid). XX is the XOR of
every byte between `$` and `*`, as two upper-case hex digits. Example:

    $SONAR,120,N,35*16   left 1.20 m, front nothing in range, right 0.35 m
"""

import math
from dataclasses import dataclass, field

MAX_LINE = 64  # bytes; a longer run without a newline is garbage
NO_ECHO, FAULT = 'N', 'E'


@dataclass(frozen=True)
class SonarScan:
    """Ranges in metres (REP 117 +inf for no echo, NaN for a fault)."""

    left: float
    front: float
    right: float


def checksum(body):
    x = 0
    for b in body:
        x ^= b
    return f'{x:02X}'


def _field(cm):
    if math.isnan(cm):
        return FAULT
    if math.isinf(cm) and cm > 0:
        return NO_ECHO
    value = round(cm)
    if not 0 <= value <= 999:
        raise ValueError(f'sonar reading must be 0-999 cm, inf or nan, got {cm}')
    return str(value)


def encode_sonar(left_cm, front_cm, right_cm):
    body = ('SONAR,' + ','.join(_field(float(v)) for v in (left_cm, front_cm, right_cm)))
    body = body.encode('ascii')
    return b'$' + body + b'*' + checksum(body).encode('ascii') + b'\r\n'


def _reading(text):
    if text == NO_ECHO:
        return math.inf
    if text == FAULT:
        return math.nan
    if not text.isdigit() or len(text) > 3:
        raise ValueError(f'bad reading {text!r}')
    return int(text) / 100.0


def decode_sonar(line):
    """SonarScan from one line (bytes, with or without \\r\\n). ValueError says why not."""
    line = line.strip(b'\r\n')
    if not line.startswith(b'$') or b'*' not in line:
        raise ValueError('garbage: no $...* frame')
    body, _, check = line[1:].rpartition(b'*')
    if check.decode('ascii', 'replace') != checksum(body):
        raise ValueError(f'bad checksum {check!r}, expected {checksum(body)}')
    fields = body.decode('ascii').split(',')
    if len(fields) != 4 or fields[0] != 'SONAR':
        raise ValueError(f'garbage: {body!r} is not SONAR with three readings')
    return SonarScan(*(_reading(f) for f in fields[1:]))


@dataclass
class SonarReader:
    """Bytes in, scans out. Every line that does not decode is counted and dropped.

    On a cable shared with the SSC-32, its one-byte `Q` replies (`.`, `+`) land between
    frames: they are counted in `replies` as they arrive, not when the next line ends,
    so a silent sonar does not hide a healthy servo board. Only the reader thread
    writes the counters; other threads read them.
    """

    scans: int = 0
    replies: int = 0
    dropped: dict = field(default_factory=lambda: {
        'garbage': 0, 'bad_checksum': 0, 'oversized': 0, 'non_ascii': 0})
    _buffer: bytearray = field(default_factory=bytearray)

    def feed(self, data):
        out = []
        self._buffer += data
        while True:
            self._take_replies()
            end = self._buffer.find(b'\n')
            if end < 0:
                if len(self._buffer) > MAX_LINE:
                    self.dropped['oversized'] += 1
                    self._buffer.clear()
                return out
            line = bytes(self._buffer[:end + 1])
            del self._buffer[:end + 1]
            start = line.rfind(b'$')
            if start > 0:  # noise glued before a frame: drop it, keep the frame
                self._reject(line[:start])
                line = line[start:]
            scan = self._decode(line)
            if scan is not None:
                out.append(scan)

    def _take_replies(self):
        """Count and remove the reply bytes before the first frame start."""
        start = self._buffer.find(b'$')
        head = self._buffer if start < 0 else self._buffer[:start]
        junk = head.replace(b'.', b'').replace(b'+', b'')
        if len(junk) != len(head):
            self.replies += len(head) - len(junk)
            self._buffer[:len(head)] = junk

    def _reject(self, junk):
        if len(junk) > MAX_LINE:
            self.dropped['oversized'] += 1
        elif any(b > 0x7F for b in junk):
            self.dropped['non_ascii'] += 1
        else:
            self.dropped['garbage'] += 1

    def _decode(self, line):
        if len(line) > MAX_LINE:
            self.dropped['oversized'] += 1
            return None
        if any(b > 0x7F for b in line):
            self.dropped['non_ascii'] += 1
            return None
        try:
            scan = decode_sonar(line)
        except ValueError as err:
            self.dropped['bad_checksum' if 'checksum' in str(err) else 'garbage'] += 1
            return None
        self.scans += 1
        return scan


@dataclass
class ReplyCounter:
    """The servo board's own cable: every byte is a `Q` reply (`.` done, `+` moving)."""

    replies: int = 0

    def feed(self, data):
        self.replies += data.count(b'.') + data.count(b'+')

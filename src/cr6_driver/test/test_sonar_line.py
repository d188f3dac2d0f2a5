import math

from hypothesis import given
from hypothesis import strategies as st

from cr6_driver.sonar_line import SonarReader, SonarScan, decode_sonar, encode_sonar

VALID = b'$SONAR,120,N,35*16\r\n'


def test_documented_example():
    assert encode_sonar(120, math.inf, 35) == VALID
    scan = decode_sonar(VALID)
    assert (scan.left, scan.front, scan.right) == (1.2, math.inf, 0.35)


def test_fault_is_nan_and_round_trip():
    scan = decode_sonar(encode_sonar(0, math.nan, 999))
    assert scan.left == 0.0 and math.isnan(scan.front) and scan.right == 9.99


def test_reader_splits_lines_across_chunks():
    reader = SonarReader()
    stream = VALID + encode_sonar(5, 6, 7)
    got = [s for i in range(0, len(stream), 7) for s in reader.feed(stream[i:i + 7])]
    assert got == [SonarScan(1.2, math.inf, 0.35), SonarScan(0.05, 0.06, 0.07)]
    assert reader.scans == 2 and sum(reader.dropped.values()) == 0


def test_each_kind_of_bad_line_is_counted_and_dropped():
    reader = SonarReader()
    bad_sum = VALID.replace(b'*16', b'*17')
    out = reader.feed(b'hello\n' + bad_sum + b'\xff$SONAR\n' + b'x' * 100 + VALID)
    assert out == [decode_sonar(VALID)]
    # \xff and the x run are noise glued before a frame: dropped, the frame kept
    assert reader.dropped == {'garbage': 2, 'bad_checksum': 1, 'oversized': 1, 'non_ascii': 1}


def test_wrong_field_count_and_bad_numbers_are_garbage():
    reader = SonarReader()
    for body in (b'SONAR,1,2', b'SONAR,1,2,3,4', b'SONAR,1,x,3', b'SONAR,1,2,1000', b'RANGE,1,2,3'):
        from cr6_driver.sonar_line import checksum

        reader.feed(b'$' + body + b'*' + checksum(body).encode() + b'\r\n')
    assert reader.scans == 0 and reader.dropped['garbage'] == 5


@given(st.binary(max_size=400))
def test_random_bytes_never_raise(data):
    reader = SonarReader()
    reader.feed(data)
    assert reader.scans + sum(reader.dropped.values()) <= data.count(b'\n') + 1 + len(data) // 64


@given(st.integers(0, len(VALID) - 3), st.integers(0, 255))
def test_a_mutated_frame_is_dropped_or_still_right(pos, byte):
    mutated = bytearray(VALID)
    mutated[pos] = byte
    reader = SonarReader()
    out = reader.feed(bytes(mutated) + VALID)
    assert out[-1] == decode_sonar(VALID)  # the next frame always gets through
    if len(out) == 2:  # a one-byte change that still checks out must read the same
        assert bytes(mutated) == VALID or out[0] == decode_sonar(bytes(mutated))


def test_ssc32_query_replies_on_a_shared_cable_are_not_garbage():
    reader = SonarReader()
    assert reader.feed(b'.' + VALID + b'+.' + VALID) == [decode_sonar(VALID)] * 2
    assert reader.replies == 3 and sum(reader.dropped.values()) == 0

"""The sonar board's framing, compiled on the host, read by the driver's decoder."""

import math
import shutil
import subprocess
from pathlib import Path

import pytest

from cr6_driver.sonar_line import decode_sonar, encode_sonar

HERE = Path(__file__).resolve().parent
SKETCH = HERE.parent / 'firmware' / 'sonar_board'
CASES = [  # (left, front, right) as the board sees them: cm, -1 no echo, -2 fault
    (120, -1, 35), (0, 1, 999), (1000, 250, 7), (-2, -1, -2), (9, 10, 99), (100, 101, 110),
]


def expected(reading):
    return {-1: math.inf, -2: math.nan}.get(reading, min(reading, 999) / 100.0)


def compile_host(tmp_path_factory, source):
    """The sketch's code with a host harness, built with g++ as strictly as it goes."""
    gxx = shutil.which('g++')
    if gxx is None:
        pytest.skip('no g++ on this machine: the firmware tests need it')
    exe = tmp_path_factory.mktemp('firmware') / Path(source).stem
    subprocess.run([gxx, '-std=c++11', '-Wall', '-Wextra', '-Werror', '-I', str(SKETCH),
                    str(HERE / source), '-o', str(exe)], check=True)
    return exe


@pytest.fixture(scope='module')
def board(tmp_path_factory):
    return compile_host(tmp_path_factory, 'firmware_host.cpp')


def test_the_boards_lines_decode_to_its_readings(board):
    stdin = ''.join(f'{a} {b} {c}\n' for a, b, c in CASES)
    lines = subprocess.run([board], input=stdin.encode(), capture_output=True,
                           check=True).stdout.split(b'\n')[:-1]
    assert len(lines) == len(CASES)
    for line, case in zip(lines, CASES, strict=True):
        scan = decode_sonar(line + b'\n')
        got = (scan.left, scan.front, scan.right)
        for value, reading in zip(got, case, strict=True):
            want = expected(reading)
            assert (math.isnan(value) and math.isnan(want)) or value == want, (line, case)
        cm = [{-1: math.inf, -2: math.nan}.get(r, min(r, 999)) for r in case]
        assert line + b'\n' == encode_sonar(*cm)  # byte for byte the driver's own encoder


@pytest.fixture(scope='module')
def sketch(tmp_path_factory):
    return compile_host(tmp_path_factory, 'firmware_mock.cpp')


@pytest.mark.parametrize('sensors, want', [
    (('120', 'N', '35'), (1.20, math.inf, 0.35)),  # an echo, none, an echo
    (('2', '398', '0'), (0.02, 3.98, 0.0)),
    (('E', '80', 'S'), (math.nan, 0.80, math.nan)),  # unplugged, stuck high: faults
])
def test_the_sketch_pings_and_reports_as_the_driver_reads(sketch, sensors, want):
    out = subprocess.run([sketch, *sensors], capture_output=True, check=True).stdout
    scan = decode_sonar(out)
    for value, expect in zip((scan.left, scan.front, scan.right), want, strict=True):
        assert (math.isnan(value) and math.isnan(expect)) or value == pytest.approx(expect)

"""The physics room bench, for two minutes of the robot's time: its rows and totals are
printed, and they add up. It asserts nothing about speed (a shared machine)."""

import re
import subprocess
import sys

import pytest
from helpers import ROOT

pytest.importorskip('mujoco')


def test_two_minutes_of_the_physics_room_bench_print_rows_that_add_up():
    out = subprocess.run([sys.executable, str(ROOT / 'tests' / 'bench' /
                                              'bench_physics_room.py'),
                          '--minutes', '2', '--report-minutes', '1', '--low', '2'],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr
    rows = re.findall(r'^\| (\d+) \| (\d+) \| (\d+) \| (\d+) \| (\d+) \| (\d+) \|', out.stdout,
                      re.M)
    assert [int(r[0]) for r in rows] == [1, 2], out.stdout  # a row each minute
    cells = [int(r[5]) for r in rows]
    assert cells == sorted(cells) and cells[0] > 1, out.stdout  # it walked, and kept count
    total = re.search(r'2 minutes of the robot in [\d.]+ minutes \([\d.]+ x real time\): '
                      r'(\d+) contacts, (\d+) seen in the readings, (\d+) falls, (\d+) of '
                      r'(\d+) forward cycles stalled, (\d+) cells', out.stdout)
    assert total, out.stdout
    contacts, seen, falls, stalled, strides, reached = map(int, total.groups())
    assert (contacts, seen, falls) == tuple(int(v) for v in rows[-1][1:4])
    assert reached == cells[-1] and stalled <= strides <= 2 * 60
    assert '2 low obstacles' in out.stdout

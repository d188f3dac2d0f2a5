"""The hour-long walk bench, for a minute: its figures are printed and its two contact
counts agree. It asserts nothing about speed or memory (a shared machine)."""

import re
import subprocess
import sys
from pathlib import Path

import pytest
from helpers import ROOT

pytestmark = pytest.mark.ros


def test_a_minute_of_the_walk_bench_prints_its_figures_and_the_counts_agree():
    out = subprocess.run([sys.executable, str(ROOT / 'tests' / 'bench' / 'bench_walk.py'),
                          '--minutes', '1', '--warmup', '20'],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr
    real, detected = map(int, re.search(r'contacts: real (\d+), detected (\d+)',
                                        out.stdout).groups())
    assert real == detected, out.stdout
    moves, cells = map(int, re.search(r'moves (\d+), cells reached (\d+) of \d+ free',
                                      out.stdout).groups())
    assert moves > 0 and cells > 0, out.stdout
    shares = [int(v) for v in re.findall(r'(\d+)% at \d+ min', out.stdout)]
    assert shares == sorted(shares) and shares[-1] > 0, out.stdout  # coverage only grows
    figure = re.search(r'^coverage curve: (\S+)$', out.stdout, re.M).group(1)
    assert Path(figure).read_bytes()[:4] == b'\x89PNG'
    for name in ('emulator', 'driver', 'learner'):
        assert re.search(rf'^  {name} +[\d.]+ -> +[\d.]+ MB', out.stdout, re.M), out.stdout
    assert re.search(r'decision latency: p50 [\d.]+ ms', out.stdout), out.stdout
    assert re.search(r'^ +0  OK \d+', out.stdout, re.M), out.stdout  # the driver's status
    assert 'WARN and ERROR lines:' in out.stdout

"""Fixtures of the graph tests."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from helpers import Probe, Proc, exe  # noqa: E402


@pytest.fixture
def launch(tmp_path):
    procs = []

    def start(package, name, *ros_args, log='out'):
        args = [exe(package, name)]
        if ros_args:
            args += ['--ros-args', *map(str, ros_args)]
        p = Proc(args, tmp_path / f'{name}-{log}-{len(procs)}.log')
        procs.append(p)
        return p

    def plain(package, name, *args):
        p = Proc([exe(package, name), *map(str, args)], tmp_path / f'{name}-{len(procs)}.log')
        procs.append(p)
        return p

    start.plain = plain
    yield start
    for p in procs:
        p.stop()


@pytest.fixture
def probe():
    p = Probe()
    yield p
    p.close()

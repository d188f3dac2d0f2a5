"""Isolates every test session on a DDS domain of its own, on this host only."""

import fcntl
import os
import random
import tempfile

# 0-101: higher domain IDs map onto Linux's ephemeral port range.
DOMAIN_IDS = range(1, 102)
_lock = None


def _claim_domain():
    global _lock
    ids = list(DOMAIN_IDS)
    random.shuffle(ids)
    for i in ids:
        f = open(os.path.join(tempfile.gettempdir(), f'fql_ros_domain_{i}.lock'), 'w')  # noqa: SIM115
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            f.close()
            continue
        _lock = f  # held until the session ends
        return i
    raise RuntimeError('no free ROS_DOMAIN_ID in 1-101')


def pytest_configure(config):
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ['ROS_DOMAIN_ID'] = str(_claim_domain())


def pytest_report_header(config):
    return f"ROS_DOMAIN_ID={os.environ['ROS_DOMAIN_ID']} (LOCALHOST discovery)"

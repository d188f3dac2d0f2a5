"""A filter on the learner's sonar input: a lost echo right after a near reading is
not open space (ROS-free).

A smooth wall met at a shallow angle sends the ping away, and the sonar reads +inf
(REP 117: nothing in range) while the wall is still there. Fuzzy states have no
memory, so +inf becomes `far` and the table drives on. The filter holds the last
finite reading for up to `hold_scans` scans when it was nearer than `hold_below_m`;
a real opening is let through `hold_scans` scans late. Readings that are not lost
pass unchanged. Works on any shape (..., 3), one row per robot.

At contact an HC-SR04 often hears nothing either: its echo is lost in its own ping.
A front echo lost right after a reading nearer than `contact_below_m`, while the robot
walked forward, is contact: it reads 0 (too close), which the learner counts as a
collision.
"""

from dataclasses import dataclass

import numba
import numpy as np

from fql_sonar.settings import check

# (field, type, lowest, highest, help): the learner's parameter is sonar_<field>.
FILTER_SETTINGS = [
    ('hold_scans', int, 0, 100,
     'hold the last near reading over this many lost echoes (+inf); 0: no filter (the '
     "ideal sonar loses none); the robot's table uses 3 (docs/results.md, Robustness)"),
    ('hold_below_m', float, 0.001, 100.0,
     'm: only a lost echo after a reading nearer than this is held'),
    ('contact_below_m', float, 0.0, 100.0,
     'm: walking forward, a front echo lost after a reading nearer than this is contact '
     '(a collision); 0: off. For the sim, whose HC-SR04 loses half its echoes at contact '
     '(train_robot.yaml: 0.1); off on the robot, where a touch and an echo lost 4 cm '
     'short of one sound alike (docs/results.md, Contacts)'),
]


@dataclass(frozen=True)
class FilterConfig:
    hold_scans: int = 0  # the paper's sonar loses no echo
    hold_below_m: float = 1.0
    contact_below_m: float = 0.0

    def __post_init__(self):
        check(self, FILTER_SETTINGS)
        if self.contact_below_m > self.hold_below_m:
            raise ValueError(f'FilterConfig: contact_below_m must be <= hold_below_m, '
                             f'got {self.contact_below_m}')


# How the robot filters an HC-SR04 (docs/results.md, "Robustness"): the main job trains
# with it (params/train_robot.yaml) and the reports judge tables with it.
ROBOT_FILTER = FilterConfig(hold_scans=3, hold_below_m=1.0, contact_below_m=0.1)


class SonarFilter:
    def __init__(self, config=None, shape=(3,)):
        self.config = config or FilterConfig()
        self.last = np.full(shape, np.inf)  # the last finite reading of each sensor
        self.held = np.zeros(shape, dtype=np.int64)  # lost scans it has been held for
        self.row_of = np.arange(self.last.size // 3).reshape(self.last.shape[:-1])

    def reset(self, rows=None, first=None):
        """Forget the past: a new episode (all rows, or those in `rows`), whose first
        scan, if given, is the one to hold from."""
        index = slice(None) if rows is None else rows
        self.last[index] = np.inf
        self.held[index] = 0
        if first is not None:
            self(first, rows=index)

    def __call__(self, ranges_m, walked=False, rows=None):
        """ranges_m (..., 3); walked (bool, or one per row): the robot stepped forward
        since the last scan; rows: the rows these ranges are (default: all)."""
        r = np.array(ranges_m, dtype=float)
        scans = r.reshape(-1, 3)
        index = self.row_of.ravel() if rows is None else np.ravel(self.row_of[rows])
        walked = np.ascontiguousarray(np.broadcast_to(walked, len(scans)), dtype=bool)
        out = np.empty_like(scans)
        cfg = self.config
        _filter(scans, walked, index, self.last.reshape(-1, 3), self.held.reshape(-1, 3),
                cfg.hold_below_m, cfg.hold_scans, cfg.contact_below_m, out)
        return out.reshape(r.shape)


@numba.njit(cache=True, nogil=True)
def _filter(scans, walked, rows, last, held, hold_below, hold_scans, contact_below, out):
    """Scan m is row rows[m] of last and held, which it updates. Compiled: numpy's dozen
    operations on three readings took 20 us of the learner's 100 us decision."""
    for m in range(scans.shape[0]):
        i = rows[m]
        for k in range(3):
            r, before = scans[m, k], last[i, k]
            lost = r == np.inf
            hold = lost and before < hold_below and held[i, k] < hold_scans
            out[m, k] = before if hold else r
            if k == 1 and walked[m] and lost and before < contact_below:
                out[m, k] = 0.0  # contact
            held[i, k] = held[i, k] + 1 if hold else 0
            if np.isfinite(r) or r == -np.inf:  # -inf is too close: 0; NaN is no reading
                last[i, k] = r if r >= 0.0 else 0.0  # np.maximum(r, 0.0), -0.0 included
            elif lost and not hold:
                last[i, k] = np.inf

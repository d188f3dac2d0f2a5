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

import numpy as np


@dataclass(frozen=True)
class FilterConfig:
    hold_scans: int = 3  # 0: no filter
    hold_below_m: float = 1.0  # only a lost echo after a reading nearer than this is held
    contact_below_m: float = 0.0  # walking, a front echo lost after this is contact; 0: off

    def __post_init__(self):
        if self.hold_scans < 0:
            raise ValueError(f'hold_scans must be >= 0, got {self.hold_scans}')
        if not self.hold_below_m > 0:
            raise ValueError(f'hold_below_m must be > 0, got {self.hold_below_m}')
        if not 0 <= self.contact_below_m <= self.hold_below_m:
            raise ValueError(f'contact_below_m must be in [0, hold_below_m], '
                             f'got {self.contact_below_m}')


class SonarFilter:
    def __init__(self, config=None, shape=(3,)):
        self.config = config or FilterConfig()
        self.last = np.full(shape, np.inf)  # the last finite reading of each sensor
        self.held = np.zeros(shape, dtype=int)  # lost scans it has been held for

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
        index = slice(None) if rows is None else rows
        last, held = self.last[index], self.held[index]
        r = np.array(ranges_m, dtype=float)
        cfg = self.config
        lost = np.isposinf(r)
        hold = lost & (last < cfg.hold_below_m) & (held < cfg.hold_scans)
        out = np.where(hold, last, r)
        contact = np.asarray(walked) & lost[..., 1] & (last[..., 1] < cfg.contact_below_m)
        out[..., 1] = np.where(contact, 0.0, out[..., 1])
        self.held[index] = np.where(hold, held + 1, 0)
        seen = np.isfinite(r) | np.isneginf(r)  # -inf is too close: 0; NaN is no reading
        self.last[index] = np.where(seen, np.maximum(r, 0.0), np.where(lost & ~hold, np.inf, last))
        return out

"""Roaming: a table run greedily repeats one path for as long as it runs (a limit cycle
over 27 states), and walks the same loop of a room for an hour. Roaming breaks the cycle
with seeded random turns where the table would walk on, as a random-bounce walk does,
and never anywhere near an obstacle: there the table's choice stands.

Two kinds of bout, each some whole turns the same way, drawn uniformly from 1 to
`turns_max` (15 degrees each on the robot):
- after the table turns away from something and would walk on: the angle it leaves at
  (a bout of 0 to turns_max: sometimes none);
- in the open, now and then (`wander_p` per step): a new heading.
A bout turns only while every reading is beyond `clear_m`; the table's own turns pass,
and one the other way ends the bout.

Looks (a LookConfig), for safety: after the table has walked `every` strides
straight, `turns` turns one way and as many back, each look the other way first, where
every reading is beyond `clear_m`; and `start` looks (2: one each way) before the first
stride of a run, when nothing is remembered yet. Three sonars 45 degrees apart do not
hear a smooth wall whose normal lies 65-90 degrees off the heading (past the plane limit
of the side ones, fql_sim.echoes): a wall the robot walks along at a glancing angle is
silent until a leg touches it. Turned 15 degrees towards it, the side sonar hears it,
and the memory keeps it. In the shape world a look every 12 strides took a table trained
there from 0.89 to 0.94 survival in rooms, and from 0.82 to 0.87 among pillars; the
looks at the start took the as-built table from 0.85 to 0.97 in corridors
(docs/results.md). A layer does either, or both.

Also the random-bounce baseline (`evaluate --baseline bounce`): walk straight, and turn
a random angle at each obstacle.
"""

from dataclasses import dataclass

import numpy as np

from fql_sonar.actions import FORWARD_ID as FORWARD
from fql_sonar.actions import LEFT_ID as TURN_LEFT
from fql_sonar.actions import RIGHT_ID as TURN_RIGHT
from fql_sonar.fuzzy import NEAR, STATE_DIGITS
from fql_sonar.settings import check

# (field, type, low, high, help): the learner's roam_<field> parameters and evaluate's
# --roam-<field> options.
ROAM_SETTINGS = (
    ('turns_max', int, 1, 24, 'the most turns of a bout (each turn_deg: 15 degrees on the '
     'robot)'),
    ('wander_p', float, 0.0, 1.0, 'chance a step, in the open, that a bout begins'),
    ('clear_m', float, 0.0, 10.0, 'm: a bout turns only while every reading is beyond this'),
    ('open_m', float, 0.0, 10.0, 'm: the open, where a wander bout may begin: every reading '
     'beyond this'),
)
# The learner's look_<field> parameters and evaluate's --look-<field> options.
LOOK_SETTINGS = (
    ('every', int, 1, 10000, 'strides walked straight before a look: turns each way and '
     'back, for smooth walls met at a glancing angle'),
    ('turns', int, 1, 6, 'turns each way of a look (each turn_deg: 15 degrees on the robot)'),
    ('clear_m', float, 0.0, 10.0, 'm: a look turns only while every reading is beyond this'),
    ('start', int, 0, 2, 'looks before the first stride of a run, and again after a contact, '
     "an episode's end or a stale scan (2: one each way)"),
)


@dataclass(frozen=True)
class RoamConfig:
    turns_max: int = 6
    wander_p: float = 0.02
    clear_m: float = 0.4
    open_m: float = 1.0

    def __post_init__(self):
        check(self, ROAM_SETTINGS)


@dataclass(frozen=True)
class LookConfig:
    every: int = 12
    turns: int = 1
    clear_m: float = 0.4
    # Set down with a glancing wall beside it and nothing remembered yet, the robot
    # walked 4-12 strides into it before its first look: in corridors 75-90 cm wide,
    # most deaths (docs/results.md, "Corridors").
    start: int = 2

    def __post_init__(self):
        check(self, LOOK_SETTINGS)


class Roam:
    """Acts on the table's actions (N,), one robot each, given the readings (N, 3) in
    metres (REP 117) they were chosen from: bouts (config, a RoamConfig, or None), looks
    (look, a LookConfig, or None). Seeded: the same seed, the same turns."""

    def __init__(self, config, n, seed, look=None):
        self.config, self.look, self.rng = config, look, np.random.default_rng(seed)
        self.bout = np.zeros(n, dtype=int)  # turns left in each robot's bout
        self.side = np.full(n, TURN_LEFT)
        self.turned = np.full(n, FORWARD)  # the table's last action
        self.back = np.zeros(n, dtype=int)  # a look's turns back, after its bout
        self.looking = np.zeros(n, dtype=bool)
        self.strides = np.zeros(n, dtype=int)  # walked straight since the last turn
        self.look_side = np.full(n, TURN_LEFT)
        self.due = np.full(n, look.start if look else 0)  # looks owed before striding on

    def __call__(self, actions, ranges_m):
        n = len(self.bout)
        actions = np.asarray(actions).copy()
        ranges = np.nan_to_num(np.asarray(ranges_m, dtype=float).reshape(n, 3), nan=0.0,
                               neginf=0.0)
        nearest = ranges.min(axis=1)
        walking = actions == FORWARD
        # A table's turn the other way ends a bout, and any of its turns a look.
        self.bout[~walking & ((actions != self.side) | self.looking)] = 0
        self.back[~walking] = 0
        self.looking &= (self.bout > 0) | (self.back > 0)
        if self.config:
            self._bouts(walking, nearest)
        if self.look:
            self._looks(walking, nearest)
        self.turned = np.where(walking, FORWARD, actions)
        clear_m = np.where(self.looking, self.look.clear_m if self.look else 0.0,
                           self.config.clear_m if self.config else 0.0)
        clear = walking & (nearest > clear_m)
        turn = clear & (self.bout > 0)
        actions[turn] = self.side[turn]
        self.bout[turn] -= 1
        back = clear & ~turn & (self.back > 0)
        actions[back] = TURN_LEFT + TURN_RIGHT - self.side[back]
        self.back[back] -= 1
        # Near something, a bout or a look gives way for good.
        self.bout[walking & ~clear] = self.back[walking & ~clear] = 0
        self.strides = np.where(actions == FORWARD, self.strides + 1, 0)
        return actions

    def _bouts(self, walking, nearest):
        cfg, n = self.config, len(self.bout)
        lengths = self.rng.integers(0, cfg.turns_max + 1, size=n)
        left = self.rng.random(n) < 0.5
        wander = self.rng.random(n) < cfg.wander_p
        idle = self.bout == 0
        leaving = idle & walking & (self.turned != FORWARD)  # the table turned away
        self.bout[leaving] = lengths[leaving]
        self.side[leaving] = self.turned[leaving]
        start = idle & ~leaving & walking & wander & (nearest > cfg.open_m)
        self.bout[start] = np.maximum(lengths[start], 1)
        self.side[start] = np.where(left[start], TURN_LEFT, TURN_RIGHT)

    def _looks(self, walking, nearest):
        look = (self.bout == 0) & (self.back == 0) & walking & \
            ((self.strides >= self.look.every) | (self.due > 0)) & (nearest > self.look.clear_m)
        self.due[look & (self.due > 0)] -= 1
        self.look_side[look] = TURN_LEFT + TURN_RIGHT - self.look_side[look]
        self.side[look] = self.look_side[look]
        self.bout[look] = self.back[look] = self.look.turns
        self.looking |= look

    def reset(self, robots=slice(None)):
        self.bout[robots] = self.back[robots] = self.strides[robots] = 0
        self.due[robots] = self.look.start if self.look else 0
        self.looking[robots] = False
        self.turned[robots] = FORWARD


class Bounce:
    """The random-bounce baseline, a policy (phi, rng) -> actions: forward until the
    front reading is mostly near (or a side's almost only near: a wall it walks into at
    a glancing angle), then turn a random angle (1 to `turns` turns), away from the
    nearer side (either way for the front alone). Turning at every near side instead, it
    kept 60 cm from all walls and covered 10% of a room in 7000 steps, not 14%."""

    def __init__(self, turns=12):
        self.turns, self.bout, self.side = turns, None, None

    def __call__(self, phi, rng):
        phi = np.atleast_2d(phi)
        n = len(phi)
        if self.bout is None:
            self.bout, self.side = np.zeros(n, dtype=int), np.full(n, TURN_LEFT)
        near = phi @ (STATE_DIGITS == NEAR)  # (N, 3): left, front, right mostly near
        blocked = ((near[:, 1] > 0.5) | (near[:, [0, 2]].max(axis=1) > 0.9)) & \
            (self.bout == 0)
        lengths = rng.integers(1, self.turns + 1, size=n)
        coin = np.where(rng.random(n) < 0.5, TURN_LEFT, TURN_RIGHT)
        away = np.where(near[:, 0] > near[:, 2], TURN_RIGHT,
                        np.where(near[:, 2] > near[:, 0], TURN_LEFT, coin))
        self.bout[blocked] = lengths[blocked]
        self.side[blocked] = away[blocked]
        turning = self.bout > 0
        self.bout[turning] -= 1
        return np.where(turning, self.side, FORWARD)

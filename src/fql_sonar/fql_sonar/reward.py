"""The step reward: one definition for the sim, the batched world and the online learner."""

import math
from dataclasses import dataclass

import numpy as np

from fql_sonar import fuzzy_kernels
from fql_sonar.fuzzy import STATE_REWARDS
from fql_sonar.fuzzy_kernels import fuzzy_memberships
from fql_sonar.settings import check

# (field, type, lowest, highest, help): the learner's parameters and train's options.
REWARD_SETTINGS = [
    ('collision_penalty', float, -1e6, 0.0, 'reward of a collision (terminal)'),
    ('turn_cost', float, 0.0, 100.0, "subtracted from a turn's reward; 0: the paper's reward"),
    ('new_cell_reward', float, 0.0, 1000.0,
     'added for a stride onto a 10 cm cell of odom not visited in the episode (needs '
     "odometry); 0: the paper's reward"),
]


@dataclass(frozen=True)
class RewardConfig:
    fuzzy: bool = True  # eqs. 6-7 of what the sonars read; False: 0 a step (Fig. 5)
    collision_penalty: float = -100.0
    # 0 is the paper's reward, under which spinning in place is optimal (see
    # docs/results.md); 2 makes the learned policies move.
    turn_cost: float = 2.0
    # `NewGround`: the fuzzy reward pays for open space around the robot, this for going
    # somewhere.
    new_cell_reward: float = 0.0

    def __post_init__(self):
        check(self, REWARD_SETTINGS)


PAPER_REWARD = RewardConfig(turn_cost=0.0)


def sonar_reward(ranges_m, min_range_m, max_range_m):
    """Eqs. 6-7 of what the sonars read (metres, REP 117); shape ranges.shape[:-1], NaN
    where a reading is NaN. The bits of `fuzzy.fuzzy_reward(to_centimetres(...))`."""
    mu, _ = fuzzy_memberships(ranges_m, min_range_m, max_range_m)
    return reward_of(mu).reshape(np.shape(ranges_m)[:-1])[()]


def cone_rewards(readings_m, cone_of, min_range_m, max_range_m):
    """`sonar_reward` of scans gathered from readings (N, D) in metres: (N, K), the scan
    of (cone_of[k, 0], cone_of[k, 1], cone_of[k, 2]) of each row. The memberships are
    taken once for each distinct reading, however many scans share it: the 12800 cone
    readings of a map with the ideal sonar are some 60 values."""
    values, index = fuzzy_kernels.distinct(readings_m)
    mu, valid = fuzzy_kernels.reading_memberships(values[:, None], min_range_m, max_range_m)
    out = np.empty((len(readings_m), len(cone_of)))
    if not (valid and fuzzy_kernels.cone_rewards(mu[:, 0], index.reshape(np.shape(readings_m)),
                                           np.ascontiguousarray(cone_of), STATE_REWARDS,
                                           out)):
        raise ValueError('a scan of NaN readings, or one that activates no state')
    return out


def reward_of(mu):
    """`sonar_reward` of memberships mu (N, 3, 3) from `fuzzy_kernels.fuzzy_memberships`: (N,)."""
    out = np.empty(len(mu))
    if not fuzzy_kernels.rewards(mu, STATE_REWARDS, out):
        raise ValueError('activations have a zero total: invalid scan')
    return out


_SCALARS = (bool, int, float, np.generic)


def step_reward(sonar_value, collided, turned, config=RewardConfig()):
    """The collision penalty; else the sonar reward (0 without the fuzzy reward), less
    the turn cost for a turn. Elementwise over arrays."""
    base = sonar_value if config.fuzzy else 0.0
    if isinstance(collided, _SCALARS) and isinstance(base, _SCALARS):
        # One robot: a tenth of np.where's cost (and of np.ndim's test).
        return config.collision_penalty if collided else base - config.turn_cost * turned
    return np.where(collided, config.collision_penalty,
                    base - config.turn_cost * np.asarray(turned))


GROUND_CELL_M = 0.1  # new ground is counted in the squares the sim's maps are made of


class NewGround:
    """The cells each of n robots has stood on in its episode: `entered` tells a stride
    that reached a new one. Cells are (row, column) pairs, or poses' (x, y) in metres
    through `cell_of`."""

    def __init__(self, n):
        self.seen = [set() for _ in range(n)]

    def entered(self, cells, walked):
        """cells (n, 2), walked (n,) -> (n,) bools: a stride onto an unvisited cell. A
        robot without a cell (None) enters none."""
        out = np.zeros(len(self.seen), dtype=bool)
        # Python's ints from a batch's array at once: converting them one by one was
        # a tenth of the shapes job's time.
        rows = cells.tolist() if isinstance(cells, np.ndarray) else cells
        for k, (cell, stride) in enumerate(zip(rows, np.asarray(walked).tolist(),
                                               strict=True)):
            if cell is None:
                continue
            cell = tuple(cell)
            out[k] = stride and cell not in self.seen[k]
            self.seen[k].add(cell)
        return out

    def reset(self, rows, cells):
        """New episodes of robots `rows`, standing on `cells` (None: not known yet)."""
        for k, cell in zip(rows, cells, strict=True):
            self.seen[k] = set() if cell is None else {tuple(int(c) for c in cell)}


def cell_of(x, y):
    """The (row, column) of ground under a pose in metres; None for a NaN pose."""
    if math.isnan(x) or math.isnan(y):
        return None
    return math.floor(y / GROUND_CELL_M), math.floor(x / GROUND_CELL_M)

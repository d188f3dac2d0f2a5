"""The step reward: one definition for the sim, the batched world and the online learner."""

import numpy as np

from fql_sonar.fuzzy import fuzzy_reward
from fql_sonar.ranges import to_centimetres


def sonar_reward(ranges_m, min_range_m, max_range_m):
    """Eqs. 6-7 of what the sonars read (metres, REP 117); shape ranges.shape[:-1]."""
    return fuzzy_reward(to_centimetres(ranges_m, min_range_m, max_range_m))


def step_reward(sonar_value, collided, turned, fuzzy=True, collision_penalty=-100.0,
                turn_cost=0.0):
    """The collision penalty; else the sonar reward (0 without the fuzzy reward), less
    turn_cost for a turn. Elementwise over arrays."""
    base = sonar_value if fuzzy else 0.0
    if np.ndim(collided) == 0 and np.ndim(base) == 0:  # one robot: a tenth of np.where's cost
        return collision_penalty if collided else base - turn_cost * turned
    return np.where(collided, collision_penalty, base - turn_cost * np.asarray(turned))

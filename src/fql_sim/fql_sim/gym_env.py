"""The world as a Gymnasium environment: an optional extra, the only module that imports
gymnasium (`bash ros2_ws/setup.sh --extras` installs it).

    import gymnasium as gym
    env = gym.make('fql_sim.gym_env:fql_sim/Hexapod-v0', sonar_preset='hc_sr04',
                   motion='continuous', steps_per_episode=500, map_family='rooms')

Observations are the (left, front, right) sonar ranges in metres, Box(3) with +inf for
nothing in range (REP 117); actions are Discrete(3): forward, turn left, turn right
(fql_sonar.Action). Keyword arguments are a sonar preset, a motion mode and any
WorldConfig field. `reset(seed=s)` builds the map from s, so an episode sequence equals
`GridWorld(config, seed=s)` reset again and again.

world='shapes' is the CR-6 as built (fql_sim.shape_world: its footprint and sonar mounts,
the sonar per kind of target, family maps at 0.15 m a cell, the robot's sonar and gait
unless given); sonar_box=True draws each episode's sonar numbers from their box (a
path: the box with the numbers you measured, fql_sim.echoes.load_sonar_box), and
calibration a robot of one's own (a cr6_driver calibration file: its footprint and sonar
mounts; default the installed one).
"""

import gymnasium
import numpy as np
from gymnasium import spaces

from fql_sim.config import PAPER_WORLD, ROBOT_WORLD, make_world
from fql_sim.echoes import SONAR_BOX, EchoModel, check_inside, load_sonar_box
from fql_sim.shape_world import SHAPE_CELL_M, ShapeWorld, robot_as_built
from fql_sim.world import GridWorld

ENV_ID = 'fql_sim/Hexapod-v0'


class HexapodEnv(gymnasium.Env):
    metadata = {'render_modes': []}

    def __init__(self, world='grid', sonar_box=False, calibration=None, **fields):
        if world not in ('grid', 'shapes'):
            raise ValueError(f'world must be grid or shapes, got {world!r}')
        shapes = world == 'shapes'
        for name, value in (('calibration', calibration), ('sonar_box', sonar_box)):
            if value and not shapes:
                raise ValueError(f"{name} is the shape world's: give world='shapes'")
        defaults = {**ROBOT_WORLD, 'cell_m': SHAPE_CELL_M} if shapes else PAPER_WORLD
        self.config = make_world(**{**defaults, **fields})
        if shapes:
            robot, box = robot_as_built(calibration), self._box(sonar_box)
            self.make = lambda seed: ShapeWorld(self.config, robot, seed=seed, box=box)
        else:
            self.make = lambda seed: GridWorld(self.config, seed=seed)
        self.observation_space = spaces.Box(0.0, np.inf, shape=(3,), dtype=np.float64)
        self.action_space = spaces.Discrete(3)
        self.world = None

    def _box(self, sonar_box):
        if sonar_box is False or sonar_box is None:
            return None
        box = SONAR_BOX if sonar_box is True else load_sonar_box(sonar_box)
        check_inside(box, EchoModel(), self.config.dropout, self.config.contact_loss)
        return box

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        if seed is not None or self.world is None:
            # A new seed is a new map, as GridWorld(config, seed) makes it.
            first = seed if seed is not None else int(self.np_random.integers(2**31))
            self.world = self.make(first)
        return self.world.reset(options=options)

    def step(self, action):
        if not self.action_space.contains(action):
            raise ValueError(f'action must be 0, 1 or 2 (forward, left, right), got {action!r}')
        return self.world.step(int(action))


if ENV_ID not in gymnasium.registry:
    gymnasium.register(ENV_ID, entry_point=HexapodEnv)

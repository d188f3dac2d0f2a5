"""The sonar memory on the batched world's robots, fed by their odometry with the
world's error model: what the learner's input is on the robot, for evaluation and
training without ROS."""

import dataclasses

import numpy as np

from fql_sim.motion import action_motion
from fql_sim.odometry import Odometry
from fql_sonar.sonar_memory import SonarMemory


class Remembered:
    def __init__(self, world, seeds, config):
        if not world.config.continuous:
            raise ValueError('the sonar memory needs continuous motion (--motion continuous)')
        self.world = world
        self.odometry = Odometry(world.config, seeds)
        mounts = getattr(world, 'mounts', None)  # the shape world's CR-6: x, y, yaw each
        if mounts is not None:
            config = dataclasses.replace(config, sonar_mounts_m=tuple(map(tuple, mounts[:, :2])),
                                         sonar_angles_deg=tuple(mounts[:, 2]))
        self.memory = SonarMemory(config, world.n)
        self.restart(np.arange(world.n))

    def __call__(self, ranges, heard):
        """ranges (N, 3), what to act on; heard (N, 3), the live echoes."""
        return self.memory(ranges, self.odometry.poses, heard)

    def moved(self, actions):
        self.odometry.step(*action_motion(self.world.config, actions))

    def restart(self, rows):
        """New episodes in rows: odometry from their new poses, nothing remembered."""
        self.odometry.reset(rows, self.world.xy[rows], self.world.theta[rows])
        self.memory.reset(rows)

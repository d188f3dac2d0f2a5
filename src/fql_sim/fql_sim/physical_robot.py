"""The emulator's body on MuJoCo (`emulator --physics mujoco`): the SSC-32 moves walk the
legs of fql_sim.physics.Cr6Physics, stepped with the wall clock, and the body is where
the physics has it, not where the gait's geometry says. The room is a shape world's
(fql_sim.shape_world) in 3-D (fql_sim.scene): its walls, legs, tops and seats stand in
the physics, and a contact is any part of the robot touching one of them, which pushes
back; low obstacles lie on the floor, to be walked over. The sonars hear the 3-D room
from their mounts as the body carries them (fql_sim.sonar3d), with the pings' faults of
the world's sonar preset.
"""

import functools
import math
import time

import numpy as np

from fql_sim.mujoco_model import load_physics
from fql_sim.physics import Cr6Physics
from fql_sim.scene import furnish
from fql_sim.sonar3d import Sonar3d

TOO_FAR_BEHIND_S = 0.5  # a busy machine: the physics skips what it cannot catch up
TOLD = functools.partial(print, flush=True)  # the emulator's log, read as it runs
START_CLEAR_M = 0.35  # no low obstacle under the robot where it starts: its reach and more


class PhysicalRobot:
    """The emulator's Robot (on_move, sonar_cm, contacts) with MuJoCo legs; cal and
    calibration_path are the robot's own, which the driver's may not match."""

    def __init__(self, cal, calibration_path, world, clock=time.monotonic, start=None,
                 low=0, seed=0, log=TOLD):
        """start: (x, y, heading) in the room; default: the world's own start. low: how
        many low obstacles lie on the floor; seed: the furniture's heights and their
        places; log: where moves and contacts are told, as the emulator prints them."""
        self.world, self.clock, self.log = world, clock, log
        world.reset()
        if start is not None:
            world.place(start)
        self.start = world.pose()
        batch = world.batch
        m = batch.map_index[0]
        self.scene = furnish(batch.scenes[m], np.random.default_rng(seed), batch.starts_of(m),
                             low, (self.start[:2], START_CLEAR_M))
        self.physics = Cr6Physics(cal, load_physics(calibration_path), self.scene.xml(),
                                  self.start)
        self.sonar = Sonar3d(self.scene, self.physics.model, self.physics.data,
                             batch.echo_model)
        self.touching = False
        self.contacts = self.blocked = 0
        self.move_end = 0.0
        self.stepped = clock()
        self.falls = 0
        self.fallen = False

    def on_move(self, move):
        self.advance()
        self.physics.move(move.pulses, move.time_ms or 0)
        self.move_end = self.clock() + (move.time_ms or 0) / 1000.0
        self.blocked += self.touching  # a move made against something
        if not self.touching:  # as the geometric body says it, for the same readers
            x, y, heading = self.pose()
            self.log(f'moved to cell {self.world.cell} ({x:.3f}, {y:.3f}) m, '
                     f'{math.degrees(heading):.0f} deg')

    def advance(self):
        """Step the physics up to now; then place the room's robot at its pose."""
        now = self.clock()
        behind = min(now - self.stepped, TOO_FAR_BEHIND_S)
        self.stepped = now
        if behind > 0:
            self.physics.run(behind)
        x, y, yaw = self.pose()
        self.world.place([x, y, yaw])
        touching = self.physics.touching()
        if touching:
            self.contacts += not self.touching
            if not self.touching:
                self.log(f'contact {self.contacts} at cell {self.world.cell} '
                         f'({x:.3f}, {y:.3f}) m')
        self.touching = touching
        roll, pitch, _ = self.physics.tilt()
        fallen = max(abs(roll), abs(pitch)) > math.radians(45)
        self.falls += fallen and not self.fallen
        self.fallen = fallen

    def pose(self):
        """The body's true pose in the room (x, y, heading), the physics'."""
        x, y, heading = self.physics.pose()
        return np.array([x, y, heading % (2 * math.pi)])

    def sonar_cm(self):
        self.advance()
        raw = [self.sonar.echo(p, axis)[0] for p, axis in
               self.physics.sonars(self.world.batch.mounts)]
        obs = self.world.batch.with_faults(np.array([raw]), np.zeros(1, dtype=np.intp))[0]
        if self.touching:
            obs[1] = 0.0  # the front sonar at contact, as the shape world has it
        return [v * 100.0 for v in obs]

"""The emulator's body on MuJoCo (`emulator --physics mujoco`): the SSC-32 moves walk the
legs of fql_sim.physics.Cr6Physics, stepped with the wall clock, and the body is where
the physics has it, not where the gait's geometry says. The room is a shape world's
(fql_sim.shape_world): the sonars hear it from their mounts at the physics pose, with
the shapes' sonar physics, and a contact is the footprint touching a shape there. The
room's shapes are not in the physics: a contact is counted, not felt.
"""

import math
import time

import numpy as np

from fql_sim.body import touches
from fql_sim.mujoco_model import load_physics
from fql_sim.physics import Cr6Physics

TOO_FAR_BEHIND_S = 0.5  # a busy machine: the physics skips what it cannot catch up


class PhysicalRobot:
    """The emulator's Robot (on_move, sonar_cm, contacts) with MuJoCo legs; cal and
    calibration_path are the robot's own, which the driver's may not match."""

    def __init__(self, cal, calibration_path, world, clock=time.monotonic):
        self.world, self.clock = world, clock
        self.physics = Cr6Physics(cal, load_physics(calibration_path))
        world.reset()
        self.start = world.pose()  # the physics' origin is this pose in the room
        self.footprint = world.batch.robot.footprint
        self.scene = world.batch.scenes[world.batch.map_index[0]]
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
        if not self.touching:  # as the geometric body says it, for the same readers
            x, y, heading = self.pose()
            print(f'moved to cell {self.world.cell} ({x:.3f}, {y:.3f}) m, '
                  f'{math.degrees(heading):.0f} deg', flush=True)

    def advance(self):
        """Step the physics up to now; then place the room's robot at its pose."""
        now = self.clock()
        behind = min(now - self.stepped, TOO_FAR_BEHIND_S)
        self.stepped = now
        if behind > 0:
            self.physics.run(behind)
        x, y, yaw = self.pose()
        self.world.place([x, y, yaw])
        touching = touches(self.footprint, self.scene, x, y, yaw)
        if touching:
            self.blocked += 1
            self.contacts += not self.touching
            if not self.touching:
                print(f'contact {self.contacts} at cell {self.world.cell} ({x:.3f}, {y:.3f}) m',
                      flush=True)
        self.touching = touching
        roll, pitch, _ = self.physics.tilt()
        fallen = max(abs(roll), abs(pitch)) > math.radians(45)
        self.falls += fallen and not self.fallen
        self.fallen = fallen

    def pose(self):
        """The body's true pose in the room (x, y, heading): the physics' from the start."""
        px, py, pyaw = self.physics.pose()
        x0, y0, h0 = self.start
        c, s = math.cos(h0), math.sin(h0)
        return np.array([x0 + c * px - s * py, y0 + s * px + c * py,
                         (h0 + pyaw) % (2 * math.pi)])

    def sonar_cm(self):
        self.advance()
        obs = self.world.observe()
        if self.touching:
            obs[1] = 0.0  # the front sonar at contact, as the shape world has it
        return [v * 100.0 for v in obs]

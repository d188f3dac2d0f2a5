"""Dead reckoning from the gait the driver sent (ROS-free).

Each group move that went out to the SSC-32 moves the body as its grounded feet say
(`gait.body_motion`): the pose integrates what was sent, not what cmd_vel asked for, so
a gait still finishing its cycle, a stand, or a move refused by a closed port count as
they are. Poses are in the odom frame (REP 105): x, y in metres from where the driver
started, yaw in radians.
"""

import math

from cr6_driver.gait import body_motion


class GaitOdometry:
    def __init__(self, cal):
        self.cal = cal
        self.last = None  # the pulses of the last move sent
        self.pose = (0.0, 0.0, 0.0)

    def sent(self, pulses):
        """A group move went out: move the pose by the body motion since the last one."""
        if self.last is not None:
            dx, dyaw = body_motion(self.cal, self.last, pulses)
            x, y, yaw = self.pose
            # The push moves the body along its heading at the move's start, then turns it.
            self.pose = (x + dx * math.cos(yaw), y + dx * math.sin(yaw),
                         math.remainder(yaw + dyaw, 2 * math.pi))
        self.last = {**(self.last or {}), **pulses}

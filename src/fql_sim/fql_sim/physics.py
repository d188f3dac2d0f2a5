"""The CR-6 in MuJoCo (an extra: `setup.sh --extras`), driven as the SSC-32 drives it:
group moves of pulses per channel over a time, decoded into joint targets through the
robot's own calibration (its zero, direction and us-per-degree), which need not be the
one the driver was given. The body's pose is read from the physics, not from the gait's
geometry.

A group move `#<ch>P<us>...T<ms>` brings every servo named to its target at the same
time, T ms from now, each setpoint moving linearly (the SSC-32's manual); a servo cannot
follow faster than its speed (the `physics` section's servo_speed_dps), so its setpoint
moves at most that fast.
"""

import math

import mujoco
import numpy as np

from cr6_driver.kinematics import JOINTS, ik, neutral_foot
from fql_sim.mujoco_model import ROBOT_GROUP, joint_name, mjcf
from fql_sim.scene import SCENE_GROUP


class Cr6Physics:
    """scene: MJCF worldbody geoms (fql_sim.scene.Scene.xml); start: where the robot
    stands in it, (x, y, heading) in metres and radians."""

    def __init__(self, cal, physics, scene='', start=(0.0, 0.0, 0.0)):
        self.cal, self.physics, self.start = cal, physics, tuple(start)
        self.model = mujoco.MjModel.from_xml_string(mjcf(cal, physics, scene))
        groups = self.model.geom_group
        self.robot_geoms = groups == ROBOT_GROUP
        self.scene_geoms = groups == SCENE_GROUP
        self.data = mujoco.MjData(self.model)
        self.body = self.model.body('body').id
        # channel -> (actuator index, the joint's calibration)
        self.channels = {
            joint.channel: (self.model.actuator(joint_name(leg, name)).id, joint)
            for leg in cal.legs for name, joint in zip(JOINTS, leg.joints, strict=True)}
        self.target = np.zeros(self.model.nu)  # radians, where each move ends
        self.rate = np.zeros(self.model.nu)  # radians a second its setpoint moves
        self.stand()

    def stand(self):
        """The robot standing on its neutral feet, at rest, its setpoints there."""
        mujoco.mj_resetData(self.model, self.data)
        for leg in self.cal.legs:
            angles, _ = ik(self.cal, leg, neutral_foot(self.cal, leg))
            for name, a in zip(JOINTS, np.radians(angles), strict=True):
                self.data.joint(joint_name(leg, name)).qpos[0] = a
                self.data.ctrl[self.model.actuator(joint_name(leg, name)).id] = a
        x, y, heading = self.start
        self.data.qpos[:3] = x, y, self.cal.stand_height_m + self.physics.foot_radius_m
        self.data.qpos[3:7] = math.cos(heading / 2), 0.0, 0.0, math.sin(heading / 2)
        self.target[:] = self.data.ctrl
        self.rate[:] = 0.0
        mujoco.mj_forward(self.model, self.data)

    def move(self, pulses, time_ms):
        """A group move: {channel: pulse us}, all there in time_ms (as the board)."""
        us_per_degree = self.cal.us_per_degree
        seconds = max(time_ms, 1) / 1000.0
        top = math.radians(self.physics.servo_speed_dps)
        for channel, us in pulses.items():
            if channel not in self.channels:
                continue  # a channel the robot has no servo on: the board drives nothing
            k, joint = self.channels[channel]
            angle = math.radians((us - joint.zero_us) / (joint.direction * us_per_degree))
            self.target[k] = angle
            self.rate[k] = min(abs(angle - self.data.ctrl[k]) / seconds, top)

    def run(self, seconds):
        """Step the physics for this long, the setpoints moving towards their targets."""
        dt = self.model.opt.timestep
        for _ in range(max(1, round(seconds / dt))):
            gap = self.target - self.data.ctrl
            self.data.ctrl += np.clip(gap, -self.rate * dt, self.rate * dt)
            mujoco.mj_step(self.model, self.data)

    def pose(self):
        """(x, y, yaw) of the body in the world, metres and radians."""
        w, x, y, z = self.data.qpos[3:7]
        yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
        return np.array([self.data.qpos[0], self.data.qpos[1], yaw])

    def touching(self):
        """Whether any part of the robot touches any of the scene's shapes now."""
        contacts = self.data.contact[:self.data.ncon]
        a, b = contacts.geom1, contacts.geom2
        return bool(((self.robot_geoms[a] & self.scene_geoms[b]) |
                     (self.robot_geoms[b] & self.scene_geoms[a])).any())

    def tilt(self):
        """(roll, pitch) of the body, radians, and its height above the floor, metres."""
        w, x, y, z = self.data.qpos[3:7]
        roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
        pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
        return roll, pitch, float(self.data.qpos[2])

    def sonars(self, mounts):
        """[(position (3,), unit axis (3,))] in the world of each sonar mount (x, y, yaw
        degrees in the body frame, sonar_z_m above its origin), as the body stands now."""
        rotation = self.data.xmat[self.body].reshape(3, 3)
        at = self.data.xpos[self.body]
        z = self.physics.sonar_z_m
        return [(at + rotation @ (x, y, z), rotation @ (math.cos(math.radians(yaw)),
                                                        math.sin(math.radians(yaw)), 0.0))
                for x, y, yaw in mounts]

"""The CR-6 as a MuJoCo model (MJCF), generated from its calibration
(params/cr6_calibration.yaml): the body, and per leg a coxa (yaw), a femur and a tibia
(pitch) as hinges with the calibration's axes and limits, capsule segments, sphere feet.
Each joint is a servo: a position actuator with the stall torque as its force limit.
The numbers the geometry does not hold (masses, servo, friction, timestep) come from the
calibration's `physics` section, each with its source or marked as an estimate there.

Joint angles follow cr6_driver.kinematics: coxa 0 along the mount's yaw, femur 0
horizontal and positive up, tibia from the femur, negative down. The body frame's origin
is the plane of the coxa pivots; a foot's site is the tip that cr6_driver.kinematics.fk
places. No mesh files: only primitives. This module builds text; mujoco itself (an
extra) is imported by its users.
"""

import math
from dataclasses import dataclass, fields
from pathlib import Path

import yaml

from cr6_driver.kinematics import JOINTS


@dataclass(frozen=True)
class Physics:
    body_kg: float = 1.2
    coxa_kg: float = 0.06
    femur_kg: float = 0.07
    tibia_kg: float = 0.04
    leg_radius_m: float = 0.01
    foot_radius_m: float = 0.006
    body_half_height_m: float = 0.02
    servo_torque_nm: float = 1.08
    servo_speed_dps: float = 428.0
    servo_kp: float = 20.0
    joint_damping: float = 0.2
    armature: float = 0.002
    foot_friction: float = 0.9
    sonar_z_m: float = 0.01
    timestep_s: float = 0.002

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f'physics: {f.name} must be a number above 0, got {value!r}')


def load_physics(path):
    """The `physics` section of a calibration file; ValueError names a bad or unknown
    entry. A file without the section gets the defaults above (the shipped numbers)."""
    try:
        doc = yaml.safe_load(Path(path).read_text()) or {}
    except (OSError, yaml.YAMLError) as err:
        raise ValueError(f'cannot read calibration {path}: {err}') from err
    section = doc.get('physics') or {}
    known = {f.name for f in fields(Physics)}
    unknown = sorted(set(section) - known)
    if unknown:
        raise ValueError(f'calibration {path}: physics has no {", ".join(unknown)}; it has '
                         f'{", ".join(sorted(known))}')
    return Physics(**section)


ROBOT_GROUP = 1  # geom group: sonar rays and contact counts leave the robot's out (the
# scene's groups: fql_sim.scene)


def joint_name(leg, joint):
    return f'{leg.name}_{joint}'


def mjcf(cal, physics, scene=''):
    """The model's XML: the robot on a floor, with scene (MJCF worldbody elements) beside
    it. The robot's geoms are in ROBOT_GROUP, so that sonar rays can leave them out."""
    p = physics
    legs = '\n'.join(_leg(cal, p, leg) for leg in cal.legs)
    actuators = '\n'.join(
        f'    <position name="{joint_name(leg, j)}" joint="{joint_name(leg, j)}" '
        f'kp="{p.servo_kp:g}" forcerange="{-p.servo_torque_nm:g} {p.servo_torque_nm:g}" '
        f'ctrlrange="{math.radians(joint.min_deg):.6f} {math.radians(joint.max_deg):.6f}"/>'
        for leg in cal.legs for j, joint in zip(JOINTS, leg.joints, strict=True))
    xs = [leg.x for leg in cal.legs]
    ys = [leg.y for leg in cal.legs]
    half = (max(xs) - min(xs)) / 2, (max(ys) - min(ys)) / 2, p.body_half_height_m
    start = cal.stand_height_m + p.foot_radius_m + 0.01
    return f"""<mujoco model="cr6">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{p.timestep_s:g}" integrator="implicitfast" cone="elliptic"/>
  <default>
    <joint damping="{p.joint_damping:g}" armature="{p.armature:g}"/>
    <geom friction="{p.foot_friction:g} 0.01 0.001"/>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="20 20 0.1"/>
{scene}
    <body name="body" pos="0 0 {start:g}">
      <freejoint name="body"/>
      <geom name="body" type="box" size="{half[0]:g} {half[1]:g} {half[2]:g}"
            mass="{p.body_kg:g}" group="{ROBOT_GROUP}"/>
{legs}
    </body>
  </worldbody>
  <actuator>
{actuators}
  </actuator>
</mujoco>
"""


def _leg(cal, p, leg):
    """A leg's bodies: the coxa hinge about z at the mount, the femur and tibia hinges
    about -y (so that a positive angle lifts), as cr6_driver.kinematics has them. The
    tibia's capsule ends a radius short of the tip, so that the foot touches first."""
    n = leg.name
    coxa, femur, tibia = leg.joints
    r = p.leg_radius_m

    def rng(j):
        return f'range="{math.radians(j.min_deg):.6f} {math.radians(j.max_deg):.6f}"'

    yaw = math.radians(leg.yaw_deg)
    return f"""      <body name="{n}_coxa" pos="{leg.x:g} {leg.y:g} 0" euler="0 0 {yaw:.6f}">
        <joint name="{n}_coxa" axis="0 0 1" {rng(coxa)}/>
        <geom type="capsule" fromto="0 0 0 {cal.coxa_m:g} 0 0" size="{r:g}"
              mass="{p.coxa_kg:g}" group="{ROBOT_GROUP}"/>
        <body name="{n}_femur" pos="{cal.coxa_m:g} 0 0">
          <joint name="{n}_femur" axis="0 -1 0" {rng(femur)}/>
          <geom type="capsule" fromto="0 0 0 {cal.femur_m:g} 0 0" size="{r:g}"
                mass="{p.femur_kg:g}" group="{ROBOT_GROUP}"/>
          <body name="{n}_tibia" pos="{cal.femur_m:g} 0 0">
            <joint name="{n}_tibia" axis="0 -1 0" {rng(tibia)}/>
            <geom type="capsule" fromto="0 0 0 {cal.tibia_m - r:g} 0 0" size="{r:g}"
                  mass="{p.tibia_kg:g}" group="{ROBOT_GROUP}"/>
            <geom name="{n}_foot" type="sphere" pos="{cal.tibia_m:g} 0 0"
                  size="{p.foot_radius_m:g}" density="0" group="{ROBOT_GROUP}"/>
            <site name="{n}_foot" pos="{cal.tibia_m:g} 0 0"/>
          </body>
        </body>
      </body>"""

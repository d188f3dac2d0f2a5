"""The tripod gait: one SSC-32 group move per phase, from the action (ROS-free).

Two tripods alternate: while one is lifted and swings forward, the other pushes the
body. Feet are placed at +1/2 or -1/2 of a step (a stride forward, or a yaw for a
turn) around where they stand.
"""

import math
from dataclasses import dataclass

import numpy as np

from cr6_driver.kinematics import fk, from_pulses, ik, neutral_foot, to_pulses
from fql_sonar import Action

TRIPOD = {'left_front': 'A', 'right_middle': 'A', 'left_rear': 'A',
          'right_front': 'B', 'left_middle': 'B', 'right_rear': 'B'}
# (lifted tripod or None, step fraction of tripod A, step fraction of tripod B)
PHASES = (('A', 0.5, -0.5), (None, 0.5, -0.5), ('B', -0.5, 0.5), (None, -0.5, 0.5))
# The same, each swing lifting in place first: a foot then crosses at its full lift, so
# a threshold below lift_m does not catch it (the physics: a 4 cm strip stops the arc).
LIFT_FIRST = (('A', -0.5, 0.5), ('A', 0.5, -0.5), (None, 0.5, -0.5),
              ('B', 0.5, -0.5), ('B', -0.5, 0.5), (None, -0.5, 0.5))
SWINGS = {'arc': PHASES, 'lift': LIFT_FIRST}
STAND = ((None, 0.0, 0.0),)


@dataclass(frozen=True)
class GaitConfig:
    stride_m: float = 0.04
    turn_deg: float = 15.0
    lift_m: float = 0.03
    phase_ms: int = 250
    swing: str = 'arc'  # arc: a swing lifts as it moves; lift: it lifts first (SWINGS)

    def __post_init__(self):
        if self.swing not in SWINGS:
            raise ValueError(f'swing must be {" or ".join(SWINGS)}, got {self.swing!r}')


def _step(action, gait):
    """(dx, dyaw_rad) of one whole step for an action."""
    return {
        Action.FORWARD: (gait.stride_m, 0.0),
        Action.TURN_LEFT: (0.0, math.radians(gait.turn_deg)),
        Action.TURN_RIGHT: (0.0, -math.radians(gait.turn_deg)),
    }[action]


def _place(point, dx, dyaw):
    c, s = math.cos(dyaw), math.sin(dyaw)
    return np.array([c * point[0] - s * point[1] + dx, s * point[0] + c * point[1], point[2]])


def phases(cal, action, gait=None):
    """[(pulses {channel: us}, [legs clamped]), ...] for one gait cycle; None stands."""
    gait = gait or GaitConfig()
    dx, dyaw = (0.0, 0.0) if action is None else _step(Action(action), gait)
    out = []
    for lifted, frac_a, frac_b in (STAND if action is None else SWINGS[gait.swing]):
        pulses, clamped = {}, []
        for leg in cal.legs:
            tripod = TRIPOD[leg.name]
            f = frac_a if tripod == 'A' else frac_b
            foot = _place(neutral_foot(cal, leg), f * dx, f * dyaw)
            if lifted == tripod:
                foot[2] += gait.lift_m
            angles, was_clamped = ik(cal, leg, foot)
            if was_clamped:
                clamped.append(leg.name)
            pulses.update(to_pulses(cal, leg, angles))
        out.append((pulses, clamped))
    return out


def feet(cal, pulses):
    """Body points (6, 3) of the feet, LEGS order, from a full set of pulses."""
    return np.array([fk(cal, leg, from_pulses(cal, leg, pulses)) for leg in cal.legs])


def body_motion(cal, before, after, ground_tol=0.005):
    """(dx, dyaw_rad) of the body between two poses, from the feet that stayed down.

    Grounded feet are fixed in the world, so the body moved by the opposite of their
    motion in the body frame. (0, 0) when fewer than three feet stayed down.
    """
    a, b = feet(cal, before), feet(cal, after)
    down = (np.abs(a[:, 2] + cal.stand_height_m) < ground_tol) & (
        np.abs(b[:, 2] + cal.stand_height_m) < ground_tol)
    if down.sum() < 3:
        return 0.0, 0.0
    a, b = a[down, :2], b[down, :2]
    # Least-squares rigid motion b = R a + t of the feet; the body's is its inverse.
    ca, cb = a.mean(axis=0), b.mean(axis=0)
    h = (a - ca).T @ (b - cb)
    yaw = math.atan2(h[0, 1] - h[1, 0], h[0, 0] + h[1, 1])
    c, s = math.cos(yaw), math.sin(yaw)
    t = cb - np.array([[c, -s], [s, c]]) @ ca
    return float(-t[0]), float(-yaw)



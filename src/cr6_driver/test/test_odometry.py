import math
from pathlib import Path

import pytest

from cr6_driver.gait import body_motion, phases
from cr6_driver.kinematics import load_calibration
from cr6_driver.odometry import GaitOdometry
from fql_sonar import Action

CAL = load_calibration(Path(__file__).resolve().parents[3] / 'params' / 'cr6_calibration.yaml')


def send(odo, action, count):
    cycle = phases(CAL, action)
    moves = [cycle[k % len(cycle)][0] for k in range(count)]
    for pulses in moves:
        odo.sent(pulses)
    return moves


def test_a_forward_gait_walks_its_strides():
    odo = GaitOdometry(CAL)
    send(odo, None, 1)  # standing
    send(odo, Action.FORWARD, 5)
    # Half a stride as the first tripod lifts, then a whole one at each push: 2.5 strides.
    x, y, yaw = odo.pose
    assert (x, y, yaw) == pytest.approx((2.5 * 0.04, 0.0, 0.0), abs=1e-3)


def test_a_turn_turns_its_degrees_in_place():
    odo = GaitOdometry(CAL)
    send(odo, None, 1)
    send(odo, Action.TURN_LEFT, 9)  # half a push, then four: 4.5 * 15 degrees
    x, y, yaw = odo.pose
    assert math.hypot(x, y) < 1e-3 and math.degrees(yaw) == pytest.approx(67.5, abs=0.5)


def test_the_pose_is_the_composition_of_the_moves_sent_exactly():
    odo = GaitOdometry(CAL)
    moves = send(odo, None, 1) + send(odo, Action.FORWARD, 4) + send(odo, Action.TURN_RIGHT, 4) \
        + send(odo, Action.FORWARD, 3)
    x = y = yaw = 0.0
    for before, after in zip(moves, moves[1:], strict=False):
        dx, dyaw = body_motion(CAL, before, after)
        x, y = x + dx * math.cos(yaw), y + dx * math.sin(yaw)
        yaw = math.remainder(yaw + dyaw, 2 * math.pi)
    assert odo.pose == (x, y, yaw)
    assert y < -0.01  # it turned right, then walked


def test_standing_moves_nothing():
    odo = GaitOdometry(CAL)
    send(odo, None, 5)
    assert odo.pose == (0.0, 0.0, 0.0)

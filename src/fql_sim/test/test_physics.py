import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from cr6_driver.gait import GaitConfig, body_motion, phases
from cr6_driver.kinematics import load_calibration
from fql_sim.mujoco_model import load_physics
from fql_sim.physics import Cr6Physics
from fql_sim.scene import furnish
from fql_sim.shapes import shapes
from fql_sonar import Action

CAL_PATH = Path(__file__).resolve().parents[3] / 'params' / 'cr6_calibration.yaml'
GAIT = GaitConfig()


@pytest.fixture(scope='module')
def cal():
    return load_calibration(CAL_PATH)


@pytest.fixture(scope='module')
def robot(cal):
    return Cr6Physics(cal, load_physics(CAL_PATH))


def walk(robot, driver_cal, action, cycles):
    """The body's motion per cycle once walking (dx, dy in its start frame, dyaw), and the
    lowest the body came, from cycles of the gait as the driver sends it."""
    robot.stand()
    cycle = [pulses for pulses, _ in phases(driver_cal, action, GAIT)]
    lowest = math.inf

    def play():
        nonlocal lowest
        for pulses in cycle:
            robot.move(pulses, GAIT.phase_ms)
            robot.run(GAIT.phase_ms / 1000.0)
            lowest = min(lowest, robot.tilt()[2])

    play()  # from standing, the first cycle is half a stride short
    start, yaw = robot.pose(), 0.0
    before = start
    for _ in range(cycles):
        play()
        now = robot.pose()
        yaw += (now[2] - before[2] + math.pi) % (2 * math.pi) - math.pi
        before = now
    c, s = math.cos(-start[2]), math.sin(-start[2])
    d = now[:2] - start[:2]
    return np.array([c * d[0] - s * d[1], s * d[0] + c * d[1]]) / cycles, yaw / cycles, lowest


def claimed(action):
    """(dx, dyaw) a cycle as the gait claims it: each tripod pushes one whole step."""
    return {Action.FORWARD: (2 * GAIT.stride_m, 0.0),
            Action.TURN_LEFT: (0.0, 2 * math.radians(GAIT.turn_deg)),
            Action.TURN_RIGHT: (0.0, -2 * math.radians(GAIT.turn_deg))}[action]


def geometry(cal, action):
    """(dx, dyaw) per steady cycle as the gait's geometry has it (gait.body_motion)."""
    cycle = [pulses for pulses, _ in phases(cal, action, GAIT)] * 2
    moves = [body_motion(cal, a, b) for a, b in zip(cycle[3:7], cycle[4:8], strict=True)]
    return sum(m[0] for m in moves), sum(m[1] for m in moves)


@pytest.mark.parametrize('action', list(Action))
def test_a_gait_cycle_moves_the_body_as_the_gait_says_within_the_band(cal, robot, action):
    (dx, dy), dyaw, lowest = walk(robot, cal, action, 4)
    want_dx, want_dyaw = claimed(action)
    assert geometry(cal, action) == pytest.approx((want_dx, want_dyaw), abs=1e-9)
    if action == Action.FORWARD:
        assert 0.7 <= dx / want_dx <= 1.1
        assert abs(dy) < 0.05 * want_dx and abs(dyaw) < math.radians(1)
    else:
        assert 0.7 <= dyaw / want_dyaw <= 1.1
        assert math.hypot(dx, dy) < 0.01
    body_bottom = lowest - robot.physics.body_half_height_m
    assert body_bottom > 0.02  # never near the floor: standing on its feet


def test_a_stance_that_does_not_push_walks_nowhere(cal, robot):
    # Every foot back where it stands before it is put down: the tripods lift and swing,
    # and nothing pushes. The gait still claims its stride.
    cycle = [pulses for pulses, _ in phases(cal, Action.FORWARD, GAIT)]
    stand = phases(cal, None, GAIT)[0][0]
    lame = [cycle[0], stand, cycle[2], stand]
    robot.stand()
    start = robot.pose()
    for _ in range(4):
        for pulses in lame:
            robot.move(pulses, GAIT.phase_ms)
            robot.run(GAIT.phase_ms / 1000.0)
    dx = (robot.pose() - start)[0] / 4
    assert dx < 0.7 * claimed(Action.FORWARD)[0]


def test_a_tibia_turning_the_wrong_way_fails_where_the_geometry_cannot_tell(cal, robot):
    # The driver is told the left middle tibia turns the other way; the robot's does not.
    legs = list(cal.legs)
    leg = legs[1]
    tibia = dataclasses.replace(leg.joints[2], direction=-leg.joints[2].direction,
                                zero_us=3000 - leg.joints[2].zero_us)
    legs[1] = dataclasses.replace(leg, joints=(*leg.joints[:2], tibia))
    wrong = dataclasses.replace(cal, legs=tuple(legs))
    want_dx, _ = claimed(Action.FORWARD)
    assert geometry(wrong, Action.FORWARD)[0] == pytest.approx(want_dx)  # all is well to it
    (dx, dy), dyaw, _ = walk(robot, wrong, Action.FORWARD, 4)
    roll, pitch, _ = robot.tilt()
    walked = 0.7 <= dx / want_dx <= 1.1 and abs(dy) < 0.05 * want_dx and \
        abs(dyaw) < math.radians(1)
    upright = max(abs(roll), abs(pitch)) < math.radians(5)
    assert not (walked and upright)


def test_a_wall_in_the_scene_stops_the_legs_and_is_a_contact(cal):
    wall = shapes(segments=[(0.4, -1.0, 0.4, 1.0)])
    robot = Cr6Physics(cal, load_physics(CAL_PATH), furnish(wall, None).xml())
    assert not robot.touching()
    cycle = [pulses for pulses, _ in phases(cal, Action.FORWARD, GAIT)]
    touched, furthest = False, 0.0
    for _ in range(12):  # 96 cm of claimed walking
        for pulses in cycle:
            robot.move(pulses, GAIT.phase_ms)
            for _ in range(10):
                robot.run(GAIT.phase_ms / 10000.0)
                touched |= robot.touching()
                furthest = max(furthest, robot.pose()[0])
    assert touched
    # The front feet stand 16.5 cm ahead of the centre: the body stays behind the wall.
    assert 0.4 - 0.2 < furthest < 0.4 - 0.15


def test_the_emulator_names_what_the_physics_lacks(tmp_path, monkeypatch):
    import sys

    from fql_sim import emulator

    bad = tmp_path / 'cal.yaml'
    bad.write_text(CAL_PATH.read_text().replace('servo_kp: 20.0', 'servo_kp: -1'))
    with pytest.raises(SystemExit) as stop:
        emulator.main(['--physics', 'mujoco', '--calibration', str(bad)])
    assert 'physics: servo_kp must be a number above 0' in str(stop.value)
    monkeypatch.setitem(sys.modules, 'fql_sim.physical_robot', None)  # as if not installed
    with pytest.raises(SystemExit) as stop:
        emulator.main(['--physics', 'mujoco'])
    assert '--physics mujoco needs the extras (bash ros2_ws/setup.sh --extras)' in \
        str(stop.value)


def test_the_sonars_hear_the_room_from_their_mounts_at_the_physics_pose(cal):
    from fql_sim.config import make_world
    from fql_sim.physical_robot import PhysicalRobot
    from fql_sim.shape_world import ShapeWorld, robot_as_built

    exact = make_world('hc_sr04', 'continuous', noise_m=0.0, dropout=0.0, crosstalk=0.0,
                       quantum_m=0.0)
    front = cal.sonar_mounts[1][0]
    # A wall 50 cm ahead of the front sonar, and a chair leg ahead-left, in the left
    # sonar's axis.
    left_x, left_y, _ = cal.sonar_mounts[0]
    at = 0.6 / math.sqrt(2)
    room = shapes(segments=[(0.5 + front, -1.0, 0.5 + front, 1.0)],
                  circles=[(left_x + at, left_y + at, 0.02)])
    world = ShapeWorld(exact, robot_as_built(CAL_PATH), room, [(0.0, 0.0)], seed=0)
    clock = [0.0]
    body = PhysicalRobot(cal, CAL_PATH, world, clock=lambda: clock[0], start=(0.0, 0.0, 0.0))
    clock[0] = 1.0  # a second standing
    left, ahead, _ = body.sonar_cm()
    assert ahead == pytest.approx(50.0, abs=1.0)
    assert left == pytest.approx(60.0 - 2.0, abs=1.0)  # the leg's near side


@pytest.mark.parametrize('height, gait, crossed', [
    (0.012, GAIT, True), (0.04, GAIT, False),
    (0.04, dataclasses.replace(GAIT, lift_m=0.05, swing='lift'), True)])
def test_the_gait_walks_over_a_cable_and_a_4_cm_threshold_stops_it_unless_it_lifts_first(
        cal, height, gait, crossed):
    from fql_sim.scene import Scene

    room = shapes(polygons=[[(-1, -2), (4, -2), (4, 2), (-1, 2)]])
    across = np.array([(0.6, 0.0, height / 2, 0.5, 0.025, height / 2, math.pi / 2)])
    scene = Scene(room, np.zeros(0), np.zeros((0, 7)), across)
    robot = Cr6Physics(cal, load_physics(CAL_PATH), scene.xml())
    cycle = [pulses for pulses, _ in phases(cal, Action.FORWARD, gait)]
    for _ in range(20):  # 1.6 m claimed: every foot over the strip
        for pulses in cycle:
            robot.move(pulses, gait.phase_ms)
            robot.run(gait.phase_ms / 1000.0)
    walked = robot.pose()[0]
    assert (walked > 0.7 * 1.6) == crossed, walked
    assert not robot.touching()  # a low obstacle trips; it is not a contact


def test_a_pulse_turns_its_joint_the_way_and_as_far_as_the_calibration_says(cal):
    from fql_sim.mujoco_model import joint_name

    robot = Cr6Physics(cal, load_physics(CAL_PATH))
    robot.model.opt.gravity[:] = 0.0  # no load on the servos: the angle is the command's
    for leg in (cal.legs[0], cal.legs[3]):  # left front (direction 1), right front (-1)
        for name, joint in zip(('coxa', 'femur', 'tibia'), leg.joints, strict=True):
            robot.stand()
            qpos = robot.data.joint(joint_name(leg, name)).qpos
            start = math.degrees(qpos[0])
            us = joint.zero_us + joint.direction * cal.us_per_degree * (start + 10.0)
            robot.move({joint.channel: us}, 200)
            robot.run(0.6)
            assert math.degrees(qpos[0]) == pytest.approx(start + 10.0, abs=0.2), \
                (leg.name, name)


@pytest.mark.parametrize('flags, message', [
    (['--map', 'room.yaml', '--map-family', 'rooms'],
     '--map room.yaml is the room: give it or --map-family rooms, not both'),
    (['--low', '3'], '--low lies on the physics\' floor: it needs --physics mujoco'),
    (['--physics', 'mujoco', '--low', '-1'], '--low must be 0 or more, got -1'),
    (['--physics', 'mujoco', '--map', 'nowhere.yaml'], 'cannot read map nowhere.yaml'),
    (['--soft-sofa'], "--soft-sofa is the shape world's: give --world shapes or --physics"),
])
def test_the_emulator_refuses_a_room_given_twice_or_a_floor_it_has_not(flags, message):
    from fql_sim import emulator

    with pytest.raises(SystemExit) as stop:
        emulator.main(flags)
    assert message in str(stop.value)


def test_a_ros_maps_walls_stand_in_the_physics_and_are_heard(tmp_path, cal):
    from fql_sim.config import make_world
    from fql_sim.physical_robot import PhysicalRobot
    from fql_sim.shape_world import SHAPE_CELL_M, ShapeWorld, robot_as_built

    # A 4 x 3 m room, 5 cm pixels, its walls one pixel thick (map_server: 0 occupied).
    pixels = np.full((60, 80), 254, dtype=np.uint8)
    pixels[[0, -1], :] = pixels[:, [0, -1]] = 0
    (tmp_path / 'map.pgm').write_bytes(b'P5\n80 60\n255\n' + pixels.tobytes())
    (tmp_path / 'map.yaml').write_text('image: map.pgm\nresolution: 0.05\n'
                                       'origin: [0.0, 0.0, 0.0]\nnegate: 0\n'
                                       'occupied_thresh: 0.65\nfree_thresh: 0.196\n')
    exact = make_world('hc_sr04', 'continuous', noise_m=0.0, dropout=0.0, crosstalk=0.0,
                       quantum_m=0.0, cell_m=SHAPE_CELL_M, map_path=str(tmp_path / 'map.yaml'))
    world = ShapeWorld(exact, robot_as_built(CAL_PATH), seed=0)
    clock = [0.0]
    body = PhysicalRobot(cal, CAL_PATH, world, clock=lambda: clock[0], start=(2.0, 1.5, 0.0))
    assert body.scene.xml().count('name="wall') == len(world.batch.scenes[0].segments) >= 4
    clock[0] = 1.0
    left, ahead, right = body.sonar_cm()
    front = cal.sonar_mounts[1][0]
    east = world.batch.scenes[0].segments[:, [0, 2]].max()  # the east wall's inner face
    assert ahead == pytest.approx((east - 2.0 - front) * 100, abs=1.5)

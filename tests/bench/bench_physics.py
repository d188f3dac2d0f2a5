"""What the tripod gait does on MuJoCo legs (fql_sim.physics), against what it claims:
per command (forward, left, right), over --cycles gait cycles, each push's stride and turn
(mean, spread) against the gait's, its sideways slip, and the body's roll, pitch and
height; falls over --fall-cycles cycles of random commands; the driver's dead reckoning
against the true pose over --minutes of random walking, and the sim's odometry error
model (odom_stride_sd, odom_turn_sd_deg, odom_slip_m) fitted from its pushes, beside the
sim's guess; the same cycles with each estimated physics number at an end of its range; and how many
times real time the physics runs, alone and with the sonar.

    source ros2_ws/env.sh && python tests/bench/bench_physics.py [--cycles 100]
        [--fall-cycles 1000] [--minutes 10] [--calibration params/cr6_calibration.yaml]

The physics has no noise of its own (a flat floor, servos without backlash): its spread is
the gait's, not the world's.
"""

import argparse
import dataclasses
import math
import time
from pathlib import Path

import numpy as np

from cr6_driver.gait import GaitConfig, body_motion, phases
from cr6_driver.kinematics import load_calibration
from fql_sim.config import WorldConfig, make_world
from fql_sim.mujoco_model import load_physics
from fql_sim.physical_robot import PhysicalRobot
from fql_sim.physics import Cr6Physics
from fql_sim.shape_world import SHAPE_CELL_M, ShapeWorld, robot_as_built
from fql_sonar import Action

ROOT = Path(__file__).resolve().parents[2]
GAIT = GaitConfig()


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--cycles', type=int, default=100)
    p.add_argument('--fall-cycles', type=int, default=1000)
    p.add_argument('--minutes', type=float, default=10.0)
    p.add_argument('--calibration', type=Path, default=ROOT / 'params' / 'cr6_calibration.yaml')
    args = p.parse_args()
    cal = load_calibration(args.calibration)
    robot = Cr6Physics(cal, load_physics(args.calibration))
    cycles = {a: [pulses for pulses, _ in phases(cal, a, GAIT)] for a in Action}
    print(f'{args.calibration}: {args.cycles} cycles a command, {GAIT.phase_ms} ms a phase\n')
    print('| command | push (mean +/- sd) | the gait\'s | ratio | slip sideways | '
          'roll / pitch (max) | height |\n|---|---|---|---|---|---|---|')
    for action in Action:
        measure(robot, cycles[action], args.cycles, cal, action)
    ends(cal, load_physics(args.calibration), cycles)
    falls(robot, cycles, args.fall_cycles)
    drift(robot, cal, cycles, args.minutes)
    speed(cal, args.calibration, cycles)


def measure(robot, cycle, n, cal, action):
    """Per push (two phases: one tripod's stance), the body's move in its own frame."""
    robot.stand()
    for pulses in cycle:  # the first cycle starts from standing
        play(robot, pulses)
    rows, tilts = [], []
    for _ in range(n):
        for half in (cycle[:2], cycle[2:]):
            before = robot.pose()
            for pulses in half:
                play(robot, pulses)
                tilts.append(robot.tilt())
            rows.append(relative(before, robot.pose()))
    rows, tilts = np.array(rows), np.array(tilts)
    robot.stand()
    want = {Action.FORWARD: GAIT.stride_m, Action.TURN_LEFT: math.radians(GAIT.turn_deg),
            Action.TURN_RIGHT: -math.radians(GAIT.turn_deg)}[action]
    claimed = sum(body_motion(cal, a, b)[action != Action.FORWARD]
                  for a, b in zip(cycle[1:3], cycle[2:4], strict=True))
    column = 0 if action == Action.FORWARD else 2
    got = rows[:, column]
    unit, scale = ('cm', 100.0) if action == Action.FORWARD else ('deg', math.degrees(1.0))
    print(f'| {action.name.lower()} | {got.mean() * scale:.2f} +/- {got.std() * scale:.3f} '
          f'{unit} | {want * scale:.2f} {unit} (geometry {claimed * scale:.2f}) | '
          f'{got.mean() / want:.3f} | {np.abs(rows[:, 1]).mean() * 1000:.2f} mm | '
          f'{math.degrees(np.abs(tilts[:, 0]).max()):.2f} / '
          f'{math.degrees(np.abs(tilts[:, 1]).max()):.2f} deg | '
          f'{tilts[:, 2].min() * 100:.1f}-{tilts[:, 2].max() * 100:.1f} cm |', flush=True)


# The estimated physics numbers at the ends of what they might be (the calibration's
# physics section; the servo's at 4.8 V as its datasheet gives them).
ENDS = {'foot_friction': (0.5, 1.2), 'servo_kp': (10.0, 40.0), 'body_kg': (0.8, 1.8),
        'servo_torque_nm': (0.92,), 'servo_speed_dps': (353.0,),
        'joint_damping': (0.05, 1.0)}


def ends(cal, physics, cycles):
    """Each cycle's motion over the gait's claim with one estimate at an end of its range."""
    print('\none estimate moved, the motion a cycle over the gait\'s claim (forward, left, '
          'right):')
    for field, values in ENDS.items():
        for value in values:
            robot = Cr6Physics(cal, dataclasses.replace(physics, **{field: value}))
            ratios = []
            for action in Action:
                robot.stand()
                for _ in range(2):  # from standing, then one whole cycle walking
                    before = robot.pose()
                    for pulses in cycles[action]:
                        play(robot, pulses)
                dx, _, dyaw = relative(before, robot.pose())
                ratios.append(dx / (2 * GAIT.stride_m) if action == Action.FORWARD else
                              abs(dyaw) / (2 * math.radians(GAIT.turn_deg)))
            print(f'  {field} {value:g}: ' + ', '.join(f'{r:.3f}' for r in ratios), flush=True)


def falls(robot, cycles, n):
    rng = np.random.default_rng(0)
    robot.stand()
    fallen, worst = 0, 0.0
    for _ in range(n):
        for pulses in cycles[Action(int(rng.integers(3)))]:
            play(robot, pulses)
        roll, pitch, height = robot.tilt()
        worst = max(worst, abs(roll), abs(pitch))
        if max(abs(roll), abs(pitch)) > math.radians(45) or height < 0.03:
            fallen += 1
            robot.stand()
    print(f'falls in {n} cycles of random commands: {fallen} (worst tilt '
          f'{math.degrees(worst):.2f} deg)', flush=True)


def drift(robot, cal, cycles, minutes):
    """The driver's odometry (the gait's geometry, gait.body_motion, summed over what it
    sent) against the physics over a random walk, and the sim's odometry error model
    fitted from each push's error there: changes of command included, as a learner
    makes them."""
    rng = np.random.default_rng(1)
    robot.stand()
    odom, last, worst = np.zeros(3), None, 0.0
    errors = {a: [] for a in Action}  # per push: (dx, dy, dyaw) true minus claimed
    n = int(minutes * 60 / (4 * GAIT.phase_ms / 1000))
    for _ in range(n):
        action = Action(int(rng.choice(3, p=(0.6, 0.2, 0.2))))
        for half in (cycles[action][:2], cycles[action][2:]):
            before, claim = robot.pose(), np.zeros(2)
            for pulses in half:
                if last is not None:
                    dx, dyaw = body_motion(cal, last, pulses)
                    odom += (dx * math.cos(odom[2]), dx * math.sin(odom[2]), dyaw)
                    claim += (dx, dyaw)
                last = pulses
                play(robot, pulses)
            true = relative(before, robot.pose())
            errors[action].append((true[0] - claim[0], true[1], true[2] - claim[1]))
        pose = robot.pose()
        worst = max(worst, math.dist(odom[:2], pose[:2]))
    heading = math.degrees((odom[2] - pose[2] + math.pi) % (2 * math.pi) - math.pi)
    print(f'dead reckoning over {minutes:g} min ({n} cycles): {math.dist(odom[:2], pose[:2]):.3f} '
          f'm off at the end (worst {worst:.3f} m), heading {heading:+.2f} deg', flush=True)
    walk = np.array(errors[Action.FORWARD])
    turns = np.array(errors[Action.TURN_LEFT] + errors[Action.TURN_RIGHT])
    guess = WorldConfig()
    print(f'odometry errors a push, fitted there: odom_stride_sd '
          f'{walk[:, 0].std() / GAIT.stride_m:.4f} (mean {walk[:, 0].mean() / GAIT.stride_m:+.4f}'
          f'), odom_turn_sd_deg {math.degrees(turns[:, 2].std()):.3f} (mean '
          f'{math.degrees(turns[:, 2].mean()):+.3f}), odom_slip_m '
          f'{np.sqrt(np.mean(walk[:, 1] ** 2)):.4f}; the sim guesses {guess.odom_stride_sd}, '
          f'{guess.odom_turn_sd_deg}, {guess.odom_slip_m}. A stride also turns '
          f'{math.degrees(walk[:, 2].mean()):+.3f} +/- {math.degrees(walk[:, 2].std()):.3f} deg',
          flush=True)


def speed(cal, path, cycles):
    alone = Cr6Physics(cal, load_physics(path))
    started = time.perf_counter()
    for _ in range(20):
        for pulses in cycles[Action.FORWARD]:
            play(alone, pulses)
    bare = 20 * 4 * GAIT.phase_ms / 1000 / (time.perf_counter() - started)
    clock = [0.0]
    config = make_world('hc_sr04', 'continuous', map_family='rooms', cell_m=SHAPE_CELL_M)
    body = PhysicalRobot(cal, path, ShapeWorld(config, robot_as_built(path), seed=1),
                         clock=lambda: clock[0])
    started = time.perf_counter()
    for _ in range(20):  # turning in place: the room's walls stay clear of the legs
        for pulses in cycles[Action.TURN_LEFT]:
            for _ in range(5):  # the emulator's 20 ms ticks, a sonar line every 100 ms
                clock[0] += GAIT.phase_ms / 5000
                body.advance()
            body.sonar_cm()
            body.physics.move(pulses, GAIT.phase_ms)
    heard = 20 * 4 * GAIT.phase_ms / 1000 / (time.perf_counter() - started)
    print(f'speed: {bare:.1f} x real time alone, {heard:.1f} x with the sonar and contacts '
          'at the emulator\'s rates (one core)')


def play(robot, pulses):
    robot.move(pulses, GAIT.phase_ms)
    robot.run(GAIT.phase_ms / 1000.0)


def relative(a, b):
    """b's pose (dx, dy, dyaw) in a's frame."""
    c, s = math.cos(-a[2]), math.sin(-a[2])
    d = b[:2] - a[:2]
    return c * d[0] - s * d[1], s * d[0] + c * d[1], (b[2] - a[2] + math.pi) % (
        2 * math.pi) - math.pi


if __name__ == '__main__':
    main()

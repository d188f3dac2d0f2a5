"""A table walking the MuJoCo CR-6 through a furnished 3-D room in lockstep, faster than
real time: the legs (fql_sim.physics), the room with its tops, seats and low obstacles
(fql_sim.scene), the sonars in 3-D (fql_sim.sonar3d) with the hc_sr04 pings' faults, and
the learner's own code as the robot scripts run a table: the filter, the sonar memory fed
by the driver's dead reckoning (cr6_driver.odometry), committed turns and looks, as the
table's run map says. One decision a gait cycle, each cycle the driver's pulses.

    source ros2_ws/env.sh && python tests/bench/bench_physics_room.py [--minutes 60]
        [--map-family pillars] [--low 6] [--soft-sofa] [--lift-m 0.03] [--swing arc]
        [--edge-m 0.5] [--seed 1]
        [--table PATH]

Prints, per --report-minutes of the robot's time: real contacts (the physics), contacts
the readings showed (below the learner's collision_distance), falls, stalled strides (a
forward cycle that moved the body less than a quarter of its claim: a foot caught on a
low obstacle), cells reached, times real time and the process's RSS; at the end the
totals.
"""

import argparse
import dataclasses
import math
import resource
import time
from pathlib import Path

import numpy as np

from cr6_driver.gait import GaitConfig, phases
from cr6_driver.kinematics import load_calibration
from cr6_driver.odometry import GaitOdometry
from fql_policy.online import OnlineConfig, OnlineLearner
from fql_policy.qtable import load_q_table
from fql_policy.roam import LookConfig
from fql_sim.config import make_world
from fql_sim.echoes import EchoModel
from fql_sim.physical_robot import PhysicalRobot
from fql_sim.rooms import MAP_FAMILIES
from fql_sim.shape_world import SHAPE_CELL_M, ShapeWorld, robot_as_built
from fql_sonar.sonar_filter import SonarFilter
from fql_sonar.sonar_memory import MemoryConfig, SonarMemory

ROOT = Path(__file__).resolve().parents[2]
STALLED = 0.25  # a forward cycle whose body moved less than this of its two strides
SCAN_MS = 100  # the emulator's sonar lines, 10 a second: each one the learner's scan
TICK_MS = 10  # the physics stepped and contacts looked for (the emulator: 20 ms at most)


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--minutes', type=float, default=60.0, help="the robot's time")
    p.add_argument('--report-minutes', type=float, default=10.0)
    p.add_argument('--map-family', choices=MAP_FAMILIES, default='pillars')
    p.add_argument('--low', type=int, default=6, help='low obstacles on the floor')
    p.add_argument('--soft-sofa', action='store_true', help='the furniture family\'s '
                   'sofa of fabric: no echo')
    p.add_argument('--decide-ms', type=int, default=SCAN_MS, help='the learner decides at '
                   'most this often (a contact at once); default every scan, as the learner '
                   'node does')
    p.add_argument('--edge-m', type=float, default=EchoModel.edge_m,
                   help='convex edges heard out to this, m (fql_sim.echoes.SONAR_BOX: 0-1)')
    p.add_argument('--lift-m', type=float, default=GaitConfig.lift_m)
    p.add_argument('--swing', choices=('arc', 'lift'), default=GaitConfig.swing,
                   help='the gait\'s swing (cr6_driver.gait.SWINGS)')
    p.add_argument('--seed', type=int, default=1)
    p.add_argument('--table', type=Path, default=ROOT / 'params' / 'q_table_shapes.yaml')
    p.add_argument('--calibration', type=Path, default=ROOT / 'params' / 'cr6_calibration.yaml')
    args = p.parse_args()
    run(args)


def run(args):
    cal = load_calibration(args.calibration)
    q, meta = load_q_table(args.table)
    how = meta.get('run', {})
    config = make_world('hc_sr04', 'continuous', map_family=args.map_family, cell_m=SHAPE_CELL_M,
                        soft_sofa=args.soft_sofa)
    world = ShapeWorld(config, robot_as_built(args.calibration), seed=args.seed,
                       echo_model=EchoModel(edge_m=args.edge_m))
    clock = [0.0]
    body = PhysicalRobot(cal, args.calibration, world, clock=lambda: clock[0], low=args.low,
                         seed=args.seed, log=lambda line: None)  # counted, not told
    scene = body.scene
    print(f'{args.table.name} on the physics: {args.map_family} seed {args.seed}, '
          f'{len(scene.boxes)} tops and seats, {len(scene.low)} low obstacles, lift '
          f'{args.lift_m * 100:.1f} cm, swing {args.swing}, edges heard to {args.edge_m} m; '
          f'run {how}', flush=True)
    gait = GaitConfig(lift_m=args.lift_m, swing=args.swing)
    cycles = {a: [pulses for pulses, _ in phases(cal, a, gait)] for a in (0, 1, 2, None)}
    learner = OnlineLearner(OnlineConfig(
        learning=False, commit_turns=how.get('commit_turns', False),
        look=LookConfig() if how.get('look') else None), q=q, seed=args.seed)
    mounts = tuple(map(tuple, np.asarray(cal.sonar_mounts)[:, :2]))
    memory = SonarMemory(dataclasses.replace(MemoryConfig(), sonar_mounts_m=mounts)) \
        if how.get('sonar_memory') else None
    sonar_filter, odometry = SonarFilter(), GaitOdometry(cal)
    cells, stalled, strides = {world.cell}, 0, 0
    action = latest = None  # what the driver walks, what the learner last said
    phase, before = 0, body.pose()[:2]
    end_ms, every_ms = round(args.minutes * 60000), round(args.report_minutes * 60000)
    started = time.perf_counter()
    print('| minutes | contacts | seen in the readings | falls | stalled strides | cells | '
          'x real time | RSS MB |\n|---|---|---|---|---|---|---|---|', flush=True)
    for t_ms in range(0, end_ms, TICK_MS):
        if t_ms % SCAN_MS == 0:  # a sonar line: the learner's scan
            heard = np.array(body.sonar_cm()) / 100.0
            live = sonar_filter(heard, action == 0)
            ranges = memory([live], [odometry.pose], [heard])[0] if memory else live
            if t_ms % args.decide_ms == 0 or min(live) < learner.config.collision_distance:
                latest = learner.on_scan(ranges.tolist(), config.min_range_m,
                                         config.max_range_m, False, live.tolist()).action
        if t_ms % gait.phase_ms == 0:
            if phase == 0:  # a cycle ends: the driver takes the latest command
                if action == 0:
                    strides += 1
                    stalled += math.dist(before, body.pose()[:2]) < STALLED * gait.stride_m * 2
                cells.add(world.cell)
                action = None if latest is None else int(latest)
                before = body.pose()[:2]
            pulses = cycles[action][phase]
            odometry.sent(pulses)
            body.physics.move(pulses, gait.phase_ms)
            phase = (phase + 1) % len(cycles[action])
        clock[0] = (t_ms + TICK_MS) / 1000.0
        body.advance()
        if (t_ms + TICK_MS) % every_ms == 0:
            wall = time.perf_counter() - started
            rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
            print(f'| {clock[0] / 60:.0f} | {body.contacts} | {learner.contacts} | '
                  f'{body.falls} | {stalled} | {len(cells)} | {clock[0] / wall:.1f} | '
                  f'{rss:.0f} |', flush=True)
    wall = time.perf_counter() - started
    print(f'\n{clock[0] / 60:.0f} minutes of the robot in {wall / 60:.1f} minutes '
          f'({clock[0] / wall:.1f} x real time): {body.contacts} contacts, '
          f'{learner.contacts} seen in the readings, {body.falls} falls, {stalled} of '
          f'{strides} forward cycles stalled, {len(cells)} '
          f'cells of {world.batch.w * world.batch.h}, true pose '
          f'({body.pose()[0]:.2f}, {body.pose()[1]:.2f}) m from '
          f'({body.start[0]:.2f}, {body.start[1]:.2f})')
    return body, learner, cells


if __name__ == '__main__':
    main()

"""A first look at a table in the world as built (fql_sim.shape_world): the CR-6's
footprint among the indoor families' shapes, its sonars at their mounts hearing by
fql_sim.echoes, run as the robot runs it (the robot's filter, the memory on true
odometry, committed turns), against the hand-written controller on the same input.

    source ros2_ws/env.sh && python tests/bench/bench_shape_world.py [--episodes 20]
        [--steps 500] [--cell-m 0.1] [--edge-m 0.5] [--plane-deg 20] [--beam-deg 20]

Prints survival and the forward fraction per family and policy, and the time a step
took. Python-speed: a few ms a step, not yet the batched world's. The families are
drawn for a 10 cm disc (corridors 50-100 cm): --cell-m 0.2 draws them twice as large.
"""

import argparse
import dataclasses
import time

import numpy as np

from cr6_driver.kinematics import default_calibration, load_calibration
from fql_policy.fuzzify import Fuzzifier
from fql_policy.installed import params_file
from fql_policy.policies import Greedy, committed, fuzzy_baseline
from fql_policy.qtable import load_q_table
from fql_sim.body import footprint
from fql_sim.echoes import EchoModel
from fql_sim.rooms import FAMILIES, indoor_map
from fql_sim.shape_world import ShapeWorld, ShapeWorldConfig, scene_from_grid
from fql_sonar.actions import FORWARD
from fql_sonar.sonar_filter import ROBOT_FILTER, SonarFilter
from fql_sonar.sonar_memory import MemoryConfig, SonarMemory


def episode(policy, world, rng, steps):
    """(collided, forward fraction) of one episode as the robot runs a policy."""
    filt, memory = SonarFilter(ROBOT_FILTER), SonarMemory(MemoryConfig())
    fuzzify = Fuzzifier(world.config.min_range_m, world.config.echo.max_range_m)
    obs, _ = world.reset()
    walked, forward = False, 0
    for _ in range(steps):
        live = filt(obs, walked)
        ranges = memory([live], [world.pose], [obs])[0]
        action = int(policy(fuzzify(ranges)[None], rng)[0])
        obs, _, collided, _, _ = world.step(action)
        walked = action == FORWARD
        forward += walked
        if collided:
            return True, forward / steps
    return False, forward / steps


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--episodes', type=int, default=20)
    p.add_argument('--steps', type=int, default=500)
    p.add_argument('--seed', type=int, default=10_000)
    p.add_argument('--cell-m', type=float, default=0.1, help='the maps\' cell size')
    for field in ('edge_m', 'plane_deg', 'beam_deg'):
        p.add_argument('--' + field.replace('_', '-'), type=float,
                       default=getattr(EchoModel, field))
    args = p.parse_args()
    echo = EchoModel(edge_m=args.edge_m, plane_deg=args.plane_deg, beam_deg=args.beam_deg,
                     plane_max_deg=max(args.plane_deg, EchoModel.plane_max_deg))
    config = dataclasses.replace(ShapeWorldConfig(), echo=echo)
    cal = load_calibration(default_calibration())
    fp = footprint(cal)
    q, meta = load_q_table(params_file('q_table.yaml'))
    print(f'echo model {echo}; {args.episodes} episodes of {args.steps} steps a family, '
          f'cells of {args.cell_m} m')
    for family in sorted(FAMILIES):
        for name, make in (('shipped table', lambda: committed(Greedy(q, meta['fusion']))),
                           ('hand-written', lambda: committed(fuzzy_baseline))):
            rng = np.random.default_rng(args.seed)
            results, started = [], time.perf_counter()
            for k in range(args.episodes):
                grid = indoor_map(family, rng)
                free = np.argwhere(grid == 0)
                world = ShapeWorld(scene_from_grid(grid, args.cell_m), fp, cal.sonar_mounts,
                                   (free[:, ::-1] + 0.5) * args.cell_m, config,
                                   seed=args.seed + k)
                results.append(episode(make(), world, rng, args.steps))
            per_step = (time.perf_counter() - started) / (args.episodes * args.steps)
            collided, forward = np.array(results).T
            print(f'{family:10s} {name:14s} survival {1 - collided.mean():.2f}  forward '
                  f'{forward.mean():.2f}  ({per_step * 1e3:.1f} ms a step at most)', flush=True)


if __name__ == '__main__':
    main()

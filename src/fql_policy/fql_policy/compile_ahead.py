"""train_batch's kernels compiled beside it, on another core. numba compiles a kernel at
its first call and caches it; on a first run (a fresh clone, or any source edited since
the last) that is some 40 s of the main job's 90, one kernel after another on one core,
while the other core idles. This process runs the job's own code on a hand-drawn room
(no map to trace: the job compiles the tracing meanwhile), learning then validation, so
the job finds most kernels in numba's cache when it reaches them. It runs at the lowest
priority, taking only a core that nothing else wants: at the normal one, beside two
busy loops, it had taken the job's own CPU (a cold job 81 -> 100 s). With the cache warm
it compiles nothing and ends within seconds. What it computes is thrown away: the job's
numbers do not depend on it, only its time does.

    python -m fql_policy.compile_ahead [train_batch's options]
"""

import dataclasses
import os
import subprocess
import sys
from types import SimpleNamespace

import numpy as np

from fql_policy.agent import N_ACTIONS
from fql_sonar.fuzzy import N_STATES

WORLDS = 64  # the batched kernels run with threads from here (fql_sim.shape_world)


def start(argv):
    """This module run on train_batch's arguments, in the background, silent; None if no
    process could be started (no more processes, no memory): the job only runs slower."""
    try:
        return subprocess.Popen([sys.executable, '-m', 'fql_policy.compile_ahead', *argv],
                                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
    except OSError:
        return None


def room_maker(robot, model):
    """make(config, seeds, maps=None, box=None): worlds in a 3 m room with a leg and a
    box, drawn as shapes, not traced from cells."""
    from fql_sim.shape_world import BatchedShapeWorld
    from fql_sim.shapes import shapes

    walls = [(0, 0, 3, 0), (3, 0, 3, 3), (3, 3, 0, 3), (0, 3, 0, 0)]
    scene = shapes(segments=walls, circles=[(2.2, 2.2, 0.02)],
                   polygons=[[(0.5, 2.2), (0.8, 2.2), (0.8, 2.5), (0.5, 2.5)]])
    starts = np.array([(1.5, 1.5), (1.4, 1.2), (1.6, 1.3)])

    def make(config, seeds, maps=None, box=None):
        world = BatchedShapeWorld(config, seeds, robot, [scene], [starts],
                                  [0] * len(seeds), echo_model=model, box=box)
        world.grid_maps = [SimpleNamespace(grid=np.zeros((world.h, world.w), dtype=np.int8))]
        return world
    return make


def main(argv=None):
    from fql_policy.cli import echo_model, filter_config, memory_config
    from fql_policy.policies import Greedy
    from fql_policy.runs import learn, quiet
    from fql_policy.train_batch import configs, parse_args, run_as_validated
    from fql_sim.shape_world import robot_as_built

    args = parse_args(argv)
    agent_cfg, world_cfg, _, box = configs(args)
    make = room_maker(robot_as_built(args.calibration_path), echo_model(args))
    short = dataclasses.replace(world_cfg, steps_per_episode=3)
    learn(short, agent_cfg, list(range(args.agents)), 2, quiet, filter_config(args),
          memory_config(args), make=lambda config, seeds: make(config, seeds, box=box))
    run_as_validated(Greedy(np.zeros((WORLDS, N_STATES, N_ACTIONS)), agent_cfg.fusion),
                     dataclasses.replace(short, new_map_on_reset=False), list(range(WORLDS)),
                     args, make)


if __name__ == '__main__':
    os.nice(19)
    main()

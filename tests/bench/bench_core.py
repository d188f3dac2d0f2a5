"""Core speed: one world + agent in a plain loop, the batched world, default training.

    source ros2_ws/env.sh && python tests/bench/bench_core.py [--shapes-only] [--busy N]

--busy N runs N CPU-bound processes beside it (the robot's computer is busy too); the
bare shape world's line then says how much CPU this process took for it.

Not part of the test command: the machine is shared, so the figures are printed
for a person to read, not asserted.
"""

import os

os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')  # "on one core"
os.environ.setdefault('OMP_NUM_THREADS', '1')

import dataclasses  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from fql_policy.agent import Agent, AgentConfig, BatchedAgent  # noqa: E402
from fql_policy.evaluate import EVAL_SEED, run_episodes  # noqa: E402
from fql_policy.fuzzify import Fuzzifier  # noqa: E402
from fql_policy.policies import Greedy  # noqa: E402
from fql_policy.runs import Curves, learn_compiled, learn_stepped, quiet  # noqa: E402
from fql_policy.train import main as train_main  # noqa: E402
from fql_sim.batched import BatchedGridWorld  # noqa: E402
from fql_sim.config import WorldConfig  # noqa: E402
from fql_sim.maps import make_map  # noqa: E402
from fql_sim.motion import motion  # noqa: E402
from fql_sim.shape_world import SHAPE_CELL_M, robot_as_built, shape_worlds  # noqa: E402
from fql_sim.sonar import preset  # noqa: E402
from fql_sim.world import GridWorld  # noqa: E402


def plain_loop(fusion, steps=100_000):
    world = GridWorld(WorldConfig(), seed=0)
    agent = Agent(AgentConfig(fusion=fusion), seed=1)
    fuzzify = Fuzzifier()
    obs, _ = world.reset()
    phi = fuzzify(obs)
    for _ in range(2_000):  # warm the activation cache
        world.step(agent.act(phi).action)
    t0 = time.perf_counter()
    for _ in range(steps):
        choice = agent.act(phi)
        obs, reward, terminated, truncated, _ = world.step(choice.action)
        phi_next = fuzzify(obs)
        agent.update(phi, choice, reward, phi_next, terminated)
        phi = phi_next
        if terminated or truncated:
            obs, _ = world.reset()
            agent.begin_episode()
            phi = fuzzify(obs)
    return steps / (time.perf_counter() - t0)


def batched(forward_share, cfg=None, n=1024, maps=16, steps=300, make=BatchedGridWorld):
    cfg = cfg or WorldConfig()
    shared = [make_map(cfg, np.random.default_rng(s)) for s in range(maps)]
    if not cfg.continuous:
        for m in shared:
            assert m.tables  # built before the clock starts: the world's step alone
    world = make(cfg, list(range(n)), maps=[shared[k % maps] for k in range(n)])
    world.reset()
    turn = (1 - forward_share) / 2
    actions = np.random.default_rng(0).choice(3, p=[forward_share, turn, turn], size=(steps, n))
    t0 = time.perf_counter()
    for a in actions:
        world.step(a)
    return steps * n / (time.perf_counter() - t0)


def batched_learning(learner, n=1024, maps=16, episodes=20, cfg=None, make=BatchedGridWorld):
    """runs.learn's work (fql, fuzzify included) on shared maps, with either loop; the
    compiled loop's set-up (every cell's tables and phi) inside the clock, and the loading
    of numba's cached kernels (50-100 ms, once a process) outside it."""
    cfg = cfg or WorldConfig()
    shared = [make_map(cfg, np.random.default_rng(s)) for s in range(maps)]
    world = make(cfg, list(range(n)), maps=[shared[k % maps] for k in range(n)])
    agent = BatchedAgent(AgentConfig(), n, seed=0)
    t0 = time.perf_counter()
    args = (None,) if learner is learn_stepped else ()
    learner(world, agent, Curves(n, episodes), quiet, *args)
    return agent.steps.sum() / (time.perf_counter() - t0)


def greedy_evaluation(episodes=512, steps_per_episode=400, cfg=None, make=BatchedGridWorld):
    """evaluate's work: new maps (ray tables, or traced shapes), then greedy episodes."""
    q = np.random.default_rng(0).normal(size=(27, 3))
    cfg = dataclasses.replace(cfg or WorldConfig(), steps_per_episode=steps_per_episode)
    t0 = time.perf_counter()
    result, _ = run_episodes(Greedy(q, 'fql'), cfg,
                             [EVAL_SEED + k for k in range(episodes)], np.random.default_rng(0),
                             make=make)
    return result['steps'].sum() / (time.perf_counter() - t0)


def map_tables(cfg, maps=50):
    """ms to build a map's tables for every cell (the single world's, and learning's)."""
    built = [make_map(cfg, np.random.default_rng(s)) for s in range(maps)]
    t0 = time.perf_counter()
    for m in built:
        assert m.tables
    return (time.perf_counter() - t0) / maps * 1e3


def timed_train():
    t0 = time.perf_counter()
    train_main(['--out', '/tmp/fql_bench_q.yaml', '--quiet'])
    return time.perf_counter() - t0


def best(measure, *args, runs=3, **kwargs):
    """The best of a few runs: other tenants of the machine only ever slow a run down."""
    return max(measure(*args, **kwargs) for _ in range(runs))


def grid_figures():
    print('(best of 3 runs each, but for learning and train)')
    for fusion in ('paper', 'fql', 'crisp'):
        print(f'plain loop, {fusion:5s}: {best(plain_loop, fusion):10,.0f} steps/s   '
              '(target 60,000)')
    bare = {}
    for share in (1 / 3, 0.8):
        bare[share] = best(batched, share)
        print(f'batched, 1024 worlds, random actions, {share:.0%} forward: '
              f'{bare[share]:12,.0f} env-steps/s')
    for learner in (learn_stepped, learn_compiled):
        batched_learning(learner, n=8, maps=1, episodes=1)  # load the compiled kernels first
        print(f'batched, 1024 worlds, learning (fql, fuzzify included), {learner.__name__}: '
              f'{batched_learning(learner):12,.0f} env-steps/s (target 2,000,000)')
    print(f'map tables, every cell: ideal {map_tables(WorldConfig()):.2f} ms, hc_sr04 '
          f'{map_tables(WorldConfig(**preset("hc_sr04"))):.2f} ms a map (target 2 ms)')
    evaluation = best(greedy_evaluation)
    print(f'greedy evaluation, 512 new maps x 400 steps, maps built: {evaluation:12,.0f} '
          f'env-steps/s = {evaluation / bare[0.8]:.3f} of the bare world at 80% forward '
          '(target 0.3)')
    # The robot's world: rays cast at every step from a float pose, faults on every ping.
    robot = WorldConfig(**preset('hc_sr04'), **motion('continuous'))
    print(f'batched, 256 worlds, hc_sr04 continuous, 80% forward: '
          f'{best(batched, 0.8, robot, n=256, steps=200):12,.0f} env-steps/s')
    print(f'train with defaults:  {timed_train():12.2f} s')


def shape_figures():
    """The CR-6 as built: every ping cast against shapes, every step a footprint test."""
    shapes = WorldConfig(**preset('hc_sr04'), **motion('continuous'), cell_m=SHAPE_CELL_M,
                         map_family='indoor')
    robot = robot_as_built()

    def make(config, seeds, maps=None):
        return shape_worlds(config, seeds, robot, maps)
    cpu = os.times()
    bare_shapes = best(batched, 0.8, shapes, steps=200, make=make)
    cpu = (os.times().user - cpu.user) / 3
    print(f'shape world, 1024 worlds, 80% forward: {bare_shapes:12,.0f} env-steps/s '
          f'({cpu:.2f} CPU-s a run of 200 steps)')
    learned = batched_learning(learn_stepped, cfg=shapes, make=make, episodes=5)
    print(f'shape world, 1024 worlds, learning (fql): {learned:12,.0f} env-steps/s '
          '(target 1,000,000)')
    greedy = best(greedy_evaluation, 1024, 400, shapes, make)
    print(f'shape world, greedy evaluation, 1024 new maps x 400 steps, shapes traced: '
          f'{greedy:12,.0f} env-steps/s = {greedy / bare_shapes:.3f} of the bare shape world '
          '(target 0.3)')


if __name__ == '__main__':
    n = int(sys.argv[sys.argv.index('--busy') + 1]) if '--busy' in sys.argv else 0
    busy = [subprocess.Popen([sys.executable, '-c', 'while True: pass']) for _ in range(n)]
    try:
        if '--shapes-only' not in sys.argv:
            grid_figures()
        shape_figures()
    finally:
        for b in busy:
            b.kill()

"""Many agents at once in the batched world (fql_policy.runs.learn), the best one kept:
each agent's table runs greedily on validation maps, which neither training nor
`evaluate` uses, as the robot runs a table (the memory on odometry, committed turns,
looks), and the one that survives most while walking at least --min-forward is written;
on the indoor mix, survival is that of the table's worst family.

    train_batch --world shapes --sonar-box --map-family indoor --new-map-each-episode \\
        --agents 8 --out params/q_table_shapes.yaml

One agent learns a table that survives 0.5 or 0.9 by the luck of its seed: in the shape
world eight agents of one recipe survived 0.51-0.89 of 100 unseen rooms. The run takes
all agents' steps in one batch, so eight cost little more than one, and validates every
table in one batch a family; in the shape world a niced process beside it compiles its
kernels ahead, on a first run most of its time (fql_policy.compile_ahead, docs/speed.md).
A run stopped before its end (Ctrl-C, kill) writes nothing, and says so: the tables are
chosen at the end.
"""

import dataclasses
import signal
import sys
import time

import numpy as np

from fql_policy import compile_ahead
from fql_policy.agent import AGENT_SETTINGS, BATCHED_FUSIONS, AgentConfig
from fql_policy.cli import (
    batch_maker,
    filter_config,
    memory_config,
    parse_world_args,
    positive_int,
    sonar_box,
    world_config,
)
from fql_policy.evaluate import LONG_EVAL_STEPS, run_episodes, summarise
from fql_policy.policies import Greedy, committed
from fql_policy.qtable import save_q_table
from fql_policy.roam import LookConfig
from fql_policy.runs import learn
from fql_policy.train import parser, train_recipe
from fql_sim.rooms import FAMILIES, MIXED
from fql_sonar.reward import REWARD_SETTINGS, RewardConfig
from fql_sonar.sonar_memory import MemoryConfig

# How the kept table runs on the robot, and how it is validated: the memory on odometry,
# committed turns, looks (fql_policy.roam). Roaming's random bouts are for coverage.
RUN = {'sonar_memory': True, 'commit_turns': True, 'look': True}
VALIDATE_SEED = 30_000  # training's seeds are small, evaluate's from 10_000, search's 20_000


def parse_args(argv=None):
    p = parser('train_batch', __doc__)
    p.add_argument('--agents', type=positive_int, default=8, help='agents trained at once, '
                   'seeds --seed to --seed + agents - 1 (default %(default)s)')
    p.add_argument('--validate-episodes', type=positive_int, default=64,
                   help='validation maps each table runs on (default %(default)s)')
    p.add_argument('--validate-steps', type=positive_int, default=LONG_EVAL_STEPS,
                   help='steps of each validation episode (default %(default)s)')
    p.add_argument('--min-forward', type=float, default=0.4,
                   help='a table walking less than this fraction of its validation steps is '
                   'kept only if none walks enough (default %(default)s)')
    return parse_world_args(p, argv)


def configs(args):
    """(agent config, world config, make, sonar box or None) of the arguments; a
    ValueError says what is wrong with them."""
    agent_cfg = AgentConfig(fusion=args.fusion, clock=args.clock,
                            **{f: getattr(args, f) for f, *_ in AGENT_SETTINGS})
    if agent_cfg.fusion not in BATCHED_FUSIONS:
        raise ValueError(f'--fusion {agent_cfg.fusion}: the batched agent runs '
                         f'{", ".join(BATCHED_FUSIONS)}')
    world_cfg = world_config(args, steps_per_episode=args.steps_per_episode,
                             reward=RewardConfig(not args.no_fuzzy_reward, **{
                                 f: getattr(args, f) for f, *_ in REWARD_SETTINGS}))
    if not world_cfg.continuous:
        raise ValueError('validation runs a table as the robot does, with the memory on '
                         'odometry: it needs --motion continuous')
    make = batch_maker(args)  # reads the calibration
    return agent_cfg, world_cfg, make, sonar_box(args) if args.sonar_box else None


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parse_args(argv)
    try:
        agent_cfg, world_cfg, make, box = configs(args)
    except ValueError as err:
        sys.exit(f'train_batch: {err}')
    ahead = compile_ahead.start(argv) if args.world == 'shapes' else None
    try:
        train(args, agent_cfg, world_cfg, make, box)
    finally:
        if ahead:
            ahead.kill()
            ahead.wait()


def train(args, agent_cfg, world_cfg, make, box):
    seeds = [args.seed + k for k in range(args.agents)]
    train_make = (lambda config, s: make(config, s, box=box)) if box else make
    started = time.monotonic()
    print(f'train_batch: {args.agents} agents, {args.episodes} episodes of '
          f'{args.steps_per_episode} steps each, in the {args.world} world', flush=True)
    check = dataclasses.replace(world_cfg, steps_per_episode=args.validate_steps,
                                new_map_on_reset=False)
    # Ctrl-C and kill stop it with a line that says what is kept, also under a shell's
    # `&`, which starts us with SIGINT ignored.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    try:
        _, tables = learn(world_cfg, agent_cfg, seeds, args.episodes, Progress(started),
                          filter_config(args), memory_config(args), make=train_make)
        scores = validate(tables, check, args, agent_cfg.fusion, make, started)
    except KeyboardInterrupt:
        kept = f'{args.out} is as it was' if args.out.exists() else f'no {args.out} written'
        sys.exit(f'train_batch: stopped after {time.monotonic() - started:.0f} s, before the '
                 f'tables were chosen: {kept}')
    best = choose(scores, args.min_forward)
    for k, (survival, forward) in enumerate(scores):
        print(f'agent {k} (seed {seeds[k]}): survival {survival:.2f}, forward {forward:.2f}'
              f'{"  <- kept" if k == best else ""}')
    recipe = {**train_recipe(agent_cfg, world_cfg, args, box), 'seed': seeds[best]}
    save_q_table(args.out, tables[best], recipe=recipe, fusion=agent_cfg.fusion,
                 run=RUN,
                 episodes=args.episodes, steps=args.episodes * args.steps_per_episode,
                 seed=seeds[best])
    print(f'train_batch: wrote {args.out} (agent {best}) after '
          f'{time.monotonic() - started:.0f} s')


class Progress:
    """A line a few seconds, as train prints one."""

    def __init__(self, started):
        self.started, self.last = started, started

    def __call__(self, done, total):
        now = time.monotonic()
        if now - self.last > 5.0 or done == total:
            self.last = now
            print(f'  episode {done}/{total} of every agent, {now - self.started:.0f} s',
                  flush=True)


def validate(tables, config, args, fusion, make, started):
    """(survival, forward) of each table on the validation maps, at the nominal sonar.
    On the indoor mix, the maps are split among its families and a table's survival is
    its worst family's: the mix's mean hid a family that one agent in three fails. Every
    table runs a family's maps in one batch, each world on its own table: a world's
    episode does not depend on the others' (its own generators and memory), and a step's
    Python costs the same for 8 tables as for one."""
    families = sorted(FAMILIES) if config.map_family == MIXED else [config.map_family]
    each = max(1, args.validate_episodes // len(families))
    q = np.repeat(np.asarray(tables, dtype=float), each, axis=0)  # table t's worlds in a block
    survival, forward = np.empty((2, len(tables), len(families)))
    for j, family in enumerate(families):
        seeds = [VALIDATE_SEED + j * 1000 + k for k in range(each)]  # a block a family
        result, _ = run_as_validated(Greedy(q, fusion),
                                     dataclasses.replace(config, map_family=family),
                                     seeds * len(tables), args, make)
        for t in range(len(tables)):
            block = slice(t * each, (t + 1) * each)
            figures = summarise({name: v[block] for name, v in result.items()})
            survival[t, j], forward[t, j] = figures['survival_rate'], figures['forward_fraction']
        print(f'  validation: {family} done ({j + 1}/{len(families)} families), '
              f'{time.monotonic() - started:.0f} s', flush=True)
    for t in range(len(tables)):
        each_family = ', '.join(f'{f} {v:.2f}' for f, v in zip(families, survival[t],
                                                              strict=True))
        print(f'  validated {t + 1}/{len(tables)} tables: survival {each_family}')
    return [(float(s.min()), float(f.mean())) for s, f in zip(survival, forward, strict=True)]


def run_as_validated(policy, config, seeds, args, make):
    """run_episodes of policy as validation runs a table, as the robot does: the filter,
    the memory on odometry, committed turns, looks."""
    return run_episodes(committed(policy), config, seeds, np.random.default_rng(VALIDATE_SEED),
                        sonar_filter=filter_config(args),
                        memory=memory_config(args) or MemoryConfig(), make=make,
                        look=LookConfig())


def choose(scores, min_forward):
    """The index of the most surviving table among those walking enough (all if none)."""
    walking = [k for k, (_, forward) in enumerate(scores) if forward >= min_forward]
    return max(walking or range(len(scores)), key=lambda k: scores[k])


if __name__ == '__main__':
    main()

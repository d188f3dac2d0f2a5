"""Headless training: one grid world, one agent, a loop that reads top to bottom.

    train --episodes 400 --out params/q_table.yaml --log runs/train.csv
"""

import argparse
import csv
import signal
import sys
import time
from collections import deque
from pathlib import Path

import numpy as np

from fql_policy.agent import AGENT_SETTINGS, FUSIONS, Agent, AgentConfig, Fusion, probe
from fql_policy.cli import (
    add_world_options,
    echo_model,
    filter_config,
    input_recipe,
    parse_world_args,
    positive_int,
    shape_recipe,
    sonar_box,
    world_config,
)
from fql_policy.fuzzify import Fuzzifier
from fql_policy.qtable import save_q_table
from fql_policy.recipe import VERSION, world_recipe
from fql_sim.config import WorldConfig
from fql_sim.shape_world import ShapeWorld, robot_as_built
from fql_sim.world import GridWorld
from fql_sonar import Action
from fql_sonar.reward import REWARD_SETTINGS, NewGround, RewardConfig
from fql_sonar.settings import option
from fql_sonar.sonar_filter import SonarFilter

LOG_FIELDS = ['episode', 'reward', 'steps', 'collision', 'alpha', 'epsilon']


def parse_args(argv=None):
    p = parser('train', __doc__)
    p.add_argument('--log', type=Path, help='CSV, one row per episode')
    p.add_argument('--save-every', type=positive_int, default=50,
                   help='episodes between saves of --out (default %(default)s)')
    p.add_argument('--quiet', action='store_true', help='no progress lines')
    return parse_world_args(p, argv)


def parser(prog, doc):
    """train's options: the agent's, the reward's, the world's (train_batch's too)."""
    p = argparse.ArgumentParser(prog=prog, description=doc,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--fusion', choices=FUSIONS, default=AgentConfig.fusion)
    p.add_argument('--episodes', type=positive_int, default=400)
    p.add_argument('--steps-per-episode', type=positive_int,
                   default=WorldConfig.steps_per_episode)
    p.add_argument('--clock', choices=('episode', 'total'), default=AgentConfig.clock,
                   help='what t in eq. 8 counts (default %(default)s)')
    p.add_argument('--no-fuzzy-reward', action='store_true',
                   help='0 per step, only the collision penalty (the Fig. 5 baseline)')
    for config, table in ((AgentConfig, AGENT_SETTINGS), (RewardConfig, REWARD_SETTINGS)):
        for field, kind, _, _, text in table:
            p.add_argument(option(field), type=kind, default=getattr(config, field),
                           help=f'{text} (default %(default)s)')
    p.add_argument('--seed', type=int, default=0)
    p.add_argument('--out', type=Path, default=Path('q_table.yaml'), help='Q-table file')
    p.add_argument('--sonar-box', action='store_true',
                   help='shapes: each episode draws the sonar numbers that no measurement '
                   'pins down from their box (fql_sim.echoes.SONAR_BOX, or '
                   '--sonar-box-file), and the recipe records the box')
    add_world_options(p)
    return p


def main(argv=None):
    args = parse_args(argv)
    # Ctrl-C and kill save what was learned, also when a shell's `&` started us with
    # SIGINT ignored.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    try:
        agent_cfg = AgentConfig(fusion=args.fusion, clock=args.clock,
                                **{f: getattr(args, f) for f, *_ in AGENT_SETTINGS})
        world_cfg = world_config(args, steps_per_episode=args.steps_per_episode,
                                 reward=RewardConfig(not args.no_fuzzy_reward, **{
                                     f: getattr(args, f) for f, *_ in REWARD_SETTINGS}))
        sonar_filter = filter_config(args)
        if args.memory:
            raise ValueError('--memory: train learns in one world, without odometry; the '
                             'learner node learns with the memory (bash ros2_ws/train_sim.sh '
                             '-- -p sonar_memory:=true)')
        if agent_cfg.fusion == Fusion.PAPER_PROBE and (world_cfg.reward.new_cell_reward or
                                                       sonar_filter.hold_scans):
            raise ValueError('--fusion paper_probe probes a copy of the world, which pays no '
                             'new-ground reward and has no sonar filter: drop --new-cell-reward '
                             'and --hold-scans, or use another fusion')
        box = sonar_box(args) if args.sonar_box else None
        world = ShapeWorld(world_cfg, robot_as_built(args.calibration_path),
                           seed=args.seed, echo_model=echo_model(args), box=box) \
            if args.world == 'shapes' else GridWorld(world_cfg, seed=args.seed)
    except ValueError as err:
        sys.exit(f'train: {err}')
    agent, rows = train(agent_cfg, world_cfg, world, args, sonar_filter, box)
    print(f'train: wrote {args.out} after {len(rows)} episodes, {agent.steps} steps')


def train_recipe(agent_cfg, world_cfg, args, box=None):
    """The table's recipe, under the learner's and the sim's parameter names; box: the
    sonar box drawn from, if any."""
    reward = world_cfg.reward
    return {**world_recipe(world_cfg, args.sonar_preset, args.motion),
            **shape_recipe(args, box), **input_recipe(args), 'fusion': agent_cfg.fusion,
            'clock': agent_cfg.clock, **{f: getattr(agent_cfg, f) for f, *_ in AGENT_SETTINGS},
            'fuzzy_reward': reward.fuzzy, **{f: getattr(reward, f) for f, *_ in REWARD_SETTINGS},
            'steps_per_episode': world_cfg.steps_per_episode,
            'seed': args.seed, 'version': VERSION}


def train(agent_cfg, world_cfg, world, args, sonar_filter=None, box=None):
    filt = SonarFilter(sonar_filter) if sonar_filter and sonar_filter.hold_scans else None
    agent = Agent(agent_cfg, seed=args.seed + 1)
    fuzzify = Fuzzifier(world_cfg.min_range_m, world_cfg.max_range_m, agent_cfg.active_threshold)
    log = _open_log(args.log)
    recent = deque(maxlen=20)
    rows = []
    pay = world_cfg.reward.new_cell_reward
    ground = NewGround(1)
    started = last_print = time.monotonic()

    recipe = train_recipe(agent_cfg, world_cfg, args, box)

    def save():
        save_q_table(args.out, agent.q, recipe=recipe, fusion=agent_cfg.fusion,
                     episodes=len(rows), steps=agent.steps, seed=args.seed)

    try:
        for episode in range(1, args.episodes + 1):
            obs, info = world.reset()
            ground.reset([0], [info['cell']])
            agent.begin_episode()
            if filt:
                filt.reset()
            phi = fuzzify(filt(obs) if filt else obs)
            total, done, collision = 0.0, False, False
            while not done:
                if agent_cfg.fusion == Fusion.PAPER_PROBE:
                    probe(agent, phi, world, fuzzify)
                choice = agent.act(phi)
                obs, reward, terminated, truncated, info = world.step(choice.action)
                walked = choice.action == Action.FORWARD
                if pay:
                    reward += pay * ground.entered([info['cell']], [walked and not terminated])[0]
                phi_next = fuzzify(filt(obs, walked) if filt else obs)
                agent.update(phi, choice, reward, phi_next, terminated)
                phi, total, done = phi_next, total + reward, terminated or truncated
                collision = info['collision']
            row = dict(episode=episode, reward=total, steps=world.steps, collision=int(collision),
                       alpha=agent.alpha, epsilon=agent.epsilon)
            rows.append(row)
            recent.append(row)
            if log:
                log[1].writerow(row)
            if episode % args.save_every == 0:
                save()
            now = time.monotonic()
            if not args.quiet and (now - last_print > 1.0 or episode == args.episodes):
                last_print = now
                print(_progress(episode, args.episodes, recent, agent.steps / (now - started)),
                      flush=True)
    except KeyboardInterrupt:
        print('train: interrupted, saving what was learned', file=sys.stderr)
    finally:
        save()
        if log:
            log[0].close()
    return agent, rows


def _progress(episode, episodes, recent, rate):
    reward = np.mean([r['reward'] for r in recent])
    collisions = np.mean([r['collision'] for r in recent])
    steps = np.mean([r['steps'] for r in recent])
    return (f'episode {episode:5d}/{episodes}  mean reward {reward:8.1f}  '
            f'mean steps {steps:5.1f}  collision rate {collisions:4.2f}  '
            f'({len(recent)} ep.)  {rate:,.0f} steps/s')


def _open_log(path):
    if path is None:
        return None
    path.parent.mkdir(parents=True, exist_ok=True)
    f = path.open('w', newline='')
    writer = csv.DictWriter(f, fieldnames=LOG_FIELDS)
    writer.writeheader()
    return f, writer


if __name__ == '__main__':
    main()

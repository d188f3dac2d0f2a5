"""Per map family, random and indoor: survival, steps before collision and the forward
fraction of the shipped table, of the main job's recipe over training seeds, and of both
baselines, with 95% intervals (docs/results.md, "Rooms").

    python -m fql_policy.indoor_report --seeds 10 --out docs/results

The recipe is the shipped table's own (the recipe it carries, params/train_robot.yaml
through the learner), trained headless by the same agent code (`runs.learn`, seeds
100...), or the main job's tables given with --tables. `--fusions paper crisp` trains
the recipe with those fusions instead, for the other learned variants' rows.
Modes: `plain`, the sonar straight into the table; `alone`, the robot's input (hold
filter, contact rule, sonar memory on odometry with the error model) without committed
turns; `robot`, that input with committed turns, as the robot scripts run a table.
Baselines get the robot's input. Intervals are over training seeds, or over 5 groups of
episodes for a single table or a baseline.
"""

import argparse
import csv
import dataclasses
import functools
from pathlib import Path

import numpy as np

from fql_policy.agent import AGENT_SETTINGS, BATCHED_FUSIONS, AgentConfig
from fql_policy.evaluate import EVAL_SEED, LONG_EVAL_STEPS, run_episodes, summarise
from fql_policy.installed import params_file
from fql_policy.policies import BASELINES, Greedy, committed
from fql_policy.qtable import load_q_table
from fql_policy.runs import band, in_parallel, learn, quiet
from fql_sim.config import ROBOT_WORLD, WorldConfig, make_world
from fql_sonar.reward import REWARD_SETTINGS, RewardConfig
from fql_sonar.sonar_filter import FILTER_SETTINGS, ROBOT_FILTER, FilterConfig
from fql_sonar.sonar_memory import MemoryConfig

FAMILIES = [
    ('random, 8 blobs', {}, 300),
    ('random, 14 blobs', {'clusters': 14}, 300),
    ('random, 20 small blobs', {'clusters': 20, 'cluster_radius': 1.5}, 300),
    *((f, {'map_family': f}, 100) for f in ('rooms', 'corridors', 'pillars', 'furniture',
                                              'slanted')),
]
MODES = {'plain': (None, None, False), 'alone': (ROBOT_FILTER, MemoryConfig(), False),
         'robot': (ROBOT_FILTER, MemoryConfig(), True)}
TARGETS = {'robot': (0.95, 0.5), 'alone': (0.9, 0.4)}  # survival, forward (random maps)
METRICS = ('survival_rate', 'mean_steps_before_collision', 'forward_fraction')


def recipe(table):
    """The world, agent and sonar filter a table was trained with, from its recipe."""
    r = load_q_table(table)[1].get('recipe')
    if not r:
        raise SystemExit(f'indoor_report: {table} has no recipe to train by')
    fields = {f.name for f in dataclasses.fields(WorldConfig)} - {'reward'}
    reward = RewardConfig(fuzzy=r['fuzzy_reward'], **{f: r[f] for f, *_ in REWARD_SETTINGS})
    world = WorldConfig(**{k: r[k] for k in fields & r.keys()}, reward=reward)
    agent = AgentConfig(r['fusion'], clock=r['clock'], **{f: r[f] for f, *_ in AGENT_SETTINGS})
    hold = FilterConfig(**{f: r[f'sonar_{f}'] for f, *_ in FILTER_SETTINGS})
    return world, agent, hold


def train_tables(seeds, episodes, table, fusion=None):
    """One table per seed, trained headless by the recipe of `table` (with `fusion`)."""
    world, agent, hold = recipe(table)
    agent = dataclasses.replace(agent, fusion=fusion or agent.fusion)
    print(f'indoor_report: training {len(seeds)} seeds of {agent.fusion}, {episodes} episodes '
          f'each, by the recipe of {table}', flush=True)
    return learn(world, agent, list(seeds), episodes, quiet, hold)[1]


def evaluate(policy_of, tables, extra, episodes, mode, groups=5):
    """Summaries: one per table, or one per group of episodes for a single policy."""
    filt, memory, commit = MODES[mode]
    cfg = make_world(**ROBOT_WORLD, steps_per_episode=LONG_EVAL_STEPS,
                      **extra)
    seeds = [EVAL_SEED + 7000 + k for k in range(episodes)]
    out = []
    for table in tables:
        policy = policy_of(table)
        policy = committed(policy) if commit else policy
        result = run_episodes(policy, cfg, seeds, np.random.default_rng(0), sonar_filter=filt,
                              memory=memory)[0]
        if len(tables) > 1:
            out.append(summarise(result))
        else:
            parts = np.array_split(np.arange(episodes), groups)
            out += [summarise({k: v[p] for k, v in result.items()}) for p in parts]
    return out


def greedy(fusion):
    return functools.partial(Greedy, fusion=fusion)  # a lambda would not pickle


def baseline(name):
    return BASELINES[name]


def policy_sets(args):
    """[(label, modes, policy_of, items)]: what the report runs, and how."""
    learned = ('alone', 'robot')
    if args.fusions:  # the recipe's headless training, fused and learned another way
        return [(f'{f} fusion, headless, {args.seeds} seeds', learned, greedy(f),
                 list(train_tables(range(100, 100 + args.seeds), args.episodes, args.table, f)))
                for f in args.fusions]
    if args.tables:  # the main job's own, one per seed (train_sim.sh -- -p seed:=K)
        tables, label = [load_q_table(t)[0] for t in args.tables], 'main job'
    else:
        tables = train_tables(range(100, 100 + args.seeds), args.episodes, args.table)
        label = 'recipe'
    fql = greedy('fql')
    return [('shipped table', tuple(MODES), fql, [load_q_table(args.table)[0]]),
            (f'{label}, {len(tables)} seeds', learned, fql, list(tables)),
            *((f'{name} baseline', ('alone',), baseline, [name]) for name in BASELINES)]


def report(args):
    """Rows (one per family, policy and mode) and, for sets of several tables, seed rows;
    written to <out>/<name>.csv and <name>_seeds.csv."""
    sets, jobs, labels = policy_sets(args), [], []
    for family, extra, episodes in FAMILIES:
        for label, modes, policy_of, items in sets:
            for mode in modes:
                jobs.append((evaluate, policy_of, items, extra, episodes, mode))
                labels.append((family, label, mode, len(items) > 1))
    rows, seeds = [], []
    for (family, label, mode, several), summaries in zip(
            labels, in_parallel(jobs, _progress(len(jobs))), strict=True):
        if several:
            seeds += [{'family': family, 'policy': label, 'mode': mode, 'seed': k,
                       **{m: float(s[m]) for m in METRICS}} for k, s in enumerate(summaries)]
        row = {'family': family, 'policy': label, 'mode': mode}
        for metric in METRICS:
            mean, half = band(np.array([[s[metric]] for s in summaries]))
            row[metric], row[f'{metric}_ci95'] = float(mean[0]), float(half[0])
        rows.append(row)
    args.out.mkdir(parents=True, exist_ok=True)
    name = 'indoor_fusions' if args.fusions else 'indoor'
    _write(args.out / f'{name}.csv', rows)
    _write(args.out / f'{name}_seeds.csv', seeds)
    return rows, seeds


def _write(path, rows):
    with path.open('w', newline='') as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def seeds_meeting_targets(seeds):
    """{(policy, mode): (seeds that meet issue 23's random-family targets in that mode,
    seeds)}: as the robot runs it, survival >= 0.95 and forward >= 0.5; alone, 0.9 and
    0.4."""
    out = {}
    for policy, mode in dict.fromkeys((r['policy'], r['mode']) for r in seeds):
        survive, walk = TARGETS[mode]
        rows = [r for r in seeds if (r['policy'], r['mode']) == (policy, mode) and
                r['family'].startswith('random')]
        ids = sorted({r['seed'] for r in rows})
        good = [k for k in ids if all(r['survival_rate'] >= survive and
                                      r['forward_fraction'] >= walk
                                      for r in rows if r['seed'] == k)]
        out[policy, mode] = (len(good), len(ids))
    return out


def _progress(total):
    def done(count):
        print(f'indoor_report: {count}/{total} evaluations', flush=True)
    return done


def markdown(rows):
    """Survival / forward (95% intervals) by family (rows) and policy and mode (columns)."""
    columns = list(dict.fromkeys((r['policy'], r['mode']) for r in rows))
    lines = ['| map | ' + ' | '.join(f'{p} ({m})' for p, m in columns) + ' |',
             '|---|' + '---|' * len(columns)]
    for family in dict.fromkeys(r['family'] for r in rows):
        cells = {(r['policy'], r['mode']): r for r in rows if r['family'] == family}
        lines.append(f'| {family} | ' + ' | '.join(
            '{survival_rate:.2f}±{survival_rate_ci95:.2f} / {forward_fraction:.2f}'.format(
                **cells[c]) for c in columns) + ' |')
    return '\n'.join(lines)


def main(argv=None):
    p = argparse.ArgumentParser(prog='indoor_report', description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--seeds', type=int, default=10, help='training seeds of the recipe')
    p.add_argument('--episodes', type=int, default=200, help='training episodes per seed')
    p.add_argument('--table', type=Path,
                   help='the shipped table, whose recipe the seeds train by (default: the '
                   'installed params/q_table.yaml)')
    p.add_argument('--tables', type=Path, nargs='+',
                   help="tables of the main job, one per seed, instead of the recipe's "
                   'headless training')
    p.add_argument('--fusions', nargs='+', choices=[str(f) for f in BATCHED_FUSIONS],
                   help='only the recipe trained with these fusions instead, written to '
                   'indoor_fusions.csv')
    p.add_argument('--out', type=Path, default=Path('docs/results'))
    args = p.parse_args(argv)
    args.table = args.table or params_file('q_table.yaml')
    rows, seeds = report(args)
    print(markdown(rows))
    for (policy, mode), (good, total) in seeds_meeting_targets(seeds).items():
        survive, walk = TARGETS[mode]
        print(f'{policy} ({mode}): {good} of {total} seeds survive >= {survive} and walk >= '
              f'{walk} on every random family')


if __name__ == '__main__':
    main()

"""Per map family, random and indoor: survival, steps before collision and the forward
fraction of the shipped table, of the main job's recipe over training seeds, and of both
baselines, with 95% intervals (docs/results.md, "Rooms").

    python -m fql_policy.indoor_report --seeds 10 --out docs/results

The recipe is params/train_robot.yaml's learner settings, trained headless by the same
agent code (`runs.learn`, seeds 100...), or the main job's tables given with --tables.
Modes: `plain`, the sonar straight into the table; `alone`, the robot's input (hold
filter, contact rule, sonar memory on odometry with the error model) without committed
turns; `robot`, that input with committed turns, as the robot scripts run a table.
Baselines get the robot's input. Intervals are over training seeds, or over 5 groups of
episodes for a single table or a baseline.
"""

import argparse
import csv
from pathlib import Path

import numpy as np
import yaml

from fql_policy.agent import AgentConfig
from fql_policy.evaluate import EVAL_SEED, LONG_EVAL_STEPS, run_episodes, summarise
from fql_policy.policies import BASELINES, Greedy, committed
from fql_policy.qtable import load_q_table
from fql_policy.runs import band, in_parallel, learn, quiet
from fql_sim.config import ROBOT_WORLD, WorldConfig, make_world
from fql_sonar.reward import REWARD_SETTINGS, RewardConfig
from fql_sonar.sonar_filter import ROBOT_FILTER, FilterConfig
from fql_sonar.sonar_memory import MemoryConfig

PARAMS = Path('params')  # the README's commands run from the repository's root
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


def recipe(path):
    """The world and agent the main job trains in, from train_robot.yaml's keys."""
    doc = yaml.safe_load(Path(path).read_text())
    learner = doc['/**/learner']['ros__parameters']
    sim = doc['/**/sim']['ros__parameters']
    world = make_world(**ROBOT_WORLD, map_family=sim.get('map_family', WorldConfig.map_family),
                        steps_per_episode=learner['steps_per_episode'],
                        reward=RewardConfig(**{f: learner[f] for f, *_ in REWARD_SETTINGS}))
    hold = FilterConfig(hold_scans=learner['sonar_hold_scans'])
    return world, AgentConfig('fql', gamma=learner['gamma']), hold


def train_tables(seeds, episodes, recipe_path):
    world, agent, hold = recipe(recipe_path)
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


def greedy(q):
    return Greedy(q, 'fql')


def baseline(name):
    return BASELINES[name]


def report(args):
    if args.tables:  # the main job's own, one per seed (train_sim.sh -- -p seed:=K)
        tables = [load_q_table(t)[0] for t in args.tables]
    else:
        tables = train_tables(range(100, 100 + args.seeds), args.episodes, args.recipe)
    shipped, _ = load_q_table(args.table)
    recipe_label = (f'main job, {len(tables)} seeds' if args.tables else
                    f'recipe, {len(tables)} seeds')
    jobs, labels = [], []
    for family, extra, episodes in FAMILIES:
        runs = [('shipped table', mode, greedy, [shipped]) for mode in MODES] + \
            [(recipe_label, mode, greedy, list(tables))
             for mode in ('alone', 'robot')] + \
            [(f'{name} baseline', 'alone', baseline, [name]) for name in BASELINES]
        for label, mode, policy_of, items in runs:
            jobs.append((evaluate, policy_of, items, extra, episodes, mode))
            labels.append((family, label, mode))
    rows, seeds = [], []
    for (family, label, mode), summaries in zip(labels, in_parallel(jobs, _progress(len(jobs))),
                                                strict=True):
        if label == recipe_label:
            seeds += [{'family': family, 'mode': mode, 'seed': k,
                       **{m: float(s[m]) for m in METRICS}} for k, s in enumerate(summaries)]
        row = {'family': family, 'policy': label, 'mode': mode}
        for metric in METRICS:
            mean, half = band(np.array([[s[metric]] for s in summaries]))
            row[metric], row[f'{metric}_ci95'] = float(mean[0]), float(half[0])
        rows.append(row)
    args.out.mkdir(parents=True, exist_ok=True)
    _write(args.out / 'indoor.csv', rows)
    _write(args.out / 'indoor_seeds.csv', seeds)
    return rows, seeds


def _write(path, rows):
    with path.open('w', newline='') as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def seeds_meeting_targets(seeds):
    """{mode: (seeds that meet issue 23's random-family targets in that mode, seeds)}:
    as the robot runs it, survival >= 0.95 and forward >= 0.5; alone, 0.9 and 0.4."""
    out = {}
    for mode, (survive, walk) in TARGETS.items():
        rows = [r for r in seeds if r['mode'] == mode and r['family'].startswith('random')]
        ids = sorted({r['seed'] for r in rows})
        good = [k for k in ids if all(r['survival_rate'] >= survive and
                                      r['forward_fraction'] >= walk
                                      for r in rows if r['seed'] == k)]
        out[mode] = (len(good), len(ids))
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
    p.add_argument('--table', type=Path, default=PARAMS / 'q_table.yaml')
    p.add_argument('--tables', type=Path, nargs='+',
                   help="tables of the main job, one per seed, instead of the recipe's "
                   'headless training')
    p.add_argument('--recipe', type=Path, default=PARAMS / 'train_robot.yaml')
    p.add_argument('--out', type=Path, default=Path('docs/results'))
    args = p.parse_args(argv)
    rows, seeds = report(args)
    print(markdown(rows))
    for mode, (good, total) in seeds_meeting_targets(seeds).items():
        survive, walk = TARGETS[mode]
        print(f'{mode}: {good} of {total} seeds survive >= {survive} and walk >= {walk} on '
              'every random family')


if __name__ == '__main__':
    main()

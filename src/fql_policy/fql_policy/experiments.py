"""The paper's experiments and the baselines, over many seeds, with figures.

    experiments all --seeds 20 --episodes 400 --out results/
    experiments fig5 --seeds 2 --episodes 5 --out /tmp/smoke

Each learning curve is the mean over seeds with a 95% band (1.96 standard errors).
Paper settings (fusion paper, eq. 8 with alpha0 0.05 and epsilon0 0.02, no turn
cost) reproduce Figs. 5, 7 and 8; the product defaults (fql, turn cost 2) are
compared in the baselines. Every figure is a PNG with its data in a CSV beside it.

The world options (train's: --world, --map, --map-family, the sonar, the motion, the
filter, the memory) set the world that fig5, fig7, fig8 and heatmap learn in, as each
varies its own setting over it; by default the paper's. fig6, baselines and robustness
keep worlds of their own (a grid path, the blob densities, the sonar faults one by one),
and refuse those options rather than ignore them.

    experiments fig5 --world shapes --map-family rooms --seeds 5 --episodes 200
"""

import argparse
import csv
import dataclasses
import functools
import sys
import time
from pathlib import Path

import numpy as np

from fql_policy import plots
from fql_policy.agent import AgentConfig, Fusion
from fql_policy.cli import (
    add_world_options,
    batch_maker,
    filter_config,
    memory_config,
    parse_world_args,
    positive_int,
    world_config,
)
from fql_policy.evaluate import EVAL_SEED, EVAL_STEPS, LONG_EVAL_STEPS, run_episodes, summarise
from fql_policy.policies import BASELINES, Greedy
from fql_policy.qtable import QTableError
from fql_policy.robustness import robustness
from fql_policy.runs import band, in_parallel, learn, learn_probe_one, quiet
from fql_sim.config import WorldConfig
from fql_sim.maps import make_map
from fql_sonar.fuzzy import STATE_CODES
from fql_sonar.reward import PAPER_REWARD, RewardConfig
from fql_sonar.sonar_filter import FilterConfig

PAPER = AgentConfig(Fusion.PAPER, alpha0=0.05, epsilon0=0.02)
# The experiments that learn in the world the options give, each varying its own setting.
OVER_THE_WORLD = ('fig5', 'fig7', 'fig8', 'heatmap')
DENSITIES = {'sparse': 4, 'medium': 8, 'dense': 14}  # obstacle blobs per map


def write_curves(path, curves):
    """curves: {label: {metric: (seeds, episodes)}} -> one CSV row per label and episode."""
    with path.open('w', newline='') as f:
        w = csv.writer(f)
        metrics = list(next(iter(curves.values())))
        w.writerow(['label', 'episode'] + [f'{m}_{s}' for m in metrics for s in ('mean', 'ci95')])
        for label, data in curves.items():
            stats = [band(data[m]) for m in metrics]
            for e in range(stats[0][0].shape[0]):
                w.writerow([label, e + 1] + [f'{v[e]:.6g}' for pair in stats for v in pair])


def curves_figure(name, args, run, configs, title):
    """configs: {label: (world_cfg, agent_cfg)}; one learning run per label, in parallel."""
    seeds = list(range(args.seeds))
    jobs = [(learn, wc, ac, seeds, args.episodes, quiet, *run.loop)
            for wc, ac in configs.values()]
    results = in_parallel(jobs, run.finished(name, len(jobs)))
    curves = {label: data for label, (data, _) in zip(configs, results, strict=True)}
    write_curves(args.out / f'{name}.csv', curves)
    summary = {label: {m: band(v) for m, v in data.items()} for label, data in curves.items()}
    plots.plot_curves(args.out / f'{name}.png', summary, title, args.seeds)
    return curves


def fig5(args, run):
    no_fuzzy = run.world(reward=RewardConfig(fuzzy=False, turn_cost=0.0))
    configs = {'with fuzzy reward': (run.world(reward=PAPER_REWARD), PAPER),
               'without fuzzy reward': (no_fuzzy, PAPER)}
    return curves_figure('fig5', args, run, configs, 'Fig. 5: with and without the fuzzy reward')


def fig7(args, run):
    configs = {f'{s} steps per episode': (run.world(reward=PAPER_REWARD, steps_per_episode=s),
                                          PAPER)
               for s in (100, 500)}
    return curves_figure('fig7', args, run, configs, 'Fig. 7: 100 vs 500 steps per episode')


def fig8(args, run):
    configs = {f'alpha0 = {a}': (run.world(reward=PAPER_REWARD),
                                 AgentConfig(Fusion.PAPER, alpha0=a, epsilon0=0.02))
               for a in (0.01, 0.08, 0.20)}
    return curves_figure('fig8', args, run, configs, 'Fig. 8: learning rates')


def fig6(args, run):
    q = run.default_table()
    cfg = WorldConfig(steps_per_episode=EVAL_STEPS)
    seed = EVAL_SEED + 500  # a map no table was trained on
    world_map = make_map(cfg, np.random.default_rng(seed))
    result, path = run_episodes(Greedy(q, Fusion.FQL), cfg, [seed],
                                np.random.default_rng(0), maps=[world_map])
    collided = bool(result['collided'][0])
    plots.plot_trajectory(args.out / 'fig6.png', world_map, path, collided,
                          f'Fig. 6: trained table (fql) on a new map, {len(path) - 1} steps')
    with (args.out / 'fig6.csv').open('w', newline='') as f:
        w = csv.writer(f)
        w.writerow(['step', 'row', 'col', 'heading', 'collided'])
        for k, ((i, j), h) in enumerate(path):
            w.writerow([k, i, j, h, int(collided and k == len(path) - 1)])
    return path


def heatmap(args, run):
    q = run.default_table()
    plots.plot_q_table(args.out / 'heatmap.png', q, 'Learned Q-table (fql, turn cost 2)')
    with (args.out / 'heatmap.csv').open('w', newline='') as f:
        w = csv.writer(f)
        w.writerow(['state', 'forward', 'turn_left', 'turn_right', 'greedy'])
        for code, row in zip(STATE_CODES, q, strict=True):
            w.writerow([code, *(f'{v:.4g}' for v in row), ('F', 'L', 'R')[int(row.argmax())]])
    return q


BASELINE_ROWS = [
    ('paper (paper settings)', WorldConfig(reward=PAPER_REWARD), PAPER),
    ('paper', WorldConfig(), AgentConfig(Fusion.PAPER)),
    ('fql (default)', WorldConfig(), AgentConfig(Fusion.FQL)),
    ('crisp', WorldConfig(), AgentConfig(Fusion.CRISP)),
    ('paper_probe', WorldConfig(), AgentConfig(Fusion.PAPER_PROBE)),
]
METRICS = ('survival_rate', 'mean_steps_before_collision', 'forward_fraction',
           'mean_cells_visited')


def baselines(args, run, maps_per_density=20, steps_per_episode=EVAL_STEPS):
    seeds = list(range(args.seeds))
    eval_cfgs = {d: WorldConfig(clusters=c, steps_per_episode=steps_per_episode)
                 for d, c in DENSITIES.items()}
    eval_seeds = [EVAL_SEED + 1000 + k for k in range(maps_per_density)]
    maps = {d: [make_map(c, np.random.default_rng(s)) for s in eval_seeds]
            for d, c in eval_cfgs.items()}
    # The batched runs and paper_probe's seeds, one process each, all at once.
    jobs = []
    for _, wc, ac in BASELINE_ROWS:
        if ac.fusion == Fusion.PAPER_PROBE:
            jobs += [(learn_probe_one, wc, ac, seed, args.episodes) for seed in seeds]
        else:
            jobs.append((learn, wc, ac, seeds, args.episodes, quiet))
    results = iter(in_parallel(jobs, run.finished('baselines: training', len(jobs))))
    # Each row's policies on a density's maps, one summary per seed. Policies that draw no
    # random numbers run every seed's episodes in one batch (a table per world).
    evaluations = {}
    for label, _, ac in BASELINE_ROWS:
        tables = ([next(results) for _ in seeds] if ac.fusion == Fusion.PAPER_PROBE
                  else next(results)[1])
        evaluations[label] = functools.partial(_tables_per_seed, np.array(tables), ac.fusion)
    evaluations['fuzzy (baseline)'] = functools.partial(_per_seed, BASELINES['fuzzy'],
                                                        args.seeds)
    evaluations['random (baseline)'] = functools.partial(_random_per_seed, args.seeds)
    rows = []
    for label, evaluate in evaluations.items():
        for density, cfg in eval_cfgs.items():
            per_seed = evaluate(cfg, eval_seeds, maps[density])
            row = {'policy': label, 'density': density,
                   'obstacle_fraction': float(np.mean([m.grid[1:-1, 1:-1].mean()
                                                       for m in maps[density]]))}
            for m in METRICS:
                mean, half = band(np.array([[s[m]] for s in per_seed]))
                row[m], row[f'{m}_ci95'] = float(mean[0]), float(half[0])
            rows.append(row)
    with (args.out / 'baselines.csv').open('w', newline='') as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    plots.plot_baselines(args.out / 'baselines.png', rows, METRICS)
    return rows


def _tables_per_seed(tables, fusion, cfg, eval_seeds, maps):
    """Each of the tables (seeds, 27, 3) greedy on every map, all in one batch."""
    q = np.repeat(tables, len(maps), axis=0)
    return _per_seed(Greedy(q, fusion), len(tables), cfg, eval_seeds,
                     maps)


def _per_seed(policy, seeds, cfg, eval_seeds, maps):
    """A policy (phi, rng) that draws nothing from rng on every map, for each seed: all in
    one batch, world k * len(maps) + m being seed k's episode on map m."""
    result, _ = run_episodes(policy, cfg, eval_seeds * seeds, np.random.default_rng(0),
                             maps=maps * seeds)
    n = len(maps)
    return [summarise({k: v[i * n:(i + 1) * n] for k, v in result.items()})
            for i in range(seeds)]


def _random_per_seed(seeds, cfg, eval_seeds, maps):
    """The random baseline's seed k draws from np.random.default_rng(k)."""
    return [summarise(run_episodes(BASELINES['random'], cfg, eval_seeds,
                                   np.random.default_rng(k), maps=maps)[0])
            for k in range(seeds)]


EXPERIMENTS = {'fig5': fig5, 'fig6': fig6, 'fig7': fig7, 'fig8': fig8,
               'baselines': baselines, 'heatmap': heatmap, 'robustness': robustness}


def parse_args(argv=None):
    p = argparse.ArgumentParser(prog='experiments', description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('which', choices=[*EXPERIMENTS, 'all'])
    p.add_argument('--seeds', type=positive_int, default=20)
    p.add_argument('--episodes', type=positive_int, default=400)
    p.add_argument('--out', type=Path, default=Path('results'))
    p.add_argument('--eval-episodes', type=positive_int, default=100,
                   help='robustness: unseen maps per condition (default %(default)s)')
    p.add_argument('--eval-steps', type=positive_int, default=LONG_EVAL_STEPS,
                   help='robustness: steps of each of those episodes (default %(default)s)')
    p.add_argument('--params', type=Path,
                   help='robustness: a folder with the shipped q_table.yaml and '
                   'q_table_paper.yaml, to compare them too (the repository\'s params/)')
    p.add_argument('--quiet', action='store_true')
    add_world_options(p)
    args = parse_world_args(p, argv)
    given = sorted(args.given & WORLD_DESTS)
    if given:
        own = [name for name in ([*EXPERIMENTS] if args.which == 'all' else [args.which])
               if name not in OVER_THE_WORLD]
        if own:
            keeps = 'keeps a world of its' if len(own) == 1 else 'keep worlds of their'
            p.error(f'{", ".join(args.flags[d] for d in given)}: {", ".join(own)} {keeps} '
                    f'own and do not read it; the world options are for '
                    f'{", ".join(OVER_THE_WORLD)}')
    try:
        args.base = world_config(args)
        filter_config(args)
    except ValueError as err:
        p.error(str(err))
    if args.memory and not args.base.continuous:
        p.error('--memory moves what it heard with odometry: it needs continuous motion '
                '(--motion continuous, or --world shapes)')
    return args


def _world_dests():
    p = argparse.ArgumentParser()
    add_world_options(p)
    return {a.dest for a in p._actions if a.option_strings and a.dest != 'help'}


WORLD_DESTS = _world_dests()


class Run:
    """One invocation: its progress lines (at most one every 2 s) and the default table,
    which fig6 and heatmap share."""

    def __init__(self, args):
        self.args = args
        self.started = time.monotonic()
        self.last = 0.0
        self.table = None
        # learn's arguments after the progress: the sonar filter, the memory, committed
        # turns (never) and the world's maker. None and the grid's by default.
        given = filter_config(args)
        self.loop = (given if given != FilterConfig() else None, memory_config(args), False,
                     batch_maker(args))

    def world(self, **settings):
        """The options' world (the paper's by default) with this experiment's settings."""
        return dataclasses.replace(self.args.base, **settings)

    def progress(self, name, index, count):
        def report(done, total):
            now = time.monotonic()
            if not self.args.quiet and (now - self.last > 2.0 or done == total):
                self.last = now
                print(f'[{now - self.started:6.1f} s] {name} ({index + 1}/{count}): '
                      f'{done}/{total} episodes', flush=True)
        return report

    def finished(self, name, count):
        """A progress callback for `in_parallel`: a line as each of count runs ends."""
        def report(done):
            if not self.args.quiet:
                print(f'[{time.monotonic() - self.started:6.1f} s] {name}: {done}/{count} '
                      'runs done', flush=True)
        return report

    def default_table(self):
        if self.table is None:
            _, q = learn(self.world(), AgentConfig(), [0], self.args.episodes,
                         lambda *_: None, *self.loop)
            self.table = q[0]
        return self.table


def main(argv=None):
    args = parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    run = Run(args)
    chosen = list(EXPERIMENTS) if args.which == 'all' else [args.which]
    for name in chosen:
        t0 = time.monotonic()
        try:
            EXPERIMENTS[name](args, run)
        except QTableError as err:
            sys.exit(f'experiments: {err}')
        print(f'{name}: {time.monotonic() - t0:.1f} s -> {args.out}/{name}.*', flush=True)
    print(f'experiments: done in {time.monotonic() - run.started:.1f} s', file=sys.stderr)


if __name__ == '__main__':
    main()

"""Robustness: tables and baselines on sonar as the robot hears it (experiments robustness).

Every batched fusion is trained with the robot's recipe as it stood before the rooms
work (the hc_sr04 sonar, the filter in the loop, collision penalty -500, gamma 0.95, turn
cost 3; params/train_robot.yaml now walks more: docs/results.md, "Rooms")
in each motion mode, over --seeds seeds. Each table, both baselines and the two shipped
tables then run on --eval-episodes unseen maps, --eval-steps steps an episode (1000),
with the sonar filter on, under
each sonar fault alone and all together. Intervals are 95% over training seeds (over
groups of episodes for the baselines and shipped tables, which have one table each).
"""

import csv

import numpy as np

from fql_policy import plots
from fql_policy.agent import BATCHED_FUSIONS, AgentConfig, Fusion
from fql_policy.evaluate import EVAL_SEED, run_episodes, summarise
from fql_policy.policies import BASELINES, Greedy
from fql_policy.qtable import load_q_table
from fql_policy.runs import band, learn
from fql_sim.config import WorldConfig
from fql_sim.motion import motion
from fql_sim.sonar import preset
from fql_sonar.reward import RewardConfig
from fql_sonar.sonar_filter import ROBOT_FILTER

ROBOT_RECIPE = dict(reward=RewardConfig(collision_penalty=-500.0, turn_cost=3.0),
                    steps_per_episode=200)
ROBOT_AGENT = dict(gamma=0.95)
IDEAL = preset('ideal')
HC_SR04 = preset('hc_sr04')
BEAM = ('cone_deg', 'cone_rays', 'specular_deg')
# Each fault of the hc_sr04 model alone on the ideal sonar, then all of them.
CONDITIONS = {
    'ideal': IDEAL,
    'beam': {**IDEAL, **{k: HC_SR04[k] for k in BEAM}},
    'noise': {**IDEAL, 'noise_m': HC_SR04['noise_m'], 'quantum_m': HC_SR04['quantum_m']},
    'loss': {**IDEAL, 'dropout': HC_SR04['dropout']},
    'crosstalk': {**IDEAL, 'crosstalk': HC_SR04['crosstalk']},
    'contact': {**IDEAL, 'contact_loss': HC_SR04['contact_loss']},
    'all (hc_sr04)': HC_SR04,
}
METRICS = ('survival_rate', 'mean_steps_before_collision', 'forward_fraction')
SHIPPED = {'shipped robot table': 'q_table.yaml', 'shipped paper table': 'q_table_paper.yaml'}


def robustness(args, run, groups=5):
    eval_seeds = [EVAL_SEED + 2000 + k for k in range(args.eval_episodes)]
    shipped = _shipped(args.params) if args.params else {}  # a bad file fails before training
    rows = []
    for m, mode in enumerate(('grid', 'continuous')):
        policies = _train(args, run, mode, m)
        for name, fn in BASELINES.items():
            policies[f'{name} (baseline)'] = fn
        policies.update(shipped)
        for condition, sonar in CONDITIONS.items():
            cfg = WorldConfig(**sonar, **motion(mode), steps_per_episode=args.eval_steps)
            for label, fns in policies.items():
                per = _evaluate(fns, cfg, eval_seeds, groups)
                row = {'motion': mode, 'condition': condition, 'policy': label}
                for metric in METRICS:
                    mean, half = band(np.array([[s[metric]] for s in per]))
                    row[metric], row[f'{metric}_ci95'] = float(mean[0]), float(half[0])
                rows.append(row)
            print(f'robustness: {mode} {condition} done', flush=True)
    with (args.out / 'robustness.csv').open('w', newline='') as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    for mode in ('grid', 'continuous'):
        plots.plot_baselines(args.out / f'robustness_{mode}.png',
                             [r for r in rows if r['motion'] == mode], METRICS,
                             group='condition',
                             title=f'{mode} motion, sonar filter on: each fault alone and all '
                             '(95% intervals)')
    return rows


def _shipped(folder):
    out = {}
    for label, file in SHIPPED.items():
        q, meta = load_q_table(folder / file)  # QTableError names a missing or bad file
        fusion = meta.get('fusion', Fusion.FQL)
        out[label] = Greedy(q, fusion)
    return out


def _train(args, run, mode, index):
    """{label: [policy per training seed]} of every batched fusion, robot recipe."""
    cfg = WorldConfig(**HC_SR04, **motion(mode), **ROBOT_RECIPE)
    seeds = list(range(args.seeds))
    out = {}
    for k, fusion in enumerate(BATCHED_FUSIONS):
        report = run.progress(f'robustness: training {fusion}, {mode}',
                              index * len(BATCHED_FUSIONS) + k, 2 * len(BATCHED_FUSIONS))
        agent = AgentConfig(fusion, **ROBOT_AGENT)
        tables = learn(cfg, agent, seeds, args.episodes, report, ROBOT_FILTER)[1]
        out[f'{fusion} (robot recipe)'] = [Greedy(q, fusion) for q in tables]
    return out


def _evaluate(fns, cfg, eval_seeds, groups):
    """One summary per training seed; for a single policy, one per group of episodes."""
    if isinstance(fns, list):
        return [summarise(run_episodes(fn, cfg, eval_seeds, np.random.default_rng(k),
                                       sonar_filter=ROBOT_FILTER)[0])
                for k, fn in enumerate(fns)]
    result = run_episodes(fns, cfg, eval_seeds, np.random.default_rng(0),
                          sonar_filter=ROBOT_FILTER)[0]
    parts = np.array_split(np.arange(len(eval_seeds)), groups)
    return [summarise({key: v[p] for key, v in result.items()}) for p in parts]

"""Coverage over time: the share of the reachable free area visited against steps, for
the shipped table as the robot runs it, with and without roaming, the hand-written
controller on the same input and the random-bounce baseline (docs/results/coverage.png).
The robot makes about 7000 moves an hour (tests/bench/bench_walk.py).

    python -m fql_policy.coverage_figure docs/results/coverage.png [--family rooms]
        [--episodes 20] [--steps 7000] [--table params/q_table.yaml] [--tradeoff OUT.png]

--tradeoff also runs the table with the roaming settings of TRADEOFF, from none to wild,
and draws coverage against the forward fraction, with each setting's survival: where the
shipped settings sit among them.
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from fql_policy.evaluate import EVAL_SEED, run_episodes  # noqa: E402
from fql_policy.installed import params_file  # noqa: E402
from fql_policy.policies import Greedy, committed, fuzzy_baseline  # noqa: E402
from fql_policy.qtable import load_q_table  # noqa: E402
from fql_policy.roam import Bounce, RoamConfig  # noqa: E402
from fql_sim.config import ROBOT_WORLD, make_world  # noqa: E402
from fql_sim.rooms import MAP_FAMILIES  # noqa: E402
from fql_sonar.sonar_filter import ROBOT_FILTER, FilterConfig  # noqa: E402
from fql_sonar.sonar_memory import MemoryConfig  # noqa: E402

EVERY = 200  # steps between the curve's points
EARLY = 2000  # the early mark


def runs(table):
    """{label: (make a policy, memory, roam)}, each on the robot's filter."""
    q, meta = load_q_table(table)
    greedy = Greedy(q, meta.get('fusion', 'fql'))
    return {
        'table': (lambda: committed(greedy), MemoryConfig(), None),
        'table, roaming': (lambda: committed(greedy), MemoryConfig(), RoamConfig()),
        'hand-written': (lambda: committed(fuzzy_baseline), MemoryConfig(), None),
        'random bounce': (Bounce, None, None),
    }


# From no roaming to roaming that turns close to obstacles, often and far.
TRADEOFF = {
    'none': None,
    'shipped': RoamConfig(),
    'no wander': RoamConfig(wander_p=0.0),
    'long bouts': RoamConfig(turns_max=12, wander_p=0.05),
    'near walls': RoamConfig(clear_m=0.2, open_m=0.6),
    'wild': RoamConfig(turns_max=12, wander_p=0.1, clear_m=0.1, open_m=0.4),
}


def tradeoff(table, family, episodes, steps, out):
    """Survival and coverage of the table with each of TRADEOFF's settings."""
    q, meta = load_q_table(table)
    greedy = Greedy(q, meta.get('fusion', 'fql'))
    cfg = make_world(**ROBOT_WORLD, map_family=family, steps_per_episode=steps)
    seeds = [EVAL_SEED + k for k in range(episodes)]
    fig, ax = plt.subplots(figsize=(6.0, 4.0))
    print(f'{"roaming":12s} survival forward coverage')
    for label, roam in TRADEOFF.items():
        result, _ = run_episodes(committed(greedy), cfg, seeds, np.random.default_rng(EVAL_SEED),
                                 sonar_filter=robot_filter(), memory=MemoryConfig(), roam=roam)
        survival = float(np.mean(~result['collided']))
        forward = float(result['forward'].sum() / result['steps'].sum())
        cover = float(result['coverage'].mean())
        print(f'{label:12s} {survival:8.2f} {forward:7.2f} {cover:8.2f}')
        ax.scatter(forward, cover, marker='*' if label == 'shipped' else 'o', s=70,
                   label=f'{label} (survival {survival:.2f})')
    ax.set_xlabel('forward fraction')
    ax.set_ylabel(f'coverage at {steps} steps')
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.grid(alpha=0.3)
    ax.set_title(f'Roaming in {family}: coverage against walking, and survival')
    ax.legend(loc='upper left', fontsize=8)
    fig.savefig(out, dpi=110, bbox_inches='tight')
    print(f'wrote {out}')


def robot_filter():
    """The robot's hold filter, with the sim's contact rule (train_robot.yaml)."""
    return FilterConfig(hold_scans=ROBOT_FILTER.hold_scans,
                        hold_below_m=ROBOT_FILTER.hold_below_m, contact_below_m=0.1)


def curves(table, family, episodes, steps):
    """({label: (survival, forward, coverage (len(ticks), episodes))}, ticks)."""
    cfg = make_world(**ROBOT_WORLD, map_family=family, steps_per_episode=steps)
    ticks = np.arange(EVERY, steps + 1, EVERY)
    seeds = [EVAL_SEED + k for k in range(episodes)]
    out = {}
    for label, (make, memory, roam) in runs(table).items():
        result, _ = run_episodes(make(), cfg, seeds, np.random.default_rng(EVAL_SEED),
                                 sonar_filter=robot_filter(), memory=memory, roam=roam,
                                 checkpoints=tuple(ticks))
        # An episode that ended early keeps the coverage it reached.
        curve = np.maximum.accumulate(np.vstack([result['curve'], np.zeros(
            (len(ticks) - len(result['curve']), episodes))]), axis=0)
        out[label] = (float(np.mean(~result['collided'])),
                      float(result['forward'].sum() / result['steps'].sum()), curve)
    return out, ticks


def main(argv=None):
    p = argparse.ArgumentParser(prog='python -m fql_policy.coverage_figure', description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('out', type=Path)
    p.add_argument('--family', choices=MAP_FAMILIES, default='rooms')
    p.add_argument('--episodes', type=int, default=20)
    p.add_argument('--steps', type=int, default=7000)
    p.add_argument('--table', type=Path, default=params_file('q_table.yaml'))
    p.add_argument('--tradeoff', type=Path, help='also draw coverage against survival here')
    args = p.parse_args(argv)
    if args.steps < EARLY:
        p.error(f'--steps must be at least {EARLY}')
    found, ticks = curves(args.table, args.family, args.episodes, args.steps)
    early = EARLY // EVERY - 1
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    print(f'{"policy":16s} survival forward  coverage at {EARLY}, {ticks[-1]} steps')
    for label, (survival, forward, curve) in found.items():
        mean = curve.mean(axis=1)
        ax.plot(ticks, mean, label=f'{label} (survival {survival:.2f})')
        ax.fill_between(ticks, np.percentile(curve, 25, axis=1),
                        np.percentile(curve, 75, axis=1), alpha=0.15)
        print(f'{label:16s} {survival:8.2f} {forward:7.2f}  {mean[early]:.2f}, {mean[-1]:.2f}')
    ax.set_xlabel('steps (about 7000 an hour on the robot)')
    ax.set_ylabel('share of the reachable free area visited')
    ax.set_title(f'Coverage in {args.family}, {args.episodes} unseen maps (mean, quartiles)')
    ax.set_ylim(0, 1)
    ax.grid(alpha=0.3)
    ax.legend(loc='upper left', fontsize=8)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=110, bbox_inches='tight')
    print(f'wrote {args.out}')
    if args.tradeoff:
        tradeoff(args.table, args.family, args.episodes, args.steps, args.tradeoff)


if __name__ == '__main__':
    main()

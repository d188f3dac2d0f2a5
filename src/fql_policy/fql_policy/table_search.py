"""Direct search over rule tables: the best memoryless policy that evaluation can find,
to tell what the 27 fuzzy states can do from what Q-learning learns in them.

    table_search --sonar-preset hc_sr04 --motion continuous --hold-scans 3 \\
        --contact-below 0.1 --out table.yaml

Coordinate ascent from the hand-written controller's rules: one state's action is
changed at a time and kept if the score improves on the search's maps (never those
`evaluate` uses). The score is the mean fraction of the episode survived plus
--forward-weight times the forward fraction, counted up to --min-forward only: past it,
only survival counts. The result is written as a Q-table (1 for each state's action, 0
elsewhere, fusion fql) that `evaluate`, the learner and the driver load as any other.
Not learning: it needs a simulator and many evaluations (about 3 s each here).
"""

import argparse
import sys

import numpy as np

from fql_policy.agent import Fusion
from fql_policy.cli import (
    add_world_options,
    batch_maker,
    filter_config,
    input_recipe,
    memory_config,
    parse_world_args,
    positive_int,
    shape_recipe,
    world_config,
)
from fql_policy.evaluate import LONG_EVAL_STEPS, run_episodes, summarise
from fql_policy.policies import HAND_RULES, Greedy
from fql_policy.qtable import save_q_table
from fql_policy.recipe import VERSION, world_recipe
from fql_sonar import Action
from fql_sonar.fuzzy import N_STATES, STATE_CODES

SEARCH_SEED = 20_000  # evaluate's maps start at 10_000; 20_000 on are never evaluated
NAMES = {Action.FORWARD: 'F', Action.TURN_LEFT: 'L', Action.TURN_RIGHT: 'R'}


def rule_table(rules):
    q = np.zeros((N_STATES, len(Action)))
    q[np.arange(N_STATES), rules] = 1.0
    return q


def score(figures, steps_per_episode, min_forward, weight):
    return (figures['mean_steps_before_collision'] / steps_per_episode
            + weight * min(figures['forward_fraction'], min_forward))


def search(evaluate, start, sweeps, progress, keep=lambda rules: None, top=np.inf):
    """Coordinate ascent on evaluate(rules) -> score, until a sweep changes nothing or
    the score reaches top; returns the best rules and score. keep(rules) is called with
    every improvement (to save it: a stopped search loses nothing found)."""
    rules, best = np.array(start), evaluate(start)
    progress(f'start {"".join(NAMES[Action(a)] for a in rules)} score {best:.4f}')
    for sweep in range(sweeps):
        improved = False
        for state in range(N_STATES):
            for action in Action:
                if action == rules[state] or best >= top:
                    continue
                trial = rules.copy()
                trial[state] = action
                value = evaluate(trial)
                if value > best:
                    rules, best, improved = trial, value, True
                    keep(rules)
                    progress(f'sweep {sweep + 1}: {STATE_CODES[state]} -> {NAMES[action]}, '
                             f'score {best:.4f}')
        if not improved or best >= top:
            break
    return rules, best


def main(argv=None):
    p = argparse.ArgumentParser(prog='table_search', description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--out', required=True, help='the Q-table file to write')
    p.add_argument('--episodes', type=positive_int, default=192, help='search maps')
    p.add_argument('--steps-per-episode', type=positive_int, default=LONG_EVAL_STEPS)
    p.add_argument('--min-forward', type=float, default=0.5)
    p.add_argument('--forward-weight', type=float, default=2.0)
    p.add_argument('--sweeps', type=positive_int, default=3)
    add_world_options(p)
    args = parse_world_args(p, argv)
    try:
        config = world_config(args, steps_per_episode=args.steps_per_episode)
        sonar_filter, memory = filter_config(args), memory_config(args)
        if memory and not config.continuous:
            raise ValueError('--memory needs --motion continuous')
        make = batch_maker(args)  # reads the calibration
    except ValueError as err:
        sys.exit(f'table_search: {err}')
    seeds = [SEARCH_SEED + k for k in range(args.episodes)]

    def evaluate(rules):
        q = rule_table(rules)
        result, _ = run_episodes(Greedy(q, Fusion.FQL), config, seeds,
                                 np.random.default_rng(SEARCH_SEED), sonar_filter=sonar_filter,
                                 memory=memory, make=make)
        return score(summarise(result), args.steps_per_episode, args.min_forward,
                     args.forward_weight)

    # The world and input the table was searched in, as a learned table's recipe holds them.
    recipe = {**world_recipe(config, args.sonar_preset, args.motion),
              **shape_recipe(args), **input_recipe(args),
              'fusion': str(Fusion.FQL), 'steps_per_episode': args.steps_per_episode,
              'version': VERSION}

    def keep(rules):
        # No episodes learned: the learner needs the counts to take the file as complete.
        save_q_table(args.out, rule_table(rules), recipe=recipe, fusion=Fusion.FQL, episodes=0,
                     steps=0)

    keep(HAND_RULES)
    top = 1.0 + args.forward_weight * args.min_forward  # all survived, forward enough
    rules, best = search(evaluate, HAND_RULES, args.sweeps, lambda line: print(line, flush=True),
                         keep, top)
    print(f'wrote {args.out}: {"".join(NAMES[Action(a)] for a in rules)} score {best:.4f}')


if __name__ == '__main__':
    main()

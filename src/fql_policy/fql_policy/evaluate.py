"""Greedy evaluation of a Q-table, or of a baseline, on maps unseen in training.

    evaluate --table params/q_table.yaml --episodes 200 --json
    evaluate --baseline fuzzy
    evaluate --table params/q_table.yaml --plot trajectory.png

Each episode runs on a new random map from a random free start, until a
collision or --steps-per-episode. A policy that only spins never collides, so the
forward fraction and the cells visited are reported next to survival.
"""

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from fql_policy.agent import FUSIONS, Fusion
from fql_policy.agent_kernels import (
    FUSION_CODES,
    Tracks,
    greedy_scratch,
    grid_greedy_step,
    grid_worlds,
)
from fql_policy.animate import animate, record
from fql_policy.cli import (
    RECIPE_DESTS,
    add_world_options,
    apply_recipe,
    batch_maker,
    check_read,
    filter_config,
    memory_config,
    overridden,
    parse_world_args,
    positive_int,
    sonar_box,
    world_config,
)
from fql_policy.fuzzify import PosePhi
from fql_policy.fuzzify import phi as fuzzify
from fql_policy.plots import plot_trajectory
from fql_policy.policies import BASELINES, Greedy, committed
from fql_policy.qtable import load_q_table
from fql_policy.recipe import RUN_KEYS, recipe_box
from fql_policy.remembered import Remembered
from fql_policy.roam import LOOK_SETTINGS, ROAM_SETTINGS, Bounce, LookConfig, Roam, RoamConfig
from fql_policy.runs import compiled_grid
from fql_sim.batched import BatchedGridWorld
from fql_sim.coverage import coverage, reachable
from fql_sim.echoes import SONAR_BOX, box_corners
from fql_sim.maps import make_map
from fql_sonar.actions import FORWARD
from fql_sonar.fuzzy import N_STATES
from fql_sonar.sonar_filter import SonarFilter

EVAL_SEED = 10_000  # training uses small seeds; these maps are unseen
EVAL_STEPS = 500  # an evaluation episode: five of the paper's training episodes
LONG_EVAL_STEPS = 1000  # the robot's targets: 40 m of walking, time to find a wall


def parse_args(argv=None):
    p = argparse.ArgumentParser(prog='evaluate', description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    who = p.add_mutually_exclusive_group(required=True)
    who.add_argument('--table', type=Path, help='a Q-table file written by train or learner')
    who.add_argument('--baseline', choices=sorted(MAKERS),
                     help='fuzzy: the hand-written rules; random; bounce: walk straight, turn '
                     'a random angle at each obstacle')
    p.add_argument('--fusion', choices=FUSIONS, help="fusion to act with (default: the file's)")
    p.add_argument('--episodes', type=positive_int, default=200)
    p.add_argument('--steps-per-episode', type=positive_int, default=EVAL_STEPS)
    p.add_argument('--seed', type=int, default=EVAL_SEED)
    p.add_argument('--commit-turns', action=argparse.BooleanOptionalAction, default=False,
                   help='no turn reverses the last one before a forward step, as the learner '
                   'runs a table with commit_turns:=true (the robot does)')
    r = p.add_argument_group('roaming (fql_policy.roam), as the learner runs a table with '
                             'roam:=true')
    _add_layer(r, 'roam', ROAM_SETTINGS, RoamConfig, 'seeded random turns where the table '
               'would walk on, never near an obstacle')
    _add_layer(r, 'look', LOOK_SETTINGS, LookConfig, 'turns each way and back after some '
               'strides straight, for smooth walls met at a glancing angle, as the learner '
               'runs a table with look:=true')
    p.add_argument('--sonar-box', action='store_true',
                   help='shapes: also run every corner of the sonar box on the same maps and '
                   'starts, and report the worst: the box of --sonar-box-file, else the one '
                   "the table's recipe drew from, else fql_sim.echoes.SONAR_BOX "
                   f'({2 ** len(SONAR_BOX)} corners)')
    p.add_argument('--json', action='store_true', help='print the figures as one JSON object')
    p.add_argument('--plot', type=Path, help='draw the first episode as a PNG (as Fig. 6)')
    p.add_argument('--animate', type=Path, help='the first episode as an animated GIF')
    add_world_options(p)
    return parse_world_args(p, argv, check=False)


def _add_layer(group, name, settings, config, text):
    """--NAME / --no-NAME, and --NAME-FIELD for each of the layer's settings."""
    group.add_argument(f'--{name}', action=argparse.BooleanOptionalAction, default=False,
                       help=text)
    for field, kind, _, _, about in settings:
        group.add_argument(f'--{name}-{field.replace("_", "-")}', dest=f'{name}_{field}',
                           type=kind, default=getattr(config, field),
                           help=f'{about} (default %(default)s)')


# A new policy for each run: the bounce remembers its turns.
MAKERS = {**{name: (lambda f=f: f) for name, f in BASELINES.items()}, 'bounce': Bounce}


def make_policy(args):
    """A maker of functions phi (N, 27), rng -> actions (N,), and its name."""
    if args.baseline:
        check_read(args)
        return MAKERS[args.baseline], args.baseline
    q, meta = load_q_table(args.table)
    fusion = args.fusion or meta.get('fusion', Fusion.FQL)
    trained = (meta.get('recipe') or {}).get('fusion', fusion)
    if fusion != trained:
        print(f'evaluate: warning: {args.table} was trained with fusion {trained}, and runs '
              f'with {fusion}: its q values mean another rule base there', file=sys.stderr)
    use_recipe(args, meta.get('recipe'), meta.get('run') or {})
    table = Greedy(q, fusion)
    return lambda: table, f'{args.table} ({fusion})'


# The run map's keys as these options' destinations: the recipe's names where it has them.
RUN_DESTS = {key: RECIPE_DESTS.get(key, key) for key in RUN_KEYS}


def use_run(args, run):
    """Run the table as its file's run map says where no option says otherwise; an
    option that turns a part of it off is reported."""
    for key, on in run.items():
        dest = RUN_DESTS[key]
        if dest not in args.given:
            setattr(args, dest, on)
            print(f'evaluate: from the run map of {args.table}: {dest} {on}', file=sys.stderr)
        elif on and not getattr(args, dest):
            print(f'evaluate: {args.flags[dest].replace("--", "--no-", 1)} as given: the table '
                  f'runs with {key} (its run map), and was judged with it', file=sys.stderr)


def use_recipe(args, recipe, run):
    """The table's world and input, and how it runs, where no option says otherwise, said
    on stderr (the figures on stdout stay one JSON object with --json)."""
    if not recipe:
        print(f'evaluate: {args.table} has no recipe (written before table_format 2): '
              'the options and their defaults only', file=sys.stderr)
        return
    args.table_box = recipe_box(recipe)
    taken = apply_recipe(args, recipe, args.given)
    shown = ', '.join(f'{k} {v if v != "" else repr(v)}' for k, v in taken.items())
    print(f'evaluate: from the recipe of {args.table}: {shown}', file=sys.stderr)
    for flag, value, theirs in overridden(args, recipe):
        print(f'evaluate: {flag} {value} as given, not the recipe\'s {theirs}', file=sys.stderr)
    use_run(args, run)
    check_read(args, f'the recipe of {args.table}')


def evaluation_box(args):
    """The box whose corners --sonar-box runs: --sonar-box-file's, else the one the
    table's recipe drew from (said on stderr), else SONAR_BOX."""
    table_box = getattr(args, 'table_box', None)
    if args.sonar_box_path or table_box is None:
        return sonar_box(args)
    print(f'evaluate: the sonar box of the recipe of {args.table}', file=sys.stderr)
    return sonar_box(args, table_box)


def run_episodes(policy, config, seeds, rng, maps=None, sonar_filter=None, memory=None,
                 make=BatchedGridWorld, corner=None, roam=None, checkpoints=(), look=None):
    """One episode per seed (its own map and start, or maps[k]). Returns per-episode
    arrays and the first episode's trajectory as a list of (cell, heading).
    sonar_filter (a FilterConfig) sits between the sonar and the policy, and after it
    memory (a MemoryConfig: continuous motion), fed by the world's odometry. make(config,
    seeds, maps=maps) builds the batched world (cli.batch_maker); corner: the shape
    world's sonar numbers throughout ({name: value} of its sonar box, or one a seed);
    roam: a RoamConfig on the policy's actions, seeded from rng, and look a LookConfig
    (fql_policy.roam); checkpoints: step counts
    at which 'curve' (len(checkpoints), N) takes each episode's coverage so far."""
    world = make(config, seeds, maps=maps)
    if corner is not None:
        world.at_corner(corner)
    obs = world.reset()
    n = world.n
    filt = SonarFilter(sonar_filter, (n, 3)) if sonar_filter and sonar_filter.hold_scans else None
    remembered = Remembered(world, seeds, memory) if memory else None
    alive = np.ones(n, dtype=bool)
    steps = np.zeros(n, dtype=int)
    forward = np.zeros(n, dtype=int)
    collided = np.zeros(n, dtype=bool)
    visited = np.zeros((n, world.h, world.w), dtype=bool)
    rows = np.arange(n)
    visited[rows, world.cells[:, 0], world.cells[:, 1]] = True
    path = [(tuple(world.cells[0]), int(world.headings[0]))]
    reach = episode_reach(world)
    walked = np.zeros(n, dtype=bool)
    # Where a pose always reads the same, its phi is a lookup, and a table's greedy
    # episodes run compiled.
    roaming = Roam(roam, n, rng.integers(2**63), look) if roam or look else None
    plain = filt is None and remembered is None and roaming is None and not checkpoints
    curve, t = [], 0
    by_pose = PosePhi(world) if plain and compiled_grid(config) else None
    everyone = slice(None)
    retire = getattr(world, 'retire', None)  # the shape world's: ended worlds step no more
    if by_pose and isinstance(policy, Greedy):
        tracks = Tracks(alive, steps, forward, collided, visited)
        _greedy_compiled(world, policy, by_pose, tracks, path)
    while alive.any():  # any other policy or world (none is alive after the kernel's)
        if by_pose:
            phi = by_pose(world.rows(everyone))
        else:
            inputs = filt(obs, walked) if filt else obs
            if remembered:
                inputs = remembered(inputs, obs)
            phi = fuzzify(inputs, config.min_range_m, config.max_range_m)
        actions = policy(phi, rng)
        if roaming:
            actions = roaming(actions, inputs)
        obs, _, terminated, truncated, info = world.step(actions)
        if remembered:
            remembered.moved(actions)
        walked = actions == FORWARD
        steps += alive
        forward += alive & walked
        collided |= alive & terminated
        live = rows[alive]
        visited[live, info['cells'][live, 0], info['cells'][live, 1]] = True
        if alive[0]:
            path.append((tuple(info['cells'][0]), int(info['headings'][0])))
        alive &= ~(terminated | truncated)
        if retire:
            retire(rows[~alive])
        t += 1
        if t in checkpoints:
            curve.append(coverage(visited, reach))
    result = {'steps': steps, 'collided': collided, 'forward': forward,
              'cells': visited.sum(axis=(1, 2)), 'coverage': coverage(visited, reach)}
    if checkpoints:
        result['curve'] = np.array(curve)
    return result, path


def episode_reach(world):
    """(N, H, W): the free area reachable from each world's start this episode, on cells
    of the world's visited grid (maps smaller than it are padded with obstacles)."""
    grids = np.ones((world.n, world.h, world.w), dtype=bool)
    for k, m in enumerate(world.episode_maps()):
        grids[k, :m.grid.shape[0], :m.grid.shape[1]] = m.grid
    return reachable(grids, world.cells, world.config.cell_m, world.reach_m)


def _greedy_compiled(world, policy, by_pose, tracks, path):
    """run_episodes' loop, a kernel call a step, for a Greedy policy where `PosePhi`
    holds; path gets world 0's poses."""
    n = world.n
    rows = world.rows(slice(None))

    def tables():  # new cells' tables grow the world's arrays into new ones
        return by_pose.built(), grid_worlds(world, rows)
    table, state = tables()
    scratch = greedy_scratch(n, N_STATES)
    q, fusion = policy.tables(n), FUSION_CODES[policy.fusion]
    alive = tracks.alive
    going = alive.sum()
    while going:
        first = alive[0]
        going, unbuilt = grid_greedy_step(fusion, q, table, state, tracks, scratch)
        if first:
            path.append((tuple(world.cells[0]), int(world.headings[0])))
        if unbuilt:
            rows[:] = world.rows(slice(None))  # builds the cells reached
            table, state = tables()


def roam_config(args):
    return _layer_config(args, 'roam', RoamConfig, ROAM_SETTINGS)


def look_config(args):
    return _layer_config(args, 'look', LookConfig, LOOK_SETTINGS)


def _layer_config(args, name, kind, settings):
    """The layer's config from its options, or None when it is off."""
    return kind(**{f: getattr(args, f'{name}_{f}') for f, *_ in settings}) \
        if getattr(args, name) else None


def summarise(result):
    steps = result['steps']
    return {
        'episodes': int(len(steps)),
        'survival_rate': float(np.mean(~result['collided'])),
        'mean_steps_before_collision': float(steps.mean()),
        'forward_fraction': float(result['forward'].sum() / steps.sum()),
        'mean_cells_visited': float(result['cells'].mean()),
        'mean_coverage': float(result['coverage'].mean()),
    }


def worst_corner(run, box=SONAR_BOX):
    """The corner of the sonar box where the policy survives least (then walks least),
    with its figures; a line per corner on stderr. run(corners) runs the episodes at each
    corner, all at once, corner after corner."""
    corners = box_corners(box)
    worst = None
    for k, (corner, figures) in enumerate(zip(corners, per_corner(run(corners)[0],
                                                                  len(corners)), strict=True), 1):
        key = (figures['survival_rate'], figures['forward_fraction'])
        print(f'evaluate: corner {k}/{len(corners)} {_named(corner)}: survival '
              f'{key[0]:.3f}, forward {key[1]:.3f}', file=sys.stderr, flush=True)
        if worst is None or key < worst[0]:
            worst = key, {'corner': corner, **figures}
    return worst[1]


def per_corner(result, count):
    """summarise() of each corner's episodes of a corner_runs batch, corner after corner."""
    return [summarise({key: value[rows] for key, value in result.items()})
            for rows in np.array_split(np.arange(len(result['steps'])), count)]


def corner_runs(seeds, corners):
    """(seeds, None), or with corners the seeds once for each corner, corner after corner,
    and each run's corner: one batch runs them all on the same maps and starts."""
    if corners is None:
        return seeds, None
    return seeds * len(corners), [c for c in corners for _ in seeds]


def _named(corner):
    return ' '.join(f'{k} {v:g}' for k, v in sorted(corner.items()))


def main(argv=None):
    args = parse_args(argv)
    try:
        make_one, name = make_policy(args)
        roam, look = roam_config(args), look_config(args)
        config = world_config(args, steps_per_episode=args.steps_per_episode)
        if args.world == 'shapes' and (args.plot or args.animate):
            raise ValueError('--plot and --animate draw the grid world\'s cells; the shape '
                             'world has no drawing yet')
        if args.plot and config.continuous:
            raise ValueError('--plot draws grid motion only, whose poses are cells')
        sonar_filter = filter_config(args)
        memory = memory_config(args)
        if memory and not config.continuous:
            raise ValueError('--memory needs --motion continuous')
        make = batch_maker(args)  # reads the calibration
        box = evaluation_box(args) if args.sonar_box else None
    except ValueError as err:  # QTableError is one
        print(f'evaluate: {err}', file=sys.stderr)
        sys.exit(2)
    seeds = [args.seed + k for k in range(args.episodes)]

    def run_policy():  # committed turns remember the last turn: a new one for each run
        policy = make_one()
        return committed(policy) if args.commit_turns else policy

    def run(corners=None):  # every corner's episodes at once: one batch, the same starts
        runs, each = corner_runs(seeds, corners)
        return run_episodes(run_policy(), config, runs, np.random.default_rng(args.seed),
                            sonar_filter=sonar_filter, memory=memory, make=make, corner=each,
                            roam=roam, look=look)

    result, path = run()
    figures = {'policy': name, 'world': args.world, 'steps_per_episode': args.steps_per_episode,
               'sonar': args.sonar_preset, 'motion': args.motion,
               **({'map': args.map_path} if args.map_path else {'map_family': args.map_family}),
               'hold_scans': args.hold_scans, 'memory': args.memory,
               'commit_turns': args.commit_turns, 'roam': args.roam, 'look': args.look,
               **summarise(result)}
    if box:
        figures['worst_corner'] = worst_corner(run, box)
    if args.plot:
        world_map = make_map(config, np.random.default_rng(seeds[0]))  # episode 0's map
        plot_trajectory(args.plot, world_map, path, bool(result['collided'][0]), name)
    if args.animate:
        if roam:
            print('evaluate: --animate: the drawn episode roams on draws of its own, so it is '
                  'not the first episode of the figures (--no-roam draws that one)',
                  file=sys.stderr)
        grid, poses, readings, collided = record(run_policy(), config, seeds[0],
                                                 np.random.default_rng(args.seed), sonar_filter,
                                                 memory, roam, look)
        animate(args.animate, grid, config, poses, readings, collided,
                f'{name}, {args.sonar_preset} sonar, {args.motion} motion')
    if args.json:
        print(json.dumps(figures))
        return
    worst = figures.pop('worst_corner', None)
    for key, value in figures.items():
        print(f'{key:28s} {value:.3f}' if isinstance(value, float) else f'{key:28s} {value}')
    if worst:
        print(f'worst corner of the sonar box: {_named(worst.pop("corner"))}')
        for key, value in worst.items():
            print(f'  {key:26s} {value:.3f}' if isinstance(value, float) else
                  f'  {key:26s} {value}')


if __name__ == '__main__':
    main()

"""A table's recipe: the world and the input it was trained with, kept in the table file
(fql_policy.qtable) under the names of the sim's and the learner's parameters.

`evaluate --table` takes its world and input from it, and the learner warns when it runs
a table in a world or with an input unlike the recipe's.
"""

import argparse
import dataclasses
import importlib.metadata
from pathlib import Path

from fql_policy.agent import AGENT_SETTINGS, AgentConfig
from fql_sim.config import WorldConfig, make_world
from fql_sim.echoes import ECHO_SETTINGS, SONAR_BOX, EchoModel, load_sonar_box, shifted
from fql_sim.motion import MOTION_SIZES
from fql_sim.sonar import SONAR_EFFECTS
from fql_sonar.reward import REWARD_SETTINGS, RewardConfig
from fql_sonar.sonar_filter import FILTER_SETTINGS, ROBOT_FILTER, FilterConfig
from fql_sonar.sonar_memory import MEMORY_SETTINGS, MemoryConfig

# The shape world's (the sim's parameters world, echo_*, sonar_box), and the sonar box a
# table drew from, box_<number>: [low, high] (a ROS parameter file holds lists, not
# mappings).
ECHO_KEYS = tuple(f for f, *_ in ECHO_SETTINGS)
# calibration_path: the robot's (its footprint, its sonars' mounts); '': the installed one.
# sonar_box_path: the file of a box narrowed by measurement; '': SONAR_BOX.
SHAPE_KEYS = ('world', *(f'echo_{f}' for f in ECHO_KEYS), 'sonar_box', 'sonar_box_path',
              'calibration_path')
BOX_KEYS = tuple(f'box_{name}' for name in sorted(SONAR_BOX))
# The sim's parameters that make the world a table learns in.
WORLD_KEYS = (*SHAPE_KEYS, 'sonar_preset', *(f for f, *_ in SONAR_EFFECTS), 'motion',
              *(f for f, *_ in MOTION_SIZES), 'map_family', 'clusters', 'cluster_radius',
              'density', 'new_map_on_reset', 'odom_stride_sd', 'odom_turn_sd_deg', 'odom_slip_m')
# The sim's parameters among them: the preset and the motion set the others.
SIM_KEYS = tuple(k for k in WORLD_KEYS
                 if k not in {f for f, *_ in (*SONAR_EFFECTS, *MOTION_SIZES)})
# The learner's parameters that shape its input, and those of its learning.
INPUT_KEYS = (*(f'sonar_{f}' for f, *_ in FILTER_SETTINGS), 'sonar_memory',
              *(f'memory_{f}' for f, *_ in MEMORY_SETTINGS), 'commit_turns')
LEARNING_KEYS = ('fusion', 'alpha0', 'epsilon0', 'gamma', 'clock', 'active_threshold',
                 'fuzzy_reward', *(f for f, *_ in REWARD_SETTINGS), 'collision_distance',
                 'steps_per_episode', 'seed')
# What a table must find again where it runs. The memory, committed turns and the contact
# rule are added on the robot to a table trained without them (docs/results.md, "Rooms").
# A fusion other than the table's reads its q values as another rule base would.
COMPARED = ('world', 'sonar_preset', 'motion', 'sonar_hold_scans', 'sonar_hold_below_m',
            'fusion')
VERSION = importlib.metadata.version('fql_policy')
# How a table is run (learning:=false, `evaluate --table`): the parts of the input and
# the choice that the robot adds to a table trained without them. A nested `run:` map of
# the table file, which rcl reads as the learner's `run.NAME` parameters.
RUN_KEYS = ('sonar_memory', 'commit_turns', 'roam', 'look')
# The sim's other parameters that are world settings: a recipe may name them too.
MAP_KEYS = ('size', 'cell_m', 'map_path', 'sonar_angles_deg')


def _kinds():
    """{recipe key: the type its declaration gives it}."""
    world = {f.name: type(f.default) for f in dataclasses.fields(WorldConfig)
             if f.name in WORLD_KEYS + MAP_KEYS}
    world.update(map_path=str, sonar_angles_deg=list, sonar_preset=str)
    own = {**{f'sonar_{f.name}': type(f.default) for f in dataclasses.fields(FilterConfig)},
           **{f'memory_{f.name}': type(f.default) for f in dataclasses.fields(MemoryConfig)},
           **{f: t for f, t, *_ in AGENT_SETTINGS + REWARD_SETTINGS},
           'sonar_memory': bool, 'commit_turns': bool, 'fusion': str, 'clock': str,
           'fuzzy_reward': bool, 'collision_distance': float, 'steps_per_episode': int,
           'seed': int}
    shapes = {'world': str, **{f'echo_{f}': float for f in ECHO_KEYS}, 'sonar_box': bool,
              'sonar_box_path': str, 'calibration_path': str,
              **{k: list for k in BOX_KEYS}}
    return {**world, **shapes, **{k: own[k] for k in INPUT_KEYS + LEARNING_KEYS},
            'version': str}


KINDS = _kinds()


def check_recipe(recipe):
    """ValueError naming the first key or value of a recipe that the sim's and the
    learner's declarations do not allow. The file's digest catches damage, not forgery:
    a recipe is checked for what it says."""
    if not isinstance(recipe, dict):
        raise ValueError(f'recipe must be a mapping of settings, got {type(recipe).__name__}')
    unknown = sorted(set(recipe) - set(KINDS))
    if unknown:
        raise ValueError(f'recipe: unknown settings {", ".join(map(str, unknown))}')
    for key, value in recipe.items():
        kind = KINDS[key]
        fits = isinstance(value, kind) and (kind is bool or not isinstance(value, bool))
        if not (fits or (kind is float and type(value) is int)):
            raise ValueError(f'recipe: {key} must be a {kind.__name__}, got {value!r}')
    try:
        fields = {k: v for k, v in recipe.items() if k in KINDS and hasattr(WorldConfig, k)
                  and k != 'motion'}
        make_world(recipe.get('sonar_preset', 'ideal'), recipe.get('motion', 'grid'), **fields)
        for kind, prefix in ((FilterConfig, 'sonar_'), (MemoryConfig, 'memory_')):
            kind(**_own(recipe, kind, prefix))
        AgentConfig(**_own(recipe, AgentConfig))
        _check_shapes(recipe)
        RewardConfig(**_own(recipe, RewardConfig), **(
            {'fuzzy': recipe['fuzzy_reward']} if 'fuzzy_reward' in recipe else {}))
    except (KeyError, ValueError, TypeError) as err:
        raise ValueError(f'recipe: {err.args[0] if err.args else err}') from None


def check_run(run):
    """ValueError naming the first key or value of a table's run map that is not one."""
    if not isinstance(run, dict):
        raise ValueError(f'run must be a mapping of settings, got {type(run).__name__}')
    for key, value in run.items():
        if key not in RUN_KEYS:
            raise ValueError(f'run: unknown setting {key}; a table runs with '
                             f'{", ".join(RUN_KEYS)}')
        if type(value) is not bool:
            raise ValueError(f'run: {key} must be true or false, got {value!r}')


def _check_shapes(recipe):
    if recipe.get('world', 'grid') not in ('grid', 'shapes'):
        raise ValueError(f'world must be grid or shapes, got {recipe["world"]!r}')
    shifted(EchoModel(), {k[5:]: v for k, v in recipe.items() if k.startswith('echo_')})
    for key in BOX_KEYS:
        ends = recipe.get(key, [0.0, 0.0])
        if not (len(ends) == 2 and all(type(v) in (float, int) for v in ends)
                and ends[0] <= ends[1]):
            raise ValueError(f'{key} must be [low, high], got {ends!r}')


def box_recipe(world, box=None):
    """The box_* keys of a world (the sim's parameters) that drew from the sonar box: box,
    or the one its sonar_box_path names, or SONAR_BOX."""
    if not world.get('sonar_box'):
        return {}
    if box is None:
        path = world.get('sonar_box_path')
        box = load_sonar_box(path) if path else SONAR_BOX
    return {f'box_{k}': [float(low), float(high)] for k, (low, _, high, _) in box.items()}


def recipe_box(recipe):
    """The sonar box a table's recipe drew from (its box_* keys), or None."""
    if not all(key in recipe for key in BOX_KEYS):
        return None
    return {name: (recipe[f'box_{name}'][0], None, recipe[f'box_{name}'][1],
                   "the table's recipe") for name in SONAR_BOX}


def _own(recipe, kind, prefix=''):
    """The recipe's values of a config's fields, named prefix + field."""
    return {f.name: recipe[prefix + f.name] for f in dataclasses.fields(kind)
            if prefix + f.name in recipe}


def learner_recipe(settings, world=None):
    """The recipe of a learner's table: its settings (an object with the learner's
    parameters as attributes) and the world it learned in (the sim's parameters, and the
    box_* keys of its sonar box: fql_policy.table_world)."""
    own = {k: getattr(settings, k) for k in INPUT_KEYS + LEARNING_KEYS}
    world = dict(world or {})
    if world.get('world') != 'shapes':  # the echo model and its box are the shape world's
        world = {k: v for k, v in world.items()
                 if k == 'world' or k not in SHAPE_KEYS + BOX_KEYS}
    return {**world, **own, 'version': VERSION}


def world_recipe(config, sonar_preset, motion):
    """The WORLD_KEYS of a WorldConfig, for tables that `train` writes."""
    fields = {k: getattr(config, k) for k in WORLD_KEYS if hasattr(WorldConfig, k)}
    return {**fields, 'sonar_preset': sonar_preset, 'motion': motion}


def mismatches(recipe, actual, keys=COMPARED):
    """[(key, the recipe's, actual)] where both have the key and they differ."""
    return [(k, recipe[k], actual[k]) for k in keys
            if k in recipe and k in actual and recipe[k] != actual[k]]


def describe(pairs):
    return ', '.join(f'{k} {table!r} (here {now!r})' for k, table, now in pairs)


def _table_recipe(path):
    from fql_policy.qtable import QTableError, load_q_table  # it imports this module

    try:
        return load_q_table(path)[1].get('recipe') or {}
    except QTableError:
        return {}  # the learner refuses the table, and says why, in one line


def robot_filter_args(path):
    """The learner's `-p` arguments for the filter a table runs with on the robot: its
    recipe's, or the robot's (ROBOT_FILTER) for a table that has none."""
    recipe = _table_recipe(path)
    values = {'sonar_hold_scans': ROBOT_FILTER.hold_scans,
              'sonar_hold_below_m': ROBOT_FILTER.hold_below_m}
    values.update({k: recipe[k] for k in values if k in recipe})
    return [f'{k}:={v}' for k, v in values.items()]


def sim_args(path):
    """The sim's `-p` arguments for the world a table was trained in: its recipe's, at the
    nominal sonar (a table is run there, not across the box it drew from)."""
    recipe = _table_recipe(path)
    return [f'{k}:={_ros_value(recipe[k])}' for k in SIM_KEYS
            if k in recipe and k not in ('sonar_box', 'sonar_box_path')]


def _ros_value(value):
    if isinstance(value, bool):
        return str(value).lower()
    return value if value != '' else "''"


def main(argv=None):
    p = argparse.ArgumentParser(prog='python -m fql_policy.recipe', description=
                                'The learner -p arguments of the filter a table runs with on '
                                'the robot, one a line (the robot scripts read them).')
    p.add_argument('table', type=Path)
    p.add_argument('--sim', action='store_true',
                   help="print the sim's -p arguments for the table's world instead")
    args = p.parse_args(argv)
    for line in (sim_args if args.sim else robot_filter_args)(args.table):
        print(line)


if __name__ == '__main__':
    main()

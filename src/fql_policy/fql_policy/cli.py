"""Command-line options shared by `train` and `evaluate`."""

import argparse
import functools
import os

from fql_policy.roam import LOOK_SETTINGS, ROAM_SETTINGS
from fql_sim.config import PAPER_WORLD, ROBOT_WORLD, WorldConfig
from fql_sim.echoes import (
    ECHO_SETTINGS,
    SONAR_BOX,
    EchoModel,
    check_inside,
    load_sonar_box,
    shifted,
)
from fql_sim.maps import load_map
from fql_sim.motion import MOTION_SIZES, MOTIONS, motion
from fql_sim.rooms import BLOBS, MAP_FAMILIES
from fql_sim.shape_world import SHAPE_CELL_M, robot_as_built, shape_worlds
from fql_sim.sonar import SONAR_EFFECTS, SONAR_PRESETS, preset
from fql_sonar.settings import option
from fql_sonar.sonar_filter import FILTER_SETTINGS, FilterConfig
from fql_sonar.sonar_memory import MEMORY_SETTINGS, MemoryConfig

# Options named after the fields, but the range limits, which say which sensor limit.
_OPTION_NAMES = {'min_range_m': '--sonar-min-range', 'max_range_m': '--sonar-max-range',
                 'body_radius_m': '--body-radius'}
SONAR_OPTIONS = [(_OPTION_NAMES.get(f, '--' + f.replace('_', '-')), f, kind, text)
                 for f, kind, _, _, text in SONAR_EFFECTS]
MOTION_OPTIONS = [(_OPTION_NAMES.get(f, '--' + f.replace('_', '-')), f, kind, text)
                  for f, kind, _, _, text in MOTION_SIZES]


WORLDS = ('grid', 'shapes')
ECHO_OPTIONS = [('--echo-' + f.replace('_', '-'), 'echo_' + f, kind, text)
                for f, kind, _, _, text in ECHO_SETTINGS]
# The grid world's own: its sonar cone and edges (the shape world has fql_sim.echoes),
# its disc and its cells' steps (the shape world has the CR-6's footprint and its gait).
GRID_ONLY = ('cone_deg', 'cone_rays', 'specular_deg', 'edge_m', 'body_radius_m',
             'forward_cells')


def add_world_options(parser):
    s = parser.add_argument_group('world')
    s.add_argument('--world', choices=WORLDS, default='grid',
                   help="grid: the paper's grid world of cells, a disc robot (every preset "
                   "and motion); shapes: the CR-6 as built (its footprint, its sonars at "
                   'their mounts) among walls, circles and polygons, the sonar per kind of '
                   f'target (fql_sim.echoes), continuous motion, family maps at {SHAPE_CELL_M} '
                   'm a cell (default %(default)s)')
    for flag, field, kind, help_text in ECHO_OPTIONS:
        s.add_argument(flag, dest=field, type=kind, default=None,
                       help=f'shapes: {help_text} (default {getattr(EchoModel, field[5:])})')
    s.add_argument('--sonar-box-file', dest='sonar_box_path', default='',
                   help='shapes: the sonar box with the numbers you measured narrowed (YAML: '
                   'name: {low, high, why}; the rest keep fql_sim.echoes.SONAR_BOX), for '
                   '--sonar-box; the nominal model must lie inside it')
    s.add_argument('--calibration', dest='calibration_path', default='',
                   help="shapes: the robot's calibration (cr6_driver's YAML: its legs give "
                   'the footprint, its sonar_mounts where the sonars sit; default: the '
                   'installed params/cr6_calibration.yaml)')
    g = parser.add_argument_group('map')
    g.add_argument('--map', dest='map_path', help='a fixed map: .npy, text of 0/1 rows, or '
                   'a ROS map (map_server YAML with its PGM or PNG)')
    g.add_argument('--map-family', choices=MAP_FAMILIES, default=WorldConfig.map_family,
                   help='random maps of this kind (fql_sim.rooms; default %(default)s, the '
                   "paper's blobs; indoor: each map one of the indoor kinds)")
    g.add_argument('--clusters', type=int, default=WorldConfig.clusters,
                   help='obstacle blobs per random map (default %(default)s)')
    g.add_argument('--cluster-radius', type=float, default=WorldConfig.cluster_radius,
                   help='blob radius in cells (default %(default)s)')
    g.add_argument('--density', type=float, default=WorldConfig.density,
                   help='fill probability inside a blob (default %(default)s)')
    g.add_argument('--new-map-each-episode', action='store_true',
                   help='draw a new random map at every reset')
    for title, name, presets, default, text, options in (
            ('sonar (fql_sim.sonar: presets and the literature behind them)', '--sonar-preset',
             SONAR_PRESETS, PAPER_WORLD['sonar_preset'],
             "the sonar model (default %(default)s: the paper's); the options below change one "
             'effect of it', SONAR_OPTIONS),
            ('motion (fql_sim.motion)', '--motion', MOTIONS, PAPER_WORLD['motion'],
             "grid: the paper's 45 degree grid; continuous: the gait's 4 cm strides and 15 "
             'degree turns (default %(default)s)', MOTION_OPTIONS)):
        group = parser.add_argument_group(title)
        group.add_argument(name, choices=sorted(presets), default=default, help=text)
        for flag, field, kind, help_text in options:  # None: the preset's value
            group.add_argument(flag, dest=field, type=kind, default=None, help=help_text)
    f = parser.add_argument_group("sonar filter on the agent's input (fql_sonar.sonar_filter)")
    for flag, field, kind, help_text in FILTER_OPTIONS:
        f.add_argument(flag, dest=field, type=kind, default=getattr(FilterConfig, field),
                       help=f'{help_text} (default %(default)s)')
    m = parser.add_argument_group('sonar memory after the filter (fql_sonar.sonar_memory; '
                                  'continuous motion)')
    m.add_argument('--memory', action=argparse.BooleanOptionalAction, default=False,
                   help='remember where echoes came from, moved with odometry')
    for flag, field, kind, help_text in MEMORY_OPTIONS:
        m.add_argument(flag, dest=field, type=kind, default=getattr(MemoryConfig, field),
                       help=f'{help_text} (default %(default)s)')
    o = parser.add_argument_group('odometry errors (fql_sim.odometry)')
    for field, help_text in ODOMETRY_OPTIONS:
        o.add_argument('--' + field.replace('_', '-'), dest=field, type=float,
                       default=getattr(WorldConfig, field),
                       help=f'{help_text} (default %(default)s)')


FILTER_OPTIONS = [(option(f), f, kind, text) for f, kind, _, _, text in FILTER_SETTINGS]
MEMORY_OPTIONS = [(option(f, 'memory_'), f, kind, text) for f, kind, _, _, text in MEMORY_SETTINGS]
ODOMETRY_OPTIONS = [
    ('odom_stride_sd', 'stride scale error (std dev, drawn once an episode)'),
    ('odom_turn_sd_deg', 'error of each turn, degrees (std dev)'),
    ('odom_slip_m', 'slip of each stride, m (std dev, along and across)'),
]


def input_recipe(args):
    """The filter's and the memory's options under the learner's parameter names."""
    return {**{f'sonar_{field}': getattr(args, field) for _, field, _, _ in FILTER_OPTIONS},
            'sonar_memory': args.memory,
            **{f'memory_{field}': getattr(args, field) for _, field, _, _ in MEMORY_OPTIONS}}


def memory_config(args):
    """The MemoryConfig of --memory and its options, or None without --memory."""
    if not args.memory:
        return None
    return MemoryConfig(**{field: getattr(args, field) for _, field, _, _ in MEMORY_OPTIONS})


def world_config(args, **overrides):
    if args.world == 'shapes':
        if args.motion != 'continuous':
            raise ValueError(f'--world shapes walks the gait (motion continuous); this run '
                             f'has motion {args.motion}')
        overrides = {'cell_m': SHAPE_CELL_M, **overrides}
    sonar = preset(args.sonar_preset)
    sonar.update(motion(args.motion))
    sonar.update({field: getattr(args, field) for _, field, _, _ in SONAR_OPTIONS + MOTION_OPTIONS
                  if getattr(args, field) is not None})
    config = WorldConfig(
        map_path=args.map_path,
        map_family=args.map_family,
        clusters=args.clusters,
        cluster_radius=args.cluster_radius,
        density=args.density,
        new_map_on_reset=args.new_map_each_episode,
        **{field: getattr(args, field) for field, _ in ODOMETRY_OPTIONS},
        **sonar,
        **overrides,
    )
    if config.map_path:  # read here too (ms): a map that cannot be read is a usage error
        load_map(config.map_path, config.cell_m)
    return config


def echo_model(args):
    """The shape world's EchoModel: its defaults, and the --echo options given (the plane
    limit's whole curve moved by --echo-plane-deg)."""
    return shifted(EchoModel(), {field[5:]: getattr(args, field) for _, field, _, _ in
                                 ECHO_OPTIONS if getattr(args, field) is not None})


def sonar_box(args, box=None):
    """box, or the sonar box of --sonar-box-file, or SONAR_BOX; ValueError if the file
    cannot be read, or if the nominal model (the echo model, the preset's loss) lies
    outside the box."""
    if box is None:
        box = load_sonar_box(args.sonar_box_path) if args.sonar_box_path else SONAR_BOX
    sonar = preset(args.sonar_preset)
    check_inside(box, echo_model(args), *(sonar[name] if getattr(args, name) is None else
                                          getattr(args, name)
                                          for name in ('dropout', 'contact_loss')))
    return box


def shape_recipe(args, box=None):
    """The recipe's world keys (fql_policy.recipe.SHAPE_KEYS), and the box if drawn from."""
    from fql_policy.recipe import box_recipe  # it imports the agent: only when asked

    if args.world != 'shapes':
        return {'world': args.world}
    model = echo_model(args)
    keys = {'world': 'shapes', **{f'echo_{f}': getattr(model, f) for f, *_ in ECHO_SETTINGS},
            'sonar_box': box is not None,  # paths from anywhere: evaluate runs from any folder
            'sonar_box_path': os.path.abspath(args.sonar_box_path) if args.sonar_box_path
            else '',
            'calibration_path': os.path.abspath(args.calibration_path) if args.calibration_path
            else ''}
    return {**keys, **box_recipe(keys, box)}


def batch_maker(args):
    """make(config, seeds, maps=None) -> the batched world of args.world; it pickles, so
    runs in other processes (runs.in_parallel) can take it."""
    if args.world == 'grid':
        from fql_sim.batched import BatchedGridWorld
        return BatchedGridWorld
    return functools.partial(_shape_worlds, robot_as_built(args.calibration_path),
                             echo_model(args))


def _shape_worlds(robot, model, config, seeds, maps=None, **kw):
    return shape_worlds(config, seeds, robot, maps, echo_model=model, **kw)


def filter_config(args):
    return FilterConfig(**{field: getattr(args, field) for _, field, _, _ in FILTER_OPTIONS})


def positive_int(text):
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f'must be >= 1, got {value}')
    return value


# A table's recipe (fql_policy.recipe: the sim's and the learner's parameter names) as
# these options' destinations.
RECIPE_DESTS = {
    'world': 'world', **{field: field for _, field, _, _ in ECHO_OPTIONS},
    'calibration_path': 'calibration_path',
    'sonar_preset': 'sonar_preset', 'motion': 'motion', 'map_family': 'map_family',
    'clusters': 'clusters', 'cluster_radius': 'cluster_radius', 'density': 'density',
    **{field: field for _, field, _, _ in SONAR_OPTIONS + MOTION_OPTIONS},
    **{field: field for field, _ in ODOMETRY_OPTIONS},
    **{f'sonar_{field}': field for _, field, _, _ in FILTER_OPTIONS},
    'sonar_memory': 'memory',
    **{f'memory_{field}': field for _, field, _, _ in MEMORY_OPTIONS},
    'commit_turns': 'commit_turns',
}


def given_options(parser, argv):
    """The destinations that argv sets, whatever their defaults."""
    saved = [(a, a.default) for a in parser._actions]
    for action, _ in saved:
        action.default = argparse.SUPPRESS
    try:
        return set(vars(parser.parse_args(argv)))
    finally:
        for action, default in saved:
            action.default = default


def parse_world_args(parser, argv=None, check=True):
    """parse_args, with args.given (the destinations argv sets) and args.flags ({dest:
    its option}), refusing a given option that the world does not read (check=False
    leaves that to the caller, for a world that a table's recipe completes)."""
    args = parser.parse_args(argv)
    args.given = given_options(parser, argv)
    args.flags = {a.dest: a.option_strings[0] for a in parser._actions if a.option_strings}
    try:
        echo_model(args)
    except ValueError as err:
        parser.error(f'{err} (an --echo option)')
    if args.world == 'shapes':  # the robot's sonar and gait, unless given
        args.motion = args.motion if 'motion' in args.given else ROBOT_WORLD['motion']
        args.sonar_preset = args.sonar_preset if 'sonar_preset' in args.given else \
            ROBOT_WORLD['sonar_preset']
    if check:
        try:
            check_read(args)
        except ValueError as err:
            parser.error(str(err))
    return args


# (options, the world that reads them, whether this one does, what this one has): one
# rule for every option that only some worlds read. Given for a world that does not, it
# is refused, naming both: `--clusters 14` in corridors would measure corridors in silence.
def _map(a):
    return f'--map {a.map_path}' if a.map_path else f'map family {a.map_family}'


READERS = (
    (('clusters', 'cluster_radius', 'density'), 'map family blobs and no --map',
     lambda a: a.map_family == BLOBS and not a.map_path, _map),
    (('map_family', 'new_map_each_episode'), 'random maps (no --map)',
     lambda a: not a.map_path, _map),
    (tuple(f for _, f, _, _ in MEMORY_OPTIONS), '--memory', lambda a: a.memory,
     lambda a: 'no --memory'),
    (tuple(f for _, f, _, _ in ECHO_OPTIONS) + ('sonar_box', 'sonar_box_path',
                                                 'calibration_path'),
     '--world shapes',
     lambda a: a.world == 'shapes', lambda a: f'--world {a.world}'),
    (('sonar_box_path',), '--sonar-box', lambda a: getattr(a, 'sonar_box', False),
     lambda a: 'no --sonar-box'),
    (GRID_ONLY, '--world grid', lambda a: a.world == 'grid', lambda a: f'--world {a.world}'),
    (tuple(f'roam_{f}' for f, *_ in ROAM_SETTINGS), '--roam', lambda a: a.roam,
     lambda a: 'no --roam'),
    (tuple(f'look_{f}' for f, *_ in LOOK_SETTINGS), '--look', lambda a: a.look,
     lambda a: 'no --look'),
)


def check_read(args, source='the options'):
    """ValueError naming the first given option that the world chosen does not read;
    source says where that choice came from."""
    for dests, reader, reads, has in READERS:
        for dest in dests:
            if dest in args.given and not reads(args):
                raise ValueError(f'{args.flags[dest]} is read only with {reader}, and this run '
                                 f'has {has(args)} (from {source}): leave it out, or choose '
                                 'a world that reads it')


def overridden(args, recipe):
    """[(option, its given value, the recipe's)] where a given option replaces a recipe
    value: the option wins, and the caller says so."""
    return [(args.flags[dest], getattr(args, dest), recipe[key])
            for key, dest in RECIPE_DESTS.items()
            if key in recipe and dest in args.given and getattr(args, dest) != recipe[key]]


def apply_recipe(args, recipe, given):
    """Set every option that argv left out from the recipe; returns what was taken."""
    taken = {}
    # A preset given anew brings its own effects, not the recipe's.
    skip = {f for _, f, _, _ in SONAR_OPTIONS if 'sonar_preset' in given} | \
        {f for _, f, _, _ in MOTION_OPTIONS if 'motion' in given}
    for key, dest in RECIPE_DESTS.items():
        if key in recipe and dest not in given | skip and hasattr(args, dest):
            setattr(args, dest, recipe[key])
            taken[dest] = recipe[key]
    return taken

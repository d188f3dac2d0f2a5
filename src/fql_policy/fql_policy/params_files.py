"""params/learner.yaml and params/sim.yaml, written from the nodes' parameter tables:
each value is the default the node declares and each comment its description, so a file
and the code cannot disagree (test_params_files compares them).

    python -m fql_policy.params_files params
"""

import argparse
import textwrap
from pathlib import Path

import yaml

from fql_policy.learner_node import PARAMS as LEARNER
from fql_policy.learner_node import RUN_PARAMS
from fql_sim.config import WorldConfig
from fql_sim.motion import MOTION_SIZES, MOTIONS
from fql_sim.shape_world import SHAPE_CELL_M
from fql_sim.sim_node import PARAMS as SIM
from fql_sim.sim_node import model_params
from fql_sim.sonar import SONAR_EFFECTS, SONAR_PRESETS

WIDTH = 92
COMMENT = 30  # the column of every comment, as the files had them by hand
WORLD = WorldConfig()


def value(v):
    v = str(v) if isinstance(v, str) else v  # a Fusion is a str
    return yaml.safe_dump(v, default_flow_style=True, width=10**6).removesuffix(
        '\n...\n').strip()


def entry(name, default, text, optional=False):
    """A parameter's line and its comment; an optional one (fql_sonar.ros.params.Param)
    commented out, since a value in the file would count as given."""
    key = f'    {"# " if optional else ""}{name}: {value(default)}'
    return textwrap.wrap(text, WIDTH, initial_indent=key.ljust(COMMENT - 1) + ' # ',
                         subsequent_indent=' ' * COMMENT + '# ')


def comment(text, hang=''):
    return ['    # ' + line for line in textwrap.wrap(text, WIDTH - 6, initial_indent=hang,
                                                      subsequent_indent=hang * 2)]


def table(head, rows, columns):
    """A comment block: each row's name, its value under each column, and its help."""
    out = comment(head)
    for name, _, _, _, text in rows:
        values = ', '.join(f'{c} {value(v.get(name, getattr(WORLD, name)))}'
                           for c, v in columns.items())
        out += comment(f'{name} ({values}): {text}', hang='  ')
    return out


def learner_file():
    head = ['# Parameters of the learner node (fql_policy/learner). Pass with',
            '#   --ros-args --params-file params/learner.yaml',
            '# A trained table (params/q_table.yaml) can be given as a second --params-file.',
            '# Written by python -m fql_policy.params_files from the node\'s declarations.',
            '/**/learner:', '  ros__parameters:']
    return head + [line for p in LEARNER + RUN_PARAMS
                   for line in entry(p.name, p.default, p.description, p.optional)]


def sim_file():
    head = ['# Parameters of the sim node (fql_sim/sim). Pass with',
            '#   --ros-args --params-file params/sim.yaml',
            '# Written by python -m fql_policy.params_files from the node\'s declarations.',
            '/**/sim:', '  ros__parameters:']
    body = [line for p in SIM for line in entry(p.name, p.default, p.description, p.optional)]
    # Commented out: a value in the file would hold for both worlds.
    body += [line for p in model_params('grid')
             for line in entry(p.name, p.default, p.description, optional=True)]
    return head + body + comment(
        f'cell_m: m, the size of a map\'s cells; default {WorldConfig.cell_m}, and '
        f'{SHAPE_CELL_M} with world shapes (family maps for the 44 cm CR-6)') + comment(
        'field_of_view: rad, Range.field_of_view; default: the cone_deg, or an HC-SR04\'s '
        '15 degrees where the model casts one ray') + table(
        'The sonar preset\'s effects (fql_sim.sonar), each a parameter that overrides the '
        'preset\'s value:', SONAR_EFFECTS, SONAR_PRESETS) + table(
        'The motion\'s sizes (fql_sim.motion), each a parameter that overrides the mode\'s:',
        MOTION_SIZES, MOTIONS)


FILES = {'learner.yaml': learner_file, 'sim.yaml': sim_file}


def text(name):
    return '\n'.join(FILES[name]()) + '\n'


def main(argv=None):
    p = argparse.ArgumentParser(prog='python -m fql_policy.params_files', description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('folder', type=Path, help='where learner.yaml and sim.yaml go')
    folder = p.parse_args(argv).folder
    for name in FILES:
        (folder / name).write_text(text(name))
        print(f'wrote {folder / name}')


if __name__ == '__main__':
    main()

"""The CR-6 as built, in a picture: for each family, 1000-step episodes of the as-built
table as the robot runs it (the recipe's filter, the memory, committed turns, looks) on
evaluate's first unseen maps and starts, and the one that walked the median share of
its steps among those that survived, drawn among the walls and legs its sonars hear:
the footprint where it starts and ends, the three sonars' beams and the arcs of their
last echoes (docs/results/shape_world.png).

    python -m fql_policy.shape_figure docs/results/shape_world.png
        [--table params/q_table_shapes.yaml] [--families rooms pillars corridors]
        [--steps 1000] [--episodes 20] [--sonar edge_m=0 ...]

--sonar sets numbers of the sonar box that no measurement pins down (an edge heard out to
edge_m, the beam's half-width, ...) to other values within it, to see what the table
does there.
"""

import argparse
import math
from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.colors import Normalize  # noqa: E402
from matplotlib.patches import Arc, Circle, Polygon, Wedge  # noqa: E402

from fql_policy.evaluate import EVAL_SEED, run_episodes  # noqa: E402
from fql_policy.installed import params_file  # noqa: E402
from fql_policy.qtable import QTableError  # noqa: E402
from fql_policy.robot_run import as_the_robot_runs  # noqa: E402
from fql_sim.body import placed  # noqa: E402
from fql_sim.config import make_world  # noqa: E402
from fql_sim.echoes import SONAR_BOX, EchoModel  # noqa: E402
from fql_sim.rooms import FAMILIES  # noqa: E402
from fql_sim.shape_world import SHAPE_CELL_M, robot_as_built, shape_worlds  # noqa: E402

ROBOT = robot_as_built()


class Recorded:
    """A batched shape world that keeps each world's poses and last readings, step by
    step, until its first episode ends (it then starts again elsewhere)."""

    def __init__(self, world):
        self.world = world
        self.poses, self.heard, self.ended = [], None, None

    def __getattr__(self, name):
        return getattr(self.world, name)

    def reset(self):
        obs = self.world.reset()
        self.poses = [np.column_stack([self.world.xy, self.world.theta])]
        self.heard, self.ended = obs.copy(), np.zeros(self.world.n, dtype=bool)
        return obs

    def step(self, actions):
        obs, reward, terminated, truncated, info = self.world.step(actions)
        going = ~self.ended
        pose = self.poses[-1].copy()
        pose[going] = np.column_stack([info['xy'], info['theta']])[going]
        self.poses.append(pose)
        self.heard[going] = info['final_obs'][going]
        self.ended |= terminated | truncated
        return obs, reward, terminated, truncated, info


def record(run, family, steps, episodes, corner=None):
    """(Recorded world, per-episode results) of a table as the robot runs it (run: its
    as_the_robot_runs), on the family's first unseen maps and starts (evaluate's), at the
    nominal sonar or with corner's numbers of the sonar box ({name: value})."""
    policies, filt, memory, look = run
    config = make_world('hc_sr04', 'continuous', cell_m=SHAPE_CELL_M, map_family=family,
                        steps_per_episode=steps)
    kept = []

    def make(config, seeds, maps=None):
        kept.append(Recorded(shape_worlds(config, seeds, ROBOT, maps)))
        return kept[0]
    result, _ = run_episodes(policies['table'](), config,
                             [EVAL_SEED + k for k in range(episodes)],
                             np.random.default_rng(0), sonar_filter=filt, memory=memory,
                             make=make, look=look, corner=corner)
    return kept[0], result


def typical(result):
    """The episode that walked the median share of its steps among those that survived
    (among all, if none did)."""
    walked = result['forward'] / np.maximum(result['steps'], 1)
    pool = np.flatnonzero(~result['collided'])
    pool = pool if len(pool) else np.arange(len(walked))
    return int(pool[np.argsort(walked[pool])[len(pool) // 2]])


def _footprint(ax, pose, shade):
    body, legs = placed(ROBOT.footprint, *pose)
    ax.add_patch(Polygon(body, closed=True, color=shade, alpha=0.8))
    for x0, y0, x1, y1 in legs:
        ax.plot([x0, x1], [y0, y1], color=shade, lw=2, solid_capstyle='round')


def _beams(ax, pose, heard, beam_deg):
    """Each sonar's beam from its mount, out to the arc where it last heard an echo
    (somewhere on it, within the beam), or faint for half a metre if it heard none."""
    x, y, h = pose
    for (mx, my, yaw), r in zip(ROBOT.mounts, heard, strict=True):
        sx = x + mx * math.cos(h) - my * math.sin(h)
        sy = y + mx * math.sin(h) + my * math.cos(h)
        axis = math.degrees(h) + yaw
        heard_one = bool(np.isfinite(r))
        ax.add_patch(Wedge((sx, sy), r if heard_one else 0.5, axis - beam_deg,
                           axis + beam_deg, color='tab:orange',
                           alpha=0.3 if heard_one else 0.12, lw=0))
        if heard_one:
            ax.add_patch(Arc((sx, sy), 2 * r, 2 * r, theta1=axis - beam_deg,
                             theta2=axis + beam_deg, color='tab:red', lw=1.5))


def draw(ax, world, result, k, family, steps, beam_deg):
    scene = world.scenes[world.map_index[k]]
    for (x0, y0, x1, y1), soft in zip(scene.segments, scene.soft_segments, strict=True):
        ax.plot([x0, x1], [y0, y1], color='tan' if soft else 'k', lw=1.5,
                ls='--' if soft else '-')
    for cx, cy, r in scene.circles:
        ax.add_patch(Circle((cx, cy), r, color='0.3'))
    poses = np.array(world.poses)[:result['steps'][k] + 1, k]
    points = poses[:, None, :2]
    path = LineCollection(np.concatenate([points[:-1], points[1:]], axis=1), cmap='viridis',
                          norm=Normalize(0, steps), lw=1.2)
    path.set_array(np.arange(len(poses) - 1))
    ax.add_collection(path)
    _footprint(ax, poses[0], 'tab:blue')
    _footprint(ax, poses[-1], 'tab:red')
    _beams(ax, poses[-1], world.heard[k], beam_deg)
    n = len(result['steps'])
    survived = int((~result['collided']).sum())
    walked = result['forward'][k] / max(result['steps'][k], 1)
    ax.set(title=f'{family}: survived {survived} of {n}; the median one\n'
           f'{"a contact" if result["collided"][k] else "survived"} at step '
           f'{result["steps"][k]}, walking {walked:.2f}', aspect='equal', xlabel='x (m)',
           ylabel='y (m)')
    ax.title.set_fontsize(9)
    ax.autoscale_view()
    return path


def _corner(p, pairs):
    """{name: value} of NAME=VALUE pairs, each a number of the sonar box within its
    range, or None for none."""
    corner = {}
    for pair in pairs:
        name, _, text = pair.partition('=')
        if name not in SONAR_BOX:
            p.error(f'--sonar {pair}: {name!r} is no number of the sonar box '
                    f'({", ".join(sorted(SONAR_BOX))})')
        low, _, high, _ = SONAR_BOX[name]
        try:
            value = float(text)
        except ValueError:
            p.error(f'--sonar {pair}: {text!r} is not a number')
        if not low <= value <= high:
            p.error(f'--sonar {pair}: {name} must lie in the box, [{low:g}, {high:g}]')
        corner[name] = value
    return corner or None


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('out', type=Path)
    p.add_argument('--table', default=str(params_file('q_table_shapes.yaml')))
    p.add_argument('--families', nargs='+', default=['rooms', 'pillars', 'corridors'],
                   choices=sorted(FAMILIES))
    p.add_argument('--steps', type=int, default=1000)
    p.add_argument('--episodes', type=int, default=20,
                   help='episodes a family, of which the median survivor is drawn')
    p.add_argument('--sonar', nargs='+', default=[], metavar='NAME=VALUE',
                   help='numbers of the sonar box in place of the nominal ones, each within '
                   'its range (fql_sim.echoes.SONAR_BOX), as: edge_m=0 beam_deg=10')
    args = p.parse_args(argv)
    corner = _corner(p, args.sonar)
    for name in ('steps', 'episodes'):
        if getattr(args, name) < 1:
            p.error(f'--{name} must be at least 1, not {getattr(args, name)}')
    try:
        run = as_the_robot_runs(args.table)
    except QTableError as err:
        p.error(str(err))
    fig, axes = plt.subplots(1, len(args.families), figsize=(5.6 * len(args.families), 5.4))
    for ax, family in zip(np.atleast_1d(axes), args.families, strict=True):
        world, result = record(run, family, args.steps, args.episodes, corner)
        k = typical(result)
        path = draw(ax, world, result, k, family, args.steps,
                    (corner or {}).get('beam_deg', EchoModel().beam_deg))
        print(f'{family}: survived {int((~result["collided"]).sum())} of '
              f'{len(result["steps"])}; drew episode {k}: {result["steps"][k]} steps, '
              f'{result["forward"][k]} strides')
    fig.colorbar(path, ax=axes, label='step', shrink=0.8)
    sonar = ', '.join(args.sonar) if args.sonar else 'the nominal sonar'
    fig.suptitle(f'{Path(args.table).name} as the robot runs it, unseen maps, {sonar}: the '
                 'footprint at the start (blue) and the end (red), each beam out to its last '
                 'echo')
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=110)
    plt.close(fig)
    print(f'wrote {args.out}')


if __name__ == '__main__':
    main()

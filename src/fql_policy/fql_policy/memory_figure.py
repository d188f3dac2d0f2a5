"""The sonar memory at work: one episode in a room, the echoes the sonar heard and those
the memory still holds at the end (docs/results/sonar_memory.png).

    python -m fql_policy.memory_figure docs/results/sonar_memory.png [--family rooms]
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from fql_policy.evaluate import EVAL_SEED  # noqa: E402
from fql_policy.fuzzify import phi as fuzzify  # noqa: E402
from fql_policy.installed import params_file  # noqa: E402
from fql_policy.plots import save_map_figure  # noqa: E402
from fql_policy.policies import Greedy, committed  # noqa: E402
from fql_policy.qtable import load_q_table  # noqa: E402
from fql_policy.remembered import Remembered  # noqa: E402
from fql_sim.batched import BatchedGridWorld  # noqa: E402
from fql_sim.config import ROBOT_WORLD, make_world  # noqa: E402
from fql_sim.rooms import MAP_FAMILIES  # noqa: E402
from fql_sonar.actions import FORWARD  # noqa: E402
from fql_sonar.sonar_filter import ROBOT_FILTER, SonarFilter  # noqa: E402
from fql_sonar.sonar_memory import MemoryConfig  # noqa: E402


def record(table, family, seed, steps):
    """The true path (T, 3), the heard echoes (E, 2) in the map, the remembered points
    (R, 2) in the odom frame at the end, and the map's grid."""
    q, meta = load_q_table(table)
    policy = committed(Greedy(q, meta.get('fusion', 'fql')))
    cfg = make_world(**ROBOT_WORLD, map_family=family,
                      steps_per_episode=steps)
    world = BatchedGridWorld(cfg, [seed])
    obs = world.reset()
    held = SonarFilter(ROBOT_FILTER, (1, 3))
    remembered = Remembered(world, [seed], MemoryConfig())
    angles = np.radians(cfg.sonar_angles_deg)
    path, echoes, walked = [], [], np.zeros(1, dtype=bool)
    rng = np.random.default_rng(0)
    for _ in range(steps):
        x, y, theta = world.xy[0, 0], world.xy[0, 1], world.theta[0]
        path.append((x, y, theta))
        for r, a in zip(obs[0], angles, strict=True):
            if np.isfinite(r):
                echoes.append((x + r * np.cos(theta + a), y + r * np.sin(theta + a)))
        inputs = remembered(held(obs, walked), obs)
        actions = policy(fuzzify(inputs, cfg.min_range_m, cfg.max_range_m), rng)
        obs, _, terminated, truncated, _ = world.step(actions)
        remembered.moved(actions)
        walked = actions == FORWARD
        if terminated[0] or truncated[0]:
            break
    memory = remembered.memory
    kept = memory.points[0][memory.kept[0]]
    return np.array(path), np.array(echoes).reshape(-1, 2), kept, world.maps[0].grid, cfg


def plot(png, path, echoes, kept, grid, cfg, title):
    c = cfg.cell_m
    h, w = grid.shape
    fig, ax = plt.subplots(figsize=(6, 6))
    ax.imshow(grid, origin='lower', cmap='Greys', extent=(0, w * c, 0, h * c))
    ax.plot(echoes[:, 0], echoes[:, 1], '.', color='tab:orange', ms=2, alpha=0.5,
            label=f'echoes heard ({len(echoes)})')
    ax.plot(path[:, 0], path[:, 1], '-', color='tab:blue', lw=1.2, label='path')
    ax.plot(kept[:, 0], kept[:, 1], 'o', mfc='none', color='tab:red', ms=5,
            label=f'remembered at the end ({len(kept)}, odom frame)')
    ax.plot(*path[-1, :2], 's', color='tab:blue', ms=8, label='end')
    save_map_figure(png, fig, ax, title, (w * c, h * c))


def main(argv=None):
    p = argparse.ArgumentParser(prog='memory_figure', description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('png', type=Path)
    p.add_argument('--table', type=Path,
                   help='default: the installed params/q_table.yaml')
    p.add_argument('--family', choices=MAP_FAMILIES[1:], default='rooms')
    p.add_argument('--seed', type=int, default=EVAL_SEED)
    p.add_argument('--steps', type=int, default=400)
    args = p.parse_args(argv)
    args.table = args.table or params_file('q_table.yaml')
    path, echoes, kept, grid, cfg = record(args.table, args.family, args.seed, args.steps)
    plot(args.png, path, echoes, kept, grid, cfg,
         f'sonar memory, {args.family}: {len(path)} steps, hc_sr04, odometry with errors')
    print(f'wrote {args.png}')


if __name__ == '__main__':
    main()

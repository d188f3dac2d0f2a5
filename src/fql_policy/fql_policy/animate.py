"""An episode as an animated GIF, in either motion mode: the map, the robot, its sonar
rays at their readings (coloured by the winning fuzzy set), its path (evaluate --animate).
"""

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.animation import FuncAnimation, PillowWriter  # noqa: E402

from fql_policy.fuzzify import phi as fuzzify  # noqa: E402
from fql_policy.remembered import Remembered  # noqa: E402
from fql_policy.roam import Roam  # noqa: E402
from fql_sim.batched import BatchedGridWorld  # noqa: E402
from fql_sonar import Action  # noqa: E402
from fql_sonar.ranges import winning_sets  # noqa: E402
from fql_sonar.sonar_filter import SonarFilter  # noqa: E402

SET_COLOURS = ('tab:red', 'gold', 'tab:green')  # near, middle, far


def record(policy, config, seed, rng, sonar_filter=None, memory=None, roam=None, look=None):
    """The first episode that `run_episodes` runs for this seed, with the same filter and
    memory: the grid, poses (T, 3), the live readings (T, 3), and whether it collided.
    With roam (a RoamConfig) it roams on draws of its own: a batch of one draws unlike
    the batch of all, so the path is not run_episodes' first."""
    world = BatchedGridWorld(config, [seed])
    obs = world.reset()
    filt = SonarFilter(sonar_filter, (1, 3)) if sonar_filter and sonar_filter.hold_scans else None
    remembered = Remembered(world, [seed], memory) if memory else None
    roaming = Roam(roam, 1, rng.integers(2**63), look) if roam or look else None
    poses, readings, walked = [_pose(world, world.cells, world.headings)], [obs[0]], False
    while True:
        seen = filt(obs, walked) if filt else obs
        seen = remembered(seen, obs) if remembered else seen
        actions = policy(fuzzify(seen, config.min_range_m, config.max_range_m), rng)
        if roaming:
            actions = roaming(actions, seen)
        obs, _, terminated, truncated, info = world.step(actions)
        if remembered:
            remembered.moved(actions)
        walked = actions[0] == Action.FORWARD
        poses.append(_pose(world, info['cells'], info['headings'], info))
        readings.append(info['final_obs'][0])
        if terminated[0] or truncated[0]:
            grid = world.maps[world.map_index[0]].grid
            return grid, np.array(poses), np.array(readings), bool(terminated[0])


def _pose(world, cells, headings, info=None):
    """World 0's (x, y, heading), metres and radians, REP 103 (x along columns)."""
    cfg = world.config
    if cfg.continuous:
        xy, theta = (info['xy'], info['theta']) if info else (world.xy, world.theta)
        return float(xy[0, 0]), float(xy[0, 1]), float(theta[0])
    (i, j), c = cells[0], cfg.cell_m
    return (j + 0.5) * c, (i + 0.5) * c, float(np.radians(cfg.turn_deg * headings[0]))


def animate(gif, grid, config, poses, readings, collided, title, frames=150, fps=12):
    """Every k-th step, at most `frames` frames."""
    c = config.cell_m
    h, w = grid.shape
    fig, ax = plt.subplots(figsize=(5, 5))
    ax.imshow(grid, origin='lower', cmap='Greys', extent=(0, w * c, 0, h * c))
    ax.set(xlabel='x (m)', ylabel='y (m)', xlim=(0, w * c), ylim=(0, h * c))
    path, = ax.plot([], [], '-', color='tab:blue', lw=1)
    robot, = ax.plot([], [], 'o', color='tab:blue', ms=6)
    rays = [ax.plot([], [], '-', lw=2)[0] for _ in config.sonar_angles_deg]
    text = ax.set_title(title, fontsize=9)
    steps = np.unique(np.linspace(0, len(poses) - 1, min(frames, len(poses))).astype(int))
    winners = winning_sets(readings, config.min_range_m, config.max_range_m)

    def draw(t):
        x, y, heading = poses[t]
        path.set_data(poses[:t + 1, 0], poses[:t + 1, 1])
        robot.set_data([x], [y])
        end = t == len(poses) - 1
        robot.set_color('tab:red' if end and collided else 'tab:blue')
        for k, (line, offset) in enumerate(zip(rays, config.sonar_angles_deg, strict=True)):
            r = readings[t, k]
            length = min(max(r, 0.0), config.max_range_m)
            a = heading + np.radians(offset)
            line.set_data([x, x + length * np.cos(a)], [y, y + length * np.sin(a)])
            line.set_color(SET_COLOURS[winners[t, k]])
            line.set_alpha(0.3 if np.isinf(r) else 0.9)
        status = ' - collision' if end and collided else ''
        text.set_text(f'{title}\nstep {t}/{len(poses) - 1}{status}')
        return [path, robot, *rays, text]

    anim = FuncAnimation(fig, draw, frames=steps, blit=False)
    gif.parent.mkdir(parents=True, exist_ok=True)
    anim.save(gif, writer=PillowWriter(fps=fps))
    plt.close(fig)

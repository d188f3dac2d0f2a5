"""An episode as an animated GIF, in either motion mode: the map, the robot, its sonar
rays at their readings (coloured by the winning fuzzy set), its path (evaluate --animate).
"""

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.animation import FuncAnimation, PillowWriter  # noqa: E402

from fql_policy.fuzzify import phi as fuzzify  # noqa: E402
from fql_sim.world import GridWorld  # noqa: E402
from fql_sonar import Action  # noqa: E402
from fql_sonar.ranges import winning_sets  # noqa: E402
from fql_sonar.sonar_filter import SonarFilter  # noqa: E402

SET_COLOURS = ('tab:red', 'gold', 'tab:green')  # near, middle, far


def record(policy, config, seed, rng, sonar_filter=None):
    """One episode of GridWorld(config, seed): poses (T, 3), readings (T, 3), collided."""
    world = GridWorld(config, seed=seed)
    obs, _ = world.reset()
    filt = SonarFilter(sonar_filter) if sonar_filter and sonar_filter.hold_scans else None
    poses, readings, walked = [world.pose()], [obs], False
    while True:
        seen = filt(obs, walked) if filt else obs
        action = int(policy(fuzzify(seen[None], config.min_range_m, config.max_range_m), rng)[0])
        obs, _, terminated, truncated, _ = world.step(action)
        walked = action == Action.FORWARD
        poses.append(world.pose())
        readings.append(obs)
        if terminated or truncated:
            return world.grid, np.array(poses), np.array(readings), terminated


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

"""Figures: a trajectory on its map (the paper's Fig. 6)."""

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot_trajectory(png, world_map, path, collided, title, rays_at=5):
    """path: [((i, j), heading index), ...] from the start to the end."""
    cfg = world_map.config
    c = cfg.cell_m
    h, w = world_map.grid.shape
    fig, ax = plt.subplots(figsize=(6, 6))
    ax.imshow(world_map.grid, origin='lower', cmap='Greys', extent=(0, w * c, 0, h * c))
    xy = np.array([((j + 0.5) * c, (i + 0.5) * c) for (i, j), _ in path])
    ax.plot(xy[:, 0], xy[:, 1], '-', color='tab:blue', lw=1.5, zorder=3,
            label=f'path ({len(path) - 1} steps)')
    ax.plot(*xy[0], 'o', color='tab:green', ms=9, label='start')
    ax.plot(*xy[-1], 'X' if collided else 's', color='tab:red' if collided else 'tab:blue',
            ms=10, label='collision' if collided else 'end')
    for k in np.linspace(0, len(path) - 1, rays_at).astype(int):
        (i, j), heading = path[k]
        reading = world_map.sonar_m[heading, :, i, j]
        for offset, r in zip(cfg.sonar_angles_deg, reading, strict=True):
            a = np.radians(cfg.turn_deg * heading + offset)
            length = min(r, cfg.max_range_m)
            ax.plot([xy[k, 0], xy[k, 0] + length * np.cos(a)],
                    [xy[k, 1], xy[k, 1] + length * np.sin(a)],
                    ':' if np.isinf(r) else '-', color='tab:orange', lw=0.7, alpha=0.6)
    ax.plot([], [], '-', color='tab:orange', lw=0.8, label='sonar rays (dotted: nothing in range)')
    ax.set(xlabel='x (m)', ylabel='y (m)', title=title, xlim=(0, w * c), ylim=(0, h * c))
    ax.legend(loc='upper right', fontsize=7, framealpha=0.9)
    fig.tight_layout()
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=110)
    plt.close(fig)

"""The figures, as PNGs: a trajectory on its map (Fig. 6), learning curves with their 95%
bands (Figs. 5, 7, 8), the Q-table as a heat map, the baselines and the robustness bars."""

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from fql_sonar.fuzzy import STATE_CODES  # noqa: E402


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
        reading = world_map.tables.sonar_m[heading, i, j]
        for offset, r in zip(cfg.sonar_angles_deg, reading, strict=True):
            a = np.radians(cfg.turn_deg * heading + offset)
            length = min(r, cfg.max_range_m)
            ax.plot([xy[k, 0], xy[k, 0] + length * np.cos(a)],
                    [xy[k, 1], xy[k, 1] + length * np.sin(a)],
                    ':' if np.isinf(r) else '-', color='tab:orange', lw=0.7, alpha=0.6)
    ax.plot([], [], '-', color='tab:orange', lw=0.8, label='sonar rays (dotted: nothing in range)')
    save_map_figure(png, fig, ax, title, (w * c, h * c))


def save_map_figure(png, fig, ax, title, size_m):
    """A figure drawn over a map of size_m (width, height) metres, to png."""
    ax.set(xlabel='x (m)', ylabel='y (m)', title=title, xlim=(0, size_m[0]),
           ylim=(0, size_m[1]))
    ax.legend(loc='upper right', fontsize=7, framealpha=0.9)
    fig.tight_layout()
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=110)
    plt.close(fig)


METRIC_LABELS = {
    'reward': 'episode reward', 'steps': 'steps survived', 'collision': 'collision rate',
    'forward': 'forward fraction',
    'survival_rate': 'survival rate', 'mean_steps_before_collision': 'steps before collision',
    'forward_fraction': 'forward fraction', 'mean_cells_visited': 'cells visited',
}


def plot_curves(png, curves, title, seeds, smooth=10):
    """curves: {label: {metric: (mean, ci95 half-width) per episode}}, smoothed."""
    metrics = list(next(iter(curves.values())))
    fig, axes = plt.subplots(1, len(metrics), figsize=(5 * len(metrics), 4))
    smooth = max(1, min(smooth, len(next(iter(curves.values()))[metrics[0]][0])))
    kernel = np.ones(smooth) / smooth
    for ax, metric in zip(np.atleast_1d(axes), metrics, strict=True):
        for label, data in curves.items():
            mean, half = (np.convolve(v, kernel, mode='valid') for v in data[metric])
            x = np.arange(len(mean)) + smooth
            ax.plot(x, mean, label=label)
            ax.fill_between(x, mean - half, mean + half, alpha=0.25)
        ax.set(xlabel='episode', ylabel=METRIC_LABELS[metric])
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].legend(fontsize=8)
    fig.suptitle(f'{title} (mean of {seeds} seeds, 95% band, {smooth}-episode moving mean)')
    fig.tight_layout()
    fig.savefig(png, dpi=100)
    plt.close(fig)


def plot_q_table(png, q, title):
    fig, ax = plt.subplots(figsize=(4.5, 9))
    im = ax.imshow(q, cmap='RdYlGn', aspect='auto')
    for s, row in enumerate(q):
        best = int(np.argmax(row))
        for a, v in enumerate(row):
            ax.text(a, s, f'{v:.0f}', ha='center', va='center', fontsize=7,
                    fontweight='bold' if a == best else 'normal')
    ax.set_xticks(range(3), ['forward', 'left', 'right'])
    ax.set_yticks(range(27), [f'{c}  (L F R)' if k == 0 else c
                              for k, c in enumerate(STATE_CODES)], fontsize=7)
    ax.set_ylabel('state: left, front, right (0 near, 1 middle, 2 far)')
    ax.set_title(title + '\nbold: the greedy action', fontsize=9)
    fig.colorbar(im, ax=ax, fraction=0.05)
    fig.tight_layout()
    fig.savefig(png, dpi=100)
    plt.close(fig)


def plot_baselines(png, rows, metrics, group='density',
                   title='Held-out maps at three obstacle densities (95% intervals)'):
    densities = list(dict.fromkeys(r[group] for r in rows))
    policies = list(dict.fromkeys(r['policy'] for r in rows))
    fig, axes = plt.subplots(1, len(metrics), figsize=(5 * len(metrics), 4.8))
    width = 0.8 / len(policies)
    for ax, metric in zip(axes, metrics, strict=True):
        for k, policy in enumerate(policies):
            got = [next(r for r in rows if r['policy'] == policy and r[group] == d)
                   for d in densities]
            ax.bar(np.arange(len(densities)) + k * width, [g[metric] for g in got], width,
                   yerr=[g[f'{metric}_ci95'] for g in got], capsize=2, label=policy)
        ax.set_xticks(np.arange(len(densities)) + 0.4 - width / 2, densities, rotation=20,
                      ha='right')
        ax.set(title=METRIC_LABELS[metric])
        ax.grid(axis='y', alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc='lower center', ncol=min(len(policies), 4), fontsize=8)
    fig.suptitle(title)
    fig.tight_layout(rect=(0, 0.06 * ((len(policies) + 3) // 4), 1, 1))
    fig.savefig(png, dpi=100)
    plt.close(fig)

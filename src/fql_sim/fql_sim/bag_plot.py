"""A figure of what the front sonar heard in each approach of a measurement
(edge_reach, beam_width, plane_limit), the echoes it measured marked: to see at a glance
that it measured the target, not a wall or crosstalk."""

import textwrap

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot_approaches(png, panels, marked):
    """panels [(title, times s, ranges m, marked indices)], one above the other, to png;
    `marked` names what the marks are."""
    fig, axes = plt.subplots(len(panels), 1, figsize=(9, 1.6 + 2.2 * len(panels)),
                             squeeze=False)
    for ax, (title, t, r, marks) in zip(axes[:, 0], panels, strict=True):
        t = np.asarray(t, dtype=float) - t[0]
        r = np.asarray(r, dtype=float)
        heard = np.isfinite(r) & (r > 0)
        ax.plot(t[heard], r[heard], '.', ms=3, color='0.55', label='echo')
        ax.plot(t[marks], r[marks], '.', ms=4, color='tab:red', label=marked)
        ax.plot(t[~heard], np.zeros(int((~heard).sum())), '|', ms=5, color='0.8',
                label='no echo')
        ax.set(ylabel='front (m)', title=textwrap.fill(title, 120))
        ax.title.set_fontsize(8)
        ax.legend(loc='upper right', fontsize=7, framealpha=0.9)
    axes[-1, 0].set_xlabel('time in the approach (s)')
    fig.tight_layout()
    fig.savefig(png, dpi=100)
    plt.close(fig)

"""A top-down GIF of the CR-6 walking on MuJoCo legs in a 3-D room (fql_sim.scene):
its body and feet drawn from the physics state, each foot filled while it is down, a
table choosing each gait cycle from the sonars at the physics pose (greedy, committed
turns; no memory).

    python -m fql_policy.physics_figure out.gif [--table params/q_table_shapes.yaml]
        [--map-family pillars] [--cycles 60] [--seed 1] [--low 4]

Needs the extras (mujoco, and matplotlib's Pillow writer).
"""

import argparse
import math
from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.animation import FuncAnimation, PillowWriter  # noqa: E402

from cr6_driver.gait import GaitConfig, phases  # noqa: E402
from cr6_driver.kinematics import default_calibration, load_calibration  # noqa: E402
from fql_policy.fuzzify import phi  # noqa: E402
from fql_policy.policies import Greedy, committed  # noqa: E402
from fql_policy.qtable import load_q_table  # noqa: E402
from fql_sim.config import make_world  # noqa: E402
from fql_sim.physical_robot import PhysicalRobot  # noqa: E402
from fql_sim.rooms import MAP_FAMILIES  # noqa: E402
from fql_sim.shape_world import SHAPE_CELL_M, ShapeWorld, robot_as_built  # noqa: E402

FRAMES_PER_PHASE = 1
FOOT_DOWN_M = 0.012  # a foot's centre this near the floor stands on it


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('out', type=Path)
    p.add_argument('--table', type=Path, help='default: the installed as-built table')
    p.add_argument('--map-family', choices=MAP_FAMILIES, default='pillars')
    p.add_argument('--cycles', type=int, default=60)
    p.add_argument('--seed', type=int, default=1)
    p.add_argument('--low', type=int, default=4, help='low obstacles on the floor')
    args = p.parse_args(argv)
    from fql_policy.installed import params_file
    q, meta = load_q_table(args.table or params_file('q_table_shapes.yaml'))
    frames, body = walk(q, meta['fusion'], args)
    draw(args.out, frames, body.scene)
    print(f'physics_figure: wrote {args.out} ({len(frames)} frames)')


def walk(q, fusion, args):
    """[(body xy (6, 2), feet xyz (6, 3), contact)] a frame, and the room."""
    path = default_calibration()
    cal = load_calibration(path)
    config = make_world('hc_sr04', 'continuous', map_family=args.map_family,
                        cell_m=SHAPE_CELL_M)
    world = ShapeWorld(config, robot_as_built(path), seed=args.seed)
    clock = [0.0]
    body = PhysicalRobot(cal, path, world, clock=lambda: clock[0], low=args.low,
                         seed=args.seed, log=lambda line: None)
    gait = GaitConfig()
    cycles = {a: [pulses for pulses, _ in phases(cal, a, gait)] for a in range(3)}
    policy = committed(Greedy(q, fusion))
    rng = np.random.default_rng(args.seed)
    frames = []
    for _ in range(args.cycles):
        ranges = np.array(body.sonar_cm()) / 100.0
        action = int(policy(phi(ranges[None], config.min_range_m, config.max_range_m),
                            rng)[0])
        for pulses in cycles[action]:
            body.physics.move(pulses, gait.phase_ms)
            for _ in range(FRAMES_PER_PHASE):
                clock[0] += gait.phase_ms / 1000.0 / FRAMES_PER_PHASE
                body.advance()
                frames.append(snapshot(body))
    return frames, body


def snapshot(body):
    """The body's mounts (around it) and the feet, in the room, from the physics state."""
    data, model, cal = body.physics.data, body.physics.model, body.physics.cal
    mounts = np.array([data.xpos[model.body(f'{leg.name}_coxa').id][:2] for leg in cal.legs])
    feet = np.array([data.site(f'{leg.name}_foot').xpos for leg in cal.legs])
    middle = mounts.mean(axis=0)
    order = np.argsort([math.atan2(*(m - middle)[::-1]) for m in mounts])
    return mounts[order], feet[order], body.touching


def draw(out, frames, scene):
    """scene: fql_sim.scene.Scene; tops and seats grey over their legs, low obstacles
    brown."""
    fig, ax = plt.subplots(figsize=(6, 6))
    for x0, y0, x1, y1 in scene.shapes.segments:
        ax.plot([x0, x1], [y0, y1], color='black', lw=1.5)
    for x, y, r in scene.shapes.circles:
        ax.add_patch(plt.Circle((x, y), r, color='black'))
    for rows, colour in ((scene.boxes, 'grey'), (scene.low, 'saddlebrown')):
        for cx, cy, _, hx, hy, _, yaw in rows:
            c, s = math.cos(yaw), math.sin(yaw)
            corners = [(cx + c * u - s * v, cy + s * u + c * v)
                       for u, v in ((-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy))]
            ax.add_patch(plt.Polygon(corners, color=colour, alpha=0.35))
    track = np.array([f[0].mean(axis=0) for f in frames])
    ax.plot(track[:, 0], track[:, 1], color='tab:blue', lw=0.8, alpha=0.5)
    (hull,) = ax.fill([], [], color='tab:blue', alpha=0.6)
    legs = [ax.plot([], [], color='tab:blue', lw=2)[0] for _ in range(6)]
    feet = ax.scatter([], [], s=30, zorder=3)
    centre = track.mean(axis=0)
    ax.set_xlim(centre[0] - 2.0, centre[0] + 2.0)
    ax.set_ylim(centre[1] - 2.0, centre[1] + 2.0)
    ax.set_aspect('equal')
    ax.set_title('CR-6 on MuJoCo legs: filled feet are down')

    def show(k):
        mounts, foot, touching = frames[k]
        hull.set_xy(mounts)
        hull.set_color('tab:red' if touching else 'tab:blue')
        for line, m, f in zip(legs, mounts, foot, strict=True):
            line.set_data([m[0], f[0]], [m[1], f[1]])
        feet.set_offsets(foot[:, :2])
        down = foot[:, 2] < FOOT_DOWN_M
        feet.set_facecolors(np.where(down[:, None], [[0, 0, 0, 1]], [[1, 1, 1, 1]]))
        feet.set_edgecolors('black')
        return hull, feet, *legs

    FuncAnimation(fig, show, frames=len(frames), blit=False).save(
        out, writer=PillowWriter(fps=8))
    plt.close(fig)


if __name__ == '__main__':
    main()

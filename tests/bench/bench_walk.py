"""The robot path for an hour: run_emulated_robot.sh (emulator, driver, learner over
real serial and DDS) in an indoor room, and what a user would want to know after it.

    source ros2_ws/env.sh && python tests/bench/bench_walk.py [--minutes 60] [--busy 2]
        [--table PATH] [--physics mujoco [--low N]] [--map-family rooms]

Prints real contacts (the emulator's) and contacts the learner detected; moves, cells
reached and their share of the room's free cells, and of the free area reachable from
the start (fql_sim.coverage) over time, drawn as coverage.png beside the log; each
process's RSS slope after
--warmup; the learner's decision latency; /diagnostics levels per minute; and every
WARN and ERROR line counted by kind. --busy N runs N CPU-bound processes beside it.
"""

import argparse
import collections
import os
import random
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from rclpy.executors import ExternalShutdownException

ROOT = Path(__file__).resolve().parents[2]
EXES = {'emulator': b'/fql_sim/emulator', 'driver': b'/cr6_driver/driver',
        'learner': b'/fql_policy/learner'}
NODES = tuple(EXES)
LEVELS = {0: 'OK', 1: 'WARN', 2: 'ERROR', 3: 'STALE'}


def descendants(pid):
    children = collections.defaultdict(list)
    for stat in Path('/proc').glob('[0-9]*/stat'):
        try:
            fields = stat.read_text().rsplit(')', 1)[1].split()
        except OSError:
            continue  # gone meanwhile
        children[int(fields[1])].append(int(stat.parent.name))
    found, todo = [], [pid]
    while todo:
        found += (kids := children[todo.pop()])
        todo += kids
    return found


def node_pids(script_pid):
    """{emulator, driver, learner: pid} among the script's descendants: an installed
    executable is run as `python3 .../lib/PKG/NAME`."""
    pids = {}
    for pid in descendants(script_pid):
        try:
            argv = Path(f'/proc/{pid}/cmdline').read_bytes().split(b'\0')[:2]
        except OSError:
            continue
        for name, exe in EXES.items():
            if any(a.endswith(exe) for a in argv):
                pids[name] = pid
    return pids


def rss_mb(pid):
    for line in Path(f'/proc/{pid}/status').read_text().splitlines():
        if line.startswith('VmRSS:'):
            return int(line.split()[1]) / 1024.0
    return float('nan')


class Diagnostics:
    """Levels on /diagnostics per minute, from a node in this process."""

    def __init__(self):
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray
        rclpy.init()
        self.rclpy = rclpy
        self.node = rclpy.create_node('bench_walk')
        self.start = time.monotonic()
        self.minutes = collections.defaultdict(collections.Counter)
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self.on_diag, 10)

    def on_diag(self, msg):
        minute = int((time.monotonic() - self.start) // 60)
        for status in msg.status:
            level = status.level if isinstance(status.level, int) else ord(status.level)
            self.minutes[minute][LEVELS.get(level, str(level))] += 1

    def spin_for(self, seconds):
        end = time.monotonic() + seconds
        while (left := end - time.monotonic()) > 0:
            self.rclpy.spin_once(self.node, timeout_sec=min(left, 0.2))

    def close(self):
        self.node.destroy_node()
        self.rclpy.try_shutdown()


def room(family, world='grid', seed=1):
    """The emulator's room (its default seed) in its world: its grid and its config, and
    the reach that coverage counts from (fql_sim.coverage)."""
    from fql_sim.config import WorldConfig
    from fql_sim.motion import motion
    from fql_sim.sonar import preset
    from fql_sim.world import GridWorld
    if world == 'shapes':
        from fql_sim.shape_world import SHAPE_CELL_M, ShapeWorld, robot_as_built
        config = WorldConfig(**preset('hc_sr04'), **motion('continuous'), map_family=family,
                             cell_m=SHAPE_CELL_M)
        world = ShapeWorld(config, robot_as_built(), seed=seed)
        return world.grid, config, world.batch.reach_m
    config = WorldConfig(**preset('hc_sr04'), **motion('continuous'), map_family=family)
    return GridWorld(config, seed=seed).grid, config, config.body_radius_m


def emulated_world(args):
    """The world run_emulated_robot.sh puts the table in: its recipe's, shapes with the
    physics."""
    from fql_policy.recipe import sim_args
    shapes = args.physics == 'mujoco' or 'world:=shapes' in sim_args(args.table)
    return 'shapes' if shapes else 'grid'


def coverage_curve(log, marks, grid, config, reach_m):
    """[(minutes, share of the reachable free area reached by then)], marks being
    (seconds, log bytes written by then)."""
    from fql_sim.coverage import reachable
    moves = [(m.start(), (int(m[1]), int(m[2]))) for m in MOVED.finditer(log)]
    if not moves:
        return []
    reach = reachable(grid[None], [moves[0][1]], config.cell_m, reach_m)[0]
    curve, seen, k = [], set(), 0
    for seconds, size in marks:
        while k < len(moves) and moves[k][0] < size:
            seen.add(moves[k][1])
            k += 1
        curve.append((seconds / 60, sum(bool(reach[c]) for c in seen) / reach.sum()))
    return curve


def draw_curve(curve, path, args):
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.0, 3.6))
    ax.plot(*zip(*curve, strict=True))
    ax.set_xlabel('minutes')
    ax.set_ylabel('share of the reachable free area')
    ax.set_ylim(0, 1)
    ax.grid(alpha=0.3)
    ax.set_title(f'The robot path in {args.map_family}: coverage over time')
    fig.savefig(path, dpi=110, bbox_inches='tight')


def kind_of(line):
    """A WARN or ERROR line without its prefix, stamp and numbers: its kind."""
    text = line.split(']: ', 1)[-1]
    return re.sub(r'\d+(\.\d+)?', 'N', text)[:100]


MOVED = re.compile(r'^\[emulator\] moved(?: \w+)? to cell \((\d+), (\d+)\)', re.M)


def report(log, samples, marks, diag, args, figure):
    real = re.findall(r'^\[emulator\] contact (\d+) at cell', log, re.M)
    detected = re.findall(r'contacts detected (\d+)', log)
    moves = MOVED.findall(log)
    cells = len(set(moves))
    grid, config, reach_m = room(args.map_family, emulated_world(args))
    free = int((grid == 0).sum())
    p50 = [float(v) for v in re.findall(r'decision p50 ([\d.]+) ms', log)]
    p99 = [float(v) for v in re.findall(r'p99 ([\d.]+) ms', log)]
    print(f'walk: {args.minutes:g} min in {args.map_family}, {args.busy} busy processes beside')
    print(f'contacts: real {int(real[-1]) if real else 0}, '
          f'detected {int(detected[-1]) if detected else 0}')
    print(f'moves {len(moves)}, cells reached {cells} of {free} free ({cells / free:.0%})')
    falls = re.findall(r'^\[emulator\] falls (\d+)', log, re.M)
    if falls:
        print(f'falls {falls[-1]} (the physics)')
    curve = coverage_curve(log, marks, grid, config, reach_m)
    if curve:
        print('coverage of the reachable free area: ' + ', '.join(
            f'{share:.0%} at {minutes:.0f} min' for minutes, share in curve[::max(
                len(curve) // 6, 1)] + curve[-1:]))
        draw_curve(curve, figure, args)
        print(f'coverage curve: {figure}')
    if p50:
        print(f'decision latency: p50 {np.median(p50):.2f} ms (median of windows), '
              f'p99 worst window {max(p99):.2f} ms')
    print(f'RSS slope after {args.warmup:.0f} s warm-up (MB per 10 min):')
    for name, s in samples.items():
        if len(s) >= 2:
            t, mb = np.array(s).T
            slope = float(np.polyfit(t, mb, 1)[0] * 600.0)
            print(f'  {name:9s} {mb[0]:7.1f} -> {mb[-1]:7.1f} MB  {slope:+7.3f}')
    print('/diagnostics levels per minute:')
    for minute in sorted(diag.minutes):
        print(f'  {minute:3d}  ' + '  '.join(f'{k} {v}' for k, v in
                                              sorted(diag.minutes[minute].items())))
    kinds = collections.Counter(f'{"ERROR" if "[ERROR]" in line else "WARN"} {kind_of(line)}'
                                for line in log.splitlines()
                                if '[WARN]' in line or '[ERROR]' in line)
    print(f'WARN and ERROR lines: {sum(kinds.values())}')
    for kind, count in kinds.most_common():
        print(f'  {count:5d}  {kind}')


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--minutes', type=float, default=60.0)
    p.add_argument('--map-family', default='rooms')
    p.add_argument('--busy', type=int, default=0, help='CPU-bound processes beside it')
    p.add_argument('--warmup', type=float, default=60.0, help='s before RSS is fitted')
    p.add_argument('--every', type=float, default=5.0, help='s between RSS samples')
    p.add_argument('--table', type=Path, default=ROOT / 'params' / 'q_table_shapes.yaml',
                   help='the table to run (as its file says: its recipe\'s world, its run '
                   'map)')
    p.add_argument('--physics', choices=('none', 'mujoco'), default='none',
                   help='mujoco: the legs walk in MuJoCo, in the shape world '
                   '(run_emulated_robot.sh --physics)')
    p.add_argument('--low', type=int, default=0,
                   help='with --physics mujoco: low obstacles on the floor (emulator --low)')
    args = p.parse_args(argv)
    if args.low and args.physics != 'mujoco':
        p.error('--low lies on the physics\' floor: it needs --physics mujoco')
    os.environ.setdefault('ROS_DOMAIN_ID', str(random.randint(60, 101)))
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    busy = [subprocess.Popen([sys.executable, '-c', 'while True: pass'])
            for _ in range(args.busy)]
    log_path = Path(tempfile.mkdtemp(prefix='fql_walk_')) / 'walk.log'
    seconds = int(args.minutes * 60)
    diag = Diagnostics()
    samples = {name: [] for name in NODES}
    marks = []  # (s, log bytes by then): coverage over time
    try:
        with log_path.open('w') as log:
            script = subprocess.Popen(
                ['bash', str(ROOT / 'ros2_ws' / 'run_emulated_robot.sh'), '--seconds',
                 str(seconds), '--map-family', args.map_family, '--log-every', '1',
                 '--table', str(args.table), '--physics', args.physics,
                 *(['--', '--low', str(args.low)] if args.low else [])],
                stdout=log, stderr=subprocess.STDOUT)
            start, stopped = time.monotonic(), False
            try:
                walk(script, diag, samples, marks, args, start, seconds, log)
            except (KeyboardInterrupt, ExternalShutdownException):  # Ctrl-C: report
                script.send_signal(signal.SIGTERM)
                script.wait(60)
                stopped = True
        if script.returncode and not stopped:
            sys.exit(f'bench_walk: run_emulated_robot.sh failed ({script.returncode}); '
                     f'see {log_path}')
    finally:
        for b in busy:
            b.kill()
        diag.close()
    print(f'log: {log_path}')
    report(log_path.read_text(), samples, marks, diag, args, log_path.parent / 'coverage.png')


def walk(script, diag, samples, marks, args, start, seconds, log):
    while script.poll() is None:
        diag.spin_for(args.every)
        elapsed = time.monotonic() - start
        log.flush()
        marks.append((elapsed, os.path.getsize(log.name)))
        if elapsed >= args.warmup:
            for name, pid in node_pids(script.pid).items():
                samples[name].append((elapsed, rss_mb(pid)))
        if int(elapsed) % 300 < args.every:
            print(f'[walk] {elapsed:5.0f} s of {seconds}', flush=True)


if __name__ == '__main__':
    main()

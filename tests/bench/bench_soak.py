"""Soak: the lockstep graph (sim + learner) for a while, each process's RSS slope.

    source ros2_ws/env.sh && python tests/bench/bench_soak.py --seconds 600 [--robot]
        [--shapes]

Samples VmRSS from /proc every --every s, drops the first --warmup s (imports,
DDS discovery, allocator pools), and fits a line to the rest. Target: under
1 MB per 10 minutes per node, measured over 10 minutes.
"""

import argparse
import os
import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / 'tests'))
from helpers import exe  # noqa: E402  (finds installed executables with ament_index)

TARGET_MB_PER_10MIN = 1.0


def rss_mb(pid):
    for line in Path(f'/proc/{pid}/status').read_text().splitlines():
        if line.startswith('VmRSS:'):
            return int(line.split()[1]) / 1024.0
    raise RuntimeError(f'no VmRSS for {pid}')


def slope_mb_per_10min(samples):
    t, mb = np.array(samples).T
    return float(np.polyfit(t, mb, 1)[0] * 600.0)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--seconds', type=float, default=600.0, help='measured time after warm-up')
    p.add_argument('--warmup', type=float, default=60.0)
    p.add_argument('--every', type=float, default=5.0, help='s between RSS samples')
    p.add_argument('--robot', action='store_true',
                   help="the main job's robot world (params/train_robot.yaml on both nodes)")
    p.add_argument('--shapes', action='store_true',
                   help='the robot world as built (params/train_shapes.yaml on top of --robot, '
                   'which it implies: the shape world walks the gait)')
    args = p.parse_args(argv)
    robot = args.robot or args.shapes
    layer = ['--params-file', ROOT / 'params' / 'train_robot.yaml'] if robot else []
    if args.shapes:
        layer += ['--params-file', ROOT / 'params' / 'train_shapes.yaml']
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               ROS_DOMAIN_ID=os.environ.get('ROS_DOMAIN_ID', str(random.randint(60, 101))))
    out = tempfile.mkdtemp(prefix='fql_soak_')
    procs = {
        'sim': subprocess.Popen([exe('fql_sim', 'sim'), '--ros-args', '--params-file',
                                 ROOT / 'params' / 'sim.yaml', *layer], env=env,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL),
        'learner': subprocess.Popen([exe('fql_policy', 'learner'), '--ros-args',
                                     '--params-file', ROOT / 'params' / 'learner.yaml', *layer,
                                     '-p', f'save_path:={out}/q.yaml', '-p', 'log_every:=1000'],
                                    env=env, stdout=subprocess.DEVNULL,
                                    stderr=subprocess.DEVNULL),
    }
    samples = {name: [] for name in procs}
    start = time.monotonic()
    try:
        while (elapsed := time.monotonic() - start) < args.warmup + args.seconds:
            for name, proc in procs.items():
                if proc.poll() is not None:
                    sys.exit(f'bench_soak: {name} exited with {proc.returncode}')
                if elapsed >= args.warmup:
                    samples[name].append((elapsed, rss_mb(proc.pid)))
            if elapsed >= args.warmup and len(samples['sim']) % 12 == 1:
                now = ', '.join(f'{n} {s[-1][1]:.1f} MB' for n, s in samples.items())
                print(f'[soak] {elapsed:6.0f} s  {now}', flush=True)
            time.sleep(args.every)
    finally:
        for proc in procs.values():
            proc.send_signal(2)
            proc.wait(15)
    print(f'RSS slope after {args.warmup:.0f} s warm-up, over {args.seconds:.0f} s '
          f'(target < {TARGET_MB_PER_10MIN} MB per 10 min per node):')
    for name, s in samples.items():
        slope = slope_mb_per_10min(s)
        verdict = 'ok' if slope < TARGET_MB_PER_10MIN else 'OVER TARGET'
        print(f'  {name:8s} {s[0][1]:7.1f} -> {s[-1][1]:7.1f} MB   '
              f'{slope:+7.3f} MB per 10 min   {verdict}')


if __name__ == '__main__':
    main()

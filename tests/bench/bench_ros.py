"""ROS speed: lockstep sim + learner steps/s against a bare ping-pong, and decision latency.

    source ros2_ws/env.sh && python tests/bench/bench_ros.py

Prints figures measured in one run (the machine is shared: compare the ratio).
Targets: lockstep >= 40% of the ping-pong rate; decision p99 < 0.5 ms.
"""

import argparse
import os
import random
import subprocess
import sys
import time
from pathlib import Path

import rclpy
from std_msgs.msg import Float64MultiArray

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(ROOT / 'tests'))
from helpers import exe  # noqa: E402  (finds installed executables with ament_index)

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(random.randint(60, 101)))


def pingpong(seconds=8):
    pong = subprocess.Popen([sys.executable, HERE / 'pingpong.py', 'pong'])
    try:
        out = subprocess.run([sys.executable, HERE / 'pingpong.py', 'ping', str(seconds)],
                             capture_output=True, text=True, check=True, timeout=120)
        return float(out.stdout.split()[-1])
    finally:
        pong.terminate()
        pong.wait()


def lockstep(seconds=10):
    sim = subprocess.Popen([exe('fql_sim', 'sim'), '--ros-args', '--params-file',
                            ROOT / 'params' / 'sim.yaml'])
    learner = subprocess.Popen([exe('fql_policy', 'learner'), '--ros-args', '--params-file',
                                ROOT / 'params' / 'learner.yaml', '-p', 'log_every:=1',
                                '-p', 'save_path:=/tmp/fql_bench_ros_q.yaml'],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    rclpy.init()
    node = rclpy.create_node('bench')
    stats = []
    node.create_subscription(Float64MultiArray, 'learner/stats',
                             lambda m: stats.append((time.monotonic(), list(m.data))), 10)
    try:
        while len(stats) < 3:
            rclpy.spin_once(node, timeout_sec=0.5)
        t0, first = stats[-1]
        while time.monotonic() - t0 < seconds:
            rclpy.spin_once(node, timeout_sec=0.5)
        t1, last = stats[-1]
        return (last[5] - first[5]) / (t1 - t0), last[6], last[7]
    finally:
        for p in (learner, sim):
            p.send_signal(2)
            p.wait(10)
        node.destroy_node()
        rclpy.shutdown()


if __name__ == '__main__':
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--rounds', type=int, default=3,
                        help='lockstep runs, each between two ping-pongs (default 3)')
    rounds = parser.parse_args().rounds
    # Ping-pong before and after each lockstep run: the shared machine drifts, so each
    # run's ceiling is their mean, and the median run is the figure.
    pongs, runs = [pingpong()], []
    for k in range(rounds):
        rate, p50, p99 = lockstep()
        pongs.append(pingpong())
        ceiling = (pongs[-2] + pongs[-1]) / 2
        runs.append((rate / ceiling, rate, ceiling, p50, p99))
        print(f'run {k + 1}: lockstep {rate:6.0f} steps/s, ping-pong {ceiling:6.0f} round '
              f'trips/s (before {pongs[-2]:.0f}, after {pongs[-1]:.0f}): {rate / ceiling:.0%}; '
              f'decision p50 {p50:.3f} ms p99 {p99:.3f} ms', flush=True)
    share, rate, ceiling, p50, p99 = sorted(runs)[len(runs) // 2]
    print(f'median run: lockstep {rate:.0f} steps/s = {share:.0%} of ping-pong '
          f'(target >= 40%); decision latency p50 {p50:.3f} ms p99 {p99:.3f} ms '
          '(target p99 < 0.5 ms)')

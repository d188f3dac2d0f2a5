"""Driver figures against the emulator: scan rate, Twist to servo command, reconnect time.

    source ros2_ws/env.sh && python tests/bench/bench_driver.py
"""

import os
import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist
from sensor_msgs.msg import Range

from fql_sonar.ros.messages import CMD_VEL_QOS, SONAR_QOS, action_to_twist

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / 'tests'))
from helpers import exe  # noqa: E402  (finds installed executables with ament_index)

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(random.randint(60, 101)))
HANGUP_AFTER, HANGUP_FOR = 6.0, 2.0


def main():
    link = Path(tempfile.mkdtemp()) / 'cr6'
    emu = subprocess.Popen([exe('fql_sim', 'emulator'), '--link', str(link),
                            '--hangup-after', str(HANGUP_AFTER), '--hangup-for',
                            str(HANGUP_FOR)], stdout=subprocess.DEVNULL)
    while not link.exists():
        time.sleep(0.05)
    drv = subprocess.Popen([exe('cr6_driver', 'driver'), '--ros-args', '-p', f'port:={link}'],
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    rclpy.init()
    node = rclpy.create_node('bench_driver')
    arrivals, diags = [], []
    node.create_subscription(Range, 'sonar/front', lambda m: arrivals.append(time.monotonic()),
                             SONAR_QOS)
    node.create_subscription(DiagnosticArray, '/diagnostics', diags.append, 10)
    pub = node.create_publisher(Twist, 'cmd_vel', CMD_VEL_QOS)
    start = time.monotonic()
    k = 0
    try:
        while time.monotonic() - start < HANGUP_AFTER + HANGUP_FOR + 6:
            rclpy.spin_once(node, timeout_sec=0.05)
            k += 1
            if k % 10 == 0:  # alternate actions, so every command is a new one
                pub.publish(action_to_twist(k // 10 % 3, 0.1, 0.8))
    finally:
        for p in (drv, emu):
            p.send_signal(2)
            p.wait(10)
        node.destroy_node()
        rclpy.shutdown()
    gaps = [b - a for a, b in zip(arrivals, arrivals[1:], strict=False)]
    before = [t for t in arrivals if t - start < HANGUP_AFTER]
    rate = (len(before) - 1) / (before[-1] - before[0])
    values = {kv.key: kv.value for kv in diags[-1].status[0].values}
    print(f'scan rate held:        {rate:.2f} Hz (emulator sends 10 Hz)')
    print(f'twist to servo write:  {values["twist to servo (ms)"]} ms (last new command)')
    print(f'longest sonar gap:     {max(gaps):.2f} s, for a {HANGUP_FOR:.1f} s unplug '
          f'-> reconnect took {max(gaps) - HANGUP_FOR:.2f} s')


if __name__ == '__main__':
    main()

"""The ceiling of any lockstep loop here: Range out, Twist back, between two processes.

    python tests/bench/pingpong.py pong &   python tests/bench/pingpong.py ping 5
"""

import contextlib
import sys
import time

import rclpy
from geometry_msgs.msg import Twist
from rclpy.executors import ExternalShutdownException
from sensor_msgs.msg import Range

from fql_sonar.ros.messages import CMD_VEL_QOS, SONAR_QOS, make_range


def pong():
    node = rclpy.create_node('pong')
    pub = node.create_publisher(Twist, 'bench/cmd', CMD_VEL_QOS)
    node.create_subscription(Range, 'bench/range', lambda m: pub.publish(Twist()), SONAR_QOS)
    rclpy.spin(node)


def ping(seconds):
    node = rclpy.create_node('ping')
    pub = node.create_publisher(Range, 'bench/range', SONAR_QOS)
    count = [0]

    def send(_=None):
        count[0] += 1
        pub.publish(make_range(node.get_clock().now().to_msg(), 'f', 1.0, 0.02, 2.5))

    node.create_subscription(Twist, 'bench/cmd', send, CMD_VEL_QOS)
    while pub.get_subscription_count() == 0 or node.count_publishers('bench/cmd') == 0:
        rclpy.spin_once(node, timeout_sec=0.05)
    # Best effort may drop the very first messages: resend until the loop runs.
    while count[0] < 10:
        send()
        rclpy.spin_once(node, timeout_sec=0.05)
    start, first = time.monotonic(), count[0]
    while time.monotonic() - start < seconds:
        rclpy.spin_once(node, timeout_sec=0.5)
    print(f'{(count[0] - first) / (time.monotonic() - start):.0f}')


if __name__ == '__main__':
    rclpy.init()
    with contextlib.suppress(KeyboardInterrupt, ExternalShutdownException):
        pong() if sys.argv[1] == 'pong' else ping(float(sys.argv[2]))

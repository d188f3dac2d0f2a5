"""ros2 topic list | echo | hz | pub."""

import math
import sys
import time

import rclpy
from rclpy.qos import (
    QoSProfile,
    ReliabilityPolicy,
)

from fql_sonar.ros.graph import matching_qos, message_class
from ros2lite.graph import command_node, spin, topic_type
from ros2lite.messages import fill, parse_values, to_csv, to_yaml


def add_parser(command):
    p = command('topic', 'Various topic related sub-commands')
    sub = p.add_subparsers(dest='topic_verb', metavar='verb', required=True)

    ls = sub.add_parser('list', help='Output a list of available topics')
    ls.add_argument('-t', '--show-types', action='store_true',
                    help='Additionally show the topic type')
    ls.set_defaults(main=list_main)

    echo = sub.add_parser('echo', help='Output messages from a topic')
    echo.add_argument('topic_name', help="Name of the ROS topic to listen to (e.g. '/chatter')")
    echo.add_argument('message_type', nargs='?',
                      help="Type of the ROS message (e.g. 'std_msgs/msg/String')")
    echo.add_argument('--once', action='store_true', help='Print the first message received '
                      'and then exit')
    echo.add_argument('--csv', action='store_true', help='Output all recursive fields '
                      'separated by commas (e.g. for plotting)')
    echo.add_argument('--truncate-length', '-l', type=int, default=128,
                      help='The length to truncate arrays, bytes, and string to (default: 128)')
    echo.add_argument('--qos-reliability', choices=['reliable', 'best_effort'],
                      help='Quality of service reliability setting (default: that of the '
                      'publishers)')
    echo.add_argument('--qos-durability', choices=['volatile', 'transient_local'],
                      help='Quality of service durability setting (default: that of the '
                      'publishers)')
    echo.set_defaults(main=echo_main)

    hz = sub.add_parser('hz', help='Print the average publishing rate to screen')
    hz.add_argument('topic_name', help="Name of the ROS topic to listen to (e.g. '/chatter')")
    hz.add_argument('--window', '-w', type=int, default=10000,
                    help='window size, in # of messages, for calculating rate (default: 10000)')
    hz.set_defaults(main=hz_main)

    pub = sub.add_parser('pub', help='Publish a message to a topic')
    pub.add_argument('topic_name', help="Name of the ROS topic to publish to (e.g. '/chatter')")
    pub.add_argument('message_type', help="Type of the ROS message (e.g. 'std_msgs/String')")
    pub.add_argument('values', nargs='?', default='{}',
                     help="Values to fill the message with in YAML format (e.g. 'data: Hello "
                     "World'), otherwise the message will be published with default values")
    rate = pub.add_mutually_exclusive_group()
    rate.add_argument('-r', '--rate', type=float, default=1.0,
                      help='Publishing rate in Hz (default: 1)')
    rate.add_argument('-1', '--once', action='store_true', help='Publish one message and exit')
    pub.add_argument('-t', '--times', type=int, default=0,
                     help='Publish this number of times and then exit')
    pub.add_argument('--qos-reliability', choices=['reliable', 'best_effort'],
                     default='reliable', help='Quality of service reliability setting')
    pub.set_defaults(main=pub_main)


def absolute(name):
    return name if name.startswith('/') else '/' + name


def list_main(args):
    with command_node('_ros2cli_topic_list') as node:
        for name, types in sorted(discovered_topics(node)):
            print(f'{name} [{", ".join(types)}]' if args.show_types else name)
    return 0


def discovered_topics(node, settle=0.7, limit=5.0):
    """Topics once another node is known and discovery has gone quiet for `settle` s
    (there is no daemon). Quiet before any other node is seen proves nothing: on a
    loaded machine the first one can take seconds to show."""
    start = changed = time.monotonic()
    seen = []
    while time.monotonic() - start < limit:
        rclpy.spin_once(node, timeout_sec=0.05)
        now = node.get_topic_names_and_types()
        if now != seen:
            seen, changed = now, time.monotonic()
        others = [n for n, _ in node.get_node_names_and_namespaces() if n != node.get_name()]
        if others and time.monotonic() - changed >= settle:
            break
    return seen


def spin_for(node, seconds):
    # Never wait past the deadline: a whole 0.1 s spin capped `pub -r` at 10 Hz.
    deadline = time.monotonic() + seconds
    while rclpy.ok() and (left := deadline - time.monotonic()) > 0:
        rclpy.spin_once(node, timeout_sec=min(0.1, left))


def subscribe(node, topic, type_name, callback, args=None, wait=False):
    """wait: as ros2cli's hz, wait for the topic to appear (saying so once), not fail."""
    type_name = type_name or topic_type(node, topic)
    if type_name is None and wait:
        print(f'WARNING: topic [{topic}] does not appear to be published yet', file=sys.stderr,
              flush=True)
        while type_name is None and rclpy.ok():
            type_name = topic_type(node, topic)
    if type_name is None:
        raise RuntimeError(f'Could not determine the type for the passed topic {topic}')
    # Choose the QoS from the publishers, so wait until discovery shows some: a
    # reliable reader would never hear the best-effort sonar.
    deadline = time.monotonic() + 3.0
    spin(node, until=lambda: node.count_publishers(topic) or time.monotonic() > deadline)
    qos = matching_qos(node.get_publishers_info_by_topic(topic),
                       getattr(args, 'qos_reliability', None),
                       getattr(args, 'qos_durability', None))
    return node.create_subscription(message_class(type_name), topic, callback, qos,
                                    raw=False)


def echo_main(args):
    topic = absolute(args.topic_name)
    received = []

    def show(msg):
        if args.csv:
            print(to_csv(msg, args.truncate_length), flush=True)
        else:
            print(to_yaml(msg, args.truncate_length) + '---', flush=True)
        received.append(True)

    with command_node('_ros2cli_topic_echo') as node:
        subscribe(node, topic, args.message_type, show, args, wait=True)
        spin(node, until=lambda: args.once and received)
    return 0


def hz_main(args):
    topic = absolute(args.topic_name)
    times = []

    def tick(_msg):
        times.append(time.monotonic())
        del times[:-args.window - 1]

    with command_node('_ros2cli_topic_hz') as node:
        subscribe(node, topic, None, tick, wait=True)
        last_print = time.monotonic()
        while rclpy.ok():
            rclpy.spin_once(node, timeout_sec=0.1)
            if time.monotonic() - last_print >= 1.0:
                last_print = time.monotonic()
                report = rate_report(times)
                if report:
                    print(report, flush=True)
    return 0


def rate_report(times):
    """The figures ros2 topic hz prints, from message arrival times."""
    if len(times) < 2:
        return None
    gaps = [b - a for a, b in zip(times, times[1:], strict=False)]
    mean = sum(gaps) / len(gaps)
    std = math.sqrt(sum((g - mean) ** 2 for g in gaps) / len(gaps))
    return (f'average rate: {1.0 / mean:.3f}\n\tmin: {min(gaps):.3f}s max: {max(gaps):.3f}s '
            f'std dev: {std:.5f}s window: {len(gaps) + 1}')


def pub_main(args):
    topic = absolute(args.topic_name)
    cls = message_class(args.message_type)
    msg = fill(cls(), parse_values(args.values))
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy[args.qos_reliability.upper()])
    times = 1 if args.once else args.times
    with command_node('_ros2cli_topic_pub') as node:
        pub = node.create_publisher(cls, topic, qos)
        if times == 1:
            # As ros2cli: a single message waits until someone is listening.
            spin(node, until=lambda: pub.get_subscription_count() > 0)
        print('publisher: beginning loop')
        count = 0
        while rclpy.ok():
            count += 1
            print(f'publishing #{count}: {msg}\n', flush=True)
            pub.publish(msg)
            if times and count >= times:
                spin_for(node, 0.3)  # let a reliable message reach its readers
                break
            spin_for(node, 1.0 / args.rate)
    return 0

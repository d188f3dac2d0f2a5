"""A live view without RViz: the graph's topics on a Foxglove WebSocket server.

    ros2 run fql_sim live_view                   # then in Foxglove: ws://localhost:8765
    ros2 run fql_sim live_view --port 8766 --topics /map /sim/markers /learner/stats

Foxglove (the desktop app, or app.foxglove.dev in a browser) decodes ROS 2 messages as
they are, so this node forwards each topic's CDR bytes with the message definitions the
app needs: `/map` and `/sim/markers` in a 3D panel (display frame `map`), the sonar
Range messages, `/learner/stats` in a Plot panel. It subscribes to a ROS topic only
while a Foxglove client watches it, so with nobody looking it costs the graph nothing,
and forwards at most --max-rate messages a second of each (lockstep training steps
hundreds of times a second).
Needs the extras (foxglove-sdk, rosbags): bash ros2_ws/setup.sh --extras.
"""

import argparse
import queue
import sys
import time

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node

from fql_sonar.ros.graph import matching_qos, message_class

DISCOVERY_S = 0.5  # how often new topics are looked for
HIDDEN = ('/parameter_events', '/rosout')


def extras():
    try:
        import foxglove
        from rosbags.typesys import Stores, get_typestore
    except ImportError:
        raise RuntimeError('live_view needs the extras: bash ros2_ws/setup.sh --extras') from None
    return foxglove, get_typestore(Stores.ROS2_JAZZY)


class LiveView(Node):
    def __init__(self, foxglove, store, topics, port, max_rate):
        super().__init__('live_view')
        self.max_rate = max_rate
        self.foxglove, self.store, self.topics = foxglove, store, topics
        self.channels = {}  # topic -> (foxglove channel, ROS type)
        self.watched = {}  # channel id -> (topic, ROS subscription or None, watchers)
        self.requests = queue.Queue()  # from the server's thread to the executor's
        view = self

        class Listener(foxglove.ServerListener):
            def on_subscribe(self, client, channel):
                view.requests.put((channel.id, +1))

            def on_unsubscribe(self, client, channel):
                view.requests.put((channel.id, -1))

        self.server = foxglove.start_server(name='fql live view', host='127.0.0.1', port=port,
                                            server_listener=Listener())
        self.get_logger().info(f'Foxglove WebSocket server on ws://127.0.0.1:{self.server.port}'
                               ' (open it in Foxglove: Open connection)')
        self.create_timer(DISCOVERY_S, self.discover)
        self.create_timer(0.05, self.serve_requests)

    def discover(self):
        for topic, types in self.get_topic_names_and_types():
            if topic in self.channels or topic in HIDDEN or len(types) != 1:
                continue
            if (self.topics and topic not in self.topics) or not self.count_publishers(topic):
                continue
            if types[0] not in self.store.types:
                self.get_logger().warn(f'{topic}: type {types[0]} unknown, not shown')
                self.channels[topic] = None
                continue
            text, _ = self.store.generate_msgdef(types[0], ros_version=2)
            schema = self.foxglove.Schema(name=types[0], encoding='ros2msg', data=text.encode())
            channel = self.foxglove.Channel(topic, message_encoding='cdr', schema=schema)
            self.channels[topic] = (channel, types[0])
            self.watched[channel.id()] = [topic, None, 0]

    def serve_requests(self):
        while not self.requests.empty():
            channel_id, change = self.requests.get()
            entry = self.watched.get(channel_id)
            if entry is None:
                continue
            topic, sub, watchers = entry
            entry[2] = watchers = max(0, watchers + change)
            if watchers and sub is None:
                channel, type_name = self.channels[topic]
                qos = matching_qos(self.get_publishers_info_by_topic(topic))
                entry[1] = self.create_subscription(message_class(type_name), topic,
                                                    self.forwarder(channel), qos, raw=True)
            elif not watchers and sub is not None:
                self.destroy_subscription(sub)
                entry[1] = None

    def forwarder(self, channel):
        """A callback that forwards at most max_rate messages a second: lockstep training
        runs at hundreds of steps a second, and no eye follows more than a few tens."""
        gap = int(1e9 / self.max_rate) if self.max_rate else 0
        last = [-gap]

        def forward(data):
            now = time.monotonic_ns()
            if now - last[0] >= gap:
                last[0] = now
                channel.log(data, log_time=time.time_ns())
        return forward

    def close(self):
        self.server.stop()


def main(argv=None):
    p = argparse.ArgumentParser(prog='live_view', description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--port', type=int, default=8765, help='WebSocket port (0: any free one)')
    p.add_argument('--topics', nargs='+', help='only these topics (default: all)')
    p.add_argument('--max-rate', type=float, default=30.0,
                   help='messages a second forwarded per topic, at most (0: all of them)')
    args, ros_args = p.parse_known_args(argv)
    try:
        foxglove, store = extras()
    except RuntimeError as err:
        sys.exit(f'live_view: {err}')
    rclpy.init(args=ros_args)
    node = None
    try:
        node = LiveView(foxglove, store, set(args.topics or ()), args.port, args.max_rate)
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError as err:  # the SDK's: a port in use
        sys.exit(f'live_view: port {args.port}: {err}')
    finally:
        if node is not None:
            node.close()
            node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()

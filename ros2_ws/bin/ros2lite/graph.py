"""One short-lived node for a command, and what it can see of the graph."""

import contextlib
import time

import rclpy


@contextlib.contextmanager
def command_node(name):
    rclpy.init()
    node = rclpy.create_node(name, start_parameter_services=False)
    try:
        yield node
    except Exception:
        # Ctrl-C: rclpy's handler shuts the context down, and a spin already past
        # rclpy.ok() fails as it goes on (ExternalShutdownException, or an RCLError that
        # the context is not valid). That is the stop asked for, not the command's error.
        if rclpy.ok():
            raise
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def topic_type(node, topic, timeout=3.0):
    """The one type published on topic, waiting for discovery; None if unseen."""
    deadline = time.monotonic() + timeout
    while True:
        types = dict(node.get_topic_names_and_types()).get(topic)
        if types:
            if len(types) > 1:
                raise RuntimeError(f'Cannot echo topic "{topic}", as it contains more than one '
                                   f'type: [{", ".join(types)}]')
            return types[0]
        if time.monotonic() > deadline:
            return None
        rclpy.spin_once(node, timeout_sec=0.1)


def spin(node, until=lambda: False):
    while rclpy.ok() and not until():
        rclpy.spin_once(node, timeout_sec=0.1)

"""main() for every node: init, clear errors for bad arguments, clean Ctrl-C."""

import sys

import rclpy
from rclpy.executors import ExternalShutdownException


def run(name, make_node, args=None, errors=(ValueError,), on_exit=None):
    """Spin make_node() until Ctrl-C, SIGTERM or node.finished (a Future) is done.

    Bad arguments or parameters print one line and exit with status 2.
    on_exit(node) runs on every exit after the node was made (saving, standing up).
    """
    try:
        rclpy.init(args=args)
    except Exception as err:  # rcl's own parser raises RCLError with the reason
        sys.exit(f'{name}: bad arguments: {err}')
    try:
        node = make_node()
    except errors as err:
        rclpy.try_shutdown()
        print(f'{name}: {err}', file=sys.stderr, flush=True)
        sys.exit(2)
    try:
        finished = getattr(node, 'finished', None)
        if finished is None:
            rclpy.spin(node)
        else:
            rclpy.spin_until_future_complete(node, finished)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:
        # A signal between two waits makes rclpy raise RCLError ("context is not
        # valid") instead of ExternalShutdownException: that is a shutdown too.
        if rclpy.ok():
            raise
    finally:
        if on_exit:
            on_exit(node)
        node.destroy_node()
        rclpy.try_shutdown()

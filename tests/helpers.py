"""Graph-test helpers: node processes, a probe node in this process, waiting."""

import contextlib
import os
import signal
import subprocess
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PARAMS = ROOT / 'params'


def exe(package, name):
    from ament_index_python.packages import get_package_prefix

    return str(Path(get_package_prefix(package)) / 'lib' / package / name)


def wait_for(condition, timeout=20.0, what='condition'):
    """Poll until condition() is truthy; returns its value or fails the test."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f'timed out after {timeout} s waiting for {what}')


class Proc:
    """A node process; its output goes to a file that the test can read."""

    def __init__(self, args, log_path):
        self.log_path = log_path
        self.log = open(log_path, 'w')  # noqa: SIM115
        # cwd: the test's own folder, so relative outputs never land in the repo.
        self.popen = subprocess.Popen(args, stdout=self.log, stderr=subprocess.STDOUT,
                                      env=dict(os.environ), cwd=log_path.parent,
                                      start_new_session=True)

    def output(self):
        return self.log_path.read_text()

    def wait_output(self, text, timeout=20.0):
        return wait_for(lambda: text in self.output(), timeout, f'{text!r} in {self.log_path}')

    def signal(self, sig):
        self.popen.send_signal(sig)

    def wait(self, timeout=30.0):
        return self.popen.wait(timeout)

    def stop(self):
        if self.popen.poll() is None:
            self.popen.send_signal(signal.SIGINT)
            try:
                self.popen.wait(10)
            except subprocess.TimeoutExpired:
                self.popen.kill()
                self.popen.wait()
        self.log.close()


class Probe:
    """An rclpy node in the test process, spun by a background thread."""

    def __init__(self):
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor

        self.context = Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('probe', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _spin(self):
        from rclpy.executors import ExternalShutdownException

        with contextlib.suppress(ExternalShutdownException):
            self.executor.spin()

    def collect(self, msg_type, topic, qos):
        """Subscribe and return the list that incoming messages are appended to."""
        received = []
        self.node.create_subscription(msg_type, topic, received.append, qos)
        return received

    def close(self):
        import rclpy

        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)
        self.thread.join(5)


def answered(cmds, send, every=0.5):
    """send() until cmds grows, again every `every` s: a best-effort scan can be lost
    (most often right after the learner matched). Returns the answer's kind."""
    count = len(cmds)

    def sent_and_answered():
        send()
        deadline = time.monotonic() + every
        while len(cmds) == count and time.monotonic() < deadline:
            time.sleep(0.01)
        return len(cmds) > count

    wait_for(sent_and_answered, what='an answer')
    last = cmds[-1]
    return 'forward' if last.linear.x > 0 else 'turn' if last.angular.z != 0 else 'stop'


def front_rule_table(tmp_path):
    """A table that walks when the front is far and turns left otherwise: its Twist says
    which state the learner saw."""
    import numpy as np

    from fql_policy.qtable import save_q_table
    from fql_sonar.fuzzy import STATE_DIGITS

    q = np.zeros((27, 3))
    front_far = STATE_DIGITS[:, 1] == 2
    q[front_far, 0] = 1.0
    q[~front_far, 1] = 1.0
    table = tmp_path / 'q.yaml'
    save_q_table(table, q, fusion='fql', episodes=1, steps=1)
    return table


async def foxglove_subscribe(ws, frame, channels, wanted=None):
    """A text frame of a Foxglove WebSocket server: subscribe to the channels it
    advertises (those on `wanted` topics, or all), keeping them in channels {id: channel}
    under subscription ids equal to the channel ids."""
    import json

    info = json.loads(frame)
    new = [c for c in info.get('channels', []) if info['op'] == 'advertise'
           and c['id'] not in channels and (wanted is None or c['topic'] in wanted)]
    channels.update({c['id']: c for c in new})
    if new:
        await ws.send(json.dumps({'op': 'subscribe', 'subscriptions': [
            {'id': c['id'], 'channelId': c['id']} for c in new]}))

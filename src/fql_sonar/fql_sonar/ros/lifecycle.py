"""main() for every node: init, clear errors for bad arguments, a clean stop on signals."""

import os
import signal
import sys
import threading

import rclpy
import yaml
from rclpy.signals import SignalHandlerOptions

from fql_sonar.ros.wait_loop import WaitLoop
from fql_sonar.ros_args import params_files

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class StopRequest:
    """SIGINT and SIGTERM ask the spin loop to stop; the context stays valid.

    rclpy's own handlers shut the context down at once, so whatever a node does on
    the way out (save its table, stand the robot up, log) would meet a dead context.
    The signal's byte on a wakeup pipe lets a thread wake the spin loop, even while it
    waits in C.
    """

    def __init__(self):
        self.requested = False
        self._lock = threading.Lock()  # the loop is woken only while it lives
        self._loop = None
        self._read_fd, write_fd = os.pipe()
        os.set_blocking(write_fd, False)
        signal.set_wakeup_fd(write_fd)
        for sig in STOP_SIGNALS:  # also lifts a SIG_IGN inherited from a shell's `&`
            signal.signal(sig, self._on_signal)
        threading.Thread(target=self._relay, daemon=True, name='signal relay').start()

    def _on_signal(self, _sig, _frame):
        self.requested = True

    def wake(self, loop):
        """From now on a signal also wakes this loop (None: none)."""
        with self._lock:
            self._loop = loop

    def _relay(self):
        while os.read(self._read_fd, 1):
            self.requested = True
            with self._lock:
                if self._loop is not None:
                    self._loop.wake()


MAX_PARAMS_BYTES = 1 << 20  # a Q-table file is 3 kB; the largest params file here, 4 kB


def params_file_problem(path):
    """Why rcl must not be given this params file, or None. Read here first: rcl's
    parser takes minutes on a huge file and cannot be stopped meanwhile, and what it
    rejects it reports in two lines, one of them its own log."""
    if not path.is_file():
        return f'params file {path} is not a file' if path.exists() else \
            f'params file {path} does not exist'
    size = path.stat().st_size
    if size > MAX_PARAMS_BYTES:
        return (f'{path} is {size} bytes, more than a parameter file of this project can '
                f'be ({MAX_PARAMS_BYTES}): not read')
    try:
        yaml.safe_load(path.read_bytes())
    except (OSError, yaml.YAMLError) as err:
        return f'cannot read params file {path}: {err}'
    return None


def _refuse(name, message):
    """One line on stderr, exit status 2: what the README promises for bad input."""
    print(f'{name}: ' + ' '.join(str(message).split()), file=sys.stderr, flush=True)
    sys.exit(2)


def run(name, make_node, args=None, errors=(ValueError,), on_exit=None):
    """Spin make_node() until SIGINT, SIGTERM or node.finished (a Future) is done.

    Bad arguments or parameters print one line and exit with status 2.
    on_exit(node) runs on every exit after the node was made (saving, standing up),
    with the node's context still valid.
    """
    for path in params_files(sys.argv if args is None else args):
        problem = params_file_problem(path)
        if problem:
            _refuse(name, problem)
    try:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except Exception as err:  # rcl's own parser raises RCLError with the reason
        _refuse(name, f'bad arguments: {err}')
    stop = StopRequest()
    try:
        node = make_node()
    except errors as err:
        rclpy.try_shutdown()
        _refuse(name, err)
    try:
        spin(node, getattr(node, 'finished', None), stop)
    finally:
        if on_exit:
            on_exit(node)
        node.destroy_node()
        rclpy.try_shutdown()


def spin(node, finished=None, stop=None):
    """Run callbacks until `stop` is requested or `finished` (a Future) is done.

    Not rclpy.spin_until_future_complete: in Jazzy it adds a done-callback to the
    future on every wake, so a node that runs for days grows without bound. The
    future is only ever completed inside a callback, so the loop checks it after each
    one: nothing runs after the callback that finished. Not the events executor: in
    Jazzy its spin_once without a timeout spins a core and never returns, and it has
    open crash reports (rclpy #1644). WaitLoop says why not
    SingleThreadedExecutor.spin_once either.
    """
    loop = WaitLoop(node)
    if stop is not None:
        stop.wake(loop)

    def done():
        return ((stop is not None and stop.requested)
                or (finished is not None and finished.done()))

    try:
        while rclpy.ok() and not done():
            loop.spin_once(done=done)
    finally:
        if stop is not None:
            stop.wake(None)
        loop.close()

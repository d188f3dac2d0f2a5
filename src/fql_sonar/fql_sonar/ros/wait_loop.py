"""The spin loop of every node here: subscriptions served from a lean wait set.

rclpy's executor rebuilds its wait set in Python at every wake, entering and
checking each entity of the node: the QoS event handlers of every publisher and
subscription, six parameter services, clients and timers. That is 110-130 us a
wake, the larger part of a lockstep step in both the sim and the learner.

Here one wait set, refilled in C at each wake, holds the node's subscriptions,
timers, clients and services, and a guard that stop requests trigger. A ready
subscription's message is taken and given to its callback at once. Whatever else
is ready, the executor serves in a drain (it waits with timeout 0 and runs what is
ready). Guard conditions and QoS events are not in the lean set, since taking a
trigger there would hide it from the executor: they wait for the next drain, which
comes at least every DRAIN_S. All callbacks run in this one thread, as under
SingleThreadedExecutor.
"""

import time

from rclpy.executors import SingleThreadedExecutor, TimeoutException
from rclpy.guard_condition import GuardCondition
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy

DRAIN_S = 0.1
LEVEL_KINDS = ('timer', 'client', 'service')  # stay ready until served: safe to see first


class WaitLoop:
    """Callbacks of one node. Its subscriptions' callbacks take the message alone."""

    def __init__(self, node):
        self.node = node
        self.executor = SingleThreadedExecutor(context=node.context)
        self.executor.add_node(node)
        self.guard = GuardCondition(None, None, context=node.context)
        self.wait_set = None
        self.sizes = None
        self.drained = time.monotonic()

    def wake(self):
        """Return from a wait now (thread-safe: a stop request calls it)."""
        self.guard.trigger()

    def close(self):
        self.executor.remove_node(self.node)
        self.executor.shutdown()
        self.guard.destroy()

    def spin_once(self, timeout_s=DRAIN_S, done=lambda: False):
        """Wait up to timeout_s, then run what is ready, but nothing after a callback
        that makes done() true (a learner that has finished takes no further scan)."""
        node = self.node
        subs = tuple(node.subscriptions)  # rclpy's Node yields its entities
        ws = self._fill(subs, tuple(node.timers), tuple(node.clients), tuple(node.services))
        ws.wait(int(timeout_s * 1e9))
        ready = ws.get_ready_entities('subscription')
        if ready:
            for sub in subs:
                if sub.handle.pointer in ready:
                    taken = sub.handle.take_message(sub.msg_type, sub.raw)
                    if taken is not None:
                        sub.callback(taken[0])
                        if done():
                            return
        due = time.monotonic() - self.drained > DRAIN_S
        if due or any(ws.get_ready_entities(kind) for kind in LEVEL_KINDS):
            self.drain(done)

    def drain(self, done=lambda: False):
        """Run every callback the executor finds ready, and the tasks they leave, until
        done() is true.

        A client's response completes its future in one pass and runs the future's
        done-callbacks as a task in the next, so passes go on until one runs nothing.
        """
        ran = True
        while ran and not done():
            ran = False
            try:
                while not done():
                    handler, _, _ = self.executor.wait_for_ready_callbacks(timeout_sec=0)
                    handler()
                    handler.result()  # raises what the callback raised
                    ran = True
            except TimeoutException:
                pass
        self.drained = time.monotonic()

    def _fill(self, subs, timers, clients, services):
        sizes = (len(subs), len(timers), len(clients), len(services))
        if sizes != self.sizes:
            self.sizes = sizes
            self.wait_set = _rclpy.WaitSet(sizes[0], 1, sizes[1], sizes[2], sizes[3], 0,
                                           self.node.context.handle)
        ws = self.wait_set
        ws.clear_entities()
        for sub in subs:
            ws.add_subscription(sub.handle)
        for timer in timers:
            ws.add_timer(timer.handle)
        for client in clients:
            ws.add_client(client.handle)
        for service in services:
            ws.add_service(service.handle)
        ws.add_guard_condition(self.guard.handle)
        return ws

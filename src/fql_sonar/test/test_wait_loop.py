import threading
import time

import pytest

rclpy = pytest.importorskip('rclpy')
from std_msgs.msg import Int32  # noqa: E402
from std_srvs.srv import Trigger  # noqa: E402

from fql_sonar.ros import wait_loop  # noqa: E402


@pytest.fixture
def node():
    rclpy.init()
    node = rclpy.create_node('wait_loop_test')
    yield node
    node.destroy_node()
    rclpy.try_shutdown()


def spin_until(loop, condition, seconds=10.0):
    end = time.monotonic() + seconds
    while not condition() and time.monotonic() < end:
        loop.spin_once(timeout_s=0.05)
    return condition()


def test_subscriptions_are_served_without_the_executor(node, monkeypatch):
    monkeypatch.setattr(wait_loop, 'DRAIN_S', 60.0)
    got = []
    node.create_subscription(Int32, 'wait_loop/a', lambda m: got.append(m.data), 10)
    pub = node.create_publisher(Int32, 'wait_loop/a', 10)
    loop = wait_loop.WaitLoop(node)
    drains = []
    monkeypatch.setattr(loop, 'drain', lambda: drains.append(1))
    end = time.monotonic() + 10
    while pub.get_subscription_count() == 0 and time.monotonic() < end:
        time.sleep(0.01)
    for k in range(5):
        pub.publish(Int32(data=k))
    assert spin_until(loop, lambda: len(got) == 5, 2.0)
    assert got == [0, 1, 2, 3, 4]
    assert drains == []
    loop.close()


def test_a_client_callback_runs_without_waiting_for_the_periodic_drain(node, monkeypatch):
    # A response completes its future in one executor pass and runs the done-callback
    # as a task in the next: one pass per drain held the learner's resets back by
    # DRAIN_S each, half its lockstep speed.
    monkeypatch.setattr(wait_loop, 'DRAIN_S', 60.0)
    node.create_service(Trigger, 'wait_loop/reset',
                        lambda req, res: setattr(res, 'success', True) or res)
    client = node.create_client(Trigger, 'wait_loop/reset')
    loop = wait_loop.WaitLoop(node)
    assert spin_until(loop, client.service_is_ready, 5.0)
    done = []
    client.call_async(Trigger.Request()).add_done_callback(lambda f: done.append(f.result()))
    assert spin_until(loop, lambda: done, 5.0)
    assert done[0].success
    loop.close()


def test_timers_run_and_what_they_raise_comes_out(node):
    ticks = []

    def tick():
        ticks.append(1)
        if len(ticks) == 3:
            raise RuntimeError('third tick')

    node.create_timer(0.01, tick)
    loop = wait_loop.WaitLoop(node)
    with pytest.raises(RuntimeError, match='third tick'):
        spin_until(loop, lambda: False, 5.0)
    assert len(ticks) == 3
    loop.close()


def test_a_subscription_callback_that_raises_stops_the_loop(node):
    def bad(_msg):
        raise ValueError('bad message')

    node.create_subscription(Int32, 'wait_loop/b', bad, 10)
    pub = node.create_publisher(Int32, 'wait_loop/b', 10)
    loop = wait_loop.WaitLoop(node)
    end = time.monotonic() + 10
    while pub.get_subscription_count() == 0 and time.monotonic() < end:
        time.sleep(0.01)
    pub.publish(Int32(data=1))
    with pytest.raises(ValueError, match='bad message'):
        spin_until(loop, lambda: False, 5.0)
    loop.close()


def test_nothing_runs_after_the_callback_that_makes_done_true(node):
    calls = []
    timers = [node.create_timer(0.01, lambda k=k: calls.append(k)) for k in range(2)]
    loop = wait_loop.WaitLoop(node)
    while any(t.time_until_next_call() > 0 for t in timers):  # both due at once
        time.sleep(0.001)
    loop.drain(done=lambda: len(calls) >= 1)
    assert len(calls) == 1
    loop.drain()
    assert len(calls) >= 2  # the other one's turn comes at the next drain
    loop.close()


def test_wake_ends_a_long_wait_from_another_thread(node):
    loop = wait_loop.WaitLoop(node)
    threading.Timer(0.2, loop.wake).start()
    start = time.monotonic()
    loop.spin_once(timeout_s=30.0)
    assert time.monotonic() - start < 10.0
    loop.close()

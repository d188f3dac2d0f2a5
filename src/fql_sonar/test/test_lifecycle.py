import pytest

rclpy = pytest.importorskip('rclpy')


def test_spin_until_finished_leaves_no_callback_per_wake():
    from rclpy.task import Future

    from fql_sonar.ros.lifecycle import spin

    rclpy.init()
    try:
        node = rclpy.create_node('spin_test')
        finished = Future()
        ticks = []  # done-callbacks that the future holds at each wake

        def tick():
            ticks.append(len(finished._callbacks))
            if len(ticks) == 300:
                finished.set_result(True)

        node.create_timer(0.0005, tick)
        spin(node, finished)
        assert len(ticks) == 300 and finished.done()
        # rclpy's spin_until_future_complete adds one done-callback per wake (299 by the
        # last tick): that was the learner's leak. Private, but it is exactly what grew.
        assert max(ticks) <= 1
        node.destroy_node()
    finally:
        rclpy.try_shutdown()

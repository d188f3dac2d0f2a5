from fql_sonar.pose_gate import PoseGate


def gate():
    return PoseGate(max_step_m=0.25, fresh_s=0.5, ahead_s=1.0)


def test_a_pose_within_a_step_is_taken_and_a_teleport_refused():
    g = gate()
    assert g.refusal(1.0, 1.0, 10.0, now=10.0) is None  # the first anchors
    assert g.refusal(1.04, 1.0, 10.1, now=10.1) is None
    assert g.refusal(1.04, 2.0, 10.2, now=10.2) == (
        'it lies 1.000 m from the last pose, further than the robot moves between two '
        'messages (odom_max_step_m 0.25)')
    assert g.last == (1.04, 1.0, 10.1)  # a refused pose anchors nothing
    assert g.refusal(1.08, 1.0, 10.3, now=10.3) is None


def test_a_stamp_ahead_of_the_clock_is_refused():
    g = gate()
    assert g.refusal(0.0, 0.0, 100010.0, now=10.0) == (
        "its stamp 100010.000 s is 100000.000 s ahead of this node's clock (more than 1.0 s)")
    assert g.refusal(0.0, 0.0, 10.9, now=10.0) is None  # within the tolerance


def test_a_source_that_restarted_its_odometry_is_taken_again_after_fresh_s():
    g = gate()
    g.refusal(0.0, 0.0, 10.0, now=10.0)
    assert g.refusal(5.0, 0.0, 10.4, now=10.4) is not None
    assert g.refusal(5.0, 0.0, 10.6, now=10.6) is None  # the anchor is 0.6 s old


def test_a_robot_moved_by_a_reset_anchors_at_its_next_newer_pose():
    g = gate()
    g.refusal(0.0, 0.0, 10.0, now=10.0)
    g.moved(after_stamp=10.0)
    assert g.refusal(0.0, 0.0, 10.0, now=10.1) is None  # a resend of the old pose
    assert g.refusal(3.0, 3.0, 10.2, now=10.2) is None  # the new start
    assert g.refusal(6.0, 3.0, 10.3, now=10.3) is not None  # and it anchors again

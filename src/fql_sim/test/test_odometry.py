import math

import numpy as np
import pytest

from fql_sim.config import WorldConfig
from fql_sim.odometry import Odometry

EXACT = WorldConfig(odom_stride_sd=0.0, odom_turn_sd_deg=0.0, odom_slip_m=0.0)


def test_without_errors_the_pose_is_the_gaits_geometry():
    odo = Odometry(EXACT, seeds=[0])
    odo.reset([0], np.array([[1.0, 2.0]]), np.array([0.0]))
    turn = math.radians(15)
    for forward, turned in [(0.04, 0.0)] * 3 + [(0.0, turn)] * 6 + [(0.04, 0.0)] * 2:
        pose = odo.step(np.array([forward]), np.array([turned]))[0]
    # 12 cm east, a quarter turn left, 8 cm north.
    np.testing.assert_allclose(pose, [1.12, 2.08, math.pi / 2], rtol=0, atol=1e-12)


def test_errors_are_seeded_and_grow_with_distance():
    cfg = WorldConfig()
    runs = []
    for _ in range(2):
        odo = Odometry(cfg, seeds=range(200))
        odo.reset(range(200), np.zeros((200, 2)), np.zeros(200))
        ends = [odo.step(np.full(200, 0.04), np.zeros(200))[:, :2].copy() for _ in range(50)]
        runs.append(ends)
    np.testing.assert_array_equal(runs[0][-1], runs[1][-1])
    true_x = [0.04 * (k + 1) for k in range(50)]
    error = [np.hypot(e[:, 0] - x, e[:, 1]).mean() for e, x in zip(runs[0], true_x, strict=True)]
    assert error[-1] > 5 * error[4] > 0  # 2 m walked, against 20 cm
    # A 5% scale error over 2 m is some 8 cm on average (|N(0, 0.05)| * 2 m).
    assert error[-1] == pytest.approx(0.08, rel=0.3)


def test_a_turn_is_off_by_its_error_and_a_turn_does_not_slip():
    odo = Odometry(WorldConfig(odom_stride_sd=0.0, odom_slip_m=0.0), seeds=range(500))
    odo.reset(range(500), np.zeros((500, 2)), np.zeros(500))
    poses = odo.step(np.zeros(500), np.full(500, 0.5))
    assert (poses[:, :2] == 0).all()
    assert np.degrees(poses[:, 2] - 0.5).std() == pytest.approx(2.0, rel=0.15)


def test_a_slipping_body_goes_where_its_pushes_and_the_errors_say():
    from fql_sim.odometry import Slip

    exact = Slip(EXACT, np.random.default_rng(0))
    assert exact(0.02, 0.0) == (0.02, 0.0) and exact(0.0, 0.1) == (0.0, 0.1)
    slips = [Slip(WorldConfig(motion='continuous', turn_deg=15.0), np.random.default_rng(k))
             for k in range(400)]
    walked = np.array([s(0.04, 0.0)[0] for s in slips])
    turned = np.array([s(0.0, math.radians(7.5))[1] for s in slips])
    # A whole stride: 5% scale and 5 mm slip, about 5.4 mm; half a turn: 1 degree.
    assert walked.mean() == pytest.approx(0.04, abs=0.001)
    assert walked.std() == pytest.approx(math.hypot(0.04 * 0.05, 0.005), rel=0.15)
    assert np.degrees(turned - math.radians(7.5)).std() == pytest.approx(1.0, rel=0.15)


def test_the_errors_are_the_generators_normals_drawn_one_by_one():
    """Odometry draws its normals a block at a time: the same numbers, in the same order,
    as a draw a robot a step and one an episode, across a block's end and resets."""
    cfg = WorldConfig()
    odo = Odometry(cfg, seeds=[4, 9])
    rngs = [np.random.default_rng([s, 0x0D0]) for s in (4, 9)]
    turn_sd = math.radians(cfg.odom_turn_sd_deg)
    theta = np.zeros(2)
    for step in range(300):  # 900 normals a robot: past three blocks
        if step % 37 == 0:
            odo.reset([1], np.zeros((1, 2)), np.zeros(1))
            scale = 1.0 + rngs[1].normal(0.0, cfg.odom_stride_sd)
            assert odo.scale[1] == scale
            theta[1] = 0.0
        before = odo.poses.copy()
        pose = odo.step(np.zeros(2), np.full(2, 0.25))
        for n in range(2):
            expected = theta[n] + 0.25 + rngs[n].normal(0.0, 1.0, 3)[0] * turn_sd
            theta[n] = np.mod(expected, 2 * np.pi)
            assert pose[n, 2] == theta[n] and (pose[n, :2] == before[n, :2]).all()

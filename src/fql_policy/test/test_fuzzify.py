import numpy as np
import pytest

from fql_policy.fuzzify import Fuzzifier, PosePhi, distinct_phi, phi
from fql_sim.batched import BatchedGridWorld
from fql_sim.config import WorldConfig
from fql_sonar.fuzzy import activations, normalise
from fql_sonar.ranges import to_centimetres


def reference(obs, lo=0.02, hi=2.5, threshold=1e-3):
    """phi as numpy wrote it before the kernels: eqs. 5-7 of fql_sonar.fuzzy."""
    act = normalise(activations(to_centimetres(obs, lo, hi)))
    act[(act < threshold) & (act < act.max(axis=-1, keepdims=True))] = 0.0
    return normalise(act)


def scans(n, seed=0):
    rng = np.random.default_rng(seed)
    x = rng.uniform(-0.1, 3.0, size=(n, 3))
    x[rng.random(x.shape) < 0.05] = np.inf
    x[rng.random(x.shape) < 0.02] = -np.inf
    return x


def test_kernel_has_the_reference_bits():
    x = scans(50_000)
    assert np.array_equal(phi(x), reference(x))
    # Every centimetre, and the set edges (25, 100, 150, 225 cm) where memberships jump.
    cm = np.arange(0.0, 2.6, 0.005)
    grid = np.stack(np.meshgrid(cm, cm[::7], cm[::11]), axis=-1).reshape(-1, 3)
    assert np.array_equal(phi(grid), reference(grid))


def test_shapes_thresholds_and_per_sensor_limits():
    x = scans(500, seed=1)
    assert np.array_equal(phi(x[0]), reference(x[0]))
    assert phi(x.reshape(10, 50, 3)).shape == (10, 50, 27)
    lo, hi = np.array([0.02, 0.05, 0.3]), np.array([2.5, 2.0, 4.0])
    assert np.array_equal(phi(x, lo, hi), reference(x, lo, hi))
    assert np.array_equal(phi(x, threshold=0.2), reference(x, threshold=0.2))
    assert np.array_equal(Fuzzifier()(x[3]), reference(x[3]))


@pytest.mark.parametrize('lo, hi', [(-0.1, 2.5), (0.5, 0.5), (0.0, np.inf),
                                    (np.array([0.0, 3.0, 0.0]), 2.5)])
def test_bad_limits_are_refused(lo, hi):
    with pytest.raises(ValueError, match='range'):
        phi(np.ones(3), lo, hi)


def test_nan_reading_is_refused_anywhere_in_a_batch():
    x = scans(20)
    x[13, 1] = np.nan
    with pytest.raises(ValueError, match='NaN'):
        phi(x)


def test_pose_phi_is_phi_of_what_the_world_reads():
    world = BatchedGridWorld(WorldConfig(steps_per_episode=30), range(8))
    by_pose = PosePhi(world)
    obs = world.reset()
    actions = np.random.default_rng(0).choice(3, p=[0.6, 0.2, 0.2], size=(200, 8))
    for a in actions:  # resets and collisions included: obs is what the next action sees
        assert np.array_equal(by_pose(world.rows(slice(None))), phi(obs))
        obs = world.step(a)[0]
    assert 0 < by_pose.known.sum() < 8 * 200  # poses came back: each was taken once


def test_distinct_phi_has_phis_bits_and_one_row_per_scan():
    rng = np.random.default_rng(4)
    readings = np.append(rng.uniform(0.0, 2.6, size=40), [np.inf, -np.inf, 0.0, 2.5])
    x = rng.choice(readings, size=(5000, 3))  # scans that repeat, as a grid world's do
    table, index = distinct_phi(x, 0.02, 2.5)
    assert np.array_equal(table[index], phi(x, 0.02, 2.5))
    assert len(table) == len({tuple(row) for row in x})
    x[77, 2] = np.nan
    with pytest.raises(ValueError, match='NaN'):
        distinct_phi(x, 0.02, 2.5)


def test_distinct_phi_refuses_more_readings_than_its_keys_hold():
    x = np.random.default_rng(5).uniform(0.1, 2.0, size=(700_000, 3))  # 2.1M distinct
    with pytest.raises(ValueError, match='too many to key by scan'):
        distinct_phi(x, 0.02, 2.5)

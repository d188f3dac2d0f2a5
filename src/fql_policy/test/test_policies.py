import numpy as np

from fql_policy.policies import CommitTurns, committed
from fql_sonar import Action

F, L, R = Action.FORWARD, Action.TURN_LEFT, Action.TURN_RIGHT


def test_a_turn_never_reverses_the_last_one_without_a_forward_step_between():
    commit = CommitTurns()
    wanted = [L, R, R, F, R, L, L, F, F, L]
    got = [int(commit([a])[0]) for a in wanted]
    assert got == [L, L, L, F, R, R, R, F, F, L]


def test_each_robot_of_a_batch_commits_on_its_own_and_reset_forgets():
    commit = CommitTurns()
    assert commit([L, R, F]).tolist() == [L, R, F]
    assert commit([R, L, R]).tolist() == [L, R, R]
    commit.reset()
    assert commit([R, L, R]).tolist() == [R, L, R]


def test_committed_wraps_a_policy_with_state_of_its_own():
    turns = iter([[L], [R], [R]])
    policy = committed(lambda phi, rng: np.array(next(turns)))
    assert [int(policy(None, None)[0]) for _ in range(3)] == [L, L, L]
    fresh = committed(lambda phi, rng: np.array([R]))
    assert fresh(None, None).tolist() == [R]

import math

import numpy as np
import pytest

from fql_policy.agent import AgentConfig
from fql_policy.online import Event, OnlineConfig, OnlineLearner
from fql_sonar import Action
from fql_sonar.fuzzy import STATE_CODES
from fql_sonar.reward import RewardConfig

FAR = [2.5, 2.5, 2.5]  # state 222, one-hot
S222 = STATE_CODES.index('222')
LIMITS = (0.02, 2.5)


def learner(q=None, **kw):
    cfg = OnlineConfig(agent=AgentConfig('fql', alpha0=0.05, epsilon0=0.0), **kw)
    return OnlineLearner(cfg, q=q, seed=0)


def scan(lrn, ranges, can_reset=True):
    return lrn.on_scan(ranges, *LIMITS, can_reset)


def test_a_scan_closes_the_previous_step_with_eq_4():
    lrn = learner()
    assert scan(lrn, FAR) == (Action.FORWARD, 'step')
    assert lrn.agent.q.sum() == 0.0  # nothing to learn from yet
    scan(lrn, FAR)
    # r = 20 (all far, forward); target = 20 + 0.9 * 0; alpha(t=0) = 0.05
    assert lrn.agent.q[S222, Action.FORWARD] == pytest.approx(1.0)
    assert lrn.episode.reward == 20.0 and lrn.episode.steps == 1


def test_turns_pay_the_turn_cost():
    q = np.zeros((27, 3))
    q[S222, Action.TURN_LEFT] = 1.0
    lrn = learner(q=q)
    assert scan(lrn, FAR).action == Action.TURN_LEFT
    scan(lrn, FAR)
    assert lrn.episode.reward == 18.0


def test_collision_is_terminal_and_asks_for_a_reset():
    lrn = learner()
    scan(lrn, FAR)
    decision = scan(lrn, [2.5, -math.inf, 2.5])  # too close: contact
    assert decision == (None, 'collision')
    # terminal: target = -100, no bootstrap
    assert lrn.agent.q[S222, Action.FORWARD] == pytest.approx(0.05 * -100.0)
    (episode,) = lrn.finished
    assert (episode.collision, episode.steps, episode.reward) == (True, 1, -100.0)
    # After the reset, a fresh episode; forward in 222 has learned its lesson.
    assert scan(lrn, FAR) == (Action.TURN_LEFT, 'step')
    assert lrn.episode.steps == 0


def test_truncation_bootstraps_and_ends_the_episode():
    q = np.zeros((27, 3))
    q[S222, Action.FORWARD] = 10.0
    lrn = learner(q=q, steps_per_episode=2)
    scan(lrn, FAR)
    scan(lrn, FAR)
    assert scan(lrn, FAR) == (None, 'truncated')
    assert lrn.finished[0].collision is False and lrn.finished[0].steps == 2


def test_without_reset_truncation_goes_on_acting():
    lrn = learner(steps_per_episode=1)
    scan(lrn, FAR, can_reset=False)
    assert scan(lrn, FAR, can_reset=False) == (Action.FORWARD, 'truncated')
    assert len(lrn.finished) == 1


def test_without_reset_a_collision_turns_away_until_clear_without_learning():
    lrn = learner()
    scan(lrn, FAR, can_reset=False)
    assert scan(lrn, [0.5, 0.0, 2.0], can_reset=False) == (Action.TURN_RIGHT, 'collision')
    q = lrn.agent.q.copy()
    assert scan(lrn, [2.0, 0.1, 0.5], can_reset=False) == (Action.TURN_LEFT, 'recovering')
    assert scan(lrn, [0.1, 2.0, 2.0], can_reset=False) == (Action.TURN_RIGHT, 'recovering')
    np.testing.assert_array_equal(lrn.agent.q, q)
    assert scan(lrn, FAR, can_reset=False).event == Event.STEP
    assert lrn.episode.steps == 0 and len(lrn.finished) == 1


def test_nan_stops_and_the_next_scan_learns_nothing():
    lrn = learner()
    scan(lrn, FAR)
    assert scan(lrn, [2.5, math.nan, 2.5]) == (None, 'invalid')
    assert scan(lrn, FAR).event == Event.STEP
    assert lrn.agent.q.sum() == 0.0 and lrn.episode.steps == 0


def test_interrupt_drops_the_open_step():
    lrn = learner()
    scan(lrn, FAR)
    lrn.interrupt()
    scan(lrn, FAR)
    assert lrn.agent.q.sum() == 0.0


def test_no_learning_leaves_the_table_alone():
    q = np.random.default_rng(0).normal(size=(27, 3))
    lrn = OnlineLearner(OnlineConfig(learning=False), q=q.copy())
    for ranges in ([0.6, 1.2, 2.0], [1.0, 0.3, 0.2], FAR):
        lrn.on_scan(ranges, *LIMITS, True)
    np.testing.assert_array_equal(lrn.agent.q, q)
    assert lrn.steps == 2


def test_fuzzy_reward_off_is_zero_per_step():
    lrn = learner(reward=RewardConfig(fuzzy=False))
    scan(lrn, FAR)
    scan(lrn, FAR)
    assert lrn.episode.reward == 0.0


def test_stats_over_recent_episodes():
    lrn = learner()
    assert math.isnan(lrn.stats()[1])
    scan(lrn, FAR)
    scan(lrn, [2.5, 0.0, 2.5])
    assert lrn.stats() == (1, -100.0, 1.0, 1.0)


def test_bad_config_is_refused():
    with pytest.raises(ValueError, match='collision_distance'):
        OnlineConfig(collision_distance=0.5, clear_distance=0.2)


def test_a_threshold_above_every_state_keeps_the_dominant_one():
    from fql_policy.fuzzify import phi

    ranges = [0.6, 0.6, 0.6]  # near and middle alike on every side: 8 states at 0.22 or less
    full = phi(ranges, threshold=0.0)
    assert full.max() < 0.5
    out = phi(ranges, threshold=0.5)
    expected = np.zeros(27)
    expected[full.argmax()] = 1.0
    assert out.tolist() == expected.tolist()
    assert phi(ranges, threshold=1e-3).tolist() == pytest.approx(full.tolist(), abs=2e-3)


def test_episode_bookkeeping_stays_bounded():
    from fql_policy.online import STATS_WINDOW

    lrn = OnlineLearner(OnlineConfig(steps_per_episode=1), seed=0)
    for _ in range(3 * STATS_WINDOW):
        lrn.on_scan([2.0, 2.0, 2.0], 0.02, 2.5, can_reset=False)
    assert lrn.episodes > 2 * STATS_WINDOW and len(lrn.finished) == STATS_WINDOW


def test_running_a_table_with_committed_turns_does_not_dither():
    near_left, near_right = [0.3, 2.5, 2.5], [2.5, 2.5, 0.3]  # states 022, 220
    q = np.zeros((27, 3))
    q[STATE_CODES.index('022'), Action.TURN_RIGHT] = 1.0
    q[STATE_CODES.index('220'), Action.TURN_LEFT] = 1.0
    q[S222, Action.FORWARD] = 1.0
    scans = [near_left, near_right, near_left, FAR, near_right]
    plain = learner(q=q, learning=False)
    assert [scan(plain, s).action for s in scans] == [
        Action.TURN_RIGHT, Action.TURN_LEFT, Action.TURN_RIGHT, Action.FORWARD,
        Action.TURN_LEFT]
    firm = learner(q=q, learning=False, commit_turns=True)
    assert [scan(firm, s).action for s in scans] == [
        Action.TURN_RIGHT, Action.TURN_RIGHT, Action.TURN_RIGHT, Action.FORWARD,
        Action.TURN_LEFT]
    learning = learner(q=q, commit_turns=True)  # learning acts as it learns: no commitment
    assert [scan(learning, s).action for s in scans[:2]] == [Action.TURN_RIGHT,
                                                             Action.TURN_LEFT]


def test_a_contact_is_what_the_sonars_read_now_not_what_is_remembered():
    lrn = learner(q=np.tile([1.0, 0.0, 0.0], (27, 1)), learning=False)
    assert lrn.on_scan(FAR, *LIMITS, False).event == Event.STEP
    remembered = [0.01, 2.5, 2.5]  # a remembered echo that odometry drift put inside the body
    assert lrn.on_scan(remembered, *LIMITS, False, live_m=FAR).event == Event.STEP
    assert lrn.contacts == 0
    assert lrn.on_scan(remembered, *LIMITS, False, live_m=remembered).event == Event.COLLISION
    assert lrn.contacts == 1


def test_the_least_reading_a_range_message_carries_is_not_a_contact():
    lrn = learner(q=np.tile([1.0, 0.0, 0.0], (27, 1)), learning=False)
    least = float(np.float32(0.02))  # 2 cm through sensor_msgs/Range: 0.0199999995
    assert least < 0.02
    assert lrn.on_scan([2.5, least, 2.5], *LIMITS, False).event == Event.STEP
    assert lrn.on_scan([2.5, 0.019, 2.5], *LIMITS, False).event == Event.COLLISION


def test_recovery_goes_on_at_the_clear_distance_as_a_range_message_carries_it():
    lrn = learner(q=np.tile([1.0, 0.0, 0.0], (27, 1)), learning=False)
    assert lrn.on_scan([2.5, 0.0, 2.5], *LIMITS, False).event == Event.COLLISION
    clear = float(np.float32(0.15))  # 0.150000006: not above 15 cm
    assert clear > 0.15
    assert lrn.on_scan([2.5, clear, 2.5], *LIMITS, False).event == Event.RECOVERING
    assert lrn.on_scan([2.5, 0.16, 2.5], *LIMITS, False).event == Event.STEP


def test_the_new_cell_reward_pays_each_stride_onto_ground_the_episode_has_not_been_on():
    forward = np.tile([1.0, 0.0, 0.0], (27, 1))
    walk = [(0, 0), (0, 1), (0, 1), (0, 2), (0, 1)]  # start, new, stood, new, back

    def episode_reward(pay):
        lrn = learner(q=forward, reward=RewardConfig(new_cell_reward=pay))
        for cell in walk:
            assert lrn.on_scan(FAR, *LIMITS, True, cell=cell).action == Action.FORWARD
        return lrn.episode.reward

    assert episode_reward(5.0) - episode_reward(0.0) == pytest.approx(2 * 5.0, abs=1e-9)

import numpy as np
import pytest

from fql_policy.agent import Agent, AgentConfig, Choice, probe
from fql_policy.fuzzify import phi as fuzzify
from fql_policy.policies import greedy
from fql_sonar.fuzzy import STATE_CODES

S = {code: i for i, code in enumerate(STATE_CODES)}


def one_hot(code):
    p = np.zeros(27)
    p[S[code]] = 1.0
    return p


def two_states(a, b, wa):
    p = np.zeros(27)
    p[S[a]], p[S[b]] = wa, 1.0 - wa
    return p


def agent(fusion, **kw):
    return Agent(AgentConfig(fusion=fusion, alpha0=0.5, epsilon0=0.0, gamma=0.9, **kw), seed=0)


def test_paper_fusion_picks_max_of_activation_times_q():
    a = agent('paper')
    a.q[S['202']] = [-10.0, 4.0, 1.0]
    a.q[S['212']] = [6.0, 0.0, 0.0]
    assert a.act(two_states('202', '212', 0.7)).action == 1  # 0.7 * 4 = 2.8 > 0.3 * 6
    assert a.act(two_states('202', '212', 0.3)).action == 0  # 0.7 * 6 = 4.2 > 1.2


def test_paper_update_moves_every_active_state():
    a = agent('paper')
    a.q[S['222']] = [10.0, 2.0, 0.0]
    a.q[S['202'], 0] = 1.0
    delta = a.update(two_states('202', '212', 0.6), Choice(0), 5.0, one_hot('222'), False)
    # target = 5 + 0.9 * 10 = 14; alpha(t=0) = 0.5
    assert a.q[S['202'], 0] == pytest.approx(1.0 + 0.5 * 13.0)
    assert a.q[S['212'], 0] == pytest.approx(0.5 * 14.0)
    np.testing.assert_allclose(delta, [13.0, 14.0])


def test_terminal_does_not_bootstrap_but_truncation_does():
    for terminated, expected in ((True, 0.5 * -100.0), (False, 0.5 * (-100.0 + 0.9 * 10.0))):
        a = agent('crisp')
        a.q[S['222'], 2] = 10.0
        a.update(one_hot('000'), Choice(0), -100.0, one_hot('222'), terminated)
        assert a.q[S['000'], 0] == pytest.approx(expected)


def test_fql_update_hand_computed():
    a = agent('fql')
    a.q[S['202']] = [1.0, 3.0, 0.0]  # local greedy action: turn left
    a.q[S['212']] = [2.0, 0.0, 0.0]  # local greedy action: forward
    a.q[S['222']] = [10.0, 0.0, 0.0]
    phi = two_states('202', '212', 0.7)
    choice = a.act(phi)
    assert choice.action == 1  # vote: left 0.7, forward 0.3
    assert choice.local[S['202']] == 1 and choice.local[S['212']] == 0
    a.update(phi, choice, 2.0, two_states('222', '212', 0.5), False)
    q_x = 0.7 * 3.0 + 0.3 * 2.0  # 2.7
    v_next = 0.5 * 10.0 + 0.5 * 2.0  # 6.0
    delta = 2.0 + 0.9 * v_next - q_x  # 4.7
    assert a.q[S['202'], 1] == pytest.approx(3.0 + 0.5 * delta * 0.7)
    assert a.q[S['212'], 0] == pytest.approx(2.0 + 0.5 * delta * 0.3)
    assert a.q[S['202'], 0] == 1.0  # not the local action: untouched


def test_crisp_uses_the_dominant_state_only():
    a = agent('crisp')
    a.update(two_states('202', '212', 0.6), Choice(2), 4.0, one_hot('222'), False)
    assert a.q[S['202'], 2] == pytest.approx(2.0)
    assert a.q[S['212']].tolist() == [0.0, 0.0, 0.0]


def test_fusions_reduce_to_tabular_q_learning_at_the_set_centres():
    # Readings at 0, 125 and 250 cm give one-hot activations.
    centres = [0.0, 1.25, 2.5]
    rng = np.random.default_rng(3)
    scans = [fuzzify(np.array([centres[i] for i in rng.integers(3, size=3)])) for _ in range(60)]
    assert all(np.count_nonzero(p) == 1 for p in scans)
    tabular = np.zeros((27, 3))
    agents = [agent(v) for v in ('paper', 'fql', 'crisp')]
    for k, (p, p_next) in enumerate(zip(scans, scans[1:], strict=False)):
        s, s_next = p.argmax(), p_next.argmax()
        a_t = int(np.argmax(tabular[s]))
        r, term = float(rng.normal()), k % 7 == 6
        target = r if term else r + 0.9 * tabular[s_next].max()
        tabular[s, a_t] += 0.5 / (0.01 * k + 1) * (target - tabular[s, a_t])
        for ag in agents:
            choice = ag.act(p)
            assert choice.action == a_t
            ag.update(p, choice, r, p_next, term)
    for ag in agents:
        np.testing.assert_allclose(ag.q, tabular, rtol=1e-12, atol=1e-12)


def test_schedules_eq_8_and_their_clock():
    a = Agent(AgentConfig('crisp', alpha0=0.05, epsilon0=0.02, clock='episode'))
    b = Agent(AgentConfig('crisp', alpha0=0.05, epsilon0=0.02, clock='total'))
    for ag in (a, b):
        for _ in range(100):
            ag.update(one_hot('222'), Choice(0), 1.0, one_hot('222'), False)
        ag.begin_episode()
    assert (a.alpha, a.epsilon) == (0.05, 0.02)
    assert b.alpha == pytest.approx(0.025) and b.epsilon == pytest.approx(0.01)


def test_epsilon_greedy_is_seeded():
    def actions(seed):
        ag = Agent(AgentConfig(epsilon0=0.5), seed=seed)
        return [ag.act(one_hot('222')).action for _ in range(200)]

    assert actions(1) == actions(1)
    assert actions(1) != actions(2)
    share = np.mean(np.array(actions(1)) != 0)
    assert 0.2 < share < 0.45  # half explore, two thirds of those pick another action


@pytest.mark.parametrize('fusion', ['paper', 'fql', 'crisp', 'paper_probe'])
def test_policies_greedy_over_many_scans_equals_agent_act(fusion):
    rng = np.random.default_rng(0)
    ag = Agent(AgentConfig(fusion=fusion), q=rng.normal(size=(27, 3)))
    scans = fuzzify(rng.uniform(0, 2.5, size=(300, 3)))
    expected = [ag.act(p, explore=False).action for p in scans]
    assert greedy(ag.q, fusion, scans).tolist() == expected


def test_probe_learns_from_peeked_steps_without_moving():
    class FakeWorld:
        peeks = []

        def peek(self, action):
            self.peeks.append(action)
            return np.array([2.5, 2.5, 2.5]), 20.0, False

    a = agent('paper_probe')
    a.q[S['222']] = [4.0, 0.0, 0.0]
    world = FakeWorld()
    probe(a, two_states('202', '212', 0.6), world, fuzzify)
    assert world.peeks == [0, 0]
    target = 20.0 + 0.9 * 4.0
    assert a.q[S['202'], 0] == pytest.approx(0.5 * target)
    assert a.q[S['212'], 0] == pytest.approx(0.5 * target)


def test_bad_config_and_table_are_refused():
    with pytest.raises(ValueError, match='fusion must be one of'):
        AgentConfig(fusion='sarsa')
    with pytest.raises(ValueError, match='gamma'):
        AgentConfig(gamma=1.5)
    with pytest.raises(ValueError, match='27x3'):
        Agent(q=np.zeros((27, 2)))


def test_nan_scan_is_refused():
    with pytest.raises(ValueError, match='NaN'):
        fuzzify(np.array([1.0, np.nan, 1.0]))

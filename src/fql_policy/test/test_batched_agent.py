import numpy as np
import pytest

from fql_policy.agent import Agent, AgentConfig, BatchedAgent
from fql_policy.fuzzify import phi as fuzzify
from fql_policy.runs import Curves, compiled_grid, learn, learn_compiled, learn_stepped, quiet
from fql_sim.batched import BatchedGridWorld
from fql_sim.config import WorldConfig
from fql_sonar.reward import PAPER_REWARD, RewardConfig


@pytest.mark.parametrize('fusion', ['paper', 'fql', 'crisp'])
def test_batch_equals_single_agents_without_exploration(fusion):
    cfg = AgentConfig(fusion, alpha0=0.3, epsilon0=0.0)
    n = 4
    batch = BatchedAgent(cfg, n)
    singles = [Agent(cfg) for _ in range(n)]
    rng = np.random.default_rng(0)
    for _ in range(300):
        p = fuzzify(rng.uniform(0, 2.6, size=(n, 3)))
        p_next = fuzzify(rng.uniform(0, 2.6, size=(n, 3)))
        reward, term = rng.normal(size=n), rng.random(n) < 0.1
        actions, local = batch.act(p)
        for k, agent in enumerate(singles):
            choice = agent.act(p[k])
            assert choice.action == actions[k]
            agent.update(p[k], choice, reward[k], p_next[k], term[k])
            if term[k]:
                agent.begin_episode()
        batch.update(p, actions, local, reward, p_next, term)
        batch.begin_episodes(term)
    for k, agent in enumerate(singles):
        np.testing.assert_allclose(batch.q[k], agent.q, rtol=1e-12, atol=1e-12)


def test_exploration_rate_follows_epsilon():
    batch = BatchedAgent(AgentConfig('crisp', epsilon0=0.6), 4000, seed=1)
    batch.q[:, :, 0] = 1.0  # greedy: forward
    actions, _ = batch.act(fuzzify(np.full((4000, 3), 2.5)))
    assert np.mean(actions != 0) == pytest.approx(0.6 * 2 / 3, abs=0.03)


def test_learn_refuses_the_probe_fusion():
    with pytest.raises(ValueError, match='learn_probe_one'):
        learn(WorldConfig(), AgentConfig('paper_probe'), [0], 1, lambda *_: None)


@pytest.mark.parametrize(('world', 'agent'), [
    (WorldConfig(), AgentConfig()),
    (WorldConfig(reward=PAPER_REWARD), AgentConfig('paper', alpha0=0.05)),
    (WorldConfig(steps_per_episode=40), AgentConfig('crisp', clock='total')),
    (WorldConfig(reward=RewardConfig(fuzzy=False), turn_deg=30.0), AgentConfig(epsilon0=0.0)),
])
def test_compiled_learning_gives_the_stepped_loops_numbers(world, agent):
    assert compiled_grid(world)
    runs = []
    for loop in (learn_stepped, learn_compiled):
        agents, curves = BatchedAgent(agent, 3, 11), Curves(3, 40)
        loop(BatchedGridWorld(world, [5, 6, 7]), agents, curves, quiet,
             *([None] if loop is learn_stepped else []))
        runs.append((curves.out, agents.q))
    (stepped, q_stepped), (compiled, q_compiled) = runs
    assert np.array_equal(q_stepped, q_compiled) and q_stepped.any()
    for metric in stepped:
        assert np.array_equal(stepped[metric], compiled[metric])


def test_compiled_learning_only_where_a_pose_reads_the_same():
    assert not compiled_grid(WorldConfig(noise_m=0.01))
    assert not compiled_grid(WorldConfig(motion='continuous'))
    assert not compiled_grid(WorldConfig(contact_loss=0.5))


def test_learn_pays_the_new_cell_reward_for_each_new_cell_walked_onto():
    # No learning and no exploration: the same walks with and without the pay.
    agent = AgentConfig('fql', alpha0=0.0, epsilon0=0.0)

    def curves(pay):
        world = WorldConfig(steps_per_episode=50, reward=RewardConfig(new_cell_reward=pay))
        assert compiled_grid(world) == (pay == 0)
        return learn(world, agent, [0, 1], 3, lambda *_: None)[0]

    plain, paid = curves(0.0), curves(7.0)
    np.testing.assert_array_equal(plain['forward'], paid['forward'])
    cells = (paid['reward'] - plain['reward']) / 7.0
    np.testing.assert_allclose(cells, np.rint(cells), atol=1e-9)
    strides = plain['forward'] * plain['steps']
    assert cells.sum() > 0
    assert (cells <= strides + 1e-9).all() and (cells[strides == 0] == 0).all()

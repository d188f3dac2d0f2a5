"""The Gymnasium environment: the checker, and the project's agent through its API."""

from pathlib import Path

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from fql_policy.agent import Agent, AgentConfig
from fql_policy.fuzzify import Fuzzifier
from fql_sim.gym_env import ENV_ID, HexapodEnv
from fql_sim.world import GridWorld

MODELS = [{}, {'sonar_preset': 'hc_sr04', 'motion': 'continuous'}]


@pytest.mark.parametrize('model', [*MODELS, {'world': 'shapes', 'sonar_box': True}],
                         ids=['ideal-grid', 'hc_sr04-continuous', 'shapes'])
def test_the_gymnasium_checker_passes(model):
    check_env(HexapodEnv(**model), skip_render_check=True)


def test_the_shape_world_through_gymnasium_is_seeded_and_refuses_an_unknown_world():
    def walk(seed):
        env = gymnasium.make(ENV_ID, world='shapes', map_family='pillars', steps_per_episode=40)
        out = [env.reset(seed=seed)[0]]
        out += [env.step(k % 3)[0] for k in range(40)]
        return np.array(out)

    assert np.array_equal(walk(5), walk(5)) and not np.array_equal(walk(5), walk(6))
    assert HexapodEnv(world='shapes').config.cell_m == 0.15
    with pytest.raises(ValueError, match='world must be grid or shapes'):
        HexapodEnv(world='cells')


def test_a_calibration_of_ones_own_is_the_shape_worlds_robot(tmp_path):
    import yaml

    from cr6_driver.kinematics import default_calibration

    doc = yaml.safe_load(Path(default_calibration()).read_text())
    doc['sonar_mounts']['front']['x'] = 0.15
    mine = tmp_path / 'mine.yaml'
    mine.write_text(yaml.safe_dump(doc))
    env = HexapodEnv(world='shapes', calibration=str(mine))
    env.reset(seed=1)
    assert env.world.batch.mounts[1, 0] == 0.15
    with pytest.raises(ValueError, match='cannot read calibration'):
        HexapodEnv(world='shapes', calibration=str(tmp_path / 'none.yaml'))
    with pytest.raises(ValueError, match="give world='shapes'"):
        HexapodEnv(calibration=str(mine))


def test_a_sonar_box_file_narrows_what_each_episode_draws(tmp_path):
    box = tmp_path / 'box.yaml'
    box.write_text('dropout: {low: 0.0, high: 0.02, why: measured}\n'
                   'contact_loss: {low: 0.5, high: 0.5, why: measured}\n')
    env = HexapodEnv(world='shapes', sonar_box=str(box))
    drawn = []
    for seed in range(6):
        env.reset(seed=seed)
        drawn.append((env.world.batch.dropout[0], env.world.batch.contact_loss[0]))
    dropouts = {d for d, _ in drawn}
    assert all(0.0 <= d <= 0.02 for d in dropouts) and len(dropouts) == 6
    assert {c for _, c in drawn} == {0.5}
    box.write_text('dropout: {low: 0.05, high: 0.1, why: measured}\n')
    with pytest.raises(ValueError, match='nominal dropout 0.02 lies outside'):
        HexapodEnv(world='shapes', sonar_box=str(box))
    with pytest.raises(ValueError, match="sonar_box is the shape world's"):
        HexapodEnv(sonar_box=True)


def episodes(reset, step, agent, fuzzify, count):
    for _ in range(count):
        obs, _ = reset()
        agent.begin_episode()
        phi, done = fuzzify(obs), False
        while not done:
            choice = agent.act(phi)
            obs, reward, terminated, truncated, _ = step(choice.action)
            phi_next = fuzzify(obs)
            agent.update(phi, choice, reward, phi_next, terminated)
            phi, done = phi_next, terminated or truncated
    return agent.q


@pytest.mark.parametrize('model', MODELS, ids=['ideal-grid', 'hc_sr04-continuous'])
def test_the_agent_learns_the_same_through_gymnasium(model):
    env = gymnasium.make(ENV_ID, steps_per_episode=60, **model)
    cfg = env.unwrapped.config
    fuzzify = Fuzzifier(cfg.min_range_m, cfg.max_range_m)
    seeded = iter([7])

    def gym_reset():
        return env.reset(seed=next(seeded, None))

    through_gym = episodes(gym_reset, env.step, Agent(AgentConfig(), seed=1), fuzzify, 8)
    world = GridWorld(cfg, seed=7)
    native = episodes(world.reset, world.step, Agent(AgentConfig(), seed=1), fuzzify, 8)
    assert np.abs(native).sum() > 0  # it learned something
    assert np.array_equal(through_gym, native)


def test_a_bad_action_or_option_is_refused():
    env = HexapodEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match='action must be 0, 1 or 2'):
        env.step(3)
    with pytest.raises(KeyError, match='sonar preset must be one of'):
        HexapodEnv(sonar_preset='lidar')


def test_an_indoor_family_is_one_keyword():
    from fql_sim.rooms import indoor_map

    env = gymnasium.make(ENV_ID, sonar_preset='hc_sr04', motion='continuous',
                         map_family='corridors')
    env.reset(seed=4)
    np.testing.assert_array_equal(env.unwrapped.world.grid,
                                  indoor_map('corridors', np.random.default_rng(4)))

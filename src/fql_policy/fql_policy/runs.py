"""Training many agents at once, and the 95% band over their seeds (experiments,
robustness)."""

import os
from concurrent.futures import ProcessPoolExecutor, as_completed

import numpy as np

from fql_policy.agent import BATCHED_FUSIONS, Agent, BatchedAgent, probe
from fql_policy.fuzzify import Fuzzifier
from fql_policy.fuzzify import phi as fuzzify
from fql_sim.batched import BatchedGridWorld
from fql_sim.world import GridWorld
from fql_sonar.actions import FORWARD
from fql_sonar.sonar_filter import SonarFilter

CURVE_METRICS = ('reward', 'steps', 'collision', 'forward')


def learn(world_cfg, agent_cfg, seeds, episodes, progress, sonar_filter=None):
    """Train one agent per seed, with a sonar filter (a FilterConfig) in the loop if
    given. Returns {reward, steps, collision, forward} arrays of shape (seeds,
    episodes) and the final Q-tables (seeds, 27, 3)."""
    if agent_cfg.fusion not in BATCHED_FUSIONS:
        raise ValueError(f'learn runs {BATCHED_FUSIONS}; {agent_cfg.fusion}: learn_probe_one')
    n = len(seeds)
    world = BatchedGridWorld(world_cfg, seeds)
    filt = SonarFilter(sonar_filter, (n, 3)) if sonar_filter else None
    agent = BatchedAgent(agent_cfg, n, seed=seeds[0] + 7919)
    out = {k: np.zeros((n, episodes)) for k in CURVE_METRICS}
    done_count = np.zeros(n, dtype=int)
    total = np.zeros(n)
    length = np.zeros(n, dtype=int)
    forward = np.zeros(n, dtype=int)
    limits = world_cfg.min_range_m, world_cfg.max_range_m
    seen = world.reset()
    if filt:
        seen = filt(seen)
    phi = fuzzify(seen, *limits)
    while done_count.min() < episodes:
        actions, local = agent.act(phi)
        obs, reward, terminated, truncated, info = world.step(actions)
        # The filter sees each scan once: the last of an episode, or the next one.
        seen = filt(info['final_obs'], actions == FORWARD) if filt else info['final_obs']
        phi_next = fuzzify(seen, *limits)
        agent.update(phi, actions, local, reward, phi_next, terminated)
        total += reward
        length += 1
        forward += actions == FORWARD
        ended = terminated | truncated
        for k in ended.nonzero()[0]:
            if done_count[k] < episodes:
                e = done_count[k]
                out['reward'][k, e], out['steps'][k, e] = total[k], length[k]
                out['collision'][k, e] = terminated[k]
                out['forward'][k, e] = forward[k] / length[k]
                done_count[k] += 1
            total[k], length[k], forward[k] = 0.0, 0, 0
        agent.begin_episodes(ended)
        phi = phi_next
        if ended.any():
            seen = np.where(ended[:, None], obs, seen)  # a new episode's first scan
            if filt:
                filt.reset(ended, first=obs[ended])
            phi = phi_next.copy()
            phi[ended] = fuzzify(seen[ended], *limits)
        progress(done_count.min(), episodes)
    return out, agent.q


def in_parallel(calls, progress=None):
    """[(function, *args)] in as many processes as there are cores, results in order;
    progress(done) after each. The runs are seeded, so any process gives the same."""
    with ProcessPoolExecutor(min(len(calls), os.cpu_count() or 1)) as pool:
        futures = [pool.submit(*call) for call in calls]
        for done, _ in enumerate(as_completed(futures), 1):
            if progress:
                progress(done)
        return [f.result() for f in futures]


def quiet(done, total):
    """A progress callback that says nothing (and pickles, for `in_parallel`)."""


def learn_probe_one(world_cfg, agent_cfg, seed, episodes):
    """One seed of paper_probe: its final Q-table (27, 3)."""
    world = GridWorld(world_cfg, seed=seed)
    agent = Agent(agent_cfg, seed=seed + 7919)
    fz = Fuzzifier(threshold=agent_cfg.active_threshold)
    for _ in range(episodes):
        obs, _ = world.reset()
        agent.begin_episode()
        phi, done = fz(obs), False
        while not done:
            probe(agent, phi, world, fz)
            choice = agent.act(phi)
            obs, reward, terminated, truncated, _ = world.step(choice.action)
            phi, done = fz(obs), terminated or truncated
    return agent.q.copy()


def band(x):
    """Mean and 95% half-width over axis 0."""
    x = np.asarray(x, dtype=float)
    half = 1.96 * x.std(axis=0, ddof=1) / np.sqrt(len(x)) if len(x) > 1 else np.zeros(x.shape[1:])
    return x.mean(axis=0), half


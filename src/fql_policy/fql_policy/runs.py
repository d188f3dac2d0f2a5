"""Training many agents at once, and the 95% band over their seeds (experiments,
robustness)."""

import os
from concurrent.futures import ProcessPoolExecutor, as_completed

import numpy as np

from fql_policy import agent_kernels
from fql_policy.agent import BATCHED_FUSIONS, Agent, BatchedAgent, probe
from fql_policy.fuzzify import Fuzzifier, distinct_phi
from fql_policy.fuzzify import phi as fuzzify
from fql_policy.policies import CommitTurns
from fql_policy.remembered import Remembered
from fql_sim.batched import BatchedGridWorld
from fql_sim.world import GridWorld
from fql_sonar.actions import FORWARD_ID
from fql_sonar.fuzzy import N_STATES
from fql_sonar.reward import NewGround
from fql_sonar.sonar_filter import SonarFilter

CURVE_METRICS = ('reward', 'steps', 'collision', 'forward')


def learn(world_cfg, agent_cfg, seeds, episodes, progress, sonar_filter=None, memory=None,
          commit_turns=False, make=BatchedGridWorld):
    """Train one agent per seed, with a sonar filter (a FilterConfig), a sonar memory
    (a MemoryConfig) and committed turns in the loop if given. Returns {reward, steps,
    collision, forward} arrays of shape (seeds, episodes) and the final Q-tables
    (seeds, 27, 3). make(config, seeds) builds the batched world (cli.batch_maker)."""
    if agent_cfg.fusion not in BATCHED_FUSIONS:
        raise ValueError(f'learn runs {BATCHED_FUSIONS}; {agent_cfg.fusion}: learn_probe_one')
    world = make(world_cfg, seeds)
    agent = BatchedAgent(agent_cfg, len(seeds), seed=seeds[0] + 7919)
    curves = Curves(len(seeds), episodes)
    plain = sonar_filter is None and memory is None and not commit_turns
    if plain and make is BatchedGridWorld and compiled_grid(world_cfg):
        learn_compiled(world, agent, curves, progress)
    else:
        remembered = Remembered(world, seeds, memory) if memory else None
        commit = CommitTurns() if commit_turns else None
        learn_stepped(world, agent, curves, progress, sonar_filter, remembered, commit)
    return curves.out, agent.q


def compiled_grid(config):
    """Whether `learn_compiled` gives this world's numbers: grid motion, every pose
    reading the same on every visit, no random draw at contact, and one map a world."""
    return not (config.continuous or config.noisy or config.contact_loss > 0
                or config.reward.new_cell_reward or config.new_map_on_reset)


class Curves:
    """The learning curves of N runs, an episode at a time, up to `episodes` each."""

    def __init__(self, n, episodes):
        self.episodes = episodes
        self.out = {k: np.zeros((n, episodes)) for k in CURVE_METRICS}
        self.done = np.zeros(n, dtype=int)
        self.total = np.zeros(n)
        self.length = np.zeros(n, dtype=int)
        self.forward = np.zeros(n, dtype=int)

    def step(self, reward, actions):
        self.total += reward
        self.length += 1
        self.forward += actions == FORWARD_ID

    def end(self, ended, collided):
        worlds = ended.nonzero()[0]
        if not len(worlds):  # most steps of a few worlds: the indexing below cost 10 us
            return
        counted = worlds[self.done[worlds] < self.episodes]
        e = self.done[counted]
        self.out['reward'][counted, e] = self.total[counted]
        self.out['steps'][counted, e] = self.length[counted]
        self.out['collision'][counted, e] = collided[counted]
        self.out['forward'][counted, e] = self.forward[counted] / self.length[counted]
        self.done[counted] += 1
        self.total[worlds], self.length[worlds], self.forward[worlds] = 0.0, 0, 0

    def finished(self):
        return self.done.min() >= self.episodes


def learn_stepped(world, agent, curves, progress, sonar_filter, remembered=None, commit=None):
    """Any world, with a sonar filter or not, a memory (a Remembered) or not, and
    committed turns (a CommitTurns) or not: a world step and an agent step at a time.
    A turn that commit overrides is learned as what was done: every rule's local action
    becomes the executed one (fql), as if the rules had voted for it."""
    filt = SonarFilter(sonar_filter, (world.n, 3)) if sonar_filter else None
    limits = world.config.min_range_m, world.config.max_range_m
    pay = world.config.reward.new_cell_reward
    ground = NewGround(world.n) if pay else None
    obs = world.reset()
    if ground:
        ground.reset(range(world.n), world.cells)
    if remembered:
        remembered.restart(np.arange(world.n))
    seen = _input(obs, obs, filt, remembered, False)
    phi = fuzzify(seen, *limits)
    while not curves.finished():
        actions, local = agent.act(phi)
        if commit:
            done = commit(actions)
            changed = done != actions
            if local is not None and changed.any():
                local[changed] = done[changed, None]
            actions = done
        obs, reward, terminated, truncated, info = world.step(actions)
        if ground:
            reward = reward + pay * ground.entered(info['cells'],
                                                   (actions == FORWARD_ID) & ~terminated)
        if remembered:
            remembered.moved(actions)
        # The filter sees each scan once: the last of an episode, or the next one.
        heard = info['final_obs']
        seen = _input(heard, heard, filt, remembered, actions == FORWARD_ID)
        phi_next = fuzzify(seen, *limits)
        agent.update(phi, actions, local, reward, phi_next, terminated)
        curves.step(reward, actions)
        ended = terminated | truncated
        curves.end(ended, terminated)
        agent.begin_episodes(ended)
        phi = phi_next
        if ended.any():
            seen = np.where(ended[:, None], obs, seen)  # a new episode's first scan
            if filt:
                filt.reset(ended, first=obs[ended])
            if commit:
                commit.last = np.where(ended, FORWARD_ID, commit.last)  # no last turn
            if remembered:  # empty: the first scan passes as it is, and is not kept
                remembered.restart(ended.nonzero()[0])
            if ground:
                ground.reset(ended.nonzero()[0], world.cells[ended])
            phi = phi_next.copy()
            phi[ended] = fuzzify(seen[ended], *limits)
        progress(curves.done.min(), curves.episodes)


def _input(ranges, heard, filt, remembered, walked):
    """What the agent acts on: the filter's output, then the memory's."""
    out = filt(ranges, walked) if filt else ranges
    return remembered(out, heard) if remembered else out


def learn_compiled(world, agent, curves, progress):
    """`learn_stepped`'s numbers in worlds where `compiled_grid` holds, a compiled step
    at a time: each distinct scan's phi is taken once, and a step is one kernel call."""
    cfg, rc = agent.config, world.config.reward
    world.build_all()
    phi_table, phi_index = distinct_phi(world.sonar[:world.used * world.k],
                                        world.config.min_range_m, world.config.max_range_m)
    world.reset()
    n = world.n
    drawn = agent.draw_arrays()
    u, rand = (x.reshape(n, -1) for x in drawn)
    learning = agent_kernels.Learning(
        q=agent.q, epsilon0=cfg.epsilon0, alpha0=cfg.alpha0, gamma=cfg.gamma, t=agent.t,
        clocks=agent.clocks, phi_table=phi_table, phi_index=phi_index, u=u, rand=rand,
        fuzzy=rc.fuzzy, penalty=rc.collision_penalty, turn_cost=rc.turn_cost)
    worlds = agent_kernels.grid_worlds(world, world.rows(slice(None)))
    tracks = agent_kernels.Curves(
        total=curves.total, length=curves.length, forward=curves.forward, done=curves.done,
        reward=curves.out['reward'], steps=curves.out['steps'],
        collision=curves.out['collision'], forward_share=curves.out['forward'])
    scratch = agent_kernels.learn_scratch(n, N_STATES)
    fusion = agent_kernels.FUSION_CODES[cfg.fusion]
    fewest = curves.done.min()
    while fewest < curves.episodes:
        if cfg.epsilon0 > 0:
            agent.draws(drawn)
        ended = agent_kernels.grid_learn_step(fusion, learning, worlds, tracks, scratch)
        if ended >= 0:
            fewest = ended
            progress(fewest, curves.episodes)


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


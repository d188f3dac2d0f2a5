"""The fuzzy Q-learning agent: a 27 x 3 Q-table and its four variants.

- paper: act by argmax over active (s, a) of phi_s Q(s, a); every active s moves
  Q(s, a_t) toward r + gamma max_a Q(s', a), s' the dominant next state (eq. 4).
- fql: Glorennec and Jouffe's fuzzy Q-learning: local epsilon-greedy actions,
  an activation-weighted vote, q(s, a_s) += alpha delta phi_s.
- crisp: tabular Q-learning on the dominant state.
- paper_probe: Algorithm 1 literally: each active state tries an action in a copy
  of the world (`probe`) and learns from it; the fused action is then taken.

phi is always the normalised activation vector (27,) of `fuzzify.phi`.
"""

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from fql_sonar.fuzzy import N_STATES

N_ACTIONS = 3
VARIANTS = ('paper', 'fql', 'crisp', 'paper_probe')
CLOCKS = ('episode', 'total')


@dataclass(frozen=True)
class AgentConfig:
    # fql, not the paper's fusion: see docs/results.md for why `paper` is not the default.
    variant: str = 'fql'
    alpha0: float = 0.05  # eq. 8
    epsilon0: float = 0.02  # eq. 8 (the text also says 0.1)
    gamma: float = 0.9  # not given in the paper
    clock: str = 'episode'  # what t in eq. 8 counts: steps in the episode, or all steps
    active_threshold: float = 1e-3  # normalised activation below which a state is inactive

    def __post_init__(self):
        if self.variant not in VARIANTS:
            raise ValueError(f'variant must be one of {VARIANTS}, got {self.variant!r}')
        if self.clock not in CLOCKS:
            raise ValueError(f'clock must be one of {CLOCKS}, got {self.clock!r}')
        for name, lo, hi in (('alpha0', 0, 1), ('epsilon0', 0, 1), ('gamma', 0, 1)):
            value = getattr(self, name)
            if not lo <= value <= hi:
                raise ValueError(f'{name} must be in [{lo}, {hi}], got {value}')
        if not 0 <= self.active_threshold < 1:
            raise ValueError(f'active_threshold must be in [0, 1), got {self.active_threshold}')


class Choice(NamedTuple):
    action: int
    local: np.ndarray | None = None  # fql: each state's local action


class Agent:
    def __init__(self, config=None, seed=None, q=None):
        self.config = config or AgentConfig()
        self.rng = np.random.default_rng(seed)
        self.q = np.zeros((N_STATES, N_ACTIONS)) if q is None else np.array(q, dtype=float)
        if self.q.shape != (N_STATES, N_ACTIONS):
            raise ValueError(f'Q-table must be {N_STATES}x{N_ACTIONS}, got {self.q.shape}')
        self.steps = 0
        self.episode_steps = 0
        self._act = _ACT[self.config.variant]
        self._update = _UPDATE[self.config.variant]

    def begin_episode(self):
        self.episode_steps = 0

    @property
    def t(self):
        return self.episode_steps if self.config.clock == 'episode' else self.steps

    @property
    def alpha(self):
        return self.config.alpha0 / (0.01 * self.t + 1)

    @property
    def epsilon(self):
        return self.config.epsilon0 / (0.01 * self.t + 1)

    def act(self, phi, explore=True):
        return self._act(self, phi, self.epsilon if explore else 0.0)

    def update(self, phi, choice, reward, phi_next, terminated):
        """One learning step; returns the TD error (per active state for `paper`).
        Advances the eq. 8 clock."""
        delta = self._update(self, phi, choice, reward, phi_next, terminated)
        self.steps += 1
        self.episode_steps += 1
        return delta

    def _explore(self, eps):
        return eps > 0 and self.rng.random() < eps

    def _target(self, reward, value_next, terminated):
        return reward if terminated else reward + self.config.gamma * value_next


def _act_paper(agent, phi, eps):
    if agent._explore(eps):
        return Choice(int(agent.rng.integers(N_ACTIONS)))
    active = phi.nonzero()[0]
    fused = phi[active, None] * agent.q[active]
    return Choice(int(fused.argmax()) % N_ACTIONS)


def _update_paper(agent, phi, choice, reward, phi_next, terminated):
    q = agent.q
    active = phi.nonzero()[0]
    target = agent._target(reward, q[phi_next.argmax()].max(), terminated)
    delta = target - q[active, choice.action]
    q[active, choice.action] += agent.alpha * delta
    return delta


def _act_crisp(agent, phi, eps):
    if agent._explore(eps):
        return Choice(int(agent.rng.integers(N_ACTIONS)))
    return Choice(int(np.argmax(agent.q[np.argmax(phi)])))


def _update_crisp(agent, phi, choice, reward, phi_next, terminated):
    s = np.argmax(phi)
    target = agent._target(reward, agent.q[np.argmax(phi_next)].max(), terminated)
    delta = target - agent.q[s, choice.action]
    agent.q[s, choice.action] += agent.alpha * delta
    return float(delta)


_STATES = np.arange(N_STATES)


def _act_fql(agent, phi, eps):
    local = agent.q.argmax(axis=1)
    if eps > 0:
        explore = agent.rng.random(N_STATES) < eps
        local = np.where(explore, agent.rng.integers(N_ACTIONS, size=N_STATES), local)
    votes = np.bincount(local, weights=phi, minlength=N_ACTIONS)
    return Choice(int(votes.argmax()), local)


def _update_fql(agent, phi, choice, reward, phi_next, terminated):
    q = agent.q
    q_now = phi.dot(q[_STATES, choice.local])
    target = agent._target(reward, phi_next.dot(q.max(axis=1)), terminated)
    delta = target - q_now
    q[_STATES, choice.local] += agent.alpha * delta * phi
    return float(delta)


def _act_probe(agent, phi, eps):
    return _act_paper(agent, phi, 0.0)  # exploration happened in `probe`


def _update_probe(agent, phi, choice, reward, phi_next, terminated):
    return 0.0  # Algorithm 1 learns from the probes only


_ACT = {'paper': _act_paper, 'fql': _act_fql, 'crisp': _act_crisp, 'paper_probe': _act_probe}
_UPDATE = {
    'paper': _update_paper,
    'fql': _update_fql,
    'crisp': _update_crisp,
    'paper_probe': _update_probe,
}


def probe(agent, phi, world, fuzzify):
    """Algorithm 1, lines 9-13: every active state tries an epsilon-greedy action
    from the current pose (`world.peek`, which does not move the robot) and
    updates Q(s, a) by eq. 4 from what it reaches."""
    eps = agent.epsilon
    alpha = agent.alpha
    for s in np.flatnonzero(phi):
        explore = agent._explore(eps)
        a = int(agent.rng.integers(N_ACTIONS)) if explore else int(agent.q[s].argmax())
        obs, reward, terminated = world.peek(a)
        value_next = 0.0 if terminated else agent.q[np.argmax(fuzzify(obs))].max()
        target = agent._target(reward, value_next, terminated)
        agent.q[s, a] += alpha * (target - agent.q[s, a])

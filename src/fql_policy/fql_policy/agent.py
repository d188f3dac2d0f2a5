"""The fuzzy Q-learning agent: a 27 x 3 Q-table and its four fusions.

- paper: act by argmax over active (s, a) of phi_s Q(s, a); every active s moves
  Q(s, a_t) toward r + gamma max_a Q(s', a), s' the dominant next state (eq. 4).
- fql: Glorennec and Jouffe's fuzzy Q-learning: local epsilon-greedy actions,
  an activation-weighted vote, q(s, a_s) += alpha delta phi_s.
- crisp: tabular Q-learning on the dominant state.
- paper_probe: Algorithm 1 literally: each active state tries an action in a copy
  of the world (`probe`) and learns from it; the fused action is then taken.

phi is always the normalised activation vector (27,) of `fuzzify.phi`. The arithmetic
is in `kernels`, shared by one agent and a batch of N.
"""

from dataclasses import dataclass
from enum import StrEnum
from typing import NamedTuple

import numpy as np

from fql_policy import agent_kernels
from fql_policy.draws import draw_into
from fql_sonar.fuzzy import ACTIVE_THRESHOLD, N_STATES
from fql_sonar.settings import check

N_ACTIONS = 3


class Fusion(StrEnum):
    """How the active rules pick the action and share the update (the module docstring)."""

    PAPER = 'paper'
    FQL = 'fql'
    CRISP = 'crisp'
    PAPER_PROBE = 'paper_probe'


FUSIONS = tuple(Fusion)
# Bound once for the per-step code, as fql_sonar.actions does for Action (Python 3.11).
PAPER, FQL, CRISP, PAPER_PROBE = FUSIONS
CLOCKS = ('episode', 'total')
# paper_probe probes one world at a time: runs.learn_probe_one.
BATCHED_FUSIONS = (Fusion.PAPER, Fusion.FQL, Fusion.CRISP)


# (field, type, lowest, highest, help): the learner's parameters and train's options.
AGENT_SETTINGS = [
    ('alpha0', float, 0.0, 1.0, 'eq. 8 initial learning rate'),
    ('epsilon0', float, 0.0, 1.0, 'eq. 8 initial exploration rate'),
    ('gamma', float, 0.0, 1.0, 'discount factor (the paper gives none)'),
    ('active_threshold', float, 0.0, 0.5,
     'normalised activation below which a state is inactive'),
]


@dataclass(frozen=True)
class AgentConfig:
    # fql, not the paper's fusion: see docs/results.md for why `paper` is not the default.
    fusion: Fusion = Fusion.FQL
    alpha0: float = 0.05  # eq. 8
    epsilon0: float = 0.02  # eq. 8 (the text also says 0.1)
    gamma: float = 0.9  # not given in the paper
    clock: str = 'episode'  # what t in eq. 8 counts: steps in the episode, or all steps
    active_threshold: float = ACTIVE_THRESHOLD

    def __post_init__(self):
        if self.fusion not in FUSIONS:
            raise ValueError(f'fusion must be one of {[str(f) for f in FUSIONS]}, '
                             f'got {self.fusion!r}')
        object.__setattr__(self, 'fusion', Fusion(self.fusion))
        if self.clock not in CLOCKS:
            raise ValueError(f'clock must be one of {CLOCKS}, got {self.clock!r}')
        check(self, AGENT_SETTINGS)


class Choice(NamedTuple):
    action: int
    local: np.ndarray | None = None  # fql: each state's local action


class BatchedAgent:
    """N independent agents of one fusion: Q-tables q (N, 27, 3), an eq. 8 clock each,
    one Generator for the batch's exploration. `Agent` is its N = 1 case."""

    def __init__(self, config, n, seed=None):
        self.config = config
        self.n = n
        self.rng = np.random.default_rng(seed)
        self.q = np.zeros((n, N_STATES, N_ACTIONS))
        self.clocks = np.zeros((2, n), dtype=np.int64)  # steps, steps in the episode
        self.t = self.clocks[1] if config.clock == 'episode' else self.clocks[0]

    @property
    def steps(self):
        return self.clocks[0]

    @property
    def episode_steps(self):
        return self.clocks[1]

    def begin_episodes(self, done):
        self.clocks[1, done] = 0

    def _schedule(self, base):
        out = np.empty(self.n)
        agent_kernels.rates(base, self.t, out)
        return out

    @property
    def alpha(self):
        return self._schedule(self.config.alpha0)

    @property
    def epsilon(self):
        return self._schedule(self.config.epsilon0)

    def act(self, phi, explore=True):
        """phi (N, 27) -> (actions (N,), local (N, 27) for fql, else None).
        paper_probe explores in `probe`, not here."""
        phi = np.ascontiguousarray(phi, dtype=float)
        fusion, eps0 = self.config.fusion, self.config.epsilon0
        if not explore or fusion == PAPER_PROBE or eps0 == 0:
            return greedy_actions(fusion, self.q, phi)
        if fusion == FQL:
            actions = np.empty(self.n, dtype=np.int64)
            local = np.empty((self.n, N_STATES), dtype=np.int64)
            agent_kernels.explore_fql(self.q, phi, eps0, self.t, *self.draws(), actions, local)
            return actions, local
        actions, _ = greedy_actions(fusion, self.q, phi)
        agent_kernels.explore_flip(eps0, self.t, *self.draws(), actions)
        return actions, None

    def draw_arrays(self):
        """Room for one step's exploration draws (uniforms, random actions): (N, 27) for
        fql, (N,) for paper and crisp."""
        shape = (self.n, N_STATES) if self.config.fusion == FQL else (self.n,)
        return np.empty(shape), np.empty(shape, dtype=np.int64)

    def draws(self, out=None):
        """One step's exploration draws, into out (from `draw_arrays`) if given."""
        u, actions = out or self.draw_arrays()
        draw_into(self.rng, u.reshape(-1), actions.reshape(-1))
        return u, actions

    def update(self, phi, actions, local, reward, phi_next, terminated):
        """One learning step of every agent (reward and terminated (N,)); returns the TD
        errors ((N, 27) for paper, one per active state; else (N,)). Advances the eq. 8
        clocks."""
        fusion = self.config.fusion
        delta = np.zeros((self.n, N_STATES) if fusion == PAPER else self.n)
        if fusion == PAPER_PROBE:  # Algorithm 1 learns from the probes only
            self.clocks += 1
            return delta
        cfg = self.config
        chosen = local if fusion == FQL else np.asarray(actions, dtype=np.int64)
        _UPDATE[fusion](self.q, np.ascontiguousarray(phi, dtype=float), chosen,
                         np.asarray(reward, dtype=float),
                         np.ascontiguousarray(phi_next, dtype=float),
                         np.asarray(terminated, dtype=bool), cfg.gamma, cfg.alpha0, self.t,
                         self.clocks, delta)
        return delta


def greedy_actions(fusion, q, phi):
    """What each of N tables q (N, 27, 3) does for phi (N, 27) with no exploration:
    (actions (N,), each state's local action (N, 27) for fql, else None)."""
    actions = np.empty(len(phi), dtype=np.int64)
    if fusion == FQL:
        local = np.empty((len(phi), N_STATES), dtype=np.int64)
        agent_kernels.greedy_fql(q, phi, actions, local)
        return actions, local
    greedy = agent_kernels.greedy_crisp if fusion == CRISP else agent_kernels.greedy_paper
    greedy(q, phi, actions)
    return actions, None


_UPDATE = {Fusion.PAPER: agent_kernels.update_paper, Fusion.FQL: agent_kernels.update_fql,
           Fusion.CRISP: agent_kernels.update_crisp}


def _first(name, kind):
    """An Agent property: the batch's value for its one agent, as a plain number."""
    return property(lambda agent: kind(getattr(agent.batch, name)[0]))


class Agent:
    """One agent: a 27 x 3 table, phi (27,) in, one action out."""

    def __init__(self, config=None, seed=None, q=None):
        self.config = config or AgentConfig()
        self.batch = BatchedAgent(self.config, 1, seed)
        self.rng = self.batch.rng
        if q is not None:
            self.q = q
        # The step handed to the batch: filled in place, not built from lists a step.
        self._action, self._reward = np.empty(1, dtype=np.int64), np.empty(1)
        self._terminated = np.empty(1, dtype=bool)

    @property
    def q(self):
        return self.batch.q[0]

    @q.setter
    def q(self, table):
        table = np.asarray(table, dtype=float)
        if table.shape != (N_STATES, N_ACTIONS):
            raise ValueError(f'Q-table must be {N_STATES}x{N_ACTIONS}, got {table.shape}')
        self.batch.q[0] = table

    steps = _first('steps', int)
    episode_steps = _first('episode_steps', int)
    alpha = _first('alpha', float)
    epsilon = _first('epsilon', float)

    def begin_episode(self):
        self.batch.episode_steps[0] = 0

    def act(self, phi, explore=True):
        actions, local = self.batch.act(phi[None], explore)
        return Choice(int(actions[0]), None if local is None else local[0])

    def update(self, phi, choice, reward, phi_next, terminated):
        """One learning step; returns the TD error (per active state for `paper`)."""
        local = None if choice.local is None else choice.local[None]
        self._action[0], self._reward[0], self._terminated[0] = choice.action, reward, terminated
        delta = self.batch.update(phi[None], self._action, local, self._reward, phi_next[None],
                                  self._terminated)[0]
        return delta[phi > 0] if self.config.fusion == PAPER else float(delta)


def probe(agent, phi, world, fuzzify):
    """Algorithm 1, lines 9-13: every active state tries an epsilon-greedy action
    from the current pose (`world.peek`, which does not move the robot) and
    updates Q(s, a) by eq. 4 from what it reaches."""
    eps, alpha, gamma = agent.epsilon, agent.alpha, agent.config.gamma
    q = agent.q
    for s in phi.nonzero()[0]:
        explore = eps > 0 and agent.rng.random() < eps
        a = int(agent.rng.integers(N_ACTIONS)) if explore else int(q[s].argmax())
        obs, reward, terminated = world.peek(a)
        target = reward if terminated else reward + gamma * q[np.argmax(fuzzify(obs))].max()
        q[s, a] += alpha * (target - q[s, a])

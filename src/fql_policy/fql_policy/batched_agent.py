"""N independent agents of one variant, updated at once with numpy (for the experiments).

Each world n has its own Q-table q[n] and eq. 8 clock. The batch draws its
exploration from one Generator, so with epsilon > 0 it matches N `Agent`s in
distribution, not draw for draw; with epsilon0 = 0 it matches them exactly.
Variants: paper, fql, crisp (paper_probe needs a world per probe: use `train`).
"""

import numpy as np

from fql_policy.agent import N_ACTIONS
from fql_sonar.fuzzy import N_STATES

BATCHED_VARIANTS = ('paper', 'fql', 'crisp')


class BatchedAgent:
    def __init__(self, config, n, seed=None):
        if config.variant not in BATCHED_VARIANTS:
            raise ValueError(f'batched variants are {BATCHED_VARIANTS}, not {config.variant!r}')
        self.config = config
        self.n = n
        self.rng = np.random.default_rng(seed)
        self.q = np.zeros((n, N_STATES, N_ACTIONS))
        self.steps = np.zeros(n, dtype=int)
        self.episode_steps = np.zeros(n, dtype=int)
        self.rows = np.arange(n)

    def begin_episodes(self, done):
        self.episode_steps[done] = 0

    def _schedule(self, base):
        t = self.episode_steps if self.config.clock == 'episode' else self.steps
        return base / (0.01 * t + 1)

    @property
    def alpha(self):
        return self._schedule(self.config.alpha0)

    @property
    def epsilon(self):
        return self._schedule(self.config.epsilon0)

    def act(self, phi, explore=True):
        """phi (N, 27) -> (actions (N,), local (N, 27) for fql or None)."""
        eps = self.epsilon if explore else np.zeros(self.n)
        v = self.config.variant
        if v == 'fql':
            local = self.q.argmax(axis=2)
            flip = self.rng.random((self.n, N_STATES)) < eps[:, None]
            local = np.where(flip, self.rng.integers(N_ACTIONS, size=local.shape), local)
            votes = np.einsum('ns,nsa->na', phi, np.eye(N_ACTIONS)[local])
            return votes.argmax(axis=1), local
        if v == 'paper':
            fused = np.where(phi[:, :, None] > 0, phi[:, :, None] * self.q, -np.inf)
            greedy = fused.reshape(self.n, -1).argmax(axis=1) % N_ACTIONS
        else:
            greedy = self.q[self.rows, phi.argmax(axis=1)].argmax(axis=1)
        flip = self.rng.random(self.n) < eps
        return np.where(flip, self.rng.integers(N_ACTIONS, size=self.n), greedy), None

    def update(self, phi, actions, local, reward, phi_next, terminated):
        gamma = self.config.gamma * ~terminated
        alpha = self.alpha
        q, rows = self.q, self.rows
        if self.config.variant == 'fql':
            states = np.arange(N_STATES)
            chosen = q[rows[:, None], states, local]
            q_now = (phi * chosen).sum(axis=1)
            target = reward + gamma * (phi_next * q.max(axis=2)).sum(axis=1)
            delta = target - q_now
            q[rows[:, None], states, local] += (alpha * delta)[:, None] * phi
        else:
            target = reward + gamma * q[rows, phi_next.argmax(axis=1)].max(axis=1)
            if self.config.variant == 'paper':
                active = phi > 0
                current = q[rows, :, actions]  # (N, 27)
                step = active * alpha[:, None] * (target[:, None] - current)
                q[rows, :, actions] = current + step
            else:
                s = phi.argmax(axis=1)
                q[rows, s, actions] += alpha * (target - q[rows, s, actions])
        self.steps += 1
        self.episode_steps += 1

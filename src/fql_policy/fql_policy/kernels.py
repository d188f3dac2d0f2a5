"""The agent's arithmetic, compiled: greedy actions, exploration and the update of N
agents of one fusion at once (N = 1 is the single agent).

q is (N, 27, 3), phi and phi_next (N, 27). Exploration draws come from the caller's
numpy Generator as arrays: handing the Generator itself to a kernel costs more than a
whole step. Sums over the 27 states add in numpy's pairwise order, so the kernels give
the bits that the numpy code they replaced gave.
"""

import numba
import numpy as np

from fql_sonar.kernels import sum_row

_jit = numba.njit(cache=True, nogil=True)


@_jit
def _argmax(row):
    best = 0
    for k in range(1, row.shape[0]):
        if row[k] > row[best]:
            best = k
    return best


@_jit
def _vote(phi, local):
    votes = np.zeros(3)
    for s in range(phi.shape[0]):
        votes[local[s]] += phi[s]
    return _argmax(votes)


@_jit
def rate(base, t):
    """Eq. 8: base / (0.01 t + 1), t the agent's clock."""
    return base / (0.01 * t + 1.0)


@_jit
def rates(base, t, out):
    for n in range(t.shape[0]):
        out[n] = rate(base, t[n])


@_jit
def greedy_fql(q, phi, actions, local):
    """Each state's greedy action, and their activation-weighted vote."""
    for n in range(q.shape[0]):
        for s in range(q.shape[1]):
            local[n, s] = _argmax(q[n, s])
        actions[n] = _vote(phi[n], local[n])


@_jit
def explore_fql(q, phi, epsilon0, t, u, rand, actions, local):
    """Local epsilon-greedy: state s of agent n takes rand[n, s] where u[n, s] < eps_n."""
    for n in range(q.shape[0]):
        eps = rate(epsilon0, t[n])
        for s in range(q.shape[1]):
            local[n, s] = rand[n, s] if u[n, s] < eps else _argmax(q[n, s])
        actions[n] = _vote(phi[n], local[n])


@_jit
def explore_flip(epsilon0, t, u, rand, actions):
    """Agent n takes rand[n] in place of its greedy action where u[n] < eps_n."""
    for n in range(actions.shape[0]):
        if u[n] < rate(epsilon0, t[n]):
            actions[n] = rand[n]


@_jit
def greedy_paper(q, phi, actions):
    """argmax over active (s, a) of phi_s q(s, a); the first maximum, s-major."""
    for n in range(q.shape[0]):
        best, best_a = -np.inf, -1
        for s in range(q.shape[1]):
            if phi[n, s] > 0.0:
                for a in range(3):
                    v = phi[n, s] * q[n, s, a]
                    if v > best or best_a < 0:
                        best, best_a = v, a
        actions[n] = best_a


@_jit
def greedy_crisp(q, phi, actions):
    for n in range(q.shape[0]):
        actions[n] = _argmax(q[n, _argmax(phi[n])])


# The updates: agent n learns with alpha from its clock t[n], bootstraps unless
# terminated[n], and its step counters advance (t is one of them).

@_jit
def update_fql(q, phi, local, reward, phi_next, terminated, gamma, alpha0, t, clocks, delta):
    """q(s, a_s) += alpha delta phi_s, delta = r + gamma phi'.max q - phi.q(., a_s)."""
    states = q.shape[1]
    now, ahead = np.empty(states), np.empty(states)
    for n in range(q.shape[0]):
        for s in range(states):
            now[s] = phi[n, s] * q[n, s, local[n, s]]
            ahead[s] = phi_next[n, s] * q[n, s].max()
        g = 0.0 if terminated[n] else gamma
        delta[n] = reward[n] + g * sum_row(ahead) - sum_row(now)
        step = rate(alpha0, t[n]) * delta[n]
        for s in range(states):
            q[n, s, local[n, s]] += step * phi[n, s]
    clocks += 1


@_jit
def update_paper(q, phi, actions, reward, phi_next, terminated, gamma, alpha0, t, clocks,
                 delta):
    """Every active state's q(s, a_t) moves toward r + gamma max q(s'_dominant);
    delta (N, 27) gets each state's TD error (0 where inactive)."""
    for n in range(q.shape[0]):
        a, alpha = actions[n], rate(alpha0, t[n])
        g = 0.0 if terminated[n] else gamma
        target = reward[n] + g * q[n, _argmax(phi_next[n])].max()
        for s in range(q.shape[1]):
            delta[n, s] = 0.0
            if phi[n, s] > 0.0:
                delta[n, s] = target - q[n, s, a]
                q[n, s, a] += alpha * delta[n, s]
    clocks += 1


@_jit
def update_crisp(q, phi, actions, reward, phi_next, terminated, gamma, alpha0, t, clocks,
                 delta):
    """Tabular Q-learning on the dominant states."""
    for n in range(q.shape[0]):
        s, a = _argmax(phi[n]), actions[n]
        g = 0.0 if terminated[n] else gamma
        delta[n] = reward[n] + g * q[n, _argmax(phi_next[n])].max() - q[n, s, a]
        q[n, s, a] += rate(alpha0, t[n]) * delta[n]
    clocks += 1

"""The agent's arithmetic, compiled: greedy actions, exploration and the update of N
agents of one fusion at once (N = 1 is the single agent).

q is (N, 27, 3), phi and phi_next (N, 27). Exploration draws come from the caller's
numpy Generator as arrays: handing the Generator itself to a kernel costs more than a
whole step. Sums over the 27 states add in numpy's pairwise order, so the kernels give
numpy's bits: the tests hold them to numpy versions of the same sums.
"""

from typing import NamedTuple

import numba
import numpy as np

from fql_sim.batched import grid_move, restart_one
from fql_sonar.actions import FORWARD_ID, LEFT_ID
from fql_sonar.fuzzy_kernels import sum_row

_jit = numba.njit(cache=True, nogil=True)
_inline = numba.njit(cache=True, nogil=True, inline='always')


@_jit
def _argmax(row):
    best = 0
    for k in range(1, row.shape[0]):
        if row[k] > row[best]:
            best = k
    return best


@_jit
def _best(a0, a1, a2):
    """The argmax of three values, the first on a tie."""
    if a1 > a0:
        return 2 if a2 > a1 else 1
    return 2 if a2 > a0 else 0


# Inlined: a call that passes an array counts references to it, which costs five times the
# comparisons.

@_inline
def _row_best(q, n, s):
    """_argmax(q[n, s]), _best without a branch: a learning table's rows make its
    branches a coin toss."""
    a0, a1, a2 = q[n, s, 0], q[n, s, 1], q[n, s, 2]
    first = a1 > a0
    last = a2 > (a1 if first else a0)
    return np.int64(first) + np.int64(last) * (2 - np.int64(first))


@_inline
def _top(q, n, s):
    """q[n, s].max()."""
    return max(q[n, s, 0], q[n, s, 1], q[n, s, 2])


@_jit
def _vote(phi, local):
    """The action with the most activation behind it (the first on a tie). Each state adds
    phi_s to its action's sum and +0.0, which changes no sum, to the others: the actions
    of a learning table are a coin toss, and a branch on them costs twice the vote."""
    v0 = v1 = v2 = 0.0
    for s in range(phi.shape[0]):
        a, p = local[s], phi[s]
        v0 += p * (a == 0)
        v1 += p * (a == 1)
        v2 += p * (a == 2)
    return _best(v0, v1, v2)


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
            local[n, s] = _row_best(q, n, s)
        actions[n] = _vote(phi[n], local[n])


@_jit
def explore_fql(q, phi, epsilon0, t, u, rand, actions, local):
    """Local epsilon-greedy: state s of agent n takes rand[n, s] where u[n, s] < eps_n."""
    for n in range(q.shape[0]):
        eps = rate(epsilon0, t[n])
        for s in range(q.shape[1]):
            local[n, s] = rand[n, s] if u[n, s] < eps else _row_best(q, n, s)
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
        actions[n] = _row_best(q, n, _argmax(phi[n]))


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
            ahead[s] = phi_next[n, s] * _top(q, n, s)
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
        target = reward[n] + g * _top(q, n, _argmax(phi_next[n]))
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
        delta[n] = reward[n] + g * _top(q, n, _argmax(phi_next[n])) - q[n, s, a]
        q[n, s, a] += rate(alpha0, t[n]) * delta[n]
    clocks += 1


# One learning step of N agents in N noise-free grid worlds whose every cell's tables are
# built: act, move, reward, update, the curves' bookkeeping and the new episodes, with no
# Python in between. The agents' fusion is a code (FUSION_CODES); the exploration draws
# are the ones BatchedAgent.act would take.
# numba's cache keys this file's kernels on this file alone: after changing
# fql_sim.batched (grid_move, restart_one), fql_sim.pcg64 or fql_sonar.fuzzy_kernels, change
# this file too (or clear __pycache__), or the cached step keeps the old code.

FUSION_CODES = {'paper': 0, 'fql': 1, 'crisp': 2, 'paper_probe': 0}  # probes act as paper


# The compiled steps' state, by name: numba reads a NamedTuple's fields where they are
# used, so no caller depends on an order.
class GridWorlds(NamedTuple):
    """N grid worlds (fql_sim.batched) and their flat tables; rows[n], each world's table
    row, is read and written; -1 in greedy evaluation where its cell has no tables yet."""
    rows: np.ndarray
    slot: np.ndarray
    map_index: np.ndarray
    cells: np.ndarray
    headings: np.ndarray
    steps: np.ndarray
    blocked: np.ndarray
    rewards: np.ndarray
    moves: np.ndarray
    horizon: int
    addresses: np.ndarray  # what restart_one reads
    starts: np.ndarray
    start_first: np.ndarray
    start_count: np.ndarray


def grid_worlds(world, rows):
    """The GridWorlds of a BatchedGridWorld, as its arrays are now (a table that grows is
    a new array)."""
    return GridWorlds(rows, world.slot, world.map_index, world.cells, world.headings,
                      world.steps, world.blocked, world.rewards, world.moves,
                      world.config.steps_per_episode, world.addresses, world.starts,
                      world.start_first, world.start_count)


class Learning(NamedTuple):
    """N agents: phi_table[phi_index[row]] is the phi of a table row, u and rand the
    exploration draws, (N, 27) for fql, (N, 1) for the others; the reward's settings."""
    q: np.ndarray
    epsilon0: float
    alpha0: float
    gamma: float
    t: np.ndarray
    clocks: np.ndarray
    phi_table: np.ndarray
    phi_index: np.ndarray
    u: np.ndarray
    rand: np.ndarray
    fuzzy: bool
    penalty: float
    turn_cost: float


class Curves(NamedTuple):
    """runs.Curves' running sums, episode counts and curves, (N,) and (N, episodes)."""
    total: np.ndarray
    length: np.ndarray
    forward: np.ndarray
    done: np.ndarray
    reward: np.ndarray
    steps: np.ndarray
    collision: np.ndarray
    forward_share: np.ndarray


class LearnScratch(NamedTuple):
    phi: np.ndarray
    phi_next: np.ndarray
    actions: np.ndarray
    local: np.ndarray
    reward: np.ndarray
    collided: np.ndarray
    truncated: np.ndarray
    delta: np.ndarray


def learn_scratch(n, states):
    return LearnScratch(np.empty((n, states)), np.empty((n, states)), np.empty(n, np.int64),
                        np.empty((n, states), np.int64), np.empty(n), np.empty(n, bool),
                        np.empty(n, bool), np.empty((n, states)))


class Tracks(NamedTuple):
    """Greedy episodes' counts: (N,) each, and the cells visited (N, H, W)."""
    alive: np.ndarray
    steps: np.ndarray
    forward: np.ndarray
    collided: np.ndarray
    visited: np.ndarray


class GreedyScratch(NamedTuple):
    phi: np.ndarray
    actions: np.ndarray
    local: np.ndarray
    hit: np.ndarray


def greedy_scratch(n, states):
    return GreedyScratch(np.empty((n, states)), np.empty(n, np.int64),
                         np.empty((n, states), np.int64), np.empty(n, bool))


@_inline
def _copy_row(source, row, target, n):
    """target[n] = source[row], element by element: a slice would be two views a call."""
    for s in range(source.shape[1]):
        target[n, s] = source[row, s]


@_jit
def _choose(fusion, q, phi, epsilon0, t, u, rand, actions, local):
    """Each world's action for its phi, exploring if epsilon0 > 0 (fql: and the local
    actions of its rules)."""
    explore = epsilon0 > 0.0
    if fusion == 1:
        if explore:
            explore_fql(q, phi, epsilon0, t, u, rand, actions, local)
        else:
            greedy_fql(q, phi, actions, local)
        return
    if fusion == 0:
        greedy_paper(q, phi, actions)
    else:
        greedy_crisp(q, phi, actions)
    if explore:
        explore_flip(epsilon0, t, u[:, 0], rand[:, 0], actions)


@_jit
def _learn(fusion, q, phi, actions, local, reward, phi_next, collided, gamma, alpha0, t,
           clocks, delta):
    """The fusion's update of q from one step of every world."""
    if fusion == 1:
        update_fql(q, phi, local, reward, phi_next, collided, gamma, alpha0, t, clocks,
                   delta[:, 0])
    elif fusion == 0:
        update_paper(q, phi, actions, reward, phi_next, collided, gamma, alpha0, t, clocks,
                     delta)
    else:
        update_crisp(q, phi, actions, reward, phi_next, collided, gamma, alpha0, t, clocks,
                     delta[:, 0])


@_jit
def grid_learn_step(fusion, learning, world, curves, scratch):
    """One step of learning in every world (a Learning, GridWorlds, Curves and
    LearnScratch). Returns the fewest episodes a world has done if an episode ended, else
    -1."""
    q, t, clocks, u, rand = learning.q, learning.t, learning.clocks, learning.u, learning.rand
    phi_table, phi_index = learning.phi_table, learning.phi_index
    rows, slot, map_index, cells = world.rows, world.slot, world.map_index, world.cells
    headings, steps, moves, rewards = world.headings, world.steps, world.moves, world.rewards
    total, length, forward, done = curves.total, curves.length, curves.forward, curves.done
    phi, phi_next, actions, local = scratch.phi, scratch.phi_next, scratch.actions, scratch.local
    reward, collided, truncated = scratch.reward, scratch.collided, scratch.truncated
    n_worlds, k = rows.shape[0], moves.shape[0]
    for n in range(n_worlds):
        _copy_row(phi_table, phi_index[rows[n]], phi, n)
    _choose(fusion, q, phi, learning.epsilon0, t, u, rand, actions, local)
    grid_move(actions, rows, world.blocked, moves, k, cells, headings, collided)
    for n in range(n_worlds):
        steps[n] += 1
        rows[n] = slot[map_index[n], cells[n, 0], cells[n, 1]] * k + headings[n]
        _copy_row(phi_table, phi_index[rows[n]], phi_next, n)
        turned = 1.0 if actions[n] != 0 else 0.0
        reward[n] = learning.penalty if collided[n] else (
            (rewards[rows[n]] if learning.fuzzy else 0.0) - learning.turn_cost * turned)
        truncated[n] = not collided[n] and steps[n] >= world.horizon
    _learn(fusion, q, phi, actions, local, reward, phi_next, collided, learning.gamma,
           learning.alpha0, t, clocks, scratch.delta)
    ended = False
    for n in range(n_worlds):
        total[n] += reward[n]
        length[n] += 1
        forward[n] += actions[n] == FORWARD_ID
        if not (collided[n] or truncated[n]):
            continue
        ended = True
        e = done[n]
        if e < curves.reward.shape[1]:
            curves.reward[n, e], curves.steps[n, e] = total[n], length[n]
            curves.collision[n, e] = collided[n]
            curves.forward_share[n, e] = forward[n] / length[n]
            done[n] += 1
        total[n], length[n], forward[n] = 0.0, 0, 0
        clocks[1, n] = 0
        restart_one(n, world.addresses, world.starts, world.start_first, world.start_count,
                    map_index, k, cells, headings, steps)
        rows[n] = slot[map_index[n], cells[n, 0], cells[n, 1]] * k + headings[n]
    return done.min() if ended else -1


@_jit
def grid_greedy_step(fusion, q, phi_table, world, tracks, scratch):
    """One step of greedy evaluation episodes in noise-free grid worlds (GridWorlds),
    those still alive: act on phi_table[rows[n]], move, count (Tracks). An episode that
    ends stays where it ended (it turns in place, which reaches no new cell). Returns how
    many episodes go on, and whether a table must be built first."""
    rows, slot, map_index, cells = world.rows, world.slot, world.map_index, world.cells
    headings, moves, horizon = world.headings, world.moves, world.horizon
    alive, steps, forward, collided = tracks.alive, tracks.steps, tracks.forward, tracks.collided
    visited = tracks.visited
    phi, actions, local, hit = scratch.phi, scratch.actions, scratch.local, scratch.hit
    n_worlds, k = rows.shape[0], moves.shape[0]
    for n in range(n_worlds):
        _copy_row(phi_table, rows[n], phi, n)
    if fusion == 1:
        greedy_fql(q, phi, actions, local)
    elif fusion == 0:
        greedy_paper(q, phi, actions)
    else:
        greedy_crisp(q, phi, actions)
    for n in range(n_worlds):
        if not alive[n]:
            actions[n] = LEFT_ID
    grid_move(actions, rows, world.blocked, moves, k, cells, headings, hit)
    going, unbuilt = 0, False
    for n in range(n_worlds):
        if not alive[n]:
            continue
        steps[n] += 1
        forward[n] += actions[n] == FORWARD_ID
        collided[n] |= hit[n]
        visited[n, cells[n, 0], cells[n, 1]] = True
        where = slot[map_index[n], cells[n, 0], cells[n, 1]]
        rows[n] = where * k + headings[n] if where >= 0 else -1
        unbuilt |= where < 0
        alive[n] = not hit[n] and steps[n] < horizon
        going += alive[n]
    return going, unbuilt

"""Greedy policies over batches of activations, and the two baselines.

Every policy maps phi (N, 27) to actions (N,), so evaluation and the
experiments run many worlds at once.
"""

import numpy as np

from fql_policy.agent import FUSIONS, N_ACTIONS, greedy_actions
from fql_sonar import Action
from fql_sonar.actions import FORWARD
from fql_sonar.fuzzy import N_STATES, NEAR, STATE_DIGITS


def _hand_rule(left, front, right):
    """The hand-written knowledge base: go forward unless something is near;
    turn away from a near side, or toward the more open side when the front is near."""
    if front == NEAR:
        return Action.TURN_LEFT if left >= right else Action.TURN_RIGHT
    if left == NEAR and right != NEAR:
        return Action.TURN_RIGHT
    if right == NEAR and left != NEAR:
        return Action.TURN_LEFT
    return Action.FORWARD


HAND_RULES = np.array([_hand_rule(*d) for d in STATE_DIGITS])
"""(27,): the hand-written controller's action for each state."""


def vote(phi, rule_actions):
    """Activation-weighted vote of per-state actions: rule_actions (27,) or (N, 27)."""
    onehot = np.eye(N_ACTIONS)[rule_actions]
    votes = np.einsum('ns,...sa->na', np.atleast_2d(phi), onehot)
    return np.argmax(votes, axis=1)


def greedy(q, fusion, phi):
    """The action each fusion takes with no exploration: q (27, 3) or one per scan
    (N, 27, 3), phi (N, 27) -> (N,)."""
    if fusion not in FUSIONS:
        raise ValueError(f'unknown fusion {fusion!r}')
    phi = np.ascontiguousarray(np.atleast_2d(phi), dtype=float)
    return greedy_actions(fusion, np.broadcast_to(q, (len(phi), N_STATES, N_ACTIONS)), phi)[0]


class Greedy:
    """A table's greedy policy (phi, rng) -> actions, for evaluation: `run_episodes` runs
    it compiled where a pose always reads the same. q (27, 3), or (N, 27, 3) one per
    world."""

    def __init__(self, q, fusion):
        if fusion not in FUSIONS:
            raise ValueError(f'unknown fusion {fusion!r}')
        self.q, self.fusion = np.asarray(q, dtype=float), fusion

    def __call__(self, phi, rng=None):
        return greedy(self.q, self.fusion, phi)

    def tables(self, n):
        """q as (n, 27, 3): one table per world."""
        return np.broadcast_to(self.q, (n, N_STATES, N_ACTIONS))


class CommitTurns:
    """No turn reverses the turn before it unless a forward step came between.

    A table without memory dithers in continuous motion: 15 degrees left, then right,
    in front of what it can neither pass nor face away from. Committed, it keeps turning
    the way it started until the way ahead is clear (docs/results.md, "Robustness").
    Acts on actions (N,), one robot each; reset() forgets the last turns."""

    def __init__(self):
        self.last = None

    def __call__(self, actions):
        actions = np.asarray(actions)
        if self.last is not None:
            reverse = (actions != FORWARD) & (self.last != FORWARD) & (actions != self.last)
            actions = np.where(reverse, self.last, actions)
        self.last = actions
        return actions

    def reset(self):
        self.last = None


def committed(policy):
    """policy (phi, rng) -> actions with its turns committed; make one per run."""
    commit = CommitTurns()
    return lambda phi, rng: commit(policy(phi, rng))


def fuzzy_baseline(phi, rng=None):
    return vote(phi, HAND_RULES)


def random_baseline(phi, rng):
    return rng.integers(N_ACTIONS, size=len(np.atleast_2d(phi)))


BASELINES = {'fuzzy': fuzzy_baseline, 'random': random_baseline}

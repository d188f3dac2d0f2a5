"""Greedy policies over batches of activations, and the two baselines.

Every policy maps phi (N, 27) to actions (N,), so evaluation and the
experiments run many worlds at once. `greedy` equals `Agent.act(explore=False)`.
"""

import numpy as np

from fql_policy.agent import N_ACTIONS
from fql_sonar import Action
from fql_sonar.fuzzy import NEAR, STATE_DIGITS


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


def greedy(q, variant, phi):
    """The action each fusion takes with no exploration; phi (N, 27) -> (N,)."""
    phi = np.atleast_2d(phi)
    if variant in ('paper', 'paper_probe'):
        fused = np.where(phi[:, :, None] > 0, phi[:, :, None] * q[None], -np.inf)
        return np.argmax(fused.reshape(len(phi), -1), axis=1) % N_ACTIONS
    if variant == 'fql':
        return vote(phi, np.argmax(q, axis=1))
    if variant == 'crisp':
        return np.argmax(q[np.argmax(phi, axis=1)], axis=1)
    raise ValueError(f'unknown variant {variant!r}')


def fuzzy_baseline(phi, rng=None):
    return vote(phi, HAND_RULES)


def random_baseline(phi, rng):
    return rng.integers(N_ACTIONS, size=len(np.atleast_2d(phi)))


BASELINES = {'fuzzy': fuzzy_baseline, 'random': random_baseline}

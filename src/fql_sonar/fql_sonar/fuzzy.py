"""Eq. 5-7 of the paper: memberships, the 27 fuzzy states, the fuzzy reward.

Distances are centimetres on the domain [0, 250]. NaN is not a distance: it
propagates, so callers can tell an invalid scan from a valid one.
"""

import itertools

import numpy as np

DOMAIN_CM = (0.0, 250.0)
CENTRES_CM = np.array([0.0, 125.0, 250.0])
SPREAD = 1500.0
# Each set is zero outside its interval (eq. 5); the closed ends sit on the
# domain edges so that clamped readings keep a membership.
LOWER_CM = np.array([0.0, 25.0, 150.0])
UPPER_CM = np.array([100.0, 225.0, 250.0])
LOWER_CLOSED = np.array([True, False, False])
UPPER_CLOSED = np.array([False, False, True])

NEAR, MIDDLE, FAR = 0, 1, 2
# Normalised activation below which a state is inactive (the agent's default).
ACTIVE_THRESHOLD = 1e-3

N_STATES = 27
STATE_DIGITS = np.array(list(itertools.product(range(3), repeat=3)))
"""(27, 3): the (left, front, right) set of each state, index 9a + 3b + c."""
STATE_CODES = tuple(''.join(map(str, d)) for d in STATE_DIGITS)


def state_reward(digits):
    """Eq. 6 on eq. 7: 20 exp(-(min(a, b, c) - 2)^2 / 2)."""
    m = np.min(digits, axis=-1)
    return 20.0 * np.exp(-((m - 2.0) ** 2) / 2.0)


STATE_REWARDS = state_reward(STATE_DIGITS)


def memberships(d_cm):
    """(near, middle, far) memberships of eq. 5; shape d.shape + (3,)."""
    d = np.clip(np.asarray(d_cm, dtype=float), *DOMAIN_CM)[..., None]
    above = np.where(LOWER_CLOSED, d >= LOWER_CM, d > LOWER_CM)
    below = np.where(UPPER_CLOSED, d <= UPPER_CM, d < UPPER_CM)
    mu = np.where(above & below, np.exp(-((d - CENTRES_CM) ** 2) / SPREAD), 0.0)
    return np.where(np.isnan(d), np.nan, mu)


def activations(d_cm):
    """Raw product activations of the 27 states; input (..., 3), output (..., 27)."""
    mu = memberships(d_cm)
    left, front, right = mu[..., 0, :], mu[..., 1, :], mu[..., 2, :]
    act = left[..., :, None, None] * front[..., None, :, None] * right[..., None, None, :]
    return act.reshape(act.shape[:-3] + (N_STATES,))


def normalise(act):
    """Activations scaled to sum to 1 over the last axis.

    Raises ValueError on a zero or NaN total: that is an invalid scan, and a
    silent division would hide it.
    """
    act = np.asarray(act, dtype=float)
    total = act.sum(axis=-1, keepdims=True)
    if not np.all(total > 0.0):
        raise ValueError('activations have a zero or NaN total: invalid scan')
    return act / total


def fuzzy_reward(d_cm):
    """Activation-weighted mean of STATE_REWARDS; shape d.shape[:-1].

    NaN where a reading is NaN; ValueError if a valid scan activates nothing.
    """
    act = activations(d_cm)
    total = act.sum(axis=-1)
    if np.any(total == 0.0):
        raise ValueError('activations have a zero total: invalid scan')
    # Elementwise, not a matmul: BLAS rounds a batch differently from one row.
    return (act * STATE_REWARDS).sum(axis=-1) / total

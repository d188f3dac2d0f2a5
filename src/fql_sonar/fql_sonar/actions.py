from enum import IntEnum


class Action(IntEnum):
    """The one action vocabulary shared by the agent, the sim and the driver."""

    FORWARD = 0
    TURN_LEFT = 1
    TURN_RIGHT = 2


ACTION_NAMES = tuple(a.name.lower() for a in Action)


# The members as module names, for per-step code: on Python 3.11 every Action.X is a
# class attribute lookup that costs about a microsecond.
FORWARD, TURN_LEFT, TURN_RIGHT = Action
# And as plain ints, for array code: numpy compares an array with an int in a fifth of
# the time it takes with an IntEnum member, and numba compiles them as constants.
FORWARD_ID, LEFT_ID, RIGHT_ID = (int(a) for a in Action)

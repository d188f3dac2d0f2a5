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

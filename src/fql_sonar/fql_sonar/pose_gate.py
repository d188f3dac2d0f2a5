"""Which odometry poses the learner takes: one that moves further than the robot can
between two messages, or whose stamp lies ahead of the clock, is refused, so one bad
pose cannot wipe the sonar memory or move a remembered wall to the wrong sensor."""

import math


class PoseGate:
    """Refusals of odometry poses against the last one taken.

    max_step_m: the farthest two consecutive poses may lie apart (a sim step or a gait
    cycle is a few cm). fresh_s: a last pose older than this, by stamp, no longer
    anchors: a source that restarted its odometry is taken again once it has been
    refused that long (the memory has forgotten by then). ahead_s: how far a stamp may
    lie ahead of the clock.
    """

    def __init__(self, max_step_m, fresh_s, ahead_s):
        self.max_step_m, self.fresh_s, self.ahead_s = max_step_m, fresh_s, ahead_s
        self.last = None  # (x, y, stamp) of the last pose taken
        self.moved_after = None  # the robot was moved: a pose newer than this anchors

    def moved(self, after_stamp):
        """The robot was put elsewhere (a sim's reset): its next pose stamped after
        after_stamp is taken wherever it is."""
        self.moved_after = after_stamp

    def refusal(self, x, y, stamp, now):
        """Why the pose (x, y) m stamped `stamp` s is refused at clock `now` s, or None
        when it is taken (it then anchors the next one)."""
        if stamp > now + self.ahead_s:
            return (f'its stamp {stamp:.3f} s is {stamp - now:.3f} s ahead of this node\'s '
                    f'clock (more than {self.ahead_s} s)')
        anchored = (self.last is not None and stamp - self.last[2] <= self.fresh_s
                    and not (self.moved_after is not None and stamp > self.moved_after))
        if anchored:
            step = math.hypot(x - self.last[0], y - self.last[1])
            if step > self.max_step_m:
                return (f'it lies {step:.3f} m from the last pose, further than the robot '
                        f'moves between two messages (odom_max_step_m {self.max_step_m})')
        if self.moved_after is not None and stamp > self.moved_after:
            self.moved_after = None
        self.last = (x, y, stamp)
        return None

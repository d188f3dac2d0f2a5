"""Dead reckoning with the errors a walking robot's has (ROS-free).

The CR-6 counts the strides and turns its gait sent; the ground does not always take
them as sent. Three errors, each from the robot's own generator:

- stride scale: every stride of an episode is `1 + e` times as long as counted, with e
  drawn once an episode (a leg calibration that is off, a carpet);
- turn error: each turn is off by a Gaussian of `odom_turn_sd_deg`;
- slip: each stride also moves the estimate by a Gaussian of `odom_slip_m`, along and
  across the heading.

The estimate starts at the episode's true pose (the odom frame's origin is where the
robot woke up, REP 105) and integrates the motion, so its error grows with distance.
"""

import numpy as np


class Odometry:
    """N robots' odometry poses (N, 3): x, y (m) and heading (rad) in their odom frame."""

    BLOCK = 255  # standard normals drawn at a time from each robot's generator

    def __init__(self, config, seeds):
        self.config = config
        # Their own streams: the world's draws, and so its episodes, stay as they were.
        self.rngs = [np.random.default_rng([int(s), 0x0D0]) for s in seeds]
        self.poses = np.zeros((len(self.rngs), 3))
        self.scale = np.ones(len(self.rngs))
        # Each generator's normals in the order it draws them one by one (numpy's normal
        # is loc + scale * a standard normal): a call a robot a step cost more than the
        # rest of the step for 200 robots.
        self.normals = np.empty((len(self.rngs), self.BLOCK))
        self.cursor = np.full(len(self.rngs), self.BLOCK)

    def _draw(self, rows, k):
        """(len(rows), k) of each row's next standard normals."""
        rows = np.asarray(rows, dtype=np.intp)
        for n in rows[self.cursor[rows] + k > self.BLOCK]:
            left = self.normals[n, self.cursor[n]:].copy()
            self.normals[n] = np.concatenate([left, self.rngs[n].standard_normal(
                self.BLOCK - len(left))])
            self.cursor[n] = 0
        z = np.take_along_axis(self.normals[rows], self.cursor[rows, None] + np.arange(k), 1)
        self.cursor[rows] += k
        return z

    def reset(self, rows, xy, theta):
        """New episodes in rows, from their true poses xy (n, 2) and theta (n,)."""
        sd = self.config.odom_stride_sd
        if sd:
            self.scale[rows] = 1.0 + (0.0 + sd * self._draw(rows, 1)[:, 0])
        else:
            self.scale[rows] = 1.0
        self.poses[rows, :2] = xy
        self.poses[rows, 2] = theta

    def step(self, forward_m, turn_rad):
        """Integrate each robot's counted motion (N,): turn, then stride (as the world
        moves). Returns the poses."""
        cfg = self.config
        n = len(self.rngs)
        turn_sd, slip = np.radians(cfg.odom_turn_sd_deg), cfg.odom_slip_m
        noise = np.zeros((n, 3))
        if turn_sd or slip:
            noise = (0.0 + self._draw(np.arange(n), 3)) * (turn_sd, slip, slip)
        turned = turn_rad != 0
        strode = forward_m != 0
        theta = self.poses[:, 2] + turn_rad + np.where(turned, noise[:, 0], 0.0)
        along = forward_m * self.scale + np.where(strode, noise[:, 1], 0.0)
        across = np.where(strode, noise[:, 2], 0.0)
        c, s = np.cos(theta), np.sin(theta)
        self.poses[:, 0] += along * c - across * s
        self.poses[:, 1] += along * s + across * c
        self.poses[:, 2] = np.mod(theta, 2 * np.pi)
        return self.poses


class Slip:
    """The same errors the other way round, for a body that is moved by what it sent
    (the emulator): each push really goes `1 + e` times as far, slips along the heading,
    and turns off by the turn error, all in proportion to the push's share of a whole
    stride or turn. The driver's odometry, which counts what it sent, then drifts from
    the body as a real robot's does."""

    def __init__(self, config, rng):
        self.config, self.rng = config, rng
        sd = config.odom_stride_sd
        self.scale = 1.0 + (rng.normal(0.0, sd) if sd else 0.0)

    def __call__(self, forward_m, turn_rad):
        """The body's (forward m, turn rad) for a push of (forward_m, turn_rad)."""
        cfg = self.config
        if forward_m and cfg.odom_slip_m:
            share = abs(forward_m) / cfg.stride_m
            forward_m = forward_m * self.scale + self.rng.normal(0.0, cfg.odom_slip_m * share)
        elif forward_m:
            forward_m *= self.scale
        if turn_rad and cfg.odom_turn_sd_deg:
            share = abs(turn_rad) / np.radians(cfg.turn_deg)
            turn_rad += self.rng.normal(0.0, np.radians(cfg.odom_turn_sd_deg) * share)
        return forward_m, turn_rad

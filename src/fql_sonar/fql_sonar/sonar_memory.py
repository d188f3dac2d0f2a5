"""A memory of where echoes came from, moved with odometry (ROS-free).

A smooth wall met at a shallow angle sends the ping away: the sonar reads +inf for as
long as the heading lasts, and a memoryless state takes that for open space. As the
occupancy grids of Moravec and Elfes and the histogram grid of Borenstein and Koren do,
the memory keeps each echo as a point in the odometry frame (REP 105's `odom`) and
gives each sensor the nearest remembered point in its sector, with the live reading if
that is nearer. A wall heard at a good angle is still there when the heading turns it
silent.

- Silence clears nothing: a lost echo is what the memory is for. A finite reading
  clears the remembered points that its beam shows are not there (nearer than the
  reading by more than `clear_margin_m`), as Nav2's range layer clears a cone.
- Points age out after the robot has walked `keep_m` (odometry drifts with distance)
  or after `keep_scans` scans, whichever comes first.
- Without odometry (a pose of NaN) the memory forgets everything and passes the live
  readings through: it cannot move points it cannot place.

The fuzzy inputs stay the three distances of the paper: only where they come from
changes. Arrays hold one row per robot, as `SonarFilter`'s do.
"""

from dataclasses import dataclass

import numpy as np

# Where a too-close reading (-inf, or 0) is kept: on its sensor's axis, so that the
# sector it belongs to is known.
CONTACT_M = 1e-3


@dataclass(frozen=True)
class MemoryConfig:
    keep_m: float = 1.0  # forget an echo once the robot has walked this far since it
    keep_scans: int = 100  # ... or after this many scans (10 s at the sonar's 10 Hz)
    sector_deg: float = 22.5  # half-width of a sensor's sector: 22.5 tiles -67.5..67.5
    beam_deg: float = 15.0  # half-width of the beam a finite reading clears
    remember_below_m: float = 1.0  # only echoes nearer than this are kept
    clear_margin_m: float = 0.05
    sonar_angles_deg: tuple[float, ...] = (45.0, 0.0, -45.0)  # left, front, right

    def __post_init__(self):
        checks = [
            (self.keep_m > 0, f'keep_m must be > 0, got {self.keep_m}'),
            (self.keep_scans >= 1, f'keep_scans must be >= 1, got {self.keep_scans}'),
            (0 < self.sector_deg <= 180, f'sector_deg must be in (0, 180], got {self.sector_deg}'),
            (0 <= self.beam_deg <= 90, f'beam_deg must be in [0, 90], got {self.beam_deg}'),
            (self.remember_below_m > 0,
             f'remember_below_m must be > 0, got {self.remember_below_m}'),
            (self.clear_margin_m >= 0, f'clear_margin_m must be >= 0, got {self.clear_margin_m}'),
            (len(self.sonar_angles_deg) == 3, 'need three sonar angles (left, front, right)'),
        ]
        for ok, message in checks:
            if not ok:
                raise ValueError(f'MemoryConfig: {message}')


class SonarMemory:
    """Remembered echoes of `robots` robots, `keep_scans` scans of three each."""

    def __init__(self, config=None, robots=1):
        self.config = cfg = config or MemoryConfig()
        self.points = np.zeros((robots, cfg.keep_scans, 3, 2))  # odom x, y of each echo
        self.kept = np.zeros((robots, cfg.keep_scans, 3), dtype=bool)
        self.walked_at = np.zeros((robots, cfg.keep_scans))  # the odometer at each scan
        self.odometer = np.zeros(robots)  # m walked
        self.last_xy = np.full((robots, 2), np.nan)
        self.scan = np.zeros(robots, dtype=np.int64)  # scans seen: the ring's write slot
        self.angles = np.radians(np.asarray(cfg.sonar_angles_deg, dtype=float))

    def reset(self, rows=None):
        """Forget every echo: a new episode (all rows, or those in `rows`)."""
        index = slice(None) if rows is None else rows
        self.kept[index] = False
        self.odometer[index] = 0.0
        self.last_xy[index] = np.nan
        self.scan[index] = 0

    def __call__(self, ranges_m, poses, heard=None):
        """ranges_m (N, 3): what to act on (live, or filtered); poses (N, 3): odom x, y
        (m) and heading (rad), NaN where there is no odometry; heard (N, 3): the live
        echoes to remember (default ranges_m). Returns (N, 3): each sensor's nearer of
        its reading and its sector's nearest remembered echo."""
        ranges = np.array(ranges_m, dtype=float)
        poses = np.asarray(poses, dtype=float)
        heard = ranges if heard is None else np.asarray(heard, dtype=float)
        blind = np.isnan(poses).any(axis=1)
        if blind.any():
            self.reset(blind)
        self._walk(poses, ~blind)
        see = ~blind
        dist, bearing = self._relative(poses)
        self._clear(heard, dist, bearing, see)
        out = np.minimum(ranges, self._nearest(dist, bearing, see))
        self._remember(heard, poses, see)
        return out

    def _walk(self, poses, see):
        step = np.hypot(*(poses[:, :2] - self.last_xy).T)
        self.odometer += np.where(see & np.isfinite(step), step, 0.0)
        self.last_xy[see] = poses[see, :2]
        old = self.odometer[:, None] - self.walked_at > self.config.keep_m
        self.kept &= ~old[:, :, None]

    def _relative(self, poses):
        """Each point's distance (N, S, 3) from the robot, and its bearing from each
        sensor's axis (N, S, 3, 3: the last axis is the sensor), in (-pi, pi]."""
        d = self.points - poses[:, None, None, :2]
        dist = np.hypot(d[..., 0], d[..., 1])
        heading = poses[:, 2][:, None, None, None] + self.angles
        bearing = np.arctan2(d[..., 1], d[..., 0])[..., None] - heading
        return dist, np.angle(np.exp(1j * bearing))

    def _clear(self, heard, dist, bearing, see):
        """A finite reading shows its beam empty short of it."""
        beam = np.abs(bearing) <= np.radians(self.config.beam_deg)
        reading = np.where(np.isfinite(heard) & see[:, None], heard, -np.inf)  # -inf: no echo
        short = dist[..., None] < reading[:, None, None, :] - self.config.clear_margin_m
        self.kept &= ~(beam & short).any(axis=3)

    def _nearest(self, dist, bearing, see):
        inside = (np.abs(bearing) <= np.radians(self.config.sector_deg)) & \
            self.kept[..., None] & see[:, None, None, None]
        near = np.where(inside, dist[..., None], np.inf)
        return near.min(axis=(1, 2))

    def _remember(self, heard, poses, see):
        slot = self.scan % self.config.keep_scans
        rows = np.arange(len(heard))
        r = np.where(heard < CONTACT_M, CONTACT_M, heard)  # -inf: too close
        keep = see[:, None] & (r < self.config.remember_below_m)
        direction = poses[:, 2][:, None] + self.angles
        xy = poses[:, None, :2] + np.where(keep, r, 0.0)[..., None] * np.stack(
            [np.cos(direction), np.sin(direction)], axis=-1)
        self.points[rows, slot] = xy
        self.kept[rows, slot] = keep
        self.walked_at[rows, slot] = self.odometer
        self.scan += see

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
- The front's sector is its sonar's beam; the sides' reach round to beside the robot.
  An echo nearer than `block_m` anywhere ahead of the robot's side-to-side axis is in
  the front's sector too, as the next stride would hit it: `near` spans 0-1 m, and a
  chair leg 5 cm off the robot's flank reads as a wall 50 cm away would. With `path_m`,
  an echo ahead within that of the line the robot walks is in the front's sector too:
  a corridor's wall that the robot closes on at a glancing angle, which no sonar hears
  then, reads ahead, and one that it walks along does not.
- Points age out after the robot has walked `keep_m` (odometry drifts with distance)
  or after `keep_scans` scans, whichever comes first.
- Without odometry (a pose of NaN) the memory forgets everything and passes the live
  readings through: it cannot move points it cannot place.

The fuzzy inputs stay the three distances of the paper: only where they come from
changes. Arrays hold one row per robot, as `SonarFilter`'s do.
"""

from dataclasses import dataclass

import numba
import numpy as np

from fql_sonar.settings import check

# Where a too-close reading (-inf, or 0) is kept: on its sensor's axis, so that the
# sector it belongs to is known.
CONTACT_M = 1e-3


# (field, type, lowest, highest, help): the learner's parameter is memory_<field>.
MEMORY_SETTINGS = [
    ('keep_m', float, 0.001, 100.0, 'm walked before a remembered echo is forgotten'),
    ('keep_scans', int, 1, 10**5, 'scans before a remembered echo is forgotten'),
    ('sector_deg', float, 0.1, 180.0,
     "half-width of a side sensor's sector, degrees (45: round to beside the robot)"),
    ('front_sector_deg', float, 0.1, 180.0,
     "half-width of the front sensor's sector, degrees: its sonar's own beam"),
    ('block_m', float, 0.0, 1.0, 'm: an echo this near, anywhere ahead of the side-to-side '
     'axis, is in the front sector too: a stride would hit it'),
    ('path_m', float, 0.0, 1.0, "m: an echo ahead within this of the robot's line of travel "
     'is in the front sector too (0: off)'),
    ('beam_deg', float, 0.0, 90.0, 'half-width of the beam a finite reading clears, degrees'),
    ('below_m', float, 0.001, 100.0, 'm: only echoes nearer than this are remembered'),
    ('clear_margin_m', float, 0.0, 1.0,
     'm: a finite reading clears the echoes nearer than it by more than this'),
]


@dataclass(frozen=True)
class MemoryConfig:
    keep_m: float = 1.0  # odometry drifts with distance
    keep_scans: int = 100  # 10 s at the sonar's 10 Hz
    # 45: the side sectors cover 0-90 degrees each side, so what is beside the robot
    # stays in view.
    sector_deg: float = 45.0
    # The front sonar's own beam (hc_sr04: 30 degrees wide). Wider, the walls of a
    # corridor, or the one the robot walks along, read as something ahead, and the robot
    # turns where it could walk (docs/results.md, "Rooms").
    front_sector_deg: float = 15.0
    # What a stride would hit: the body's radius (5 cm) and a stride (4 cm), and 3 cm
    # more, as an echo comes back along the sonar's axis, not from the obstacle's nearest
    # point (at 10 cm one run in 300 among small blobs still touched). With the narrow
    # front, an echo beside the robot's nose is in no sector that says "ahead" but this.
    block_m: float = 0.12
    # 0: off, as both shipped tables run. Learning with it at 0.3-0.5 m, the as-built
    # CR-6's tables walked corridors more but were fragile across seeds (docs/results.md,
    # "Corridors").
    path_m: float = 0.0
    beam_deg: float = 15.0
    below_m: float = 1.0
    clear_margin_m: float = 0.05
    sonar_angles_deg: tuple[float, ...] = (45.0, 0.0, -45.0)  # left, front, right
    # Where each sonar sits on the body, x forward and y left (m): echoes are placed from
    # there, and each sensor reads the remembered points from there. The CR-6's are 7-10
    # cm ahead of its centre (the calibration's sonar_mounts); a disc's are at its centre.
    sonar_mounts_m: tuple[tuple[float, float], ...] = ((0.0, 0.0),) * 3

    def __post_init__(self):
        check(self, MEMORY_SETTINGS)
        if len(self.sonar_angles_deg) != 3:
            raise ValueError('MemoryConfig: need three sonar angles (left, front, right)')
        if np.shape(self.sonar_mounts_m) != (3, 2) or \
                not np.isfinite(np.asarray(self.sonar_mounts_m, dtype=float)).all():
            raise ValueError('MemoryConfig: need three sonar mounts (x, y in m), left, '
                             f'front, right, got {self.sonar_mounts_m!r}')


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
        self.mounts = np.asarray(cfg.sonar_mounts_m, dtype=float)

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
        ranges = np.array(ranges_m, dtype=float).reshape(-1, 3)
        poses = np.ascontiguousarray(poses, dtype=float).reshape(-1, 3)
        heard = ranges if heard is None else np.ascontiguousarray(heard, dtype=float)
        cfg = self.config
        out = np.empty_like(ranges)
        _scan(ranges, poses, heard.reshape(-1, 3), self.points, self.kept, self.walked_at,
              self.odometer, self.last_xy, self.scan, self.angles, self.mounts, cfg.keep_m,
              np.radians([cfg.sector_deg, cfg.front_sector_deg, cfg.sector_deg]),
              np.radians(cfg.beam_deg), cfg.below_m, cfg.clear_margin_m, cfg.block_m, cfg.path_m,
              out)
        return out


@numba.njit(cache=True, nogil=True)
def _scan(ranges, poses, heard, points, kept, walked_at, odometer, last_xy, scan, angles,
          mounts, keep_m, sector, beam, below, margin, block, path, out):
    """One scan of each robot (row). Compiled: numpy's arrays of every point against
    every sensor cost 6 ms a step for 60 robots, a hundred times this loop."""
    slots = points.shape[1]
    tan2 = _cone_tan2(sector, beam)
    box = _box(block, path)
    axes = np.empty((3, 2))
    for i in range(ranges.shape[0]):
        x, y, yaw = poses[i, 0], poses[i, 1], poses[i, 2]
        if np.isnan(x) or np.isnan(y) or np.isnan(yaw):  # no odometry: forget, pass
            kept[i] = False
            odometer[i], last_xy[i, 0], last_xy[i, 1], scan[i] = 0.0, np.nan, np.nan, 0
            out[i] = ranges[i]
            continue
        step = np.hypot(x - last_xy[i, 0], y - last_xy[i, 1])
        if np.isfinite(step):
            odometer[i] += step
        last_xy[i, 0], last_xy[i, 1] = x, y
        c, s_ = np.cos(yaw), np.sin(yaw)
        origin = np.empty((3, 2))  # each sonar's place in the odom frame
        for k in range(3):
            origin[k, 0] = x + mounts[k, 0] * c - mounts[k, 1] * s_
            origin[k, 1] = y + mounts[k, 0] * s_ + mounts[k, 1] * c
            axes[k, 0], axes[k, 1] = np.cos(yaw + angles[k]), np.sin(yaw + angles[k])
        near = np.full(3, np.inf)
        for s in range(slots):
            if odometer[i] - walked_at[i, s] > keep_m:
                kept[i, s] = False
                continue
            for k in range(3):
                if kept[i, s, k]:
                    seen = _cones(points[i, s, k], x, y, origin, axes, tan2, box)
                    if seen:
                        kept[i, s, k] = _look(points[i, s, k], x, y, yaw, origin, angles,
                                              heard[i], sector, beam, margin, block, path,
                                              near, seen)
        for k in range(3):
            r = ranges[i, k]
            out[i, k] = near[k] if near[k] < r else r  # NaN, an invalid reading, stays
        slot = scan[i] % slots
        for k in range(3):
            r = max(heard[i, k], CONTACT_M)  # -inf: too close
            keep = r < below  # NaN and +inf: nothing to keep
            a = yaw + angles[k]
            points[i, slot, k, 0] = origin[k, 0] + (r * np.cos(a) if keep else 0.0)
            points[i, slot, k, 1] = origin[k, 1] + (r * np.sin(a) if keep else 0.0)
            kept[i, slot, k] = keep
        walked_at[i, slot] = odometer[i]
        scan[i] += 1


@numba.njit(cache=True, nogil=True)
def _box(block, path):
    """Half the side of the square about the robot's centre that _cones flags (bit 3) for
    the front's own tests: within block, or anywhere with a path (a point the robot heard,
    turned from and walked away from may lie ahead at any distance)."""
    return np.inf if path > 0.0 else block


@numba.njit(cache=True, nogil=True)
def _cone_tan2(sector, beam):
    """Each sensor's cone for _cones: a point further off its axis than its sector and
    the clearing beam is neither counted nor cleared by it, so it is screened without a
    square root or an angle (squared tangents, a margin of 1e-6 rad)."""
    tan2 = np.empty(3)
    for k in range(3):
        widest = max(beam, sector[k]) + 1e-6
        tan2[k] = np.tan(widest) ** 2 if widest < np.pi / 2 else np.inf
    return tan2


@numba.njit(cache=True, nogil=True, inline='always')
def _cones(point, x, y, origin, axes, tan2, block):
    """Which sensors' cones (axes (3, 2), unit; tan2 (3,), each cone's squared tangent)
    may hold the point: bit j for sensor j, and bit 3 where it lies within block of the
    centre on both axes. 0: it changes nothing."""
    seen = 8 if abs(point[0] - x) <= block + 1e-9 and abs(point[1] - y) <= block + 1e-9 \
        else 0
    for j in range(3):
        dx, dy = point[0] - origin[j, 0], point[1] - origin[j, 1]
        along = dx * axes[j, 0] + dy * axes[j, 1]
        side = dx * axes[j, 1] - dy * axes[j, 0]
        # At the sensor (no bearing), a cone of 90 degrees or more, or inside the cone.
        if along == 0.0 and side == 0.0 or tan2[j] == np.inf or \
                along > 0.0 and side * side <= tan2[j] * along * along * (1.0 + 1e-6):
            seen |= 1 << j
    return seen


@numba.njit(cache=True, nogil=True, inline='always')
def _look(point, x, y, yaw, origin, angles, heard, sector, beam, margin, block, path, near,
          seen):
    """A remembered point against the three sensors, each seeing it from its place
    (origin (3, 2)): False if a finite reading's beam shows it is not there; else it
    counts in the sectors it lies in (near, updated): sector (3,) holds their
    half-widths, and block the front's reach beside the robot, from its centre. seen:
    _cones' bits; a sensor whose cone cannot hold the point neither clears nor counts it."""
    inside = np.zeros(3, dtype=np.bool_)
    dist = np.empty(3)
    for j in range(3):
        if not seen >> j & 1:
            continue
        dx, dy = point[0] - origin[j, 0], point[1] - origin[j, 1]
        dist[j] = np.hypot(dx, dy)
        b = np.angle(np.exp(1j * (np.arctan2(dy, dx) - (yaw + angles[j]))))
        if np.isfinite(heard[j]) and abs(b) <= beam and dist[j] < heard[j] - margin:
            return False
        inside[j] = abs(b) < sector[j]
    dx, dy = point[0] - x, point[1] - y
    if seen & 8 and np.hypot(dx, dy) < block and \
            abs(np.angle(np.exp(1j * (np.arctan2(dy, dx) - yaw)))) < np.pi / 2:
        inside[1] = True  # ahead of the side-to-side axis, and near: in a stride's way
        dist[1] = np.hypot(point[0] - origin[1, 0], point[1] - origin[1, 1])
    if seen & 8 and path > 0.0:
        c, s_ = np.cos(yaw), np.sin(yaw)
        if dx * c + dy * s_ > 0.0 and abs(dy * c - dx * s_) < path:
            inside[1] = True  # where the robot's width walks
            dist[1] = np.hypot(point[0] - origin[1, 0], point[1] - origin[1, 1])
    for j in range(3):
        if inside[j] and dist[j] < near[j]:
            near[j] = dist[j]
    return True

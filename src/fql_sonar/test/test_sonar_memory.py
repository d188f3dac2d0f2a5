import math

import numpy as np
import pytest

from fql_sonar.sonar_memory import (
    CONTACT_M,
    MemoryConfig,
    SonarMemory,
    _box,
    _cone_tan2,
    _cones,
    _look,
)

INF = math.inf
SILENT = [INF, INF, INF]


def at(x, y, degrees):
    return [[x, y, math.radians(degrees)]]


def scan(memory, ranges, pose, heard=None):
    out = memory([ranges], pose, None if heard is None else [heard])
    return out[0].tolist()


def test_a_wall_heard_head_on_stays_when_the_heading_turns_it_silent():
    m = SonarMemory()
    assert scan(m, [INF, 0.3, INF], at(0, 0, 0)) == [INF, 0.3, INF]
    # Turned 10 degrees left, the wall's echo goes elsewhere: the sonar hears nothing.
    left, front, right = scan(m, SILENT, at(0, 0, 10))
    assert front == pytest.approx(0.3, abs=1e-15) and left == INF
    assert right == front  # 10 degrees right of the front axis is in the right's sector too


def test_the_front_sector_is_the_front_sonars_beam():
    m = SonarMemory()
    scan(m, [INF, 0.3, INF], at(0, 0, 0))
    # Turned 20 degrees left: past the front's 15 degrees, in the right's 0-90.
    assert scan(m, SILENT, at(0, 0, 20)) == [INF, INF, pytest.approx(0.3, abs=1e-15)]


@pytest.mark.parametrize(('heading', 'front', 'right'),
                         [(60, 0.08, 0.08), (85, 0.08, 0.08), (95, INF, INF)])
def test_an_echo_beside_the_robots_nose_blocks_a_stride(heading, front, right):
    m = SonarMemory()
    scan(m, [INF, 0.08, INF], at(0, 0, 0))  # a chair leg 8 cm ahead
    # Turned left: the leg is on the right flank, ahead of the side-to-side axis up to
    # 90 degrees and behind it past (and past the right sector's 90 degrees too).
    assert scan(m, SILENT, at(0, 0, heading)) == [INF, pytest.approx(front, abs=1e-15),
                                                  pytest.approx(right, abs=1e-15)]


def test_an_echo_past_block_m_stays_in_its_side_sector():
    m = SonarMemory()
    scan(m, [INF, 0.2, INF], at(0, 0, 0))
    assert scan(m, SILENT, at(0, 0, 60)) == [INF, INF, pytest.approx(0.2, abs=1e-15)]


def test_a_remembered_echo_moves_with_a_stride_and_with_a_turn():
    m = SonarMemory(MemoryConfig(sector_deg=22.5))  # sectors that do not overlap
    scan(m, [INF, 0.3, INF], at(1.0, 2.0, 90))  # a wall 30 cm north of (1, 2)
    assert scan(m, SILENT, at(1.0, 2.04, 90))[1] == pytest.approx(0.26, abs=1e-12)
    # Turned 45 degrees left: the echo is now on the right sensor's axis.
    left, front, right = scan(m, SILENT, at(1.0, 2.04, 135))
    assert right == pytest.approx(0.26, abs=1e-12) and front == left == INF
    # Past the right sector's edge (-67.5 degrees from the heading): not in any sector.
    assert scan(m, SILENT, at(1.0, 2.04, 160)) == SILENT


@pytest.mark.parametrize(('path_m', 'heading', 'front'),
                         [(0.4, 0, 0.5), (0.3, 0, INF), (0.4, 180, INF), (0.0, 0, INF)])
def test_an_echo_in_the_robots_way_reads_ahead(path_m, heading, front):
    m = SonarMemory(MemoryConfig(path_m=path_m))
    # The left sonar hears a wall 0.5 m out: 0.354 m ahead of the robot and 0.354 m left.
    assert scan(m, [0.5, INF, INF], at(0, 0, 0)) == [0.5, INF, INF]
    # Within path_m of the line the robot walks, it is ahead: the next strides would meet
    # it. Behind the robot (turned round) it is not.
    assert scan(m, SILENT, at(0, 0, heading))[1] == pytest.approx(front, abs=1e-15)


def test_the_live_reading_wins_when_it_is_nearer():
    m = SonarMemory()
    scan(m, [0.5, 0.3, INF], at(0, 0, 0))
    assert scan(m, [0.2, INF, INF], at(0, 0, 0)) == [0.2, 0.3, INF]


def test_echoes_age_out_with_distance_walked():
    m = SonarMemory(MemoryConfig(keep_m=0.1))
    scan(m, [INF, 0.9, INF], at(0, 0, 0))
    assert scan(m, SILENT, at(0.08, 0, 0))[1] == pytest.approx(0.82, abs=1e-12)
    assert scan(m, SILENT, at(0.12, 0, 0))[1] == INF  # 12 cm walked


def test_echoes_age_out_with_scans():
    m = SonarMemory(MemoryConfig(keep_scans=3))
    scan(m, [INF, 0.3, INF], at(0, 0, 0))
    fronts = [scan(m, SILENT, at(0, 0, 0))[1] for _ in range(4)]
    assert fronts == [0.3, 0.3, 0.3, INF]  # used 3 scans on, then written over


def test_a_finite_reading_clears_what_its_beam_shows_is_not_there():
    m = SonarMemory()
    scan(m, [INF, 0.3, INF], at(0, 0, 0))  # a person who walked away
    assert scan(m, [INF, 0.8, INF], at(0, 0, 0))[1] == 0.8
    assert scan(m, SILENT, at(0, 0, 0))[1] == pytest.approx(0.8)  # remembered instead


def test_without_odometry_the_live_readings_pass_and_the_memory_forgets():
    m = SonarMemory()
    scan(m, [INF, 0.3, INF], at(0, 0, 0))
    assert scan(m, [0.7, INF, INF], [[np.nan] * 3]) == [0.7, INF, INF]
    assert scan(m, SILENT, at(0, 0, 0)) == SILENT  # nothing from before the gap


def test_rows_are_separate_robots_and_reset_by_row():
    m = SonarMemory(robots=2)
    poses = [[0, 0, 0], [5, 5, 0]]
    m([[INF, 0.3, INF], [INF, 0.6, INF]], poses)
    m.reset([1])
    out = m([SILENT, SILENT], poses)
    assert out.tolist() == [[INF, 0.3, INF], SILENT]


def test_far_echoes_and_too_close_readings():
    m = SonarMemory(MemoryConfig(below_m=0.5))
    scan(m, [-INF, 0.8, INF], at(0, 0, 0))  # -inf: too close, at the sensor
    left, front, right = scan(m, SILENT, at(0, 0, 0))
    # 0.8 m was not kept; the too-close echo, 1 mm off the nose, blocks a stride too.
    assert left == front == pytest.approx(CONTACT_M) and right == INF


def test_nan_stays_an_invalid_reading():
    m = SonarMemory()
    scan(m, [INF, 0.3, INF], at(0, 0, 0))
    out = scan(m, [np.nan, INF, INF], at(0, 0, 0))
    assert math.isnan(out[0]) and out[1] == 0.3


@pytest.mark.parametrize(('field', 'value'), [('keep_m', 0.0), ('keep_scans', 0),
                                              ('sector_deg', 0.0), ('beam_deg', 91.0),
                                              ('below_m', -1.0), ('front_sector_deg', 0.0),
                                              ('block_m', -0.1)])
def test_bad_settings_are_refused_by_name(field, value):
    with pytest.raises(ValueError, match=field):
        MemoryConfig(**{field: value})


class NumpyMemory(SonarMemory):
    """The memory in numpy arrays: the reference the compiled kernel is held to."""

    def __call__(self, ranges_m, poses, heard=None):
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
        cfg = self.config
        sectors = np.radians([cfg.sector_deg, cfg.front_sector_deg, cfg.sector_deg])
        inside = np.abs(bearing) < sectors
        ahead = np.abs(np.angle(np.exp(1j * (bearing[..., 1] + self.angles[1])))) < np.pi / 2
        inside[..., 1] |= ahead & (dist < cfg.block_m)
        if cfg.path_m > 0:
            # The bearing from the front's axis, which is the heading: the distance along
            # it and across it.
            along, across = dist * np.cos(bearing[..., 1]), dist * np.sin(bearing[..., 1])
            inside[..., 1] |= (along > 0) & (np.abs(across) < cfg.path_m)
        inside &= self.kept[..., None] & see[:, None, None, None]
        near = np.where(inside, dist[..., None], np.inf)
        return near.min(axis=(1, 2))

    def _remember(self, heard, poses, see):
        slot = self.scan % self.config.keep_scans
        rows = np.arange(len(heard))
        r = np.where(heard < CONTACT_M, CONTACT_M, heard)  # -inf: too close
        keep = see[:, None] & (r < self.config.below_m)
        direction = poses[:, 2][:, None] + self.angles
        xy = poses[:, None, :2] + np.where(keep, r, 0.0)[..., None] * np.stack(
            [np.cos(direction), np.sin(direction)], axis=-1)
        self.points[rows, slot] = xy
        self.kept[rows, slot] = keep
        self.walked_at[rows, slot] = self.odometer
        self.scan += see


@pytest.mark.parametrize('path_m', [0.0, 0.45])
def test_the_compiled_memory_gives_the_numpy_references_numbers(path_m):
    rng = np.random.default_rng(5)
    cfg = MemoryConfig(keep_m=0.3, keep_scans=7, path_m=path_m)
    fast, slow = SonarMemory(cfg, robots=4), NumpyMemory(cfg, robots=4)
    poses = np.zeros((4, 3))
    for step in range(300):
        poses[:, :2] += rng.normal(0, 0.02, (4, 2))
        poses[:, 2] += rng.normal(0, 0.3, 4)
        given = poses.copy()
        given[rng.random(4) < 0.05] = np.nan  # odometry lost now and then
        heard = rng.choice([0.05, 0.2, 0.4, 0.9, 1.5, INF, -INF, np.nan], size=(4, 3))
        ranges = np.where(rng.random((4, 3)) < 0.3, 0.25, heard)  # a filter held some
        np.testing.assert_allclose(fast(ranges, given, heard), slow(ranges, given, heard),
                                   rtol=0, atol=1e-12, err_msg=f'step {step}')
        np.testing.assert_array_equal(fast.kept, slow.kept)
    assert slow.kept.any() and fast.odometer.max() > 0.3


def test_echoes_are_placed_and_read_from_where_each_sonar_sits():
    mounted = SonarMemory(MemoryConfig(sonar_mounts_m=((0.07, 0.05), (0.1, 0.0), (0.07, -0.05))))
    centred = SonarMemory()
    for m in (mounted, centred):
        scan(m, [INF, 0.5, INF], at(0, 0, 0))
    # A stride of 4 cm: the front sonar is then 46 cm from what it heard, wherever it sits.
    assert scan(mounted, SILENT, at(0.04, 0, 0))[1] == pytest.approx(0.46, abs=1e-12)
    assert scan(centred, SILENT, at(0.04, 0, 0))[1] == pytest.approx(0.46, abs=1e-12)
    # Turned 10 degrees left on the spot, the front sonar has swung along the arc of its
    # 10 cm mount, and reads the echo from there; at the centre it would not have moved.
    # (The centred memory placed the echo 10 cm short of where it was: at 0.5 m.)
    mounted_front = scan(mounted, SILENT, at(0.04, 0, 10))[1]
    mount = (0.04 + 0.1 * math.cos(math.radians(10)), 0.1 * math.sin(math.radians(10)))
    assert mounted_front == pytest.approx(math.dist(mount, (0.6, 0.0)), abs=1e-12)
    assert scan(centred, SILENT, at(0.04, 0, 10))[1] == pytest.approx(0.46, abs=1e-12)


def test_mounts_that_are_not_three_pairs_are_refused():
    with pytest.raises(ValueError, match='need three sonar mounts'):
        MemoryConfig(sonar_mounts_m=((0.1, 0.0),))


@pytest.mark.parametrize('sector_deg, beam_deg, path_m', [
    (45.0, 15.0, 0.0), (10.0, 30.0, 0.0), (89.0, 5.0, 0.0), (120.0, 15.0, 0.0),
    (45.0, 15.0, 0.45), (10.0, 30.0, 0.2)])
def test_a_point_the_screen_passes_over_is_one_that_no_sensor_would_clear_or_count(
        sector_deg, beam_deg, path_m):
    """_cones lets _look skip a sensor (or a point) only where looking would clear and
    count nothing: over random points about a robot, the same answer and the same
    nearest echoes as looking with every sensor."""
    cfg = MemoryConfig(sector_deg=sector_deg, beam_deg=beam_deg,
                       sonar_mounts_m=((0.08, 0.04), (0.1, 0.0), (0.08, -0.04)))
    rng = np.random.default_rng(7)
    angles = np.radians(cfg.sonar_angles_deg)
    sector = np.radians([sector_deg, cfg.front_sector_deg, sector_deg])
    beam, block = math.radians(beam_deg), cfg.block_m
    skipped = 0
    for _ in range(3000):
        x, y, yaw = rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-4, 4)
        mounts = np.asarray(cfg.sonar_mounts_m)
        c, s = math.cos(yaw), math.sin(yaw)
        origin = np.column_stack([x + mounts[:, 0] * c - mounts[:, 1] * s,
                                  y + mounts[:, 0] * s + mounts[:, 1] * c])
        axes = np.column_stack([np.cos(yaw + angles), np.sin(yaw + angles)])
        tan2 = _cone_tan2(sector, beam)
        point = np.array([x, y]) + rng.uniform(-0.3, 0.3, 2) * rng.choice([1, 4])
        heard = np.where(rng.random(3) < 0.3, INF, rng.uniform(0.0, 1.5, 3))
        seen = _cones(point, x, y, origin, axes, tan2, _box(block, path_m))
        near_all, near = np.full(3, INF), np.full(3, INF)
        kept_all = _look(point, x, y, yaw, origin, angles, heard, sector, beam,
                         cfg.clear_margin_m, block, path_m, near_all, 15)
        kept = _look(point, x, y, yaw, origin, angles, heard, sector, beam,
                     cfg.clear_margin_m, block, path_m, near, seen) if seen else True
        assert kept == kept_all and near.tolist() == near_all.tolist()
        skipped += 3 - bin(seen & 7).count('1')
    assert skipped > 1000  # the screen did pass over sensors

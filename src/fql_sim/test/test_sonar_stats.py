import json

import numpy as np
import pytest

from fql_sim import sonar_stats
from fql_sim.sonar_stats import outliers, sensor_stats, still_at

INF = np.inf


def test_an_outlier_is_a_short_reading_among_longer_neighbours():
    r = np.array([1.0, 1.0, 0.3, 1.0, 1.0, 0.95, INF, 0.2, 1.0])
    assert outliers(r, 0.1).tolist() == [False, False, True, False, False, False, False,
                                         True, False]


def test_a_step_in_the_distance_is_no_outlier():
    r = np.array([2.0, 2.0, 2.0, 1.0, 1.0, 1.0, 2.0, 2.0])
    assert not outliers(r, 0.1).any()


def test_the_robot_is_still_only_settle_seconds_after_a_stop():
    cmd_t = np.array([0.0, 1.0, 2.0, 5.0, 6.0])
    moving = np.array([True, False, False, True, False])
    t = np.array([0.5, 1.5, 2.5, 3.5, 5.5, 6.5, 7.5])
    still, stretch = still_at(t, cmd_t, moving, settle_s=1.0)
    assert still.tolist() == [False, False, True, True, False, False, True]
    assert stretch[still].tolist() == [0, 0, 1]


def test_no_command_at_all_is_a_robot_that_never_moved():
    still, _ = still_at(np.arange(3.0), np.array([]), np.array([], dtype=bool), 1.0)
    assert still.all()


def test_a_robot_that_never_stops_is_never_still():
    still, _ = still_at(np.arange(3.0), np.array([0.0]), np.array([True]), 1.0)
    assert not still.any()


def test_the_figures_of_one_sensor():
    # 20 readings at 10 Hz: two lost, one too close, one spurious short, the rest
    # alternating 1.00 / 1.02 m about their median 1.01 (noise 0.01 m exactly).
    r = np.tile([1.0, 1.02], 10)
    r[3], r[8], r[12], r[15] = INF, INF, -INF, 0.2
    t = np.arange(20) / 10.0
    still = np.ones(20, dtype=bool)
    f = sensor_stats(t, r, still, np.zeros(20, dtype=int))
    assert f['readings'] == 20
    assert f['rate_hz'] == pytest.approx(10.0)
    assert (f['lost'], f['too_close'], f['outliers']) == (0.1, 0.05, 0.05)
    assert f['still_readings'] == 16
    assert f['noise_m'] == pytest.approx(0.01)


def test_a_nan_reading_is_invalid_not_lost_and_no_outlier():
    r = np.array([1.0, 1.0, np.nan, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0])
    f = sensor_stats(np.arange(12) / 10.0, r, np.ones(12, dtype=bool), np.zeros(12, dtype=int))
    assert (f['invalid'], f['lost'], f['outliers']) == (1 / 12, 0.0, 0.0)
    assert f['still_readings'] == 11 and f['noise_m'] == 0.0


def test_noise_is_taken_about_each_still_stretch_not_across_them():
    r = np.concatenate([np.tile([1.0, 1.02], 6), np.tile([2.0, 2.02], 6)])
    stretch = np.repeat([0, 1], 12)
    f = sensor_stats(np.arange(24) / 10.0, r, np.ones(24, dtype=bool), stretch)
    assert f['noise_m'] == pytest.approx(0.01)


def test_too_few_still_readings_give_no_noise_figure():
    f = sensor_stats(np.arange(5.0), np.ones(5), np.ones(5, dtype=bool), np.zeros(5, dtype=int))
    assert f['noise_m'] is None


def test_a_bag_is_read_per_sensor_with_the_stills_from_cmd_vel(tmp_path, capsys, write_bag):
    readings = {'left': [(k / 10, 1.0 + 0.02 * (k % 2)) for k in range(40)],
                'front': [(k / 10, INF if k % 4 == 0 else 0.5) for k in range(40)],
                'right': [(k / 10, 2.0) for k in range(40)]}
    # Walking for the first second, then stopped: still from 2 s on with --settle 1.
    write_bag(tmp_path / 'run', readings, [(0.0, 0.1), (1.0, 0.0)])
    sonar_stats.main([str(tmp_path / 'run'), '--json'])
    f = json.loads(capsys.readouterr().out)
    assert f['left']['still_readings'] == 20
    assert f['left']['noise_m'] == pytest.approx(0.01)
    assert f['front']['lost'] == 0.25
    assert f['right']['noise_m'] == 0.0 and f['right']['rate_hz'] == pytest.approx(10.0)


def test_a_folder_that_is_no_bag_is_a_clear_error(tmp_path):
    pytest.importorskip('rosbags')
    with pytest.raises(SystemExit, match="sonar_stats: cannot read .* as a rosbag2 bag"):
        sonar_stats.main([str(tmp_path)])


def test_a_bag_without_a_sensor_says_which(tmp_path, write_bag):
    write_bag(tmp_path / 'run', {'left': [(0.0, 1.0), (0.1, 1.0)],
                                 'front': [(0.0, 1.0), (0.1, 1.0)]})
    with pytest.raises(SystemExit, match='no messages on /sonar/right'):
        sonar_stats.main([str(tmp_path / 'run')])

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from fql_policy.evaluate import EVAL_SEED, run_episodes
from fql_policy.fuzzify import phi
from fql_policy.online import OnlineConfig, OnlineLearner
from fql_policy.policies import Greedy
from fql_policy.qtable import load_q_table
from fql_policy.roam import Bounce, LookConfig, Roam, RoamConfig
from fql_sim.config import WorldConfig, make_world
from fql_sim.coverage import coverage, reachable, standing
from fql_sim.motion import motion
from fql_sim.shape_world import ShapeWorld, robot_as_built
from fql_sim.shapes import shapes
from fql_sim.sonar import preset
from fql_sonar.actions import FORWARD_ID, LEFT_ID, RIGHT_ID

TABLE = Path(__file__).parents[3] / 'params' / 'q_table.yaml'
ROBOT = WorldConfig(**preset('hc_sr04'), **motion('continuous'), steps_per_episode=600,
                    map_family='rooms')
EXACT = make_world('hc_sr04', 'continuous', noise_m=0.0, dropout=0.0, crosstalk=0.0,
                   quantum_m=0.0)


def paths(seed, roam=True):
    q, _ = load_q_table(TABLE)
    return run_episodes(Greedy(q, 'fql'), ROBOT, [EVAL_SEED], np.random.default_rng(seed),
                        roam=RoamConfig() if roam else None)[1]


def test_the_same_seed_walks_the_same_path_and_another_seed_another():
    first = paths(3)
    assert first == paths(3)
    assert first != paths(4)
    assert first != paths(3, roam=False)


readings = st.lists(st.floats(0.0, 3.0) | st.just(np.inf), min_size=3, max_size=3)


@given(st.lists(st.tuples(st.sampled_from([FORWARD_ID, LEFT_ID, RIGHT_ID]), readings),
                min_size=1, max_size=60), st.integers(0, 2**32), st.integers(0, 5))
def test_roaming_only_turns_where_the_table_walks_and_never_near_anything(steps, seed, look):
    roam = Roam(RoamConfig(wander_p=0.5), 1, seed, LookConfig(every=look) if look else None)
    for action, ranges in steps:
        out = roam([action], [ranges])[0]
        if action != FORWARD_ID or min(ranges) <= min(RoamConfig.clear_m, LookConfig.clear_m):
            assert out == action  # the table's avoiding turn, or a step near something
        else:
            assert out in (FORWARD_ID, LEFT_ID, RIGHT_ID)


def test_a_look_turns_each_way_and_back_after_look_every_strides_the_other_way_first():
    roam = Roam(None, 1, 0, LookConfig(every=4, turns=2, start=0))
    out = [int(roam([FORWARD_ID], [(2.0, 2.0, 2.0)])[0]) for _ in range(24)]
    f, left, right = FORWARD_ID, LEFT_ID, RIGHT_ID
    assert out == [f] * 4 + [right, right, left, left] + [f] * 4 + [left, left, right, right] + \
        [f] * 4 + [right, right, left, left]


def test_a_look_gives_way_to_the_table_and_to_anything_near():
    roam = Roam(None, 1, 0, LookConfig(every=2, start=0))
    far, near = (2.0, 2.0, 2.0), (2.0, 0.3, 2.0)
    assert [int(roam([FORWARD_ID], [far])[0]) for _ in range(3)] == [FORWARD_ID, FORWARD_ID,
                                                                     RIGHT_ID]
    assert roam([LEFT_ID], [far])[0] == LEFT_ID  # the table's turn: no turn back follows
    assert roam([FORWARD_ID], [far])[0] == FORWARD_ID
    assert roam([FORWARD_ID], [far])[0] == FORWARD_ID
    assert roam([FORWARD_ID], [near])[0] == FORWARD_ID  # a look is due, but not here
    assert roam([FORWARD_ID], [far])[0] == LEFT_ID


def test_a_look_hears_a_wall_walked_along_at_a_glancing_angle():
    # A smooth wall 15 degrees off the heading, on the left: its normal is 75 degrees
    # off, 30 past the left sonar's axis and its plane limit (20 degrees near).
    tilt = math.radians(-15.0)
    wall = shapes(segments=[(-1.0, 0.6 + math.tan(-tilt), 3.0, 0.6 + 3 * math.tan(tilt))])
    robot = robot_as_built()
    world = ShapeWorld(EXACT, robot, wall, [(0.0, 0.0)], seed=0)
    world.reset()
    world.place([0.0, 0.0, 0.0])
    assert world.observe()[0] == math.inf
    world.place([0.0, 0.0, math.radians(15.0)])  # a look's first turn
    x, y, yaw = robot.mounts[0]
    c, s = math.cos(math.radians(15.0)), math.sin(math.radians(15.0))
    mx, my = c * x - s * y, s * x + c * y
    normal = np.array([-math.sin(tilt), math.cos(tilt)])  # the wall's, towards it
    assert world.observe()[0] == pytest.approx(
        (np.array([0.0, 0.6]) - (mx, my)) @ normal)  # yaw 60: 15 degrees off its normal


def test_after_the_table_turns_away_a_bout_keeps_turning_the_same_way():
    roam = Roam(RoamConfig(turns_max=5, wander_p=0.0), 200, 0)
    far = np.full((200, 3), 2.0)
    roam(np.full(200, RIGHT_ID), far)  # every robot's table turns right, then walks on
    turned = np.zeros(200, dtype=int)
    for _ in range(6):
        out = roam(np.full(200, FORWARD_ID), far)
        assert set(out.tolist()) <= {FORWARD_ID, RIGHT_ID}
        turned += out == RIGHT_ID
    assert set(turned.tolist()) == set(range(6))  # bouts of 0 to turns_max turns
    assert (roam(np.full(200, FORWARD_ID), far) == FORWARD_ID).all()  # and no wander


def test_a_bad_roam_setting_is_refused_by_name():
    with pytest.raises(ValueError, match=r'RoamConfig: turns_max must be in \[1, 24\]'):
        RoamConfig(turns_max=0)
    with pytest.raises(ValueError, match='RoamConfig: wander_p'):
        RoamConfig(wander_p=1.5)
    with pytest.raises(ValueError, match=r'LookConfig: start must be in \[0, 2\]'):
        LookConfig(start=3)


def test_a_learner_running_a_table_roams_as_seeded():
    q, _ = load_q_table(TABLE)

    def decisions(seed):
        learner = OnlineLearner(OnlineConfig(learning=False, roam=RoamConfig(wander_p=0.5)),
                                q=q, seed=seed)
        return [learner.on_scan((2.0, 2.5, 2.0), 0.02, 4.0, False).action
                for _ in range(40)]

    assert decisions(1) == decisions(1)
    assert decisions(1) != decisions(2)
    assert set(decisions(1)) > {FORWARD_ID}


def test_a_learner_running_a_table_looks_every_look_every_strides():
    q = np.zeros((27, 3))
    q[:, FORWARD_ID] = 1.0  # a table that only walks
    learner = OnlineLearner(OnlineConfig(learning=False, look=LookConfig(every=3, start=0)),
                            q=q, seed=0)
    actions = [learner.on_scan((2.0, 2.5, 2.0), 0.02, 4.0, False).action for _ in range(10)]
    assert actions == [FORWARD_ID] * 3 + [RIGHT_ID, LEFT_ID] + [FORWARD_ID] * 3 + \
        [LEFT_ID, RIGHT_ID]


def test_a_run_looks_both_ways_before_its_first_stride_and_again_after_a_reset():
    roam = Roam(None, 2, 0, LookConfig(every=4))
    far = [(2.0, 2.0, 2.0)] * 2
    f, left, right = FORWARD_ID, LEFT_ID, RIGHT_ID
    first = [roam([f, f], far).tolist() for _ in range(10)]
    assert [a for a, _ in first] == [right, left, left, right] + [f] * 4 + [right, left]
    roam.reset([1])  # robot 1's contact, say: it looks both ways again, robot 0 walks on
    assert [roam([f, f], far).tolist() for _ in range(4)] == [[f, left], [f, right],
                                                              [f, right], [f, left]]


def test_a_learner_running_a_table_looks_both_ways_first_and_again_after_a_stale_scan():
    q = np.zeros((27, 3))
    q[:, FORWARD_ID] = 1.0
    learner = OnlineLearner(OnlineConfig(learning=False, look=LookConfig(every=30)), q=q, seed=0)

    def actions(k):
        return [learner.on_scan((2.0, 2.5, 2.0), 0.02, 4.0, False).action for _ in range(k)]
    both_ways = [RIGHT_ID, LEFT_ID, LEFT_ID, RIGHT_ID]
    assert actions(6) == both_ways + [FORWARD_ID] * 2
    assert learner.on_scan((2.0, math.nan, 2.0), 0.02, 4.0, False).action is None
    assert actions(5) == both_ways + [FORWARD_ID]


def test_no_look_is_owed_at_the_start_with_start_0():
    roam = Roam(None, 1, 0, LookConfig(every=4, start=0))
    assert [int(roam([FORWARD_ID], [(2.0, 2.0, 2.0)])[0]) for _ in range(4)] == [FORWARD_ID] * 4


def test_the_bounce_walks_straight_and_turns_a_random_angle_at_each_obstacle():
    bounce = Bounce(turns=12)
    rng = np.random.default_rng(0)
    open_ = phi(np.full((50, 3), 2.4), 0.02, 4.0)
    front = phi(np.tile([2.4, 0.1, 2.4], (50, 1)), 0.02, 4.0)
    assert (bounce(open_, rng) == FORWARD_ID).all()
    lengths = np.zeros(50, dtype=int)
    out = bounce(front, rng)  # an obstacle ahead: every robot starts a turn
    assert (out != FORWARD_ID).all()
    lengths += 1
    for _ in range(12):
        out = bounce(open_, rng)
        lengths += out != FORWARD_ID
    assert lengths.min() == 1 and lengths.max() == 12 and len(set(lengths)) > 6
    assert (bounce(open_, rng) == FORWARD_ID).all()
    right_near = phi(np.tile([2.4, 2.4, 0.03], (50, 1)), 0.02, 4.0)
    assert (bounce(right_near, rng) == LEFT_ID).all()  # away from the nearer side


def test_coverage_counts_the_area_the_footprint_can_reach():
    grid = np.zeros((9, 12), dtype=int)
    grid[[0, -1], :] = grid[:, [0, -1]] = 1
    grid[:, 7] = 1
    grid[4, 7] = 0  # a gap of one 10 cm cell: a 10 cm disc fits, a 30 cm one does not
    small = reachable(grid[None], [(4, 3)], 0.1, 0.05)[0]
    assert small.sum() == (grid == 0).sum() == 7 * 6 + 7 * 3 + 1
    wide = reachable(grid[None], [(4, 3)], 0.1, 0.15)[0]
    assert wide.sum() == 5 * 4  # 15 cm from the walls: the left room's core only
    assert standing(grid[None], 0.1, 0.15)[0, 4, 9]  # room to stand, but no way there
    visited = np.zeros_like(wide)[None]
    visited[0, 2:7, 2:4] = True  # 10 cells, all reachable
    visited[0, 4, 9] = True  # not reachable: not counted
    assert coverage(visited, wide[None]).tolist() == [0.5]


def test_a_roam_option_without_roaming_is_refused_naming_both(capsys):
    from fql_policy.evaluate import main

    with pytest.raises(SystemExit) as stop:
        main(['--baseline', 'fuzzy', '--roam-wander-p', '0.1'])
    assert stop.value.code == 2
    assert '--roam-turns-max' not in (err := capsys.readouterr().err)
    assert '--roam-wander-p is read only with --roam, and this run has no --roam' in err


def test_a_look_option_without_looks_is_refused_naming_both(capsys):
    from fql_policy.evaluate import main

    with pytest.raises(SystemExit) as stop:
        main(['--baseline', 'fuzzy', '--look-every', '6'])
    assert stop.value.code == 2
    assert '--look-every is read only with --look, and this run has no --look' in \
        capsys.readouterr().err


def test_an_animated_roaming_episode_roams_and_says_it_is_not_the_first(tmp_path, capsys):
    from fql_policy.evaluate import main

    gif = tmp_path / 'roam.gif'
    main(['--table', str(TABLE), '--episodes', '2', '--steps-per-episode', '40', '--animate',
          str(gif)])
    assert 'the drawn episode roams on draws of its own' in capsys.readouterr().err
    assert gif.read_bytes()[:3] == b'GIF'
    main(['--table', str(TABLE), '--episodes', '2', '--steps-per-episode', '40', '--animate',
          str(gif), '--no-roam'])
    assert 'draws of its own' not in capsys.readouterr().err

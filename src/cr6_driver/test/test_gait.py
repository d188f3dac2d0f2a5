import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

from cr6_driver.gait import PHASES, TRIPOD, GaitConfig, body_motion, feet, phases
from cr6_driver.kinematics import (
    LEGS,
    fk,
    from_pulses,
    ik,
    load_calibration,
    neutral_foot,
    to_pulses,
)
from cr6_driver.ssc32 import decode_group_move, encode_group_move
from fql_sonar import Action

CAL_PATH = Path(__file__).resolve().parents[3] / 'params' / 'cr6_calibration.yaml'
CAL = load_calibration(CAL_PATH)


@given(st.sampled_from(LEGS), st.floats(-0.03, 0.03), st.floats(-0.03, 0.03),
       st.floats(-0.03, 0.04))
def test_ik_then_fk_returns_the_target(name, dx, dy, dz):
    leg = CAL.legs[LEGS.index(name)]
    target = neutral_foot(CAL, leg) + (dx, dy, dz)
    angles, clamped = ik(CAL, leg, target)
    assert not clamped
    np.testing.assert_allclose(fk(CAL, leg, angles), target, atol=1e-9)


def test_standing_pose_hand_computed():
    leg = CAL.legs[LEGS.index('left_middle')]
    angles, _ = ik(CAL, leg, neutral_foot(CAL, leg))
    # r = 0.09, z = -0.09, d = 0.12728: femur = -45 + acos(0.40267), tibia = -(180 - acos(0.23958))
    np.testing.assert_allclose(angles, [0.0, 21.2555, -103.8619], atol=1e-3)


def test_pulses_round_trip_through_the_calibration():
    leg = CAL.legs[LEGS.index('right_front')]
    pulses = to_pulses(CAL, leg, [10.0, 20.0, -90.0])
    assert pulses[16] == pytest.approx(1500 - 10 * 11.11)  # direction -1
    np.testing.assert_allclose(from_pulses(CAL, leg, pulses), [10.0, 20.0, -90.0])


def test_out_of_reach_is_clamped_and_flagged():
    leg = CAL.legs[0]
    angles, clamped = ik(CAL, leg, neutral_foot(CAL, leg) + (0.5, 0.0, 0.0))
    assert clamped
    lows = [j.min_deg for j in leg.joints]
    highs = [j.max_deg for j in leg.joints]
    assert all(lo <= a <= hi for a, lo, hi in zip(angles, lows, highs, strict=True))


def test_phase_table_alternates_tripods():
    assert [p[0] for p in PHASES] == ['A', None, 'B', None]
    assert sorted(TRIPOD.values()).count('A') == 3
    # The lifted tripod swings forward (+1/2) while the other pushes back (-1/2).
    assert PHASES[0][1:] == (0.5, -0.5) and PHASES[2][1:] == (-0.5, 0.5)


@pytest.mark.parametrize(('action', 'dx', 'dyaw'), [
    (Action.FORWARD, 0.04, 0.0),
    (Action.TURN_LEFT, 0.0, math.radians(15)),
    (Action.TURN_RIGHT, 0.0, -math.radians(15)),
])
def test_each_gait_moves_the_body_as_its_action(action, dx, dyaw):
    cycle = [p for p, _ in phases(CAL, action)]
    moves = [body_motion(CAL, cycle[k - 1], cycle[k]) for k in range(len(cycle))]
    pushes = [m for m in moves if abs(m[0]) + abs(m[1]) > 1e-9]
    assert len(pushes) == 2
    for got_dx, got_yaw in pushes:
        assert got_dx == pytest.approx(dx, abs=1e-9) and got_yaw == pytest.approx(dyaw, abs=1e-9)


def test_every_phase_is_a_valid_ssc32_move_within_the_limits():
    for action in (*Action, None):
        for pulses, clamped in phases(CAL, action):
            assert clamped == []
            move = decode_group_move(encode_group_move(pulses, 250))
            assert len(move.pulses) == 18 and move.time_ms == 250
            for leg in CAL.legs:
                angles = from_pulses(CAL, leg, {c: float(u) for c, u in move.pulses.items()})
                for a, j in zip(angles, leg.joints, strict=True):
                    assert j.min_deg - 0.1 <= a <= j.max_deg + 0.1


def test_standing_keeps_all_feet_down_and_still():
    ((pulses, _),) = phases(CAL, None)
    assert body_motion(CAL, pulses, pulses) == (0.0, 0.0)


@pytest.mark.parametrize(('edit', 'message'), [
    (lambda d: d.pop('geometry'), "missing or malformed field 'geometry'"),
    (lambda d: d['joints']['left_rear']['tibia'].update(channel=0), 'share a channel'),
    (lambda d: d['joints']['left_rear']['femur'].update(direction=2), 'direction'),
])
def test_bad_calibration_is_refused(tmp_path, edit, message):
    doc = yaml.safe_load(CAL_PATH.read_text())
    edit(doc)
    path = tmp_path / 'cal.yaml'
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(ValueError, match=message):
        load_calibration(path)


def test_a_lift_first_swing_rises_in_place_then_crosses_at_its_full_lift():
    gait = GaitConfig(lift_m=0.05, swing='lift')
    cycle = [feet(CAL, p) for p, _ in phases(CAL, Action.FORWARD, gait)]
    assert len(cycle) == 6
    a = [k for k, leg in enumerate(CAL.legs) if TRIPOD[leg.name] == 'A']
    ground = -CAL.stand_height_m
    back, up, over, down = cycle[5][a], cycle[0][a], cycle[1][a], cycle[2][a]
    assert np.allclose(up[:, :2], back[:, :2], atol=1e-6)  # straight up first
    assert np.allclose(up[:, 2], ground + 0.05, atol=1e-6)
    assert np.allclose(over[:, 2], ground + 0.05, atol=1e-6)  # across at its full lift
    assert np.allclose(over[:, 0] - up[:, 0], 0.04, atol=1e-6)
    assert np.allclose(down[:, :2], over[:, :2], atol=1e-6) and np.allclose(down[:, 2], ground)


@pytest.mark.parametrize('action', list(Action))
def test_a_lift_first_cycle_moves_the_body_as_the_arc_does(action):
    arc, lift = (phases(CAL, action, GaitConfig(lift_m=0.05, swing=s)) for s in ('arc', 'lift'))
    for cycle in (arc, lift):
        assert all(clamped == [] for _, clamped in cycle)

    def pushes(cycle):
        moves = [body_motion(CAL, cycle[k - 1][0], cycle[k][0]) for k in range(len(cycle))]
        return np.array([m for m in moves if abs(m[0]) + abs(m[1]) > 1e-9])

    assert len(pushes(lift)) == 2
    assert np.allclose(pushes(lift), pushes(arc), atol=1e-9)


def test_an_unknown_swing_is_refused():
    with pytest.raises(ValueError, match="swing must be arc or lift, got 'hop'"):
        GaitConfig(swing='hop')

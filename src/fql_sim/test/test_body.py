import math

import pytest

from cr6_driver.kinematics import default_calibration, load_calibration
from fql_sim.body import footprint, placed, touches
from fql_sim.shapes import shapes


@pytest.fixture(scope='module')
def cr6():
    return footprint(load_calibration(default_calibration()))


def test_the_footprint_is_the_calibrations_legs_out_to_the_feet(cr6):
    _, legs = placed(cr6, 0.0, 0.0, 0.0)
    reach = sorted(round(math.hypot(x, y), 4) for x, y in legs[:, 2:])
    assert reach == [0.2, 0.2, 0.2195, 0.2195, 0.2195, 0.2195]  # mounts 8-10 cm out, + 12 cm
    assert cr6.reach_m == pytest.approx(0.2195 + 0.01, abs=1e-4)


def test_a_leg_touching_a_pillar_is_a_contact_where_the_old_disc_was_not(cr6):
    pillar = shapes(circles=[(0.0, 0.205, 0.02)])  # beside the left middle foot
    assert touches(cr6, pillar, 0.0, 0.0, 0.0)
    assert math.hypot(0.0, 0.205) - 0.02 > 0.05  # the 10 cm disc at the centre: clear
    assert not touches(cr6, pillar, 0.0, 0.0, math.radians(30.0))  # turned: between legs


def test_a_wall_is_touched_by_the_feet_before_the_body(cr6):
    wall = shapes(segments=[(-1.0, 0.205, 1.0, 0.205)])  # 20.5 cm to the left
    assert touches(cr6, wall, 0.0, 0.0, 0.0)
    assert not touches(cr6, wall, 0.0, -0.03, 0.0)


def test_an_obstacle_under_the_body_is_a_contact(cr6):
    assert touches(cr6, shapes(circles=[(0.0, 0.0, 0.01)]), 0.0, 0.0, 0.0)
    assert touches(cr6, shapes(segments=[(-0.01, 0.0, 0.01, 0.0)]), 0.0, 0.0, 1.0)

import math
from pathlib import Path

import mujoco
import numpy as np
import pytest

from cr6_driver.kinematics import JOINTS, fk, load_calibration
from fql_sim.mujoco_model import Physics, joint_name, load_physics, mjcf

CAL_PATH = Path(__file__).resolve().parents[3] / 'params' / 'cr6_calibration.yaml'


@pytest.fixture(scope='module')
def cal():
    return load_calibration(CAL_PATH)


@pytest.fixture(scope='module')
def model(cal):
    return mujoco.MjModel.from_xml_string(mjcf(cal, load_physics(CAL_PATH)))


def test_the_joints_put_the_feet_where_the_drivers_kinematics_does(cal, model):
    data = mujoco.MjData(model)
    rng = np.random.default_rng(0)
    for _ in range(20):
        data.qpos[:7] = [0, 0, 0, 1, 0, 0, 0]  # the body frame at the world's origin
        poses = {}
        for leg in cal.legs:
            angles = [rng.uniform(j.min_deg, j.max_deg) for j in leg.joints]
            poses[leg.name] = angles
            for name, a in zip(JOINTS, angles, strict=True):
                data.joint(joint_name(leg, name)).qpos[0] = math.radians(a)
        mujoco.mj_kinematics(model, data)
        for leg in cal.legs:
            tip = data.site(f'{leg.name}_foot').xpos
            assert np.abs(tip - fk(cal, leg, poses[leg.name])).max() < 1e-3


def test_the_limits_masses_and_servos_are_the_calibrations(cal, model):
    physics = load_physics(CAL_PATH)
    leg = cal.legs[0]
    tibia = model.joint(joint_name(leg, 'tibia'))
    assert np.degrees(tibia.range).tolist() == pytest.approx([leg.joints[2].min_deg,
                                                              leg.joints[2].max_deg])
    legs = 6 * (physics.coxa_kg + physics.femur_kg + physics.tibia_kg)
    assert model.body_subtreemass[model.body('body').id] == pytest.approx(
        physics.body_kg + legs)
    servo = model.actuator(joint_name(leg, 'femur'))
    assert servo.forcerange.tolist() == pytest.approx([-physics.servo_torque_nm,
                                                       physics.servo_torque_nm])
    assert model.nu == 18 and model.njnt == 19  # 18 servos and the body's free joint


def test_a_bad_physics_entry_is_refused_by_name(tmp_path):
    path = tmp_path / 'cal.yaml'
    path.write_text('physics: {body_kg: -1}\n')
    with pytest.raises(ValueError, match='physics: body_kg must be a number above 0'):
        load_physics(path)
    path.write_text('physics: {body_mass: 1}\n')
    with pytest.raises(ValueError, match='physics has no body_mass; it has'):
        load_physics(path)
    path.write_text('geometry: {}\n')
    assert load_physics(path) == Physics()

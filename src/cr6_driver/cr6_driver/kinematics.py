"""Leg geometry from a calibration file, inverse and forward kinematics, servo pulses.

Body frame: x forward, y left, z up (metres). A leg is a coxa (yaw about z at its
mount), a femur and a tibia (pitch). Angles in degrees: coxa 0 points along the
mount's yaw, femur 0 is horizontal, tibia is measured from the femur (negative: down).
"""

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml
from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

PACKAGE = 'cr6_driver'
LEGS = ('left_front', 'left_middle', 'left_rear', 'right_front', 'right_middle', 'right_rear')
JOINTS = ('coxa', 'femur', 'tibia')


@dataclass(frozen=True)
class Joint:
    channel: int
    zero_us: float
    direction: int
    min_deg: float
    max_deg: float


@dataclass(frozen=True)
class Leg:
    name: str
    x: float
    y: float
    yaw_deg: float
    joints: tuple  # (coxa, femur, tibia) Joint


@dataclass(frozen=True)
class Calibration:
    coxa_m: float
    femur_m: float
    tibia_m: float
    stand_height_m: float
    stand_reach_m: float
    us_per_degree: float
    legs: tuple  # Leg in LEGS order
    # (x, y, yaw_deg) of the left, front and right sonars on the body (SONARS order)
    sonar_mounts: tuple = ((0.0, 0.0, 45.0), (0.0, 0.0, 0.0), (0.0, 0.0, -45.0))


SONARS = ('left', 'front', 'right')


def default_calibration():
    """The calibration installed with the package (share/cr6_driver/params)."""
    try:
        share = get_package_share_directory(PACKAGE)
    except PackageNotFoundError as err:
        raise ValueError(f'{PACKAGE} is not in the ament index (source the workspace\'s '
                         'install/setup.bash), so it has no default calibration') from err
    return Path(share) / 'params' / 'cr6_calibration.yaml'


def load_calibration(path):
    """Calibration from YAML; ValueError names the missing or bad field."""
    path = Path(path)
    try:
        doc = yaml.safe_load(path.read_text())
        g = doc['geometry']
        legs = []
        for name in LEGS:
            mount = doc['legs'][name]
            joints = tuple(
                Joint(int(j['channel']), float(j['zero_us']), int(j['direction']),
                      float(j['min']), float(j['max']))
                for j in (doc['joints'][name][k] for k in JOINTS))
            legs.append(Leg(name, float(mount['x']), float(mount['y']), float(mount['yaw']),
                            joints))
        mounts = doc.get('sonar_mounts')  # older files: the three at the centre
        extra = {} if mounts is None else {'sonar_mounts': tuple(
            (float(mounts[k]['x']), float(mounts[k]['y']), float(mounts[k]['yaw']))
            for k in SONARS)}
        cal = Calibration(float(g['coxa_m']), float(g['femur_m']), float(g['tibia_m']),
                          float(g['stand_height_m']), float(g['stand_reach_m']),
                          float(doc['us_per_degree']), tuple(legs), **extra)
    except (OSError, yaml.YAMLError) as err:
        raise ValueError(f'cannot read calibration {path}: {err}') from err
    except (KeyError, TypeError) as err:
        raise ValueError(f'calibration {path}: missing or malformed field {err}') from err
    channels = [j.channel for leg in cal.legs for j in leg.joints]
    if len(set(channels)) != len(channels):
        raise ValueError(f'calibration {path}: two joints share a channel')
    for leg in cal.legs:
        for name, j in zip(JOINTS, leg.joints, strict=True):
            if j.direction not in (-1, 1) or j.min_deg >= j.max_deg:
                raise ValueError(f'calibration {path}: {leg.name}.{name} needs direction '
                                 f'1 or -1 and min < max')
    return cal


def _rot(yaw_rad):
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    return np.array([[c, -s], [s, c]])


def ik(cal, leg, foot):
    """Joint angles (deg, (3,)) that put the foot at body point `foot`, and whether
    the target had to be clamped (out of reach or past a joint limit)."""
    foot = np.asarray(foot, dtype=float)
    px, py = _rot(-math.radians(leg.yaw_deg)) @ (foot[:2] - (leg.x, leg.y))
    l2, l3 = cal.femur_m, cal.tibia_m
    coxa = math.atan2(py, px)
    r, z = math.hypot(px, py) - cal.coxa_m, foot[2]
    d = math.hypot(r, z)
    lo, hi = abs(l2 - l3) + 1e-9, l2 + l3 - 1e-9
    clamped = not lo <= d <= hi
    if clamped:
        scale = min(max(d, lo), hi) / max(d, 1e-12)
        r, z, d = r * scale, z * scale, min(max(d, lo), hi)
    femur = math.atan2(z, r) + math.acos((l2 * l2 + d * d - l3 * l3) / (2 * l2 * d))
    tibia = -(math.pi - math.acos((l2 * l2 + l3 * l3 - d * d) / (2 * l2 * l3)))
    angles = np.degrees([coxa, femur, tibia])
    limited = np.clip(angles, [j.min_deg for j in leg.joints], [j.max_deg for j in leg.joints])
    return limited, clamped or not np.allclose(limited, angles)


def fk(cal, leg, angles_deg):
    """Body point of the foot for joint angles in degrees."""
    coxa, femur, tibia = np.radians(angles_deg)
    reach = cal.coxa_m + cal.femur_m * math.cos(femur) + cal.tibia_m * math.cos(femur + tibia)
    z = cal.femur_m * math.sin(femur) + cal.tibia_m * math.sin(femur + tibia)
    xy = _rot(math.radians(leg.yaw_deg)) @ (reach * math.cos(coxa), reach * math.sin(coxa))
    return np.array([xy[0] + leg.x, xy[1] + leg.y, z])


def to_pulses(cal, leg, angles_deg):
    return {j.channel: j.zero_us + j.direction * a * cal.us_per_degree
            for j, a in zip(leg.joints, angles_deg, strict=True)}


def from_pulses(cal, leg, pulses):
    """Joint angles of a leg from the pulses of its channels."""
    return np.array([(pulses[j.channel] - j.zero_us) / (j.direction * cal.us_per_degree)
                     for j in leg.joints])


def neutral_foot(cal, leg):
    """Where the foot stands: stand_reach out along the mount's yaw, stand_height down."""
    x, y = _rot(math.radians(leg.yaw_deg)) @ (cal.stand_reach_m, 0.0)
    return np.array([leg.x + x, leg.y + y, -cal.stand_height_m])

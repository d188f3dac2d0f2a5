"""What an HC-SR04 hears among shapes (fql_sim.shapes), per kind of target, as physics
and the published measurements have it. A ping's range is that of the nearest echo
heard, or none (inf).

- Planes reflect specularly: the only echo is the one along the wall's normal, so a wall
  is heard at its perpendicular distance when the foot of that perpendicular lies on the
  wall, nothing hides it, and the sensor's axis is within the plane limit of it (Kuc and
  Siegel, IEEE PAMI 9(6), 1987). The limit: about 20 degrees near 60 cm, rising about
  0.15 degrees/cm, level at about 23.5 degrees beyond (G. Dyrkacz, "HC-SR04 beam tests",
  github.com/GaryDyr/HC-SR04-beam-tests: a large flat panel swept in front of the sensor).
- Concave corners (a room's) retro-reflect as strongly as a plane (Barshan and Kuc, IEEE
  PAMI 12(6), 1990): heard anywhere in the beam, out to the sensor's range.
- Convex edges (a box's corner, a wall's free end) only diffract and are the hardest
  targets (Kuc, IEEE PAMI 1990): heard in the beam, and only near (edge_m).
- Cylinders (legs) face the sensor from every side but echo weakly: heard in the beam
  out to cylinder_m. Dyrkacz: a 2.5 cm yardstick last read reliably at 2.15 m and lost at
  about 2.45 m; Parallax's PING))) guide: an 8.9 cm cylinder heard at 20 degrees off axis
  out to 1.66 m, and not at all by 2.29 m.
- Soft shapes (fabric: a sofa) send no echo, and still hide what lies behind them; a
  corner or an edge with a soft face sends none either.
- The beam, for everything but planes: half-width beam_deg (Parallax: 20-25 degrees for
  the cylinder; the datasheet's 15 degree "effectual angle" is a full width).

Numbers no measurement pins down (edge_m, cylinder_m, the beam, the plane limit's
spread) are the ranges of the box that training draws from and evaluation judges at its
corners; EchoModel's defaults are the nominal values.
"""

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from fql_sim.shapes import NOTHING, cast

NONE, PLANE, CORNER, EDGE, CYLINDER = 0, 1, 2, 3, 4
_SEEN = 1e-6  # m: a target is in sight when the ray to it stops this close to it


@dataclass(frozen=True)
class EchoModel:
    plane_deg: float = 20.0  # the plane limit out to plane_near_m (Dyrkacz)
    plane_near_m: float = 0.6
    plane_slope_deg_per_m: float = 15.0  # 0.15 degrees/cm (0.10-0.22) beyond it
    plane_max_deg: float = 23.5  # where it levels
    beam_deg: float = 20.0  # half-width for corners, edges and cylinders
    edge_m: float = 0.5  # convex edges heard out to this
    cylinder_m: float = 2.3  # cylinders heard out to this
    max_range_m: float = 4.0  # the sensor's range (datasheet)

    def __post_init__(self):
        for field, _, low, high, _ in ECHO_SETTINGS:
            value = getattr(self, field)
            if not low <= value <= high:
                raise ValueError(f'EchoModel: {field} must be in [{low}, {high}], got {value}')
        if self.plane_max_deg < self.plane_deg:
            raise ValueError(f'EchoModel: the plane limit levels at plane_max_deg '
                             f'{self.plane_max_deg}, below where it starts ({self.plane_deg})')

    def plane_limit_deg(self, r):
        """The plane limit at range r m (a number or an array of them)."""
        rise = self.plane_slope_deg_per_m * np.maximum(r - self.plane_near_m, 0.0)
        return np.minimum(self.plane_deg + rise, self.plane_max_deg)


# (EchoModel field, type, lowest, highest, what it is): the tools' --echo options.
ECHO_SETTINGS = [
    ('plane_deg', float, 0.0, 90.0, 'a plane heard within this of its normal near the '
     'sensor, degrees (the whole measured curve moves with it)'),
    ('beam_deg', float, 0.0, 90.0, 'half-width of the beam for corners, edges and '
     'cylinders, degrees'),
    ('edge_m', float, 0.0, 10.0, 'convex edges heard out to this, m'),
    ('cylinder_m', float, 0.0, 10.0, 'cylinders (legs) heard out to this, m'),
]


# The numbers no measurement pins down, each (low, nominal, high, why; a box loaded from
# a file has nominal None, the model's): training is to
# draw them per episode (domain randomisation, Tobin et al., IROS 2017), and a table is
# judged at every corner of the box. dropout and contact_loss are the ping's faults
# (fql_sim.sonar), the rest EchoModel's.
SONAR_BOX = {
    'plane_deg': (18.0, 20.0, 30.0, 'Dyrkacz: 20 near 60 cm, sweeps agree within 5; '
                  '30 is the old model\'s specular_deg'),
    'edge_m': (0.0, 0.5, 1.0, 'no figure for an edge: from silent (Kuc: the hardest '
               'target) to heard out to 1 m'),
    'cylinder_m': (1.6, 2.3, 2.5, 'Dyrkacz: a 2.5 cm yardstick last heard at 2.15 m and '
                   'lost at 2.45 m; Parallax: an 8.9 cm one heard at 1.66 m'),
    'beam_deg': (10.0, 20.0, 25.0, 'half-widths: the datasheet\'s 15 degree full angle, '
                 'Parallax\'s 20-25 for a cylinder'),
    'dropout': (0.0, 0.02, 0.10, 'random loss: none seen to one ping in ten'),
    'contact_loss': (0.0, 0.5, 1.0, 'at contact the echo lost never, half the time, or '
                     'always: the module rings'),
}


_FIELDS = {f.name for f in dataclasses.fields(EchoModel)}


def shifted(model, value):
    """The EchoModel with a draw's numbers: plane_deg moves the whole plane limit (its
    level too), so 18 and 30 degrees shift the measured curve, not cut it."""
    fields = {k: v for k, v in value.items() if k in _FIELDS}
    if 'plane_deg' in fields:
        fields['plane_max_deg'] = model.plane_max_deg + fields['plane_deg'] - model.plane_deg
    return dataclasses.replace(model, **fields)


# The values each number of the box may take: the --echo options' and the sonar's limits.
BOX_LIMITS = {**{f: (low, high) for f, _, low, high, _ in ECHO_SETTINGS},
              'dropout': (0.0, 1.0), 'contact_loss': (0.0, 1.0)}


def box_corners(box=SONAR_BOX):
    """Every corner of the box: [{name: low or high}], 2 ** k of them for the k numbers
    whose low and high differ (a measured number, low == high, doubles none)."""
    names = sorted(box)
    spans = [n for n in names if box[n][0] < box[n][2]]
    return [{n: box[n][2] if n in spans and bits >> spans.index(n) & 1 else box[n][0]
             for n in names} for bits in range(2 ** len(spans))]


def load_sonar_box(path):
    """SONAR_BOX with the numbers that a YAML file narrows: `name: {low: L, high: H,
    why: text}` each, low == high for a number measured to one value. Its nominal is the
    model's (the --echo options, the preset), which must lie inside (check_inside).
    ValueError names the file and what is wrong in it."""
    try:
        data = yaml.safe_load(Path(path).read_text())
    except OSError as err:
        raise ValueError(f'cannot read sonar box {path}: {err.strerror or err}') from None
    except yaml.YAMLError as err:
        raise ValueError(f'sonar box {path} is not YAML: {err}') from None
    if not isinstance(data, dict) or not data:
        raise ValueError(f'sonar box {path}: need a mapping of numbers to {{low, high, why}}, '
                         f'of {", ".join(sorted(SONAR_BOX))}')
    box = dict(SONAR_BOX)
    for name, entry in data.items():
        if name not in SONAR_BOX:
            raise ValueError(f'sonar box {path}: {name!r} is not a number of the box '
                             f'({", ".join(sorted(SONAR_BOX))})')
        if not isinstance(entry, dict) or set(entry) != {'low', 'high', 'why'}:
            raise ValueError(f'sonar box {path}: {name} needs low, high and why, got {entry!r}')
        low, high, why = entry['low'], entry['high'], entry['why']
        lowest, highest = BOX_LIMITS[name]
        if not all(type(v) in (int, float) and math.isfinite(v) for v in (low, high)) or \
                not lowest <= low <= high <= highest:
            raise ValueError(f'sonar box {path}: {name} needs {lowest} <= low <= high <= '
                             f'{highest}, got low {low!r}, high {high!r}')
        if not isinstance(why, str) or not why.strip():
            raise ValueError(f'sonar box {path}: {name}: why is the source of its range, '
                             f'as text, got {why!r}')
        box[name] = (float(low), None, float(high), why)
    return box


def check_inside(box, model, dropout, contact_loss):
    """ValueError naming the first nominal number (the EchoModel's, the sonar's loss)
    that lies outside the box."""
    nominal = {name: getattr(model, name) for name in box if hasattr(model, name)}
    nominal.update(dropout=dropout, contact_loss=contact_loss)
    for name, value in sorted(nominal.items()):
        low, _, high, _ = box[name]
        if not low <= value <= high:
            raise ValueError(f'the nominal {name} {value:g} lies outside the sonar box\'s '
                             f'[{low:g}, {high:g}]: give a nominal inside it')


def echo(scene, model, x, y, heading):
    """(range m, kind) of what a sensor at (x, y) facing heading (radians) hears: the
    nearest echo of a plane, a corner, an edge or a cylinder that nothing hides; (inf,
    NONE) for silence."""
    p = np.array([x, y], dtype=float)
    axis = np.array([math.cos(heading), math.sin(heading)])
    found = [_planes(scene, model, p, axis), _vertices(scene, model, p, axis),
             _cylinders(scene, model, p, axis)]
    r = np.concatenate([f[0] for f in found])
    kinds = np.concatenate([f[1] for f in found])
    points = np.concatenate([f[2] for f in found])
    for k in np.argsort(r, kind='stable'):
        if _in_sight(scene, p, points[k], r[k]):
            return float(r[k]), int(kinds[k])
    return math.inf, NONE


def within(axis, v, limit_deg):
    """Whether each direction v (N, 2) or (N, 3) lies within limit_deg (a number, or (N,))
    of the axis, a unit vector of the same dimension."""
    norm = np.linalg.norm(v, axis=1)
    cos = np.clip((v @ axis) / np.where(norm > 0, norm, 1.0), -1.0, 1.0)
    return np.degrees(np.arccos(cos)) <= limit_deg


def _in_sight(scene, p, target, r):
    """Whether the ray from p to target (r m away) meets nothing before it."""
    t, _, kind, _ = cast(scene, p[0], p[1], math.atan2(target[1] - p[1], target[0] - p[0]))
    return kind[0] != NOTHING and t[0] >= r - _SEEN


def _candidates(r, kind, points, keep):
    return r[keep], np.full(int(keep.sum()), kind), points[keep]


def _planes(scene, model, p, axis):
    a, e = scene.segments[:, :2], scene.segments[:, 2:] - scene.segments[:, :2]
    s = np.einsum('ij,ij->i', p - a, e) / np.einsum('ij,ij->i', e, e)
    foot = a + s[:, None] * e
    r = np.hypot(*(foot - p).T)
    limit = model.plane_limit_deg(r)
    # The normal path must meet the wall: otherwise only its ends may echo.
    keep = (s >= 0) & (s <= 1) & (r > 0) & (r <= model.max_range_m) & \
        ~scene.soft_segments & within(axis, foot - p, limit)
    return _candidates(r, PLANE, foot, keep)


def _vertices(scene, model, p, axis):
    points, ways = scene.vertices
    r = np.hypot(*(points - p).T)
    seen = (r > 0) & (r <= model.max_range_m) & ~scene.soft_vertices & \
        within(axis, points - p, np.full(len(r), model.beam_deg))
    concave = np.zeros(len(r), dtype=bool)
    for k in np.nonzero(seen)[0]:  # only those in the beam are asked which they are
        concave[k] = is_concave(ways[k], (p - points[k]) / r[k])
    out = [_candidates(r, CORNER, points, seen & concave),
           _candidates(r, EDGE, points, seen & ~concave & (r <= model.edge_m))]
    return tuple(np.concatenate(parts) for parts in zip(*out, strict=True))


def _cylinders(scene, model, p, axis):
    to = scene.circles[:, :2] - p
    centre = np.hypot(*to.T)
    r = centre - scene.circles[:, 2]
    near = p + to * (r / np.where(centre > 0, centre, 1.0))[:, None]
    keep = (r > 0) & (r <= min(model.cylinder_m, model.max_range_m)) & \
        ~scene.soft_circles & within(axis, to, np.full(len(r), model.beam_deg))
    return _candidates(r, CYLINDER, near, keep)


def is_concave(ways, towards):
    """Whether the sector between the walls that holds `towards` (the unit direction to
    the sensor) is under 180 degrees: the sensor looks into a corner, not at an edge."""
    angles = np.sort(np.arctan2(ways[:, 1], ways[:, 0]))
    look = math.atan2(towards[1], towards[0])
    after = angles[angles > look]
    before = angles[angles <= look]
    upper = after[0] if len(after) else angles[0] + 2 * math.pi
    lower = before[-1] if len(before) else angles[-1] - 2 * math.pi
    return len(angles) > 1 and upper - lower < math.pi - 1e-9

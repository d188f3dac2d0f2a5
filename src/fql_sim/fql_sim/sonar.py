"""The sonar as an HC-SR04 hears a room: presets, and the per-ping faults (ROS-free).

The deterministic part of the model (the beam sampled by `cone_rays` rays, the
nearest echo winning, no echo off a flat face met past `specular_deg`, the range
limits, quantisation) is in the world's ray tables. What changes from one ping to
the next is here: Gaussian range noise, random loss, crosstalk.

Numbers of the `hc_sr04` preset, and where they come from:
- 2-400 cm range, 3 mm resolution: the HC-SR04 datasheet (Cytron / ElecFreaks,
  "Ultrasonic Ranging Module HC-SR04").
- A 30 degree beam, sampled by 9 rays (3.75 degrees apart). The datasheet gives both
  numbers: a 15 degree "effectual angle", and a practical test that is "best in 30
  degree angle". The physics sides with 30: Kuc and Siegel model the transducer as a
  circular piston, whose beam falls by 3 dB where ka sin(theta) = 1.62; at 40 kHz
  (lambda 8.6 mm) and the module's 16 mm transducers (a = 8 mm, ka = 5.9) that is theta
  = 16 degrees off axis, a 32 degree beam. A 15 degree beam also leaves a blind wedge
  between the front sonar and each side one (7.5 to 37.5 degrees) that the robot walks
  into: docs/results.md.
- Specular reflection: a smooth wall returns the ping only if its normal is near the
  beam (R. Kuc and M. W. Siegel, "Physically based simulation model for acoustic sensor
  robot navigation", IEEE PAMI 9(6), 1987; J. J. Leonard and H. F. Durrant-Whyte,
  "Directed Sonar Sensing for Mobile Robot Navigation", Kluwer, 1992: "regions of
  constant depth"; corners and edges return echoes from any angle). Walls are audible
  up to about 30 degrees of incidence on each ray, the value used here. A ray that meets
  a face within 3 cm of its edge (a box's corner, a pillar's side, a doorframe) hears it
  at any angle: with rays 3.75 degrees apart, an edge in the beam then echoes out to
  about 1 m, where a real edge's weaker echo fades too. The 3 cm is a guess, to be
  checked against a recording like the contact rule below.
- 1 cm noise and quantisation: the datasheet's +/- 3 mm is for a flat target head-on;
  the sonar line carries whole centimetres.
- 2% random loss and 1% crosstalk: three sensors fired in turn still hear each other's
  late echoes now and then (Leonard and Durrant-Whyte, ch. 2).
- Contact: nearer than 2 cm the echo returns while the HC-SR04 is still ringing from its
  own ping; what it then reports varies by module. Half lost, half too close, is a guess,
  not a measurement: check it against a recording of the robot (sonar_stats, issue 14).
"""

import math

import numba
import numpy as np

from fql_sim.rays import incidence_deg
from fql_sonar.ranges import MAX_RANGE_M, MIN_RANGE_M

SONAR_PRESETS = {
    # The paper's world: one ray, every echo returns, exact distances.
    'ideal': dict(cone_deg=0.0, cone_rays=3, specular_deg=90.0, edge_m=0.0,
                  min_range_m=MIN_RANGE_M,
                  max_range_m=MAX_RANGE_M, noise_m=0.0, dropout=0.0, crosstalk=0.0, quantum_m=0.0,
                  contact_loss=0.0),
    'hc_sr04': dict(cone_deg=30.0, cone_rays=9, specular_deg=30.0, edge_m=0.03,
                    min_range_m=MIN_RANGE_M,
                    max_range_m=4.0, noise_m=0.01, dropout=0.02, crosstalk=0.01,
                    quantum_m=0.01, contact_loss=0.5),
}

# Every effect: (WorldConfig field, type, lowest, highest, what it does). The sim node's
# parameters and the tools' options are made from this list.
SONAR_EFFECTS = [
    ('cone_deg', float, 0.0, 90.0, 'beam width in degrees (0: one ray)'),
    ('cone_rays', int, 1, 64, 'rays that sample the beam; the nearest echo wins'),
    ('specular_deg', float, 0.0, 90.0,
     'no echo off a flat face met past this incidence, degrees (90: always an echo)'),
    ('edge_m', float, 0.0, 0.05, 'but a face hit this near its edge echoes from any angle, m'),
    ('min_range_m', float, 0.0, 10.0, 'nearer than this a reading is -inf (too close), m'),
    ('max_range_m', float, 0.01, 100.0, 'past this a reading is +inf (no echo), m'),
    ('noise_m', float, 0.0, 10.0, 'std dev of Gaussian range noise, m'),
    ('dropout', float, 0.0, 1.0, 'probability that an echo is lost at random (+inf)'),
    ('crosstalk', float, 0.0, 1.0, 'probability of a spurious short reading'),
    ('quantum_m', float, 0.0, 1.0, 'readings rounded to this, m (0: exact)'),
    ('contact_loss', float, 0.0, 1.0, 'probability that at contact the front hears nothing '
     '(+inf) rather than too close (0)'),
]


def preset(name):
    """The WorldConfig fields of a named sonar preset; KeyError names the choices."""
    try:
        return dict(SONAR_PRESETS[name])
    except KeyError:
        raise KeyError(f'sonar preset must be one of {sorted(SONAR_PRESETS)}, '
                       f'got {name!r}') from None


def sonar_rays(config, heading):
    """Angles heading.shape + (3, cone rays), radians, of every ray of the three sonars
    of robots with these headings: each sonar's direction and its cone."""
    half = np.radians(config.cone_deg) / 2
    cone = np.linspace(-half, half, config.cone_rays) if half > 0 else np.zeros(1)
    offsets = np.radians(np.asarray(config.sonar_angles_deg, dtype=float))
    return np.asarray(heading)[..., None, None] + offsets[:, None] + cone


def heard(dist_cells, kind, angles, config, axis):
    """Readings in metres from the hits of a cone's rays along `axis` (dropped): no
    echo off a flat face met past specular_deg, the nearest echo wins, quantised,
    +inf past the max range."""
    echo = incidence_deg(angles, kind) <= config.specular_deg + 1e-9
    return metres(np.where(echo, dist_cells, np.inf).min(axis=axis), config)


def metres(nearest_cells, config):
    """Readings from the nearest echoes in cells: quantised, +inf past the max range."""
    range_m = quantise(nearest_cells * config.cell_m, config.quantum_m)
    return np.where(range_m > config.max_range_m, np.inf, range_m)


def quantise(range_m, quantum_m):
    """Readings rounded to whole quanta (0: unchanged); inf stays inf."""
    if quantum_m <= 0:
        return range_m
    with np.errstate(invalid='ignore'):
        return np.where(np.isfinite(range_m), np.round(range_m / quantum_m) * quantum_m,
                        range_m)


def contact_reading(config, rng):
    """What the sonars along the heading read at contact: 0 (too close), or, with
    probability contact_loss, +inf (the echo lost in the sensor's own ping)."""
    if config.contact_loss > 0 and rng.random() < config.contact_loss:
        return np.inf
    return 0.0


class FaultDraws:
    """Each world's random draws for its pings, from a generator of its own (spawned from
    the world's, so a world and its batched twin draw alike), BLOCK pings at a time: a
    call per ping per world cost more than the batched world's whole step."""

    BLOCK = 256

    def __init__(self, rngs):
        self.rngs = [rng.spawn(1)[0] for rng in rngs]
        self.buf = np.empty((len(rngs), self.BLOCK, 4, 3))
        self.cursor = np.full(len(rngs), self.BLOCK)

    def take(self, worlds):
        """(len(worlds), 4, 3) draws, one ping's for each world (distinct indices):
        Gaussian noise, loss, crosstalk and where under the truth crosstalk lands."""
        for n in worlds[self.cursor[worlds] >= self.BLOCK]:
            rng = self.rngs[n]
            self.buf[n] = np.stack([rng.standard_normal((self.BLOCK, 3)),
                                    *rng.random((3, self.BLOCK, 3))], axis=1)
            self.cursor[n] = 0
        out = self.buf[worlds, self.cursor[worlds]]
        self.cursor[worlds] += 1
        return out


def add_faults(obs, config, draws, dropout=None):
    """One ping's noise, loss and crosstalk on readings obs (..., 3) in metres, from
    draws (..., 4, 3) of FaultDraws.take; dropout (...,), if given, each world's loss in
    place of config's (the shape world draws it from the sonar box)."""
    obs = np.array(obs, dtype=float)
    loss = np.broadcast_to(config.dropout if dropout is None else dropout, obs.shape[:-1])
    _faults(obs.reshape(-1, 3), np.ascontiguousarray(draws).reshape(-1, 4, 3),
            np.ascontiguousarray(loss, dtype=float).reshape(-1), config.noise_m,
            config.crosstalk, config.min_range_m, config.max_range_m, config.quantum_m)
    return obs


@numba.njit(cache=True, nogil=True)
def _faults(obs, draws, loss, noise_m, crosstalk, low, high, quantum_m):
    """add_faults in place on obs (N, 3), reading by reading, each step as numpy took it:
    the same numbers, for 1024 worlds in 11 us where numpy's arrays took 84."""
    for n in range(obs.shape[0]):
        for k in range(3):
            r = obs[n, k]
            if noise_m > 0:
                r = r + noise_m * draws[n, 0, k]
                if r < 0.0:
                    r = 0.0
            if loss[n] > 0 and draws[n, 1, k] < loss[n]:
                r = math.inf
            if crosstalk > 0 and draws[n, 2, k] < crosstalk:
                # Another sensor's ping heard early: a reading shorter than the truth.
                top = low if r < low else high if r > high else r
                r = low + (top - low) * draws[n, 3, k]
            if quantum_m > 0 and math.isfinite(r):
                r = np.rint(r / quantum_m) * quantum_m
            obs[n, k] = math.inf if r > high else r

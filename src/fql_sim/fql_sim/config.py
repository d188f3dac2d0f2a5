"""The world's settings: one frozen dataclass, checked when it is made."""

import functools
from dataclasses import dataclass, field

from fql_sim import motion as _motion
from fql_sim.rooms import MAP_FAMILIES
from fql_sim.sonar import preset
from fql_sonar.ranges import MAX_RANGE_M, MIN_RANGE_M
from fql_sonar.reward import RewardConfig


@dataclass(frozen=True)
class WorldConfig:
    size: int = 40  # cells a side: the paper's 40 x 40 grid world
    cell_m: float = 0.1  # the paper gives no scale: 10 cm, the sim robot's diameter
    # Random maps (the paper's Fig. 4: obstacles of random number and place): blobs of
    # radius cluster_radius cells, each cell inside filled with probability density.
    clusters: int = 8
    cluster_radius: float = 3.0
    density: float = 0.7
    map_path: str | None = None
    map_family: str = 'blobs'  # blobs (above) or an indoor family of fql_sim.rooms
    new_map_on_reset: bool = False
    # The furniture family's sofa of fabric (fql_sim.rooms): the shape world and the physics
    # hear none of it. Off, it is as hard as the rest, as the shipped tables were judged.
    soft_sofa: bool = False
    sonar_angles_deg: tuple[float, ...] = (45.0, 0.0, -45.0)  # left, front, right
    # The sonar model; SONAR_PRESETS names sets of these (fql_sim.sonar).
    cone_deg: float = 0.0  # beam width: 0 casts one ray, else cone_rays across the cone
    cone_rays: int = 3  # rays that sample a cone; the nearest echo wins
    specular_deg: float = 90.0  # a flat face met past this incidence sends no echo back
    edge_m: float = 0.0  # ...unless hit this near its edge: edges echo from any angle
    min_range_m: float = MIN_RANGE_M
    max_range_m: float = MAX_RANGE_M
    noise_m: float = 0.0  # std dev of Gaussian range noise
    dropout: float = 0.0  # probability that a reading is lost (+inf: no echo)
    crosstalk: float = 0.0  # probability of a spurious short reading (another ping heard)
    quantum_m: float = 0.0  # readings rounded to this (0.01: the sonar line's whole cm)
    contact_loss: float = 0.0  # probability that at contact the front hears nothing (+inf), not 0
    # Motion; MOTIONS (fql_sim.motion) names sets of these.
    motion: str = 'grid'  # grid (the paper's) or continuous (the gait's)
    turn_deg: float = 45.0
    forward_cells: int = 1  # grid: cells of one forward step
    stride_m: float = 0.04  # continuous: one forward step (the gait's stride)
    body_radius_m: float = 0.05  # continuous: the robot's disc (grid: half a cell)
    # Odometry (fql_sim.odometry): the errors of the pose the robot dead-reckons.
    odom_stride_sd: float = 0.05  # stride scale error, drawn once an episode
    odom_turn_sd_deg: float = 2.0  # error of each turn
    odom_slip_m: float = 0.005  # slip of each stride, along and across
    steps_per_episode: int = 100
    reward: RewardConfig = field(default_factory=RewardConfig)

    def __post_init__(self):
        checks = [
            (self.cell_m > 0, 'cell_m must be > 0'),
            (self.map_family in MAP_FAMILIES,
             f'map_family must be one of {", ".join(MAP_FAMILIES)}, got {self.map_family!r}'),
            (0 <= self.min_range_m < self.max_range_m, 'need 0 <= min_range_m < max_range_m'),
            (self.noise_m >= 0, 'noise_m must be >= 0'),
            (0 <= self.dropout <= 1, 'dropout must be in [0, 1]'),
            (0 < self.turn_deg <= 180, 'turn_deg must be in (0, 180]'),
            (_whole(360.0 / self.turn_deg), 'turn_deg must divide 360'),
            (self.forward_cells >= 1, 'forward_cells must be >= 1'),
            (self.motion in _motion.MOTIONS, f'motion must be one of {sorted(_motion.MOTIONS)}'),
            (0 < self.stride_m <= self.cell_m, 'stride_m must be in (0, cell_m]'),
            (0 < self.body_radius_m <= self.cell_m, 'body_radius_m must be in (0, cell_m]'),
            (self.steps_per_episode >= 1, 'steps_per_episode must be >= 1'),
            (min(self.odom_stride_sd, self.odom_turn_sd_deg, self.odom_slip_m) >= 0,
             'odometry errors must be >= 0'),
            (self.cone_deg >= 0, 'cone_deg must be >= 0'),
            (self.cone_rays >= 1, 'cone_rays must be >= 1'),
            (0 <= self.specular_deg <= 90, 'specular_deg must be in [0, 90]'),
            (0 <= self.edge_m <= self.cell_m / 2, 'edge_m must be in [0, cell_m / 2]'),
            (0 <= self.crosstalk <= 1, 'crosstalk must be in [0, 1]'),
            (self.quantum_m >= 0, 'quantum_m must be >= 0'),
            (0 <= self.contact_loss <= 1, 'contact_loss must be in [0, 1]'),
            (len(self.sonar_angles_deg) == 3, 'need three sonar angles (left, front, right)'),
        ]
        for ok, message in checks:
            if not ok:
                raise ValueError(f'WorldConfig: {message}')

    # Cached: the grid world asks at every step, and a property call costs 0.5 us.
    @functools.cached_property
    def noisy(self):
        """Readings vary between visits of a pose (noise, dropouts or crosstalk)."""
        return self.noise_m > 0 or self.dropout > 0 or self.crosstalk > 0

    @functools.cached_property
    def continuous(self):
        return self.motion == 'continuous'

    @functools.cached_property
    def headings(self):
        return round(360.0 / self.turn_deg)


# The paper's world, every tool's default, and the CR-6's, which the emulator plays and a
# table for the robot is trained in; keyed as the sim's parameters are.
PAPER_WORLD = {'sonar_preset': 'ideal', 'motion': 'grid'}
ROBOT_WORLD = {'sonar_preset': 'hc_sr04', 'motion': 'continuous'}


def make_world(sonar_preset, motion, **fields):
    """A WorldConfig of a sonar preset and a motion mode; fields override theirs."""
    return WorldConfig(**{**preset(sonar_preset), **_motion.motion(motion), **fields})


def _whole(x):
    return abs(x - round(x)) < 1e-9

"""The `sim` node: the grid world, or the shape world (world:=shapes: the CR-6 as built,
fql_sim.shape_world), on the driver's topics.

lockstep (training): publish a scan, wait for cmd_vel, step, publish the next
scan; a scan with no answer within `lockstep_timeout` is published again, so a
late learner never deadlocks it. realtime: step at `rate_hz` on the latest command.
"""

import dataclasses
import math
import os
from collections import deque

import numpy as np
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import OccupancyGrid
from nav_msgs.msg import Odometry as OdometryMsg
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile
from sensor_msgs.msg import Range
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

from fql_sim.config import PAPER_WORLD, ROBOT_WORLD, WorldConfig
from fql_sim.echoes import (
    ECHO_SETTINGS,
    SONAR_BOX,
    EchoModel,
    check_inside,
    load_sonar_box,
    shifted,
)
from fql_sim.maps import MAX_SIDE
from fql_sim.markers import sim_markers
from fql_sim.motion import MOTION_SIZES, MOTIONS, motion
from fql_sim.odometry import Odometry
from fql_sim.rooms import MAP_FAMILIES
from fql_sim.shape_world import SHAPE_CELL_M, ShapeWorld, robot_as_built
from fql_sim.sonar import SONAR_EFFECTS, SONAR_PRESETS, preset
from fql_sim.world import GridWorld
from fql_sonar.ros import messages
from fql_sonar.ros.lifecycle import run
from fql_sonar.ros.odometry import ODOM_QOS, ODOM_TOPIC, odometry_message
from fql_sonar.ros.params import Param, declare, refuse_changes, settle

WORLD = WorldConfig()
MARKER_HZ = 10.0
PATH_POSES = 300  # the recent path in the markers
PARAMS = [
    Param('world', 'grid', "grid (the paper's cells, a disc robot) or shapes (the CR-6's "
          'footprint and sonar mounts among traced walls and circles, continuous motion)'),
    Param('sonar_box', False, 'shapes: each episode draws the sonar numbers that no '
          'measurement pins down from their box (fql_sim.echoes.SONAR_BOX)'),
    Param('sonar_box_path', '', "sonar_box: the box with the numbers you measured narrowed "
          "(YAML: name: {low, high, why}; fql_sim.echoes.load_sonar_box); '': SONAR_BOX"),
    *[Param(f'echo_{f}', float(getattr(EchoModel, f)), f'shapes: {text}', low, high)
      for f, _, low, high, text in ECHO_SETTINGS],
    Param('calibration_path', '', "shapes: the robot's calibration (YAML; its legs give the "
          "footprint, its sonar_mounts where the sonars sit); '': the installed "
          'params/cr6_calibration.yaml, as the driver has it'),
    Param('mode', 'lockstep', 'lockstep (wait for each command) or realtime (step at rate_hz)'),
    Param('rate_hz', 10.0, 'realtime mode: steps per second', 0.1, 1000.0),
    Param('lockstep_timeout', 0.2, 'lockstep: seconds before an unanswered scan is resent',
          0.001, 60.0),
    Param('seed', 0, 'seed of the map and of the starts', 0, 2**31 - 1),
    Param('frame_id', 'map', 'frame of the map and the pose'),
    Param('size', WORLD.size, 'cells per side of a random map', 3, MAX_SIDE),
    Param('clusters', WORLD.clusters, 'obstacle blobs in a random map', 0, 1000),
    Param('cluster_radius', WORLD.cluster_radius, 'blob radius in cells', 0.0, 100.0),
    Param('density', WORLD.density, 'fill probability inside a blob', 0.0, 1.0),
    Param('map_path', '', 'a fixed map (.npy, 0/1 text, or a ROS map: map_server YAML with '
          'its PGM or PNG, resampled to cell_m); empty for a random one'),
    Param('map_family', WORLD.map_family,
          f'random maps of this kind: one of {", ".join(MAP_FAMILIES)} (fql_sim.rooms)'),
    Param('odom_stride_sd', WORLD.odom_stride_sd,
          'odometry: stride scale error (std dev, drawn once an episode)', 0.0, 1.0),
    Param('odom_turn_sd_deg', WORLD.odom_turn_sd_deg,
          'odometry: error of each turn, degrees (std dev)', 0.0, 90.0),
    Param('odom_slip_m', WORLD.odom_slip_m,
          'odometry: slip of each stride, m (std dev, along and across)', 0.0, 1.0),
    Param('new_map_on_reset', False, '~/reset also draws a new random map'),
    Param('sonar_angles_deg', list(WORLD.sonar_angles_deg),
          'left, front, right sonar directions (degrees, +left)'),
]
# Each world's sonar and motion unless given (as train's --world): the paper's, the CR-6's.
WORLD_MODELS = {'grid': PAPER_WORLD, 'shapes': ROBOT_WORLD}


def model_params(world):
    """The Params of the sonar preset and the motion, defaulting to the world's."""
    models = WORLD_MODELS[world]
    return [
        Param('sonar_preset', models['sonar_preset'],
              f'sonar model: one of {sorted(SONAR_PRESETS)} (default '
              f'{_per_world("sonar_preset")}); the effect parameters (cone_deg, dropout, '
              '...) default to its values'),
        Param('motion', models['motion'],
              f'motion: one of {sorted(MOTIONS)} (default {_per_world("motion")}); turn_deg '
              'and stride_m default to its sizes'),
    ]


def _per_world(key):
    return ', '.join(f'{m[key]} with world {w}' for w, m in WORLD_MODELS.items())


def preset_params(values, table):
    """Params of a preset's fields (fql_sim.sonar.SONAR_EFFECTS or
    fql_sim.motion.MOTION_SIZES), defaulting to the preset's values, else WorldConfig's."""
    return [Param(name, kind(values.get(name, getattr(WORLD, name))), text, low, high)
            for name, kind, low, high, text in table]


WORLD_FIELDS = {f.name for f in dataclasses.fields(WorldConfig)}


@dataclasses.dataclass(frozen=True)
class SimSettings:
    mode: str
    rate_hz: float
    lockstep_timeout: float
    seed: int
    field_of_view: float
    frame_id: str


class SimNode(Node):
    def __init__(self):
        super().__init__('sim')
        values = declare(self, PARAMS)
        if values['world'] not in WORLD_MODELS:
            raise ValueError(f"parameter world must be grid or shapes, got {values['world']!r}")
        values.update(declare(self, model_params(values['world'])))
        try:
            sonar, moves = preset(values['sonar_preset']), motion(values['motion'])
        except KeyError as err:
            raise ValueError(f'parameter {err.args[0]}') from None
        values.update(declare(self, preset_params(sonar, SONAR_EFFECTS)))
        values.update(declare(self, preset_params(moves, MOTION_SIZES)))
        shapes = values['world'] == 'shapes'
        values.update(declare(self, [Param('cell_m', SHAPE_CELL_M if shapes else WORLD.cell_m,
                                           f'cell size in metres (default {WORLD.cell_m}, '
                                           f'{SHAPE_CELL_M} with world shapes)', 0.001, 10.0)]))
        if shapes and values['motion'] != 'continuous':
            raise ValueError(f"parameter motion must be continuous with world shapes (the "
                             f"CR-6's gait), got {values['motion']!r}")
        # What the Range says of its beam: the modelled cone, or the sensor's for one ray.
        cone = math.radians(values['cone_deg']) or messages.FIELD_OF_VIEW
        if values['world'] == 'shapes':
            cone = math.radians(2 * values['echo_beam_deg'])
        values.update(declare(self, [Param('field_of_view', cone, 'Range.field_of_view in '
                                           'radians (default: the cone_deg)', 0.0, 3.14)]))
        world_values = {k: v for k, v in values.items() if k in WORLD_FIELDS}
        world_values['map_path'] = world_values['map_path'] or None
        world_values['sonar_angles_deg'] = tuple(world_values['sonar_angles_deg'])
        self.config = WorldConfig(**world_values)
        for key in ('calibration_path', 'sonar_box_path'):  # a learner's recipe records
            if values[key]:  # them: found from anywhere
                values[key] = os.path.abspath(values[key])
                settle(self, {key: values[key]})
        if values['sonar_box_path'] and not values['sonar_box']:
            raise ValueError('parameter sonar_box_path is read only with sonar_box true')
        refuse_changes(self)  # the world is built once, from these
        self.settings = SimSettings(**{f.name: values[f.name]
                                       for f in dataclasses.fields(SimSettings)})
        if self.settings.mode not in ('lockstep', 'realtime'):
            raise ValueError(f"parameter mode must be lockstep or realtime, got {values['mode']!r}")
        if shapes:
            # Else a learner started beside it only says, every 5 s, that no scan came.
            self.get_logger().info('building the shape world (the first run after an install '
                                   'or an edit compiles its kernels: about half a minute)')
            model = shifted(EchoModel(), {f: values[f'echo_{f}'] for f, *_ in ECHO_SETTINGS})
            self.world = ShapeWorld(self.config, robot_as_built(values['calibration_path']),
                                    seed=self.settings.seed,
                                    echo_model=model,
                                    box=self.sonar_box(values, model) if values['sonar_box']
                                    else None)
        else:
            self.world = GridWorld(self.config, seed=self.settings.seed)
        self.odometry = Odometry(self.config, [self.settings.seed])
        self.odom_pub = self.create_publisher(OdometryMsg, ODOM_TOPIC, ODOM_QOS)

        self.sonar_pubs = [self.create_publisher(Range, t, messages.SONAR_PUB_QOS)
                           for t in messages.SONAR_TOPICS]
        latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.map_pub = self.create_publisher(OccupancyGrid, 'map', latched)
        self.pose_pub = self.create_publisher(PoseStamped, '~/pose', 10)
        # RViz (fixed frame map, no TF): a timer, so that lockstep training pays nothing.
        self.marker_pub = self.create_publisher(MarkerArray, '~/markers', 10)
        self.path = deque(maxlen=PATH_POSES)
        self.create_timer(1.0 / MARKER_HZ, self.publish_markers)
        self.create_subscription(Twist, 'cmd_vel', self.on_cmd_vel, messages.CMD_VEL_QOS)
        self.create_service(Trigger, '~/reset', self.on_reset)
        if self.settings.mode == 'lockstep':
            self.timer = self.create_timer(self.settings.lockstep_timeout, self.on_timeout)
        else:
            self.timer = self.create_timer(1.0 / self.settings.rate_hz, self.on_tick)
        self.command = None  # realtime: the latest action
        self.fresh = True  # a scan went out since the last lockstep tick
        self.obs, _ = self.world.reset()
        self.restart_odometry()
        self.scan = messages.scan_ranges(self.get_clock().now().to_msg(), self.obs,
                                         self.config.min_range_m, self.config.max_range_m,
                                         self.settings.field_of_view)
        self.publish_map()
        self.publish_scan()
        self.get_logger().info(
            f'{self.settings.mode} sim on a {self.world.grid.shape[0]}x{self.world.grid.shape[1]}'
            f' map, start cell {self.world.cell}')

    def on_cmd_vel(self, msg):
        try:
            action = messages.twist_to_action(msg)
        except ValueError as err:
            self.get_logger().warning(f'cmd_vel rejected, not moving: {err}',
                                      throttle_duration_sec=1.0)
            return
        if self.settings.mode == 'realtime':
            self.command = action
            return
        self.step(action)
        self.timer.reset()

    def on_tick(self):
        self.step(self.command)

    def on_timeout(self):
        if not self.fresh:  # no command came for a whole timeout: resend
            self.odom_pub.publish(self.odom_msg)  # a learner that lost the first pose waits
            for pub, msg in zip(self.sonar_pubs, self.scan, strict=True):
                pub.publish(msg)  # the same scan, with its stamp
            self.pose_pub.publish(self.pose_message())  # and its pose, for whoever joined late
        self.fresh = False

    def restart_odometry(self):
        x, y, heading = self.world.pose()
        self.odometry.reset([0], np.array([[x, y]]), np.array([heading]))

    def step(self, action):
        if action is not None:
            before = self.world.pose()
            self.obs, _, _, _, info = self.world.step(action)
            self.dead_reckon(before, self.world.pose())
            if info['collision']:
                self.get_logger().info(f'collision at cell {info["cell"]}',
                                       throttle_duration_sec=1.0)
        self.publish_scan()

    def on_reset(self, request, response):
        new_map = self.config.new_map_on_reset
        self.obs, _ = self.world.reset(options={'new_map': new_map})
        self.restart_odometry()
        self.path.clear()
        if new_map:
            self.publish_map()
        self.publish_scan()
        self.timer.reset()
        response.success = True
        x, y, heading = self.world.pose()
        response.message = (f'start cell {self.world.cell}, pose ({x:.3f}, {y:.3f}) m, '
                            f'heading {np.degrees(heading):.1f} deg')
        return response

    def dead_reckon(self, before, after):
        """The odometry's step: the motion the robot made, with the error model's."""
        forward = np.hypot(after[0] - before[0], after[1] - before[1])
        turn = np.angle(np.exp(1j * (after[2] - before[2])))
        self.odometry.step(np.array([forward]), np.array([turn]))

    def publish_scan(self):
        stamp = self.get_clock().now().to_msg()
        # Before the scan, so that a learner with the scan has the pose it was taken at.
        self.odom_msg = odometry_message(stamp, *self.odometry.poses[0])
        self.odom_pub.publish(self.odom_msg)
        for msg, r in zip(self.scan, self.obs, strict=True):
            messages.set_reading(msg, stamp, r)
        for pub, msg in zip(self.sonar_pubs, self.scan, strict=True):
            pub.publish(msg)
        self.fresh = True
        self.publish_pose(stamp)

    def sonar_box(self, values, model):
        box = load_sonar_box(values['sonar_box_path']) if values['sonar_box_path'] \
            else SONAR_BOX
        check_inside(box, model, self.config.dropout, self.config.contact_loss)
        return box

    def publish_markers(self):
        if self.marker_pub.get_subscription_count() == 0:
            return
        stamp = self.get_clock().now().to_msg()
        robot, cone = (self.world.batch.robot, 2 * self.world.batch.params[0, 4]) \
            if isinstance(self.world, ShapeWorld) else (None, None)
        self.marker_pub.publish(sim_markers(stamp, self.settings.frame_id, self.world.pose(),
                                            self.obs, self.config, self.path, robot, cone))

    def publish_pose(self, stamp):
        """The pose, to its subscribers: lockstep training, with none, pays no message."""
        pose = self.world.pose()
        self.path.append(pose[:2])
        self.pose = (stamp, pose)
        if self.pose_pub.get_subscription_count():
            self.pose_pub.publish(self.pose_message())

    def pose_message(self):
        stamp, (x, y, heading) = self.pose
        msg = PoseStamped()
        msg.header.stamp = stamp
        msg.header.frame_id = self.settings.frame_id
        msg.pose.position.x, msg.pose.position.y = x, y
        msg.pose.orientation.z = float(np.sin(heading / 2))
        msg.pose.orientation.w = float(np.cos(heading / 2))
        return msg

    def publish_map(self):
        grid = self.world.grid
        msg = OccupancyGrid()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = self.settings.frame_id
        msg.info.resolution = float(self.config.cell_m)
        msg.info.height, msg.info.width = grid.shape
        msg.info.origin.orientation.w = 1.0
        msg.data = (grid.astype(np.int8) * 100).ravel().tolist()  # row-major from (0, 0)
        self.map_pub.publish(msg)


def main(args=None):
    run('sim', SimNode, args)

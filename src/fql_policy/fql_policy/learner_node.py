"""The `learner` node: sonar scans in, cmd_vel out, the Q-table learned online.

    ros2 run fql_policy learner --ros-args --params-file params/learner.yaml
    ros2 run fql_policy learner --ros-args --params-file params/q_table.yaml -p learning:=false
"""

import dataclasses
import os
import sys
import tempfile
import time
from collections import deque
from math import inf, nan
from pathlib import Path

import numpy as np
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from rclpy.duration import Duration
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, LivelinessPolicy, QoSProfile, ReliabilityPolicy
from rclpy.task import Future
from sensor_msgs.msg import Range
from std_msgs.msg import Float64MultiArray, MultiArrayDimension
from std_srvs.srv import Trigger

from fql_policy.agent import AGENT_SETTINGS, N_ACTIONS, AgentConfig, Fusion
from fql_policy.online import Event, OnlineConfig, OnlineLearner
from fql_policy.qtable import (
    COUNTS,
    MODEL,
    QTableError,
    check_table,
    hold_save_path,
    keep_backup,
    q_from_params,
    save_q_table,
    table_sources,
)
from fql_policy.recipe import RUN_KEYS, learner_recipe
from fql_policy.roam import LOOK_SETTINGS, ROAM_SETTINGS, LookConfig, RoamConfig
from fql_policy.table_world import TableWorld
from fql_sonar.actions import Action
from fql_sonar.fuzzy import N_STATES
from fql_sonar.pose_gate import PoseGate
from fql_sonar.ranges import reading_error
from fql_sonar.reward import REWARD_SETTINGS, RewardConfig, cell_of
from fql_sonar.ros.lifecycle import run
from fql_sonar.ros.messages import CMD_VEL_QOS, SONAR_QOS, SONAR_TOPICS, action_to_twist, read_range
from fql_sonar.ros.odometry import BASE_FRAME, ODOM_FRAME, ODOM_QOS, ODOM_TOPIC, read_pose
from fql_sonar.ros.params import Param, declare, refuse_changes, settings_type, settle
from fql_sonar.ros_args import params_files
from fql_sonar.sonar_filter import FILTER_SETTINGS, FilterConfig, SonarFilter
from fql_sonar.sonar_memory import MEMORY_SETTINGS, MemoryConfig, SonarMemory

STATS_LABELS = ('episodes', 'mean_reward', 'collision_rate', 'mean_steps', 'steps_per_s',
                'steps', 'decision_p50_ms', 'decision_p99_ms', 'contacts')
AGENT = AgentConfig()
ONLINE = OnlineConfig()
REWARD = RewardConfig()
FILTER = FilterConfig()
# The filter a table runs with, as the robot scripts give it (fql_policy.recipe
# .robot_filter_args): the contact rule stays off on the robot.
HOLD = ('hold_scans', 'hold_below_m')
MEMORY = MemoryConfig()
ROAM = RoamConfig()
LOOK = LookConfig()
# A resent scan this soon after our answer crossed it: not lost. Half the sim's
# lockstep_timeout, which is the soonest a resend of a lost answer comes.
RESEND_GUARD_S = 0.1
RESET_CHECK_S = 0.5
STOP_REPEAT_S = 0.5
SOURCES_CHECK_S = 2.0
# What `ros2 param set` may change while the node runs; every other parameter is read
# once, at start, and a change of it is refused.
LIVE = ('linear_speed', 'angular_speed', 'log_every', 'q_table')
NO_POSE = (nan, nan, nan)
# Asks the publishers for a lease, and so hears when one dies (SONAR_PUB_QOS: 1 s).
WATCH_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT,
                       liveliness=LivelinessPolicy.AUTOMATIC,
                       liveliness_lease_duration=Duration(seconds=2))
SERVICE_QOS = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
PARAMS = [
    Param('fusion', AGENT.fusion,
          'how the rules fuse and learn: paper, fql or crisp (docs/results.md)'),
    *(Param(f, getattr(AGENT, f), text, low, high) for f, _, low, high, text in AGENT_SETTINGS),
    Param('clock', AGENT.clock,
          'what t in eq. 8 counts: episode (steps this episode) or total'),
    Param('learning', True,
          'learn online; false runs the table greedily: no exploration, no updates'),
    Param('fuzzy_reward', REWARD.fuzzy,
          'eq. 6-7 reward per step; false: 0 per step (the Fig. 5 baseline)'),
    *(Param(f, getattr(REWARD, f), text, low, high) for f, _, low, high, text in REWARD_SETTINGS),
    Param('collision_distance', ONLINE.collision_distance,
          'm: a reading below this (or -inf) is a collision', 0.0, 10.0),
    Param('clear_distance', ONLINE.clear_distance,
          'm: without a reset service, turn away until every reading is above this', 0.0, 10.0),
    Param('steps_per_episode', ONLINE.steps_per_episode,
          'episode length; reaching it is truncation, not failure', 1, 10**9),
    Param('commit_turns', ONLINE.commit_turns,
          'running a table (learning:=false): no turn reverses the last one before a '
          'forward step, so a memoryless table cannot dither left-right (docs/results.md, '
          'Robustness); unless given, as the table\'s run.commit_turns says',
          optional=True),
    Param('roam', False, 'running a table (learning:=false): seeded random turns where the '
          'table would walk on, never near an obstacle, so it does not walk one loop for '
          'ever (fql_policy.roam); unless given, as the table\'s run.roam says', optional=True),
    *(Param(f'roam_{f}', getattr(ROAM, f), text, low, high)
      for f, _, low, high, text in ROAM_SETTINGS),
    Param('look', False, 'running a table (learning:=false): turns each way and back after '
          'look_every strides straight, and look_start times before its first stride, for '
          'smooth walls met at a glancing angle, which three sonars 45 degrees apart miss '
          '(fql_policy.roam); unless given, as the table\'s run.look says', optional=True),
    *(Param(f'look_{f}', getattr(LOOK, f), text, low, high)
      for f, _, low, high, text in LOOK_SETTINGS),
    Param('max_episodes', 0, 'save and exit after this many episodes; 0 runs until Ctrl-C', 0,
          10**9),
    Param('sensor_timeout', 0.5, 's without a whole scan before the robot is stopped', 0.01, 60.0),
    *(Param(f'sonar_{f}', getattr(FILTER, f), text + (
        "; unless given: running a table, its recipe's" if f in HOLD else ''), low, high,
            optional=f in HOLD)
      for f, _, low, high, text in FILTER_SETTINGS),
    Param('sonar_memory', False,
          'remember where echoes came from, moved with the odometry on odom '
          '(fql_sonar.sonar_memory): a wall that the heading has made silent stays near; '
          'without fresh odometry it falls back to the live readings; unless given: '
          'learning, off; running a table, as its run.sonar_memory says', optional=True),
    *(Param(f'memory_{f}', getattr(MEMORY, f), f'{text}; unless given: running a table, '
            'its recipe\'s', low, high, optional=True)
      for f, _, low, high, text in MEMORY_SETTINGS),
    Param('memory_mounts_m', [0.0] * 6,
          'm: x, y (body frame, x forward) of the left, front and right sonars, where the '
          "memory places and reads echoes from; run_robot.sh sets the calibration's "
          "sonar_mounts; 0: the centre, where the sim's grid world casts"),
    Param('odom_timeout', 0.5, 's: odometry older than this turns the memory off', 0.01, 60.0),
    Param('odom_frame', ODOM_FRAME, 'the frame_id odometry must have (REP 105)'),
    Param('base_frame', BASE_FRAME, 'the child_frame_id odometry must have (REP 105)'),
    Param('odom_max_step_m', 0.25,
          'm: a pose further than this from the last one is refused (a sim step or a gait '
          'cycle moves a few cm); after odom_timeout of refusals a pose is taken anew',
          0.001, 100.0),
    Param('odom_ahead_s', 1.0, "s: a pose stamped further ahead of this node's clock is "
          'refused', 0.0, 3600.0),
    Param('stamp_tolerance', 0.0,
          's allowed between the three stamps of one scan (0: equal, as the sim stamps)', 0.0,
          1.0),
    Param('linear_speed', 0.1, 'm/s published for forward', 0.0, 10.0),
    Param('angular_speed', 0.8, 'rad/s published for a turn (+ is left, REP 103)', 0.0, 10.0),
    # Relative: under a namespace (/r1) it is /r1/sim/reset, that robot's own sim.
    Param('reset_service', 'sim/reset',
          'std_srvs/Trigger called at episode ends (relative: the sim of this namespace); '
          'empty on the robot'),
    Param('save_path', 'q_table.yaml',
          'where the Q-table is saved (autosave, ~/save, Ctrl-C, SIGTERM)'),
    Param('autosave_steps', 5000, 'learning steps between saves; 0 saves only on exit', 0,
          10**9),
    Param('log_every', 10, 'episodes between progress lines and ~/stats messages', 1, 10**6),
    Param('seed', 0, 'seed of the exploration', 0, 2**31 - 1),
]
LearnerSettings = settings_type('LearnerSettings', PARAMS)
# How the table is run on the robot (fql_policy.recipe.RUN_KEYS): a table file's `run:`
# map sets them, and a table that this node saves keeps them. Not names of a dataclass.
RUN_PARAMS = [Param(f'run.{key}', False, f'how the table runs (learning:=false): '
                    f'{key} unless given; saved with the table', optional=True)
              for key in RUN_KEYS]
NO_TABLE = ('learning:=false runs a trained table, and none was loaded: pass one with '
            '--params-file params/q_table.yaml (after params/learner.yaml)')


class LearnerNode(Node):
    def __init__(self, argv=None):
        super().__init__('learner')
        values = declare(self, PARAMS)
        run_params = declare(self, RUN_PARAMS)
        self.run_map = {name[4:]: value for name, value in run_params.items()
                        if value is not None}
        off = _as_run(values, self.run_map)
        self.q_params = self._declare_table()
        loaded = bool(self.q_params['q_table'])
        source, section = self._table_source(argv if argv is not None else sys.argv, loaded)
        trained = _as_trained(values, section.get('recipe') or {})
        settle(self, {**{p.name: values[p.name] for p in PARAMS if p.optional},
                      **{name: bool(value) for name, value in run_params.items()}})
        v = LearnerSettings(**values)
        if not v.learning and not loaded:
            raise QTableError(NO_TABLE)
        if v.fusion == Fusion.PAPER_PROBE:
            raise ValueError('fusion paper_probe needs a world to probe: use `train`')
        q = q_from_params(self.q_params, 'parameters: ') if loaded else None
        self.learner = OnlineLearner(_online_config(v), q=q, seed=v.seed)
        self.filter = SonarFilter(_config(FilterConfig, FILTER_SETTINGS, 'sonar_', v))
        self.memory = SonarMemory(_memory_config(v)) if v.sonar_memory else None
        # The memory moves echoes with the odometry; the new-cell reward counts its cells.
        self.odometry = bool(self.memory) or v.new_cell_reward > 0
        self.settings = v
        self.table_world = TableWorld(self, v, section.get('recipe') or {})
        self.base_episodes = self.q_params['episodes'] or 0
        self.base_steps = self.q_params['steps'] or 0
        # Held for the node's life: two learners saving to one file would overwrite
        # each other's tables.
        self.save_lock = hold_save_path(v.save_path) if v.learning else None
        if v.learning and not _same_file(source, v.save_path):
            backup = keep_backup(v.save_path)
            if backup:
                self.get_logger().warning(
                    f'save_path {v.save_path} holds a table this run did not load from it: '
                    f'kept a copy as {backup}')

        self._connect(v)
        self.pending = [None, None, None]
        self.reset_checked = (-inf, False)  # (when, can_reset)
        self.last_stamp = None
        self.clock_fault = False
        self.stopped_at = -inf  # when a bad message last stopped the robot
        self.last_scan_time = time.monotonic()
        # Built once: a Twist costs 20 us to make, a tenth of a decision. Never mutated.
        self.twists = {a: action_to_twist(a, v.linear_speed, v.angular_speed)
                       for a in (*Action, None)}
        self.last_twist = self.twists[None]
        self.answered_at = 0.0
        self.waiting_reset = False
        self.held_scan = None  # the first scan that arrived while a reset was pending
        self.saved_steps = 0
        self.started = time.monotonic()
        self.latencies = deque(maxlen=2000)  # s, last Range in to Twist out
        self.updating_table = False  # the node's own q_table updates pass the guard
        refuse_changes(self, LIVE, self.check_change, own=lambda: self.updating_table)
        self.add_post_set_parameters_callback(self.on_changed)
        what = 'learning' if v.learning else 'running (no learning)'
        origin = (f'the table in {source}' if source else 'a loaded table') if loaded else \
            'a zero table'
        self.get_logger().info(f'{what} with fusion {v.fusion} from {origin}{_run_text(v)}')
        if off:
            self.get_logger().warning(
                f'{", ".join(off)} turns off what the table runs with (its run map: '
                f'{self.run_map}): it was judged with it (docs/usage.md, "What a table '
                'file holds")')
        if trained:
            self.get_logger().info(f'the input as the table\'s recipe records it: {trained}')
        unread = _unread(v)
        if unread:
            self.get_logger().warning(f'{unread}: ignored')

    def check_change(self, name, value):
        """A run-time q_table is checked as a loaded table is."""
        if name != 'q_table':
            return None
        try:
            q_from_params({**MODEL, 'q_table': list(value)})
        except QTableError as err:
            return str(err)
        return None

    def on_changed(self, params):
        """A LIVE parameter that was set: it takes effect now."""
        changes = {p.name: p.value for p in params if p.name in LIVE}
        if self.updating_table or not changes:
            return
        if 'q_table' in changes:
            self.learner.agent.q[:] = np.reshape(changes.pop('q_table'), (N_STATES, N_ACTIONS))
            self.get_logger().info('q_table set: the new table acts from the next scan')
        if changes:
            self.settings = v = dataclasses.replace(self.settings, **changes)
            # The stop keeps its object: `last_twist is twists[None]` tells a stopped robot.
            self.twists.update({a: action_to_twist(a, v.linear_speed, v.angular_speed)
                                for a in Action})
            self.get_logger().info(f'set {changes}: in effect from the next scan')

    def _connect(self, v):
        """Topics, the save service, the reset client and the timers."""
        self.cmd_pub = self.create_publisher(Twist, 'cmd_vel', CMD_VEL_QOS)
        self.stats_pub = self.create_publisher(Float64MultiArray, '~/stats', 10)
        for k, topic in enumerate(SONAR_TOPICS):
            # Raw: read_range takes the four numbers it needs from the bytes.
            self.create_subscription(Range, topic, lambda m, k=k: self.on_range(k, m), SONAR_QOS,
                                     raw=True)
        self.watch, self.alive_sources = None, 0  # see check_sources
        if self.odometry:
            self.create_subscription(Odometry, ODOM_TOPIC, self.on_odom, ODOM_QOS)
        self.odom = (NO_POSE, -inf, -inf)  # (x, y, yaw), when it came, its stamp
        self.pose_gate = PoseGate(v.odom_max_step_m, v.odom_timeout, v.odom_ahead_s)
        self.awaiting = None  # (stamp, scan, received): a scan whose pose is on its way
        # The last wait for a scan's pose ran out: scans are taken as they come until a
        # pose comes again.
        self.odom_lapsed = False
        # Every request kept until answered: the default keeps the last 10, and a burst of
        # calls beyond them would wait forever for an answer.
        self.create_service(Trigger, '~/save', self.on_save, qos_profile=SERVICE_QOS)
        self.reset_client = (self.create_client(Trigger, v.reset_service)
                             if v.reset_service else None)
        self.create_timer(v.sensor_timeout / 2, self.on_watchdog)
        self.create_timer(SOURCES_CHECK_S, self.check_sources)
        self.finished = Future()

    def _declare_table(self):
        """The Q-table, its model and counts, from a params file when one is given.

        Declared with a type and no default: a file that leaves a key out must not
        have it filled in by the node, or an incomplete table would pass the checks.
        """
        params = {}
        for key, example in {'q_table': [0.0], **MODEL, **dict.fromkeys(COUNTS, 0)}.items():
            try:
                params[key] = self.declare_parameter(key, Parameter.Type.from_parameter_value(
                    example)).value
            except Exception as err:  # a wrong type in the file: strings, ints, objects
                raise QTableError(f'parameters: {key}: {err}') from err
        params['q_table'] = params['q_table'] or []
        if params['q_table']:
            q_from_params(params, 'parameters: ')  # refuse a mismatch now, naming the field
            missing = [k for k in COUNTS if params[k] is None]
            if missing:
                raise QTableError(f'parameters: missing {", ".join(missing)}: not a complete '
                                  'Q-table file (cut short?)')
        return params

    def _table_source(self, argv, loaded):
        """The params file the table came from; refuses a table meant for another node."""
        fqn = self.get_fully_qualified_name()
        source, others, section = table_sources(params_files(argv), fqn)
        if not loaded and others:
            path, key = others[0]
            raise QTableError(f'{path} holds a table for node "{key}", but this node is '
                              f'"{fqn}": rename the key, or start the node with -r __node:=...')
        if source:
            check_table(section, f'{source}: ')
        return source, section

    def can_reset(self):
        return self.reset_client is not None and self.reset_client.service_is_ready()

    def can_reset_lately(self):
        """can_reset as of at most RESET_CHECK_S ago: the question costs 10 us, a tenth of
        a lockstep step's work, and its answer changes when a sim starts or stops."""
        now = time.monotonic()
        if now - self.reset_checked[0] > RESET_CHECK_S:
            self.reset_checked = (now, self.can_reset())
        return self.reset_checked[1]

    def can_reset_now(self):
        self.reset_checked = (time.monotonic(), self.can_reset())
        return self.reset_checked[1]

    def on_range(self, k, data):
        try:
            msg = read_range(data)
            error = reading_error(msg.range, msg.min_range, msg.max_range)
        except ValueError as err:
            error = str(err)
        if error:
            self.reject(SONAR_TOPICS[k], error)
            return
        # A resend of the scan already answered never pairs with a newer scan's readings:
        # after a long block (a first decision compiling) the queues hold both.
        last = self.last_stamp
        if last is not None:
            if msg.stamp <= last and any(m and m.stamp > last for m in self.pending):
                return
            if msg.stamp > last:
                self.pending = [m if m and m.stamp > last else None for m in self.pending]
        self.pending[k] = msg
        if any(m is None for m in self.pending):
            return
        stamps = [m.stamp for m in self.pending]
        spread = max(stamps) - min(stamps)
        if spread > self.settings.stamp_tolerance:
            self.get_logger().warning(
                f'the three sonar stamps differ by {spread:.4f} s, more than stamp_tolerance '
                f'{self.settings.stamp_tolerance} s: waiting for a matching scan (a source that '
                'stamps each reading on its own needs a larger stamp_tolerance)',
                throttle_duration_sec=5.0)
            return  # not one scan yet: wait for the rest of the newest
        scan, self.pending = self.pending, [None, None, None]
        self.last_scan_time = received = time.monotonic()
        stamp = max(stamps)
        if self.last_stamp is not None and stamp <= self.last_stamp:
            self.on_stale_stamp(stamp, received)
            return
        if self.clock_fault:
            self.clock_fault = False
            self.get_logger().info('sonar stamps advance again: back to work')
        if self.waiting_reset:
            self.held_scan = self.held_scan or (stamp, scan)
            return
        self.act(stamp, scan, received)

    def on_stale_stamp(self, stamp, received):
        """A scan no newer than the last one: a lockstep resend, or a frozen clock."""
        # Asked afresh when the cached answer is no: a sim found since must not look
        # like a clock fault.
        if stamp == self.last_stamp and (self.can_reset_lately() or self.can_reset_now()):
            # The lockstep sim resent it: our answer was lost, or is on its way (we were
            # late, and the resend came while we worked). Answering twice would step the
            # sim twice.
            if received - self.answered_at > RESEND_GUARD_S:
                self.cmd_pub.publish(self.last_twist)
            return
        # On the robot nothing resends: a clock that does not advance (use_sim_time with
        # no /clock) would otherwise repeat the last command, forward into a wall.
        self.last_stamp = stamp  # a clock that jumped back works again once it advances
        self.learner.interrupt()
        self.stop()
        if not self.clock_fault:
            self.clock_fault = True
            self.get_logger().warning(
                f'sonar stamp {stamp:.3f} s does not advance past the last scan\'s: a clock '
                'fault (use_sim_time with no /clock?); robot stopped until stamps advance')

    def on_odom(self, msg):
        try:
            stamp = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
            pose, now = read_pose(msg), time.monotonic()
            frames = (msg.header.frame_id, msg.child_frame_id)
            wanted = (self.settings.odom_frame, self.settings.base_frame)
            if frames != wanted:
                raise ValueError(f'frames {frames[0]!r} -> {frames[1]!r}, this learner reads '
                                 f'{wanted[0]!r} -> {wanted[1]!r} (odom_frame, base_frame)')
        except ValueError as err:
            self.get_logger().warning(f'dropped an Odometry on {ODOM_TOPIC}: {err}',
                                      throttle_duration_sec=2.0)
            return
        refused = self.pose_gate.refusal(*pose[:2], stamp, self.get_clock().now().nanoseconds
                                         * 1e-9)
        if refused:
            self.get_logger().warning(
                f'refused an Odometry on {ODOM_TOPIC}: {refused}; the memory keeps the last '
                'good pose', throttle_duration_sec=2.0)
        else:
            if now - self.odom[1] > self.settings.odom_timeout:
                self.get_logger().info(f'odometry on {ODOM_TOPIC}: the ' + (
                    'sonar memory is on' if self.memory else 'new-cell reward is paid'))
            self.odom, self.odom_lapsed = (pose, now, stamp), False
        # The scan that waited for this pose goes on: with it, or, refused, with the
        # last good one.
        if self.awaiting and stamp >= self.awaiting[0]:
            (scan_stamp, scan, received), self.awaiting = self.awaiting, None
            self.act(scan_stamp, scan, received)

    def act(self, stamp, scan, received):
        """process(), but with odometry in use, once the scan's pose has come: the sim and
        the driver publish them together, and which arrives first is chance. Each scan
        waits for its pose, up to odom_timeout (the watchdog), unless the last wait ran
        out: taking a scan without it, by the chance of which came first or of how busy
        the learner was, would make a training run differ from the next."""
        if self.awaiting:
            if stamp == self.awaiting[0]:
                return  # the same scan again (a lockstep resend): its pose is still due
            self.awaiting, self.odom_lapsed = None, True  # a newer scan first: poses lag
            if self.odom[1] != -inf:
                self.get_logger().warning('odometry stamps lag the sonar\'s: the memory takes '
                                          'the latest pose', throttle_duration_sec=10.0)
        elif self.odometry and self.odom[2] < stamp and not self.odom_lapsed:
            self.awaiting = (stamp, scan, received)
            return
        self.decide(stamp, scan, received)

    def decide(self, stamp, scan, received):
        """process(), and the time from the scan's arrival to the command, a wait for its
        pose included: that wait is the robot's latency too."""
        published = self.process(stamp, scan)
        if published:
            self.latencies.append(published - received)

    def pose_at(self, stamp):
        """The latest odometry pose, or NaNs (the memory then forgets and passes the live
        readings) when its stamp is older than odom_timeout at the scan's stamp. Stamps,
        not arrival: a resent scan, or one the learner was slow to take, keeps its pose."""
        pose, _, pose_stamp = self.odom
        if stamp - pose_stamp <= self.settings.odom_timeout:
            return pose
        lost = ('the sonar memory is off, acting on the live readings' if self.memory else
                'no new cell is paid')
        self.get_logger().warning(
            f'no odometry on {ODOM_TOPIC} for {self.settings.odom_timeout} s: {lost}',
            throttle_duration_sec=5.0)
        return NO_POSE

    def reject(self, topic, error):
        """A message that cannot be read: drop it, stop the robot, say which field."""
        self.pending = [None, None, None]
        self.learner.interrupt()
        now = time.monotonic()
        # A stream of bad messages stops a moving robot at once, then repeats the stop
        # now and then, not once a message.
        if self.last_twist is not self.twists[None] or now - self.stopped_at > STOP_REPEAT_S:
            self.stop()
            self.stopped_at = now
        self.get_logger().warning(f'dropped a Range on {topic}: {error}; robot stopped',
                                  throttle_duration_sec=2.0)

    def stop(self):
        self.last_twist = self.twists[None]
        self.cmd_pub.publish(self.last_twist)

    def process(self, stamp, scan):
        """Act on one scan; returns when the Twist went out, or None."""
        self.last_stamp = stamp
        walked = self.last_twist.linear.x > 0  # what the robot did since the last scan
        heard = [m.range for m in scan]
        live = self.filter(heard, walked)
        pose = self.pose_at(stamp) if self.odometry else NO_POSE
        ranges = self.memory([live], [pose], [heard])[0] if self.memory else live
        contacts = self.learner.contacts
        decision = self.learner.on_scan(ranges.tolist(), [m.min_range for m in scan],
                                        [m.max_range for m in scan], self.can_reset_lately(),
                                        live.tolist(), cell_of(*pose[:2]))
        if self.learner.contacts > contacts:
            self.get_logger().info(f'contact {self.learner.contacts}: the sonars heard '
                                   f'{heard}, the filter gave {live.tolist()}')
        if decision.event == Event.INVALID:
            self.get_logger().warning(f'invalid scan {ranges.tolist()}: stopping, not learning',
                                      throttle_duration_sec=2.0)
        if decision.event in (Event.COLLISION, Event.TRUNCATED):
            self.on_episode_end()
        if self.waiting_reset:
            return None
        self.last_twist = self.twists[decision.action]
        self.cmd_pub.publish(self.last_twist)
        published = self.answered_at = time.monotonic()
        self.autosave()
        return published

    def on_episode_end(self):
        if self.settings.learning:
            self.update_table_params()
        episodes = self.learner.episodes
        last = self.settings.max_episodes and episodes >= self.settings.max_episodes
        if last or episodes % self.settings.log_every == 0:
            self.log_stats()
        if last:
            self.finished.set_result(True)  # main() saves on the way out
            return
        if self.can_reset():
            self.table_world.ask()
            self.pose_gate.moved(self.last_stamp)  # the sim puts the robot elsewhere
            self.waiting_reset = True
            self.held_scan = None
            self.reset_client.call_async(Trigger.Request()).add_done_callback(self.on_reset_done)

    def on_reset_done(self, future):
        self.waiting_reset = False
        self.filter.reset()  # a new start: what the sonar heard before is elsewhere
        if self.memory:
            self.memory.reset()
        if future.exception() is not None:
            self.get_logger().warning(f'reset failed: {future.exception()}')
        held, self.held_scan = self.held_scan, None
        if held and held[0] != self.last_stamp:
            self.act(*held, time.monotonic())

    def check_sources(self):
        """Two robots in one domain, or a sim beside a robot: this learner hears both,
        and its commands drive both. A killed driver stays in the graph for its
        participant's lease (20 s), so with more than one publisher their liveliness is
        asked (a reader that requests a lease, made only then: it takes every message)
        and judged at the next check."""
        topic = self.resolve_topic_name(SONAR_TOPICS[1])
        infos = self.get_publishers_info_by_topic(topic)
        if len(infos) < 2:
            if self.watch is not None:
                self.destroy_subscription(self.watch)
                self.watch, self.alive_sources = None, 0
            return
        if self.watch is None:
            self.watch = self.create_subscription(
                Range, topic, lambda _: None, WATCH_QOS, raw=True,
                event_callbacks=SubscriptionEventCallbacks(
                    liveliness=self.on_liveliness, incompatible_qos=lambda _: None))
            return
        # Publishers that offer no lease as short never match the watch: taken as alive.
        lease = WATCH_QOS.liveliness_lease_duration
        unwatched = sum(i.qos_profile.liveliness_lease_duration > lease for i in infos)
        alive = self.alive_sources + unwatched
        if alive > 1:
            nodes = sorted({f"{i.node_namespace.rstrip('/')}/{i.node_name}" for i in infos})
            self.get_logger().warning(
                f'{alive} publishers on {topic} ({", ".join(nodes)}): two robots, or a '
                'sim and a robot, in one domain; this learner hears both and drives both. '
                'Give each its own ROS_DOMAIN_ID or namespace', throttle_duration_sec=30.0)

    def on_liveliness(self, info):
        self.alive_sources = info.alive_count

    def on_watchdog(self):
        if self.awaiting and time.monotonic() - self.awaiting[2] > self.settings.odom_timeout:
            (stamp, scan, received), self.awaiting = self.awaiting, None
            self.odom_lapsed = True
            self.decide(stamp, scan, received)
        # Quiet since the scan came or since we answered it, whichever is later: a first
        # decision that compiles for seconds is not a silent sonar.
        quiet = time.monotonic() - max(self.last_scan_time, self.answered_at)
        if self.waiting_reset or quiet < self.settings.sensor_timeout:
            return
        moving = self.last_twist is not self.twists[None]
        # A lockstep sim answers every command with a scan: a stop it did not ask for
        # would put a second scan in flight for good, and the learner would answer each
        # scan with the action of the one before. It moves only when told, so there is
        # nothing to stop.
        if moving and not self.can_reset_lately():
            self.learner.interrupt()  # the next scan does not close the step we stopped
            self.stop()
            self.get_logger().warning(
                f'no sonar scan for {self.settings.sensor_timeout} s: stopping the robot',
                throttle_duration_sec=5.0)
        else:
            self.get_logger().warning(
                f'no sonar scan for {self.settings.sensor_timeout} s: waiting',
                throttle_duration_sec=5.0)

    def stats(self):
        episodes, reward, collisions, steps = self.learner.stats()
        rate = self.learner.steps / max(time.monotonic() - self.started, 1e-9)
        p50, p99 = np.percentile(self.latencies, [50, 99]) * 1e3 if self.latencies else (nan, nan)
        return [float(episodes), reward, collisions, steps, rate, float(self.learner.steps),
                float(p50), float(p99), float(self.learner.contacts)]

    def log_stats(self):
        values = self.stats()
        self.get_logger().info(
            'episodes {:.0f}  mean reward {:.1f}  collision rate {:.2f}  mean steps {:.1f}  '
            '{:.0f} steps/s  decision p50 {:.2f} ms p99 {:.2f} ms  contacts detected {:.0f}'.format(
                *values[:5], *values[6:]))
        msg = Float64MultiArray(data=values)
        msg.layout.dim = [MultiArrayDimension(label=','.join(STATS_LABELS),
                                              size=len(values), stride=len(values))]
        self.stats_pub.publish(msg)

    def autosave(self):
        every = self.settings.autosave_steps
        due = self.learner.agent.steps - self.saved_steps >= every
        if every and self.settings.learning and due:
            try:
                self.save()
            except OSError as err:  # a full disk: keep learning, the exit save tries again
                self.saved_steps = self.learner.agent.steps
                self.get_logger().error(f'autosave to {self.settings.save_path} failed: {err}',
                                        throttle_duration_sec=60.0)

    def counts(self):
        return (self.base_episodes + self.learner.episodes,
                self.base_steps + self.learner.agent.steps)

    def update_table_params(self):
        """Keep q_table current, so `ros2 param dump /learner` is a loadable table."""
        episodes, steps = self.counts()
        self.updating_table = True
        try:
            self._set_table_params(episodes, steps)
        finally:
            self.updating_table = False

    def _set_table_params(self, episodes, steps):
        self.set_parameters([
            Parameter('q_table', Parameter.Type.DOUBLE_ARRAY,
                      self.learner.agent.q.ravel().tolist()),
            *(Parameter(key, value=value) for key, value in MODEL.items()),
            Parameter('episodes', Parameter.Type.INTEGER, episodes),
            Parameter('steps', Parameter.Type.INTEGER, steps),
        ])

    def save(self, path=None):
        path = path or self.settings.save_path
        episodes, steps = self.counts()
        save_q_table(path, self.learner.agent.q,
                     recipe=learner_recipe(self.settings, self.table_world.world),
                     run=self.run_map,
                     fusion=self.settings.fusion, episodes=episodes, steps=steps)
        self.saved_steps = self.learner.agent.steps
        self.get_logger().info(f'saved the Q-table to {path}',
                               throttle_duration_sec=10.0)

    def on_save(self, request, response):
        try:
            self.save()
            response.success, response.message = True, f'saved {self.settings.save_path}'
        except OSError as err:
            response.success, response.message = False, f'cannot save: {err}'
        return response



def _as_run(values, run):
    """Set sonar_memory and commit_turns where not given: running a table, as its run map
    says; learning, off. Returns the given ones that turn off a part of the run map."""
    running = not values['learning']
    off = []
    for key in RUN_KEYS:
        if values[key] is None:
            values[key] = running and run.get(key, False)
        elif running and run.get(key) and not values[key]:
            off.append(f'{key}:=false')
    return off


def _as_trained(values, recipe):
    """Set the filter's hold and the memory's settings where not given: running a table
    (the memory's with the memory on), as its recipe records them (as `evaluate --table`
    and the robot scripts take them); else the defaults. Returns 'NAME VALUE, ...' of
    those taken from the recipe that are not the defaults, or ''."""
    running = not values['learning']
    layers = [(f'sonar_{f}', getattr(FILTER, f), running) for f in HOLD]
    layers += [(f'memory_{f}', getattr(MEMORY, f), running and values['sonar_memory'])
               for f, *_ in MEMORY_SETTINGS]
    taken = []
    for name, default, trained in layers:
        if values[name] is None:
            values[name] = type(default)(recipe.get(name, default)) if trained else default
            if values[name] != default:
                taken.append(f'{name} {values[name]}')
    return ', '.join(taken)


# Each layer of the input and the choice, and the prefix of its settings: a setting given
# while its layer is off changes nothing, and is said to.
LAYERS = (('sonar_memory', 'memory_'), ('roam', 'roam_'), ('look', 'look_'))


def _unread(v):
    """'SETTING VALUE, ... read only with LAYER:=true' for the layers off, or ''."""
    parts = []
    for layer, prefix in LAYERS:
        running = layer == 'sonar_memory' or not v.learning  # roam and look: a table run
        if getattr(v, layer) and running:
            continue
        moved = [f'{p.name} {getattr(v, p.name)}' for p in PARAMS if p.name.startswith(prefix)
                 and list(np.atleast_1d(getattr(v, p.name))) != list(np.atleast_1d(p.default))]
        if moved:
            when = '' if layer == 'sonar_memory' else ', running a table'
            parts.append(f'{", ".join(moved)} read only with {layer}:=true{when}')
    return '; '.join(parts)


def _run_text(v):
    parts = [k for k in RUN_KEYS if getattr(v, k)] if not v.learning else []
    return f', with {", ".join(parts)}' if parts else ''


def _config(kind, table, prefix, v):
    """A config from the node's parameters <prefix><field>, one per row of its table."""
    return kind(**{field: getattr(v, prefix + field) for field, *_ in table})


def _memory_config(v):
    mounts = v.memory_mounts_m
    if len(mounts) != 6:
        raise ValueError(f'memory_mounts_m must hold 6 numbers (x, y of the left, front '
                         f'and right sonars), got {len(mounts)}')
    config = _config(MemoryConfig, MEMORY_SETTINGS, 'memory_', v)
    return dataclasses.replace(config, sonar_mounts_m=tuple(zip(mounts[::2], mounts[1::2],
                                                                 strict=True)))


def _online_config(v):
    """The OnlineLearner's settings from the node's parameters."""
    agent = AgentConfig(fusion=v.fusion, clock=v.clock,
                        **{f: getattr(v, f) for f, *_ in AGENT_SETTINGS})
    reward = RewardConfig(fuzzy=v.fuzzy_reward, **{f: getattr(v, f) for f, *_ in REWARD_SETTINGS})
    return OnlineConfig(agent=agent, learning=v.learning, reward=reward,
                        collision_distance=v.collision_distance,
                        clear_distance=v.clear_distance, steps_per_episode=v.steps_per_episode,
                        commit_turns=v.commit_turns,
                        roam=_config(RoamConfig, ROAM_SETTINGS, 'roam_', v) if v.roam else None,
                        look=_config(LookConfig, LOOK_SETTINGS, 'look_', v) if v.look else None)


def main(args=None):
    run('learner', lambda: LearnerNode(args), args, errors=(ValueError,),
        on_exit=_save_on_exit)


def _same_file(a, b):
    return a is not None and Path(a).resolve() == Path(b).resolve()


def _save_on_exit(node):
    if not node.settings.learning:
        return
    try:
        node.save()  # Ctrl-C and SIGTERM lose nothing
    except OSError as err:
        safe = Path(tempfile.gettempdir()) / f'q_table.{os.getpid()}.yaml'
        node.save(safe)
        node.get_logger().error(f'cannot save to {node.settings.save_path} ({err}): the '
                                f'learned table is in {safe}')

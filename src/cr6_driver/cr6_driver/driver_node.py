"""The `cr6_driver` node: sonar lines in, Range out; cmd_vel in, tripod gait out.

    ros2 run cr6_driver driver --ros-args --params-file params/cr6.yaml -p port:=/dev/ttyUSB0
"""

import contextlib
import time
from collections import deque

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import Range
from std_msgs.msg import Bool

from cr6_driver.gait import GaitConfig, phases
from cr6_driver.kinematics import default_calibration, load_calibration
from cr6_driver.odometry import GaitOdometry
from cr6_driver.sonar_line import ReplyCounter, SonarReader
from cr6_driver.ssc32 import QUERY, encode_group_move
from cr6_driver.transport import Port, PortState
from fql_sonar import Action
from fql_sonar.ranges import MAX_RANGE_M, MIN_RANGE_M
from fql_sonar.ros.lifecycle import run
from fql_sonar.ros.messages import (
    CMD_VEL_QOS,
    FIELD_OF_VIEW,
    SONAR_PUB_QOS,
    SONAR_TOPICS,
    scan_ranges,
    twist_to_action,
)
from fql_sonar.ros.odometry import ODOM_QOS, ODOM_TOPIC, odometry_message
from fql_sonar.ros.params import Param, declare, refuse_changes, settings_type

GAIT = GaitConfig()
HEARTBEAT_TIMEOUT = 2.5  # s
RATE_WINDOW = 5.0  # s over which /diagnostics counts scans
PARAMS = [
    Param('port', '/dev/ttyUSB0', 'pyserial URL of the robot (servo board and sonar)'),
    Param('servo_port', '', 'SSC-32 port if it has its own cable; empty: port'),
    Param('sonar_port', '', 'sonar board port if it has its own cable; empty: port'),
    Param('baud', 115200, 'baud rate of both boards', 300, 4000000),
    Param('calibration_path', '',
          'leg geometry and servo channels (YAML); empty: the one installed with cr6_driver'),
    Param('cmd_vel_timeout', 0.5, 's without cmd_vel before the robot stands', 0.05, 60.0),
    Param('stride_m', GAIT.stride_m, 'forward step of the gait', 0.0, 0.2),
    Param('turn_deg', GAIT.turn_deg, 'yaw of one turning step', 0.0, 45.0),
    Param('lift_m', GAIT.lift_m, 'foot lift of the swinging tripod', 0.0, 0.1),
    Param('swing', GAIT.swing, 'arc: a swing lifts as it moves forward (4 phases a cycle); '
          'lift: it lifts in place first and crosses at its full height (6 phases), for '
          'thresholds up to lift_m'),
    Param('phase_ms', GAIT.phase_ms, 'duration of one gait phase (one SSC-32 move)', 20, 5000),
    Param('min_range_m', MIN_RANGE_M, 'sonar min range (HC-SR04: 2 cm)', 0.0, 10.0),
    Param('max_range_m', MAX_RANGE_M, 'sonar max range used by the learner', 0.01, 10.0),
    Param('field_of_view', FIELD_OF_VIEW, 'Range.field_of_view in radians', 0.0, 3.14),
]
DriverSettings = settings_type('DriverSettings', PARAMS)


class DriverNode(Node):
    def __init__(self):
        super().__init__('cr6_driver')
        v = DriverSettings(**declare(self, PARAMS))
        refuse_changes(self)  # the gait, ports and timers are made once, from these
        self.settings = v
        self.cal = load_calibration(v.calibration_path or default_calibration())
        self.gait = GaitConfig(stride_m=v.stride_m, turn_deg=v.turn_deg, lift_m=v.lift_m,
                               phase_ms=v.phase_ms, swing=v.swing)
        self.cycles = {a: phases(self.cal, a, self.gait) for a in (None, *Action)}
        for action, cycle in self.cycles.items():
            clamped = sorted({leg for _, legs in cycle for leg in legs})
            if clamped:  # sent clamped, never past a limit; the user should know
                name = 'standing' if action is None else action.name.lower()
                self.get_logger().warning(
                    f'gait for {name}: {", ".join(clamped)} out of reach or past a joint '
                    'limit; clamped. Check stride_m, turn_deg, lift_m and the calibration.')
        # One protocol per port, owning its counters: only that port's thread writes them.
        self.reader = SonarReader()
        self.sonar_pubs = [self.create_publisher(Range, t, SONAR_PUB_QOS) for t in SONAR_TOPICS]
        self.odom_pub = self.create_publisher(Odometry, ODOM_TOPIC, ODOM_QOS)
        self.odometry = GaitOdometry(self.cal)
        self.diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self.create_subscription(Twist, 'cmd_vel', self.on_cmd_vel, CMD_VEL_QOS)
        self.create_subscription(Bool, 'e_stop', self.on_e_stop, 10)
        servo_url = v.servo_port or v.port
        sonar_url = v.sonar_port or v.port
        if sonar_url == servo_url:  # one cable: sonar lines and Q replies interleave
            self.replies = self.reader
            self.servo = self.sonar = Port(servo_url, v.baud, self.on_sonar_data,
                                           self.on_port_state)
        else:
            self.replies = ReplyCounter()
            self.servo = Port(servo_url, v.baud, self.replies.feed, self.on_port_state)
            self.sonar = Port(sonar_url, v.baud, self.on_sonar_data, self.on_port_state)
        self.action = None  # what the gait is doing; None stands
        self.wanted = None  # what cmd_vel asks; a walk changes at the end of a push
        self.phase = 0
        self.last_cmd = 0.0
        self.e_stop = False
        self.scan_times = deque(maxlen=10_000)  # appended by the sonar thread
        self.latency = None  # s from the last new command to its first servo move
        self.create_timer(v.phase_ms / 1000.0, self.on_phase)
        self.create_timer(0.1, self.on_reconnect)
        self.create_timer(1.0, self.publish_diagnostics)
        self.replies_seen, self.last_reply, self.board_silent = 0, time.monotonic(), False
        self.create_timer(1.0, self.on_heartbeat)
        self.on_reconnect()

    # Serial side (the port's reader thread): decode, publish; never raise.
    def on_sonar_data(self, data):
        for scan in self.reader.feed(data):
            self.publish_scan(scan)

    def on_heartbeat(self):
        """Q once a second; no reply for HEARTBEAT_TIMEOUT s: the board is not answering."""
        now = time.monotonic()
        replies = self.replies.replies
        if replies != self.replies_seen:
            self.replies_seen, self.last_reply = replies, now
            if self.board_silent:
                self.board_silent = False
                self.get_logger().info('SSC-32 answering again')
        if not self.servo.up:
            self.last_reply = now  # the port state says it all
            return
        if now - self.last_reply > HEARTBEAT_TIMEOUT and not self.board_silent:
            self.board_silent = True
            self.get_logger().warning(f'SSC-32 not answering Q for {HEARTBEAT_TIMEOUT} s')
        self.servo.write(QUERY)

    def publish_scan(self, scan):
        stamp = self.get_clock().now().to_msg()
        # Before the scan and at its stamp: the pose the scan was heard from.
        self.odom_pub.publish(odometry_message(stamp, *self.odometry.pose))
        ranges = (scan.left, scan.front, scan.right)
        for pub, msg in zip(self.sonar_pubs, scan_ranges(
                stamp, ranges, self.settings.min_range_m, self.settings.max_range_m,
                self.settings.field_of_view), strict=True):
            pub.publish(msg)
        self.scan_times.append(time.monotonic())

    def on_port_state(self, url, state, detail):
        text = f'port {url} {state}' + (f': {detail}' if detail else '')
        if state == PortState.OPEN:  # rclpy wants one severity per call site
            self.get_logger().info(text)
        else:
            self.get_logger().warning(text)

    # ROS side.
    def on_cmd_vel(self, msg):
        try:
            action = twist_to_action(msg)
        except ValueError as err:
            self.get_logger().warning(f'cmd_vel rejected, standing: {err}',
                                      throttle_duration_sec=1.0)
            action = None
        self.last_cmd = time.monotonic()
        self.set_action(action)

    def on_e_stop(self, msg):
        if msg.data != self.e_stop:
            self.e_stop = msg.data
            self.get_logger().warning('e-stop latched: standing' if msg.data
                                      else 'e-stop released')
        if self.e_stop:
            self.set_action(None)

    def set_action(self, action):
        if self.e_stop:
            action = None
        self.wanted = action
        # Stopping and starting are at once. One walk to another waits for the gait cycle
        # under way to end: the first push of a new gait undoes half of the last one, so a
        # learner that changes its mind every scan left the robot dithering in place,
        # drifting into walls (run_emulated_robot.sh: 1-2 collisions in 120 s, 0 since).
        if action != self.action and (None in (action, self.action) or self.cycle_ended()):
            self.switch(action)

    def cycle_ended(self):
        return self.phase % len(self.cycles[self.action]) == 0

    def switch(self, action):
        self.action, self.phase = action, 0
        started = time.monotonic()
        if self.send_phase():  # start the new gait now, not at the next tick
            self.latency = time.monotonic() - started

    def on_phase(self):
        silent = time.monotonic() - self.last_cmd
        if self.action is not None and silent > self.settings.cmd_vel_timeout:
            self.get_logger().warning('no cmd_vel: standing', throttle_duration_sec=5.0)
            self.set_action(None)
            return
        if self.wanted != self.action and self.cycle_ended():
            self.switch(self.wanted)
        elif self.action is not None:
            self.send_phase()

    def send_phase(self):
        cycle = self.cycles[self.action]
        pulses, _ = cycle[self.phase % len(cycle)]
        self.phase += 1
        sent = self.servo.write(encode_group_move(pulses, self.settings.phase_ms))
        if sent:
            self.odometry.sent(pulses)
        return sent

    def on_reconnect(self):
        was_up = self.servo.up
        self.servo.reconnect()
        if self.sonar is not self.servo:
            self.sonar.reconnect()
        if self.servo.up and not was_up:
            self.send_phase()  # a fresh port: put the robot where the gait thinks it is

    def scan_rate(self):
        """Scans per second over the last RATE_WINDOW s, from the clock: 0 when they stop."""
        now = time.monotonic()
        return sum(1 for t in list(self.scan_times) if now - t < RATE_WINDOW) / RATE_WINDOW

    def publish_diagnostics(self):
        rate = self.scan_rate()
        watchdog = 'e-stop' if self.e_stop else ('walking' if self.action is not None
                                                 else 'standing')
        values = {'servo port': f'{self.servo.url} {self.servo.state}',
                  'servo board': 'not answering Q' if self.board_silent else 'answering',
                  'sonar port': f'{self.sonar.url} {self.sonar.state}',
                  'scans': str(self.reader.scans), 'scan rate (Hz)': f'{rate:.1f}',
                  'watchdog': watchdog,
                  'twist to servo (ms)': f'{(self.latency or 0.0) * 1e3:.2f}',
                  'port losses': str(self.servo.losses + (
                      self.sonar.losses if self.sonar is not self.servo else 0)),
                  **{f'dropped {k}': str(n) for k, n in dict(self.reader.dropped).items()}}
        level, message = self.health(rate)
        status = DiagnosticStatus(
            level=level, name='cr6_driver', hardware_id=self.settings.port, message=message,
            values=[KeyValue(key=k, value=val) for k, val in values.items()])
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = self.get_clock().now().to_msg()
        self.diag_pub.publish(msg)

    def health(self, rate):
        """(level, message) of /diagnostics; the worst problem wins."""
        if not (self.servo.up and self.sonar.up):
            return DiagnosticStatus.ERROR, 'port down'
        if self.board_silent:
            return DiagnosticStatus.ERROR, 'SSC-32 not answering'
        if rate == 0.0:
            return DiagnosticStatus.WARN, f'no sonar scans for {RATE_WINDOW:.0f} s'
        return DiagnosticStatus.OK, 'running'

    def stand_and_close(self):
        self.action = self.wanted = None
        self.phase = 0
        with contextlib.suppress(Exception):
            self.send_phase()
        self.servo.close()
        self.sonar.close()


def main(args=None):
    run('cr6_driver', DriverNode, args, on_exit=lambda node: node.stand_and_close())

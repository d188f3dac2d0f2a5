"""Plays the CR-6's controllers on a pseudo-terminal, for tests and demos without a robot.

    emulator --link /tmp/cr6    # prints the pty path; /tmp/cr6 links to it

It reads SSC-32 commands as the board would (group moves, `Q`), infers the body's
motion from the gait it receives, moves the robot by it in an fql_sim world, and
sends sonar lines from that world at --rate Hz, each a new ping. By default the world
is the robot's: continuous motion (no rounding onto cells) and the hc_sr04 sonar.
Faults on request: garbage bytes, bad checksums, sensor faults, and a hang-up (the
pty closes, and comes back on --link). The room is a --map-family's or a --map file's
(a ROS map too). With --physics mujoco the legs walk in MuJoCo, in the room in 3-D
(fql_sim.physical_robot), with --low obstacles on its floor; --true-pose publishes where
the body truly is, for judging the driver's odometry.
"""

import argparse
import contextlib
import math
import os
import select
import signal
import sys
import time
from pathlib import Path

import numpy as np

from cr6_driver.gait import body_motion
from cr6_driver.kinematics import default_calibration, load_calibration
from cr6_driver.sonar_line import encode_sonar
from cr6_driver.ssc32 import DONE, MOVING, decode_group_move
from fql_sim.config import ROBOT_WORLD, WorldConfig, make_world
from fql_sim.motion import MOTIONS
from fql_sim.odometry import Slip
from fql_sim.rooms import MAP_FAMILIES
from fql_sim.ros_map import load_ros_map
from fql_sim.shape_world import SHAPE_CELL_M, ShapeWorld, robot_as_built
from fql_sim.sonar import SONAR_EFFECTS, SONAR_PRESETS
from fql_sim.world import GridWorld
from fql_sonar import Action

PHYSICS_TICK_S = 0.02  # the longest the physics waits for the clock


def parse_args(argv=None):
    p = argparse.ArgumentParser(prog='emulator', description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--link', type=Path, help='keep a symlink to the current pty here')
    p.add_argument('--calibration', type=Path,
                   help='leg geometry and servo channels; default: the installed one')
    p.add_argument('--rate', type=float, default=10.0, help='sonar lines per second')
    p.add_argument('--seed', type=int, default=1)
    p.add_argument('--sonar-preset', choices=sorted(SONAR_PRESETS),
                   default=ROBOT_WORLD['sonar_preset'],
                   help='the sonar model (default %(default)s)')
    for field, kind, _, _, text in SONAR_EFFECTS:  # WorldConfig checks the bounds
        p.add_argument('--' + field.replace('_', '-'), dest=field, type=kind,
                       help=f"{text} (default: the preset's)")
    p.add_argument('--map-family', choices=MAP_FAMILIES,
                   help=f'the room it walks in (fql_sim.rooms; default {WorldConfig.map_family})')
    p.add_argument('--map', type=Path, help='a fixed room instead: .npy, text of 0/1 rows, '
                   'or a ROS map (map_server YAML and its image); with --world shapes, its '
                   'walls traced into segments')
    p.add_argument('--low', type=int, default=0, metavar='N',
                   help='with --physics mujoco: N low obstacles on the floor, under the '
                   'sonars\' beam (4 cm threshold strips and 12 mm cables, by turns)')
    p.add_argument('--soft-sofa', action='store_true', help='the furniture family\'s sofa '
                   'of fabric: no echo (with --world shapes or --physics mujoco)')
    p.add_argument('--true-pose', action='store_true', help='publish the body\'s true pose '
                   '(nav_msgs/Odometry, map -> base_link) on `true_pose` with each sonar line')
    p.add_argument('--world', choices=('grid', 'shapes'),
                   help='shapes: the CR-6 as built, its footprint and sonar mounts among '
                   'traced walls and legs (fql_sim.shape_world; continuous motion); default '
                   'grid, and shapes with --physics mujoco')
    p.add_argument('--physics', choices=('none', 'mujoco'), default='none',
                   help='mujoco: the moves walk the legs of the CR-6 in MuJoCo (an extra: '
                   'setup.sh --extras), and the body is where the physics has it, in the '
                   'shape world (fql_sim.physical_robot); none: moved by the gait\'s geometry')
    p.add_argument('--exact-motion', action='store_true',
                   help='continuous: the body moves exactly as the gait pushes it, with no '
                   "stride, turn or slip error (fql_sim.odometry's)")
    p.add_argument('--motion', choices=sorted(MOTIONS), default=ROBOT_WORLD['motion'],
                   help='continuous: moved by the gait as it walks; grid: whole cells and '
                   '45 degree turns (default %(default)s)')
    p.add_argument('--garbage-every', type=int, default=0, help='garbage after every N lines')
    p.add_argument('--bad-checksum-every', type=int, default=0)
    p.add_argument('--fault-every', type=int, default=0, help='a sensor fault every N lines')
    p.add_argument('--hangup-after', type=float, default=0.0, help='s before the pty closes')
    p.add_argument('--hangup-for', type=float, default=1.0, help='s before it comes back')
    p.add_argument('--mute-after', type=float, default=0.0,
                   help='s after which the servo board stops answering (a hung SSC-32)')
    p.add_argument('--sonar-silent-after', type=float, default=0.0,
                   help='s after which the sonar board sends nothing (the SSC-32 still answers)')
    return p.parse_args(argv)


class Robot:
    """The body behind the gait: moved as the gait moves it (continuous motion), or
    by whole grid steps once the gait has walked a cell or turned 45 degrees."""

    def __init__(self, cal, world, slip=None):
        self.cal, self.world = cal, world
        self.slip = slip  # fql_sim.odometry.Slip: the ground's share of each push
        world.reset()
        self.touching = False  # at contact the sonars along the heading read 0
        self.pulses = None
        self.dx = self.dyaw = 0.0
        self.contacts = 0  # touches: a run of blocked moves is one contact
        self.blocked = 0  # moves the body could not make
        self.move_end = 0.0

    def on_move(self, move):
        pulses = {**(self.pulses or {}), **move.pulses}
        if self.pulses is not None and len(pulses) == 18:
            dx, dyaw = body_motion(self.cal, self.pulses, pulses)
            if self.world.config.continuous:
                if dx or dyaw:  # lifting a tripod moves nothing
                    if self.slip:
                        dx, dyaw = self.slip(dx, dyaw)
                    self._moved(self.world.move(dx, dyaw)[1], 'moved')
            else:
                self.dx += dx
                self.dyaw += dyaw
                self._integrate()
        self.pulses = pulses
        self.move_end = time.monotonic() + (move.time_ms or 0) / 1000.0

    def _integrate(self):
        turn = math.radians(self.world.config.turn_deg)
        while abs(self.dyaw) >= turn:
            action = Action.TURN_LEFT if self.dyaw > 0 else Action.TURN_RIGHT
            self._step(action)
            self.dyaw -= math.copysign(turn, self.dyaw)
        cell = self.world.config.cell_m * self.world.config.forward_cells
        while self.dx >= cell:
            self._step(Action.FORWARD)
            self.dx -= cell

    def _step(self, action):
        _, _, collided, _, _ = self.world.step(action)
        self._moved(collided, f'moved {action.name.lower()}')

    def _moved(self, collided, what):
        touched = collided and not self.touching
        self.touching = collided
        if collided:
            self.blocked += 1
            self.contacts += touched
            print(f'contact {self.contacts} at cell {self.world.cell} '
                  f'({self.blocked} moves blocked)', flush=True)
        else:
            x, y, heading = self.world.pose()
            print(f'{what} to cell {self.world.cell} ({x:.3f}, {y:.3f}) m, '
                  f'{math.degrees(heading):.0f} deg', flush=True)

    def sonar_cm(self):
        obs = self.world.observe()  # a new ping each line
        if self.touching:
            obs[self.world.map.contact] = 0.0
        return [v * 100.0 for v in obs]


class Pty:
    def __init__(self, link):
        self.master, self.slave = os.openpty()
        # A line nobody reads drops bytes, as a real cable does; it must not block us.
        os.set_blocking(self.master, False)
        self.path = os.ttyname(self.slave)
        if link:
            tmp = link.with_name(link.name + '.tmp')
            tmp.unlink(missing_ok=True)
            tmp.symlink_to(self.path)
            tmp.replace(link)
        print(f'pty {self.path}', flush=True)

    def send(self, data):
        with contextlib.suppress(BlockingIOError):  # nobody reads: lost on the line
            os.write(self.master, data)

    def close(self):
        os.close(self.master)
        os.close(self.slave)

    def unlink(self, link):
        """Remove the link if it still names our pty: the pty's number goes to the next
        process that opens one, and a link left behind would lead a driver to it."""
        with contextlib.suppress(OSError):
            if link and os.readlink(link) == self.path:
                link.unlink()


def main(argv=None):
    args = parse_args(argv)
    # A shell's `&` starts us with SIGINT ignored; SIGTERM should stop us the same way.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    try:
        calibration = args.calibration or default_calibration()
        cal = load_calibration(calibration)
        physical = args.physics == 'mujoco'
        if physical and args.world == 'grid':
            raise ValueError('--physics mujoco walks in the shape world, not --world grid')
        if physical and args.exact_motion:
            raise ValueError('--exact-motion is the geometric body\'s: with --physics mujoco '
                             'the physics moves it')
        args.world = args.world or ('shapes' if physical else 'grid')
        if args.map and args.map_family:
            raise ValueError(f'--map {args.map} is the room: give it or --map-family '
                             f'{args.map_family}, not both')
        if args.low and not physical:
            raise ValueError('--low lies on the physics\' floor: it needs --physics mujoco')
        if args.soft_sofa and args.world != 'shapes':
            raise ValueError('--soft-sofa is the shape world\'s: give --world shapes or '
                             '--physics mujoco')
        if args.low < 0:
            raise ValueError(f'--low must be 0 or more, got {args.low}')
    except ValueError as err:
        sys.exit(f'emulator: {err}')
    effects = {f: getattr(args, f) for f, *_ in SONAR_EFFECTS if getattr(args, f) is not None}
    try:
        shapes = {'cell_m': SHAPE_CELL_M} if args.world == 'shapes' else {}
        room = {'map_path': str(args.map)} if args.map else \
            {'map_family': args.map_family or WorldConfig.map_family}
        config = make_world(args.sonar_preset, args.motion, **room, **shapes, **effects,
                            soft_sofa=args.soft_sofa)
        world = ShapeWorld(config, robot_as_built(args.calibration), seed=args.seed) \
            if shapes else GridWorld(config, seed=args.seed)
    except ValueError as err:
        sys.exit(f'emulator: {err}')
    if physical:
        robot = physical_robot(cal, calibration, world, args.low, args.seed)
        x, y, heading = robot.pose()
        print(f'physics: MuJoCo, the CR-6 standing at ({x:.3f}, {y:.3f}) m, '
              f'{math.degrees(heading):.0f} deg', flush=True)
    else:
        slip = None if args.exact_motion else Slip(config, np.random.default_rng([args.seed, 1]))
        robot = Robot(cal, world, slip)
    true_pose = true_pose_publisher(args.map) if args.true_pose else None
    pty = Pty(args.link)
    started, lines, buffer = time.monotonic(), 0, b''
    next_scan = started
    hung_up = False
    try:
        while True:
            now = time.monotonic()
            if args.hangup_after and not hung_up and now - started > args.hangup_after:
                print('hang-up', flush=True)
                pty.close()
                time.sleep(args.hangup_for)
                pty, hung_up = Pty(args.link), True
                continue
            wait = max(0.0, next_scan - now)
            if physical:  # the physics keeps up with the clock between lines
                robot.advance()
                wait = min(wait, PHYSICS_TICK_S)
            ready, _, _ = select.select([pty.master], [], [], wait)
            if ready:
                try:
                    buffer += os.read(pty.master, 4096)
                except OSError:  # nobody has the port open
                    time.sleep(0.05)
                    continue
                *commands, buffer = buffer.split(b'\r')
                muted = args.mute_after and now - started > args.mute_after
                for cmd in commands:
                    reply = None if muted else handle(robot, cmd.strip())
                    if reply:
                        pty.send(reply)
            if time.monotonic() >= next_scan:
                next_scan += 1.0 / args.rate
                lines += 1
                silent = args.sonar_silent_after and now - started > args.sonar_silent_after
                if not silent:
                    pty.send(scan_line(robot, lines, args))
                if true_pose:
                    true_pose.publish(*(robot.pose() if physical else world.pose()))
    except KeyboardInterrupt:
        pass
    finally:
        pty.unlink(args.link)
        if true_pose:
            true_pose.close()
        print(f'contacts {robot.contacts}, moves blocked {robot.blocked}', flush=True)
        if physical:
            x, y, heading = robot.pose()
            print(f'falls {robot.falls}, true pose ({x:.3f}, {y:.3f}) m, '
                  f'{math.degrees(heading):.0f} deg', flush=True)


def true_pose_publisher(room):
    """The publisher, in the frame of the ROS map the room came from, if it did."""
    from fql_sim.true_pose import TruePose  # rclpy: only when asked

    if room is None or room.suffix not in ('.yaml', '.yml'):
        return TruePose()
    return TruePose(load_ros_map(room).origin[:2])


def physical_robot(cal, calibration, world, low, seed):
    """The MuJoCo body, or exit naming what is missing: the extra, or a physics entry."""
    try:
        from fql_sim.physical_robot import PhysicalRobot  # mujoco: only when asked
    except ImportError as err:
        sys.exit(f'emulator: --physics mujoco needs the extras (bash ros2_ws/setup.sh '
                 f'--extras): {err}')
    try:
        return PhysicalRobot(cal, calibration, world, low=low, seed=seed)
    except ValueError as err:
        sys.exit(f'emulator: {err}')


def handle(robot, cmd):
    if cmd == b'Q':
        return MOVING if time.monotonic() < robot.move_end else DONE
    if cmd.startswith(b'#'):
        try:
            robot.on_move(decode_group_move(cmd))
        except ValueError as err:
            print(f'ignored: {err}', flush=True)  # the board ignores what it cannot parse
    return None


def scan_line(robot, n, args):
    cm = robot.sonar_cm()
    if args.fault_every and n % args.fault_every == 0:
        cm[1] = math.nan
    line = encode_sonar(*cm)
    if args.bad_checksum_every and n % args.bad_checksum_every == 0:
        wrong = b'0' if line[-3:-2] != b'0' else b'1'
        line = line[:-3] + wrong + b'\r\n'  # the checksum's last digit
    if args.garbage_every and n % args.garbage_every == 0:
        line = b'\x00\xff garbage \xfe' + line
    return line


if __name__ == '__main__':
    main()

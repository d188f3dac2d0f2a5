"""A sonar box number measured as a user measures it: the driver on the emulator's pty,
`ros2 bag record`, turn commands, then the tool on the bag."""

import json
import subprocess
import time

import pytest
import yaml
from geometry_msgs.msg import Twist
from helpers import ROOT, Proc, exe, wait_for

from fql_sonar.ros.messages import CMD_VEL_QOS

pytest.importorskip('rosbags.rosbag2')
pytestmark = pytest.mark.ros


def test_plane_limit_measures_the_emulated_sonars_plane_deg(launch, probe, tmp_path):
    # The emulated room (rooms, seed 3) puts the robot between two walls 1.63 m away:
    # their arcs alternate, and /odom tells which is a turn after which.
    link = tmp_path / 'cr6'
    launch.plain('fql_sim', 'emulator', '--link', link, '--world', 'shapes', '--map-family',
                 'rooms', '--seed', 3)
    wait_for(link.exists, what='the emulator pty')
    launch('cr6_driver', 'driver', '-p', f'port:={link}')
    bag = tmp_path / 'turn'
    recorder = Proc([str(ROOT / 'ros2_ws' / 'bin' / 'ros2'), 'bag', 'record', '-o', str(bag),
                     '/sonar/front', '/cmd_vel', '/odom'], tmp_path / 'record.log')
    try:
        # The recorder subscribes to a topic once it sees a publisher of it.
        pub = probe.node.create_publisher(Twist, 'cmd_vel', CMD_VEL_QOS)
        wait_for(lambda: recorder.output().count('Subscribed to topic') >= 3, 30,
                 'the recorder on its three topics')
        wait_for(lambda: pub.get_subscription_count() >= 2, what='the driver and recorder')
        turn = Twist()
        turn.angular.z = 0.3
        end = time.monotonic() + 40.0  # three turns of the gait's 12 s
        while time.monotonic() < end:
            pub.publish(turn)
            time.sleep(0.1)
    finally:
        recorder.stop()
    box = tmp_path / 'box.yaml'
    out = subprocess.run([exe('fql_sim', 'plane_limit'), str(bag), '--json', '--box', str(box)],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    (row,) = json.loads(out.stdout)
    assert row['how'] == 'arcs a turn apart on /odom'
    assert row['range_m'] == pytest.approx(1.63, abs=0.05)
    assert len(row['limits_deg']) >= 4
    # The model's plane_deg is 20; the emulator moves the body once a gait cycle.
    entry = yaml.safe_load(box.read_text())['plane_deg']
    assert entry['low'] == entry['high'] == pytest.approx(20.0, abs=2.0)

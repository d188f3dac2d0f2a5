"""DDS listens on this host only: env.sh's Fast DDS profile binds every port of the
domain to 127.0.0.1; FQL_DDS_NETWORK=1 is the switch for a graph across machines."""

import os
import subprocess

import pytest
from helpers import ROOT, wait_for

pytestmark = pytest.mark.ros
# A participant's ports (the RTPS well-known ports): 7400 + 250 * domain + 0..249.
PORT_BASE, DOMAIN_GAIN = 7400, 250


def domain_sockets(pid, domain):
    out = subprocess.run(['ss', '-uanp'], check=True, capture_output=True, text=True).stdout
    bound = [line.split()[3] for line in out.splitlines() if f'pid={pid},' in line]
    low = PORT_BASE + DOMAIN_GAIN * domain
    return [a for a in bound if low <= int(a.rsplit(':', 1)[1]) < low + DOMAIN_GAIN]


def in_a_shell(tmp_path, command, **env):
    log = open(tmp_path / 'shell.log', 'w')  # noqa: SIM115
    return subprocess.Popen(['bash', '-c', f'source {ROOT}/ros2_ws/env.sh && {command}'],
                            env={**os.environ, **env}, stdout=log, stderr=subprocess.STDOUT,
                            cwd=tmp_path, text=True)


def test_the_domain_ports_are_on_loopback(tmp_path):
    domain = int(os.environ['ROS_DOMAIN_ID'])
    sim = in_a_shell(tmp_path, f'exec {ROOT}/ros2_ws/install/fql_sim/lib/fql_sim/sim')
    try:
        ports = wait_for(lambda: domain_sockets(sim.pid, domain), what="the sim's DDS ports")
        assert {a.rsplit(':', 1)[0] for a in ports} == {'127.0.0.1'}, ports
    finally:
        sim.terminate()
        sim.wait(10)


def test_one_switch_opens_the_graph_to_other_machines(tmp_path):
    # Only the environment is checked: a ROS process here stays on this host.
    shell = in_a_shell(tmp_path, 'echo "$ROS_AUTOMATIC_DISCOVERY_RANGE '
                       '${FASTRTPS_DEFAULT_PROFILES_FILE:-none}"', FQL_DDS_NETWORK='1')
    shell.wait(10)
    assert (tmp_path / 'shell.log').read_text().split() == ['SUBNET', 'none']

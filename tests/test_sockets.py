"""DDS on this host only, socket by socket: env.sh's Fast DDS profile binds every port of
the domain to 127.0.0.1. rmw_fastrtps's LOCALHOST mode appends a UDP transport of its
own with no interface list, whose two send sockets (one on 0.0.0.0, one on the machine's
address) nothing reads (docs/setup.md). FQL_DDS_NETWORK=1 is the switch for a graph
across machines."""

import os
import socket
import subprocess
import time

import pytest
from helpers import ROOT, wait_for

pytestmark = pytest.mark.ros
# A participant's ports (the RTPS well-known ports): 7400 + 250 * domain + 0..249.
PORT_BASE, DOMAIN_GAIN = 7400, 250
LOOPBACK = '127.0.0.1'


def sockets(pid, kind):
    """[(local address, port, recv-q)] of the process's sockets; kind 'u' (UDP) or 't'
    (TCP, every state)."""
    out = subprocess.run(['ss', f'-{kind}anp'], check=True, capture_output=True,
                         text=True).stdout
    rows = [line.split() for line in out.splitlines() if f'pid={pid},' in line]
    return [(*row[3].rsplit(':', 1), int(row[1])) for row in rows]


def host_addresses():
    out = subprocess.run(['ip', '-4', '-o', 'addr'], check=True, capture_output=True,
                         text=True).stdout
    return {line.split()[3].split('/')[0] for line in out.splitlines()}


def in_a_shell(tmp_path, command, **env):
    log = open(tmp_path / 'shell.log', 'w')  # noqa: SIM115
    return subprocess.Popen(['bash', '-c', f'source {ROOT}/ros2_ws/env.sh && {command}'],
                            env={**os.environ, **env}, stdout=log, stderr=subprocess.STDOUT,
                            cwd=tmp_path, text=True)


def test_every_socket_is_on_loopback_or_one_that_nothing_reads(tmp_path):
    domain = int(os.environ['ROS_DOMAIN_ID'])
    low = PORT_BASE + DOMAIN_GAIN * domain
    sim = in_a_shell(tmp_path, f'exec {ROOT}/ros2_ws/install/fql_sim/lib/fql_sim/sim')
    try:
        def domain_ports():
            return [s for s in sockets(sim.pid, 'u') if low <= int(s[1]) < low + DOMAIN_GAIN]

        assert {a for a, _, _ in wait_for(domain_ports, what="the sim's DDS ports")} == {
            LOOPBACK}
        assert all(a == LOOPBACK for a, _, _ in sockets(sim.pid, 't'))
        off = [(a, int(p)) for a, p, _ in sockets(sim.pid, 'u') if a != LOOPBACK]
        # The two send sockets of rmw's own transport: the wildcard and this host's own
        # interfaces, never a listening port of the domain.
        assert all(a == '0.0.0.0' or a in host_addresses() for a, _ in off), off
        assert all(not low <= p < low + DOMAIN_GAIN for _, p in off), off
        wildcard = [p for a, p in off if a == '0.0.0.0']
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            for port in wildcard:  # reached over loopback: nothing here leaves the host
                s.sendto(b'not for DDS', (LOOPBACK, port))

        def queued():
            return {int(p): q for a, p, q in sockets(sim.pid, 'u') if int(p) in wildcard}

        wait_for(lambda: all(queued().values()), what='the datagrams in their queues')
        time.sleep(1.0)  # nothing to wait for: a reader would have emptied them by now
        assert sim.poll() is None and all(q > 0 for q in queued().values()), queued()
    finally:
        sim.terminate()
        sim.wait(10)


def test_one_switch_opens_the_graph_to_other_machines(tmp_path):
    # Only the environment is checked: a ROS process here stays on this host.
    shell = in_a_shell(tmp_path, 'echo "$ROS_AUTOMATIC_DISCOVERY_RANGE '
                       '${FASTRTPS_DEFAULT_PROFILES_FILE:-none}"', FQL_DDS_NETWORK='1')
    shell.wait(10)
    assert (tmp_path / 'shell.log').read_text().split() == ['SUBNET', 'none']

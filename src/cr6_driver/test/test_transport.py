import os
import threading
import time

from cr6_driver.transport import Port


def test_an_unplugged_port_is_down_never_raises_and_backs_off(tmp_path):
    states = []
    port = Port(str(tmp_path / 'nope'), 115200, lambda d: None,
                lambda url, state, detail: states.append(state), backoff=(0.05, 0.2))
    before = time.monotonic()
    port.reconnect()
    first_delay = port.next_try - before
    assert states == ['down'] and not port.up
    assert port.write(b'#0P1500\r') is False
    time.sleep(0.06)
    again = time.monotonic()
    port.reconnect()
    assert port.next_try - again > 1.5 * first_delay  # the delay grew (doubled)
    assert states == ['down']  # each state change is reported once


def test_reads_and_writes_through_a_pty_and_sees_the_hang_up():
    master, slave = os.openpty()
    got, states = [], []
    port = Port(os.ttyname(slave), 115200, got.append,
                lambda url, state, detail: states.append(state))
    port.reconnect()
    assert port.up and port.write(b'Q\r')
    assert os.read(master, 16) == b'Q\r'
    os.write(master, b'$SONAR,1,2,3*00\r\n')
    deadline = time.monotonic() + 5
    while not got and time.monotonic() < deadline:
        time.sleep(0.01)
    assert b''.join(got).startswith(b'$SONAR')
    os.close(master)
    deadline = time.monotonic() + 5
    while port.up and time.monotonic() < deadline:
        time.sleep(0.01)
    assert states == ['open', 'down']
    port.close()
    os.close(slave)


class LinkedPty:
    """A pty behind a stable symlink, as a USB adapter that comes back after a hang-up."""

    def __init__(self, link):
        self.link = link
        self.master = None

    def plug(self):
        self.master, self.slave = os.openpty()
        tmp = self.link.with_name(self.link.name + '.tmp')
        tmp.unlink(missing_ok=True)
        tmp.symlink_to(os.ttyname(self.slave))
        tmp.replace(self.link)

    def hang_up(self):
        os.close(self.master)
        os.close(self.slave)


def open_fds():
    return len(os.listdir('/proc/self/fd'))


def wait(condition, timeout=5.0):
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, 'timed out'
        time.sleep(0.001)


def test_two_ports_survive_200_hang_ups_under_load(tmp_path):
    ptys = [LinkedPty(tmp_path / f'port{k}') for k in range(2)]
    got = [[], []]
    states = [[], []]
    ports = [Port(str(p.link), 115200, got[k].append,
                  lambda url, state, detail, k=k: states[k].append(state), backoff=(0.001, 0.002))
             for k, p in enumerate(ptys)]
    fds = None
    for cycle in range(200):
        for p, port in zip(ptys, ports, strict=True):
            p.plug()
            wait(lambda port=port: (port.reconnect(), port.up)[1])
        for p in ptys:  # load: the reader is busy when the line drops
            os.write(p.master, b'$SONAR,1,2,3*00\r\n' * 50)
        wait(lambda: all(got))
        if cycle == 10:
            fds = open_fds()  # after warm-up: nothing may pile up from here on
        for p in ptys:
            p.hang_up()
        for port in ports:
            wait(lambda port=port: not port.up)
        for g in got:
            g.clear()
    assert [port.losses for port in ports] == [200, 200]  # every reader exit reported
    assert all(s == ['open', 'down'] * 200 for s in states)
    assert threading.active_count() < 5  # no reader thread left behind
    assert open_fds() <= fds + 2  # each dead Serial was closed before the reopen
    for port in ports:
        port.close()


def test_a_link_older_than_its_pty_is_not_opened(tmp_path):
    master, slave = os.openpty()
    link = tmp_path / 'cr6'
    link.symlink_to(os.ttyname(slave))
    states = []
    fresh = Port(str(link), 115200, lambda d: None,
                 lambda url, state, detail: states.append((state, detail)))
    fresh.reconnect()
    assert fresh.up  # made after its pty: the emulator's own link
    fresh.close()
    then = os.stat(os.ttyname(slave)).st_ctime - 60
    os.utime(link, (then, then), follow_symlinks=False)  # left from a minute before
    stale = Port(str(link), 115200, lambda d: None,
                 lambda url, state, detail: states.append((state, detail)))
    stale.reconnect()
    assert not stale.up
    assert states[-1] == ('down', f'{link} is older than {os.ttyname(slave)}, the pty it '
                                  'names: a link left behind')
    os.close(master)
    os.close(slave)

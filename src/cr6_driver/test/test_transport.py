import os
import time

from cr6_driver.transport import Port


def test_an_unplugged_port_is_down_never_raises_and_backs_off(tmp_path):
    states = []
    port = Port(str(tmp_path / 'nope'), 115200, lambda d: None,
                lambda url, state, detail: states.append(state), backoff=(0.05, 0.2))
    port.reconnect()
    assert states == ['down'] and not port.up
    assert port.write(b'#0P1500\r') is False
    first = port.next_try
    time.sleep(0.06)
    port.reconnect()
    assert port.next_try - time.monotonic() > first - time.monotonic()  # the delay grew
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

"""A serial port by URL, read on a thread of its own, reopened after any loss.

pyserial's ReaderThread catches only SerialException, but `in_waiting` raises
OSError (EIO) during a hang-up and the thread then dies unreported; this reader
treats every exception as a loss, reports it once, and closes the dead Serial
before the port is reopened.
"""

import contextlib
import threading
import time
from enum import StrEnum
from pathlib import Path

import serial

READ_ERRORS = (serial.SerialException, OSError, TypeError, ValueError)


def stale_link(url):
    """Why a symlink to a pty must not be opened, or ''. A link older than the pty it
    names was left by an emulator that is gone: its pty number now belongs to whoever
    opened one next (another emulator's robot, a terminal)."""
    link = Path(url)
    try:
        if not link.is_symlink():
            return ''
        target = link.resolve(strict=True)
        if target.parent == Path('/dev/pts') and target.stat().st_ctime > link.lstat().st_mtime:
            return f'{url} is older than {target}, the pty it names: a link left behind'
    except OSError:
        pass  # a dangling link: opening it says so
    return ''


class PortState(StrEnum):
    CLOSED = 'closed'  # not opened yet, or closed on purpose
    OPEN = 'open'
    DOWN = 'down'  # lost or never reached: reconnect() retries

class Port:
    """open() and write() never raise: a failure marks the port down, and
    reconnect() (called from a timer) retries with exponential backoff.

    on_data(bytes) runs on the reader thread; on_state(url, state, detail) runs on
    whichever thread saw the change, once per change. A deliberate close() is
    not reported as a loss.
    """

    def __init__(self, url, baud, on_data, on_state, backoff=(0.2, 1.0)):
        self.url, self.baud = url, baud
        self.on_data, self.on_state = on_data, on_state
        self.backoff_min, self.backoff_max = backoff
        self.delay = self.backoff_min
        self.next_try = 0.0
        self.serial = None
        self.thread = None
        self.lock = threading.Lock()  # serial, thread and state change together
        self.state = PortState.CLOSED
        self.losses = 0

    @property
    def up(self):
        return self.state == PortState.OPEN

    def _set(self, state, detail=''):
        if state != self.state:
            self.state = state
            self.on_state(self.url, state, detail)

    def reconnect(self):
        with self.lock:
            if self.up or time.monotonic() < self.next_try:
                return
            stale = stale_link(self.url)
            if stale:
                self._backoff()
                self._set(PortState.DOWN, stale)
                return
            try:
                ser = serial.serial_for_url(self.url, baudrate=self.baud, timeout=0.1)
            except (serial.SerialException, OSError, ValueError) as err:
                self._backoff()
                self._set(PortState.DOWN, str(err))
                return
            self.serial = ser
            self.thread = threading.Thread(target=self._read, args=(ser,), daemon=True,
                                           name=f'serial {self.url}')
            self.delay = self.backoff_min
            self._set(PortState.OPEN)
            self.thread.start()

    def _backoff(self):
        self.next_try = time.monotonic() + self.delay
        self.delay = min(self.delay * 2, self.backoff_max)

    def _read(self, ser):
        detail = 'closed by the other end'
        try:
            while ser.is_open:
                data = ser.read(ser.in_waiting or 1)
                if data:
                    self.on_data(data)
        except READ_ERRORS as err:
            detail = str(err) or type(err).__name__
        except Exception as err:  # noqa: BLE001 - a bug in on_data must not kill reading
            detail = f'reader stopped by {type(err).__name__}: {err}'
        self._lost(ser, detail)

    def _lost(self, ser, detail):
        with self.lock:
            if ser is not self.serial:
                return  # closed on purpose, or already replaced
            self._drop_serial()
            self.losses += 1
            self._backoff()
            self._set(PortState.DOWN, detail)

    def _drop_serial(self):
        ser, self.serial, self.thread = self.serial, None, None
        if ser is not None:
            with contextlib.suppress(READ_ERRORS):  # a port that is gone is closed already
                ser.close()

    def write(self, data):
        with self.lock:
            if not self.up:
                return False
            try:
                self.serial.write(data)
                return True
            except READ_ERRORS as err:
                self._drop_serial()
                self.losses += 1
                self._backoff()
                self._set(PortState.DOWN, str(err))
                return False

    def close(self):
        with self.lock:
            thread = self.thread
            self._drop_serial()
            self.state = PortState.CLOSED
        if thread is not None and thread is not threading.current_thread():
            thread.join(1.0)

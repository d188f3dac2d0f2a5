"""A serial port by URL that reads on a pyserial ReaderThread and reopens after loss."""

import contextlib
import threading
import time

import serial
from serial.threaded import Protocol, ReaderThread


class _Feed(Protocol):
    def __init__(self, on_data, on_lost):
        self.on_data, self.on_lost = on_data, on_lost

    def data_received(self, data):
        self.on_data(data)

    def connection_lost(self, exc):
        self.on_lost(exc)


class Port:
    """open() and write() never raise: a failure marks the port down, and
    reconnect() (called from a timer) retries with exponential backoff."""

    def __init__(self, url, baud, on_data, on_state, backoff=(0.2, 1.0)):
        self.url, self.baud = url, baud
        self.on_data, self.on_state = on_data, on_state
        self.backoff_min, self.backoff_max = backoff
        self.delay = self.backoff_min
        self.next_try = 0.0
        self.thread = None
        self.lock = threading.Lock()
        self.state = 'closed'

    @property
    def up(self):
        return self.state == 'open'

    def _set(self, state, detail=''):
        if state != self.state:
            self.state = state
            self.on_state(self.url, state, detail)

    def reconnect(self):
        if self.up or time.monotonic() < self.next_try:
            return
        try:
            ser = serial.serial_for_url(self.url, baudrate=self.baud, timeout=0.1)
        except (serial.SerialException, OSError, ValueError) as err:
            self.next_try = time.monotonic() + self.delay
            self.delay = min(self.delay * 2, self.backoff_max)
            self._set('down', str(err))
            return
        self.thread = ReaderThread(ser, lambda: _Feed(self.on_data, self._lost))
        self.thread.start()
        self.delay = self.backoff_min
        self._set('open')

    def _lost(self, exc):
        self.next_try = time.monotonic() + self.delay
        self._set('down', str(exc) if exc else 'closed by the other end')

    def write(self, data):
        with self.lock:
            if not self.up:
                return False
            try:
                self.thread.write(data)
                return True
            except (serial.SerialException, OSError) as err:
                self._set('down', str(err))
                self.close_thread()
                return False

    def close_thread(self):
        thread, self.thread = self.thread, None
        if thread is not None:
            with contextlib.suppress(serial.SerialException, OSError):
                thread.close()

    def close(self):
        with self.lock:
            self.close_thread()
            self.state = 'closed'

"""baleka.pclink: the robot's PC link (the STM32's UART4) from Python.

The same bytes drive the robot and `baleka serve`: 69-byte command packets from the PC and a
59-byte telemetry packet from the robot every 5 ms, CRC-16/CCITT-FALSE, 500000 baud 8N1.

    from baleka import pclink
    with pclink.Link("/dev/pts/3") as link:          # the path `baleka serve` printed
        link.write_enable(); link.bridge_enable()
        link.start(r_cmd=0.30, k_r=1, ks_r=800, kd_r=20)
        t = link.read()                                # a Telemetry: t.r, t.f_r, t.phi, ...

The final firmware reloads all eleven gains from every packet, whatever its opcode, and every
packet stops control until op 30 or 31 starts it again: a Link keeps the gain set (`gains`)
and sends it with every packet, and `start` is the one call that starts control. Send one
packet at a time, with at least 1 ms between packets (the firmware's receive re-arms in
between), and none in the robot's first second.
"""

import socket as _socket
import time as _time

from ._core import pclink as _p
from ._core.pclink import (BAUD, COMMAND_BYTES, GAIN_DEFAULTS, OPS, TELEMETRY_BYTES, Telemetry,
                           TelemetryLog, TelemetryParser, crc16_ccitt_false, decode_command,
                           decode_telemetry, encode_command, encode_telemetry)

__all__ = ["Link", "Telemetry", "TelemetryLog", "TelemetryParser", "encode_command",
           "decode_command", "encode_telemetry", "decode_telemetry", "crc16_ccitt_false", "OPS",
           "GAIN_DEFAULTS", "BAUD", "COMMAND_BYTES", "TELEMETRY_BYTES"]


class _Tcp:
    # The pieces of a serial port a Link uses, over a TCP socket (`baleka serve --tcp`).
    def __init__(self, host, port, timeout):
        self._s = _socket.create_connection((host, port), timeout=timeout)
        self._s.setsockopt(_socket.IPPROTO_TCP, _socket.TCP_NODELAY, 1)
        self._s.settimeout(timeout)

    def read(self, n):
        try:
            return self._s.recv(n)
        except _socket.timeout:
            return b""

    def write(self, b):
        self._s.sendall(b)

    def close(self):
        self._s.close()


class Link:
    """A PC's end of the link: a serial device (pyserial) or "tcp:HOST:PORT".

    `gains` is the gain set every packet carries (GAIN_DEFAULTS until changed); keyword
    arguments of the command methods update it first. `log`: a file (which must not exist)
    that every packet read is written to, as `baleka log` writes it, with `from_motion` as its
    --from-motion; closed with the link.
    """

    def __init__(self, port, timeout=2.0, gains=None, log=None, from_motion=0):
        if port.startswith("tcp:"):
            host, _, p = port[4:].rpartition(":")
            self._io = _Tcp(host, int(p), timeout)
        else:
            import serial  # pyserial (Debian: python3-serial)
            self._io = serial.Serial(port, int(BAUD), timeout=timeout)
        self.timeout = timeout
        self.gains = dict(GAIN_DEFAULTS)
        self.gains.update(gains or {})
        self._parser = TelemetryParser()
        self._ready = []
        self._last_send = None
        # Every packet read, written to `log` (a TelemetryLog: the file `baleka log` writes).
        try:
            self.log = TelemetryLog(log, port, from_motion) if log else None
        except Exception:
            self._io.close()
            raise

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        try:
            if self.log:
                self.log.close()
        finally:
            self._io.close()

    # -- commands --------------------------------------------------------------------------
    def send(self, op, status=0, trigger=0, m1c=0, m2c=0, m1p=0, m2p=0, **gains):
        """Send one command packet (op by number or name, e.g. "WRITE_ENABLE")."""
        if isinstance(op, str):
            op = OPS[op]
        for k in gains:
            if k not in GAIN_DEFAULTS:
                raise KeyError(f"no gain named {k!r}: one of {', '.join(GAIN_DEFAULTS)}")
        self.gains.update(gains)
        pkt = encode_command(op, self.gains, m1c, m2c, m1p, m2p, status, trigger)
        self._io.write(pkt)
        self._last_send = _time.monotonic()
        return pkt

    def kill_bridge(self, **gains):
        return self.send(_p.KILL_BRIDGE, **gains)

    def write_enable(self, **gains):
        return self.send(_p.WRITE_ENABLE, **gains)

    def bridge_enable(self, **gains):
        return self.send(_p.BRIDGE_ENABLE, **gains)

    def zero_position(self, **gains):
        return self.send(_p.ZERO_POSITION, **gains)

    def start(self, **gains):
        """Op 30 with START: control runs with these gains from the next cycle."""
        return self.send(_p.START_CONTROL, status=_p.STATUS_START, **gains)

    def stop(self, **gains):
        """Op 30 without START (any packet stops control; this one says so)."""
        return self.send(_p.START_CONTROL, **gains)

    def trigger(self, value=1, **gains):
        """Op 31: TRIGGER = value and START (the flashed firmware plays its square table)."""
        return self.send(_p.TRIGGER_ONESHOT, trigger=value, **gains)

    def current(self, i1_a, i2_a, **gains):
        """Op 20: a current command straight to the drives (raw = I 2^15 / 60)."""
        raw = [int(i * 32768.0 / 60.0) for i in (i1_a, i2_a)]
        return self.send(_p.CURRENT_COMMAND, m1c=raw[0], m2c=raw[1], **gains)

    # -- telemetry -------------------------------------------------------------------------
    def read(self, timeout=None):
        """The next telemetry packet (a Telemetry), or None after `timeout` s without one."""
        end = _time.monotonic() + (self.timeout if timeout is None else timeout)
        while not self._ready:
            left = end - _time.monotonic()
            if left <= 0:
                return None
            chunk = self._io.read(TELEMETRY_BYTES)
            if chunk:
                self._ready.extend(self._parser.feed(chunk))
        t = self._ready.pop(0)
        if self.log:
            self.log.add(t)
        return t

    @property
    def parser(self):
        """The stream parser's counts: packets, crc_errors, bytes_skipped, packets_lost."""
        return self._parser

"""MSP (MultiWii Serial Protocol) as Betaflight speaks it: v1 and v2 frames, a client over TCP or serial.

A request is answered by a frame with the same command ('>' ok, '!' refused). ``request`` is synchronous:
one request in flight at a time, under a lock. A control loop that must not wait for a round trip sends
and has the answers handed to a listener (``listen``) on the reader's thread.
"""

from __future__ import annotations

import logging
import socket
import struct
import threading
import time
from dataclasses import dataclass

# the commands vlmppi uses (betaflight src/main/msp/msp_protocol.h)
MSP_API_VERSION = 1
MSP_FC_VARIANT = 2
MSP_FC_VERSION = 3
MSP_BUILD_INFO = 5
MSP_MODE_RANGES = 34
MSP_SET_MODE_RANGE = 35
MSP_FEATURE_CONFIG = 36
MSP_MIXER_CONFIG = 42
MSP_SET_MIXER_CONFIG = 43
MSP_ARMING_CONFIG = 61
MSP_SET_ARMING_CONFIG = 62
MSP_RX_MAP = 64
MSP_FAILSAFE_CONFIG = 75
MSP_SET_FAILSAFE_CONFIG = 76
MSP_RXFAIL_CONFIG = 77
MSP_SET_RXFAIL_CONFIG = 78
MSP_PID_ADVANCED = 94
MSP_SET_PID_ADVANCED = 95
MSP_STATUS = 101
MSP_MOTOR = 104
MSP_RC = 105
MSP_ATTITUDE = 108
MSP_ALTITUDE = 109
MSP_ANALOG = 110
MSP_RC_TUNING = 111
MSP_PID = 112
MSP_BOXNAMES = 116
MSP_BOXIDS = 119
MSP_BATTERY_STATE = 130
MSP_STATUS_EX = 150
MSP_SET_RAW_RC = 200
MSP_SET_PID = 202
MSP_SET_RC_TUNING = 204
MSP_ACC_CALIBRATION = 205
MSP_RTC = 247
MSP_SET_RTC = 246
MSP_EEPROM_WRITE = 250


class MspError(Exception):
    """The link failed, or the flight controller refused a command."""


class MspTimeout(MspError):
    pass


def crc8_dvb_s2(data: bytes, crc: int = 0) -> int:
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0xD5) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc


def encode_v1(cmd: int, payload: bytes = b"") -> bytes:
    if cmd > 255 or len(payload) > 254:
        raise ValueError("MSP v1 carries commands < 256 and payloads < 255 bytes; use v2")
    body = bytes([len(payload), cmd]) + payload
    ck = 0
    for b in body:
        ck ^= b
    return b"$M<" + body + bytes([ck])


def encode_v2(cmd: int, payload: bytes = b"", flag: int = 0) -> bytes:
    body = struct.pack("<BHH", flag, cmd, len(payload)) + payload
    return b"$X<" + body + bytes([crc8_dvb_s2(body)])


def encode(cmd: int, payload: bytes = b"") -> bytes:
    return encode_v1(cmd, payload) if cmd < 255 and len(payload) < 255 else encode_v2(cmd, payload)


@dataclass
class MspFrame:
    cmd: int
    payload: bytes
    ok: bool  # False: the flight controller answered '!' (unknown or refused command)
    version: int
    direction: str = ">"


class MspParser:
    """Bytes in, whole frames out; garbage and frames with a bad checksum are skipped."""

    def __init__(self):
        self.buf = bytearray()
        self.bad_frames = 0

    def feed(self, data: bytes) -> list[MspFrame]:
        self.buf += data
        out = []
        while True:
            i = self.buf.find(b"$")
            if i < 0:
                self.buf.clear()
                return out
            del self.buf[:i]
            if len(self.buf) < 3:
                return out
            kind, direction = self.buf[1:2], chr(self.buf[2])
            if kind not in (b"M", b"X") or direction not in "<>!":
                del self.buf[:1]
                continue
            if kind == b"M":
                if len(self.buf) < 6:
                    return out
                size, cmd = self.buf[3], self.buf[4]
                end = 5 + size + 1
                if len(self.buf) < end:
                    return out
                ck = 0
                for b in self.buf[3 : end - 1]:
                    ck ^= b
                frame = MspFrame(cmd, bytes(self.buf[5 : end - 1]), direction != "!", 1, direction)
                good = ck == self.buf[end - 1]
            else:
                if len(self.buf) < 9:
                    return out
                _flag, cmd, size = struct.unpack_from("<BHH", self.buf, 3)
                end = 8 + size + 1
                if len(self.buf) < end:
                    return out
                frame = MspFrame(cmd, bytes(self.buf[8 : end - 1]), direction != "!", 2, direction)
                good = crc8_dvb_s2(bytes(self.buf[3 : end - 1])) == self.buf[end - 1]
            del self.buf[:end]
            if good:
                out.append(frame)
            else:
                self.bad_frames += 1


# --- transports -----------------------------------------------------------------------------------


class TcpTransport:
    """The SITL's UARTs listen on TCP 5760 + n; a real FC behind a serial-to-TCP bridge looks the same."""

    def __init__(self, host: str, port: int, connect_timeout_s: float = 2.0):
        self.name = f"tcp:{host}:{port}"
        self.sock = socket.create_connection((host, port), timeout=connect_timeout_s)
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.sock.settimeout(0.1)  # the reader's poll; also bounds a write to a stuck peer

    def write(self, data: bytes) -> None:
        self.sock.sendall(data)

    def read(self, timeout_s: float) -> bytes:
        try:
            data = self.sock.recv(4096)
        except TimeoutError:
            return b""
        if not data:
            raise MspError(f"{self.name}: the flight controller closed the connection")
        return data

    def close(self) -> None:
        try:
            self.sock.close()
        except OSError:
            pass


class SerialTransport:
    """A flight controller on USB (/dev/ttyACM0, the VCP: any baud) or a UART (/dev/ttyS0 at its baud)."""

    def __init__(self, device: str, baud: int = 115200):
        import serial  # pyserial

        self.name = device
        self.port = serial.Serial(device, baudrate=baud, timeout=0.1, write_timeout=0.5)

    def write(self, data: bytes) -> None:
        self.port.write(data)

    def read(self, timeout_s: float) -> bytes:
        return self.port.read(max(1, self.port.in_waiting))

    def close(self) -> None:
        self.port.close()


def open_transport(url: str):
    """``tcp:HOST:PORT`` or a serial device, ``/dev/ttyACM0`` or ``/dev/ttyS1:921600``."""
    if url.startswith("tcp:"):
        host, _, port = url[4:].rpartition(":")
        if not host or not port.isdigit():
            raise ValueError(f"bad MSP address {url!r}: expected tcp:HOST:PORT")
        return TcpTransport(host, int(port))
    if url.startswith("serial:"):
        url = url[len("serial:") :]
    if url.startswith("/dev/") or url.upper().startswith("COM"):
        dev, _, baud = url.partition(":")
        return SerialTransport(dev, int(baud) if baud else 115200)
    raise ValueError(f"bad MSP address {url!r}: expected tcp:HOST:PORT or a serial device such as /dev/ttyACM0")


class MspClient:
    """One reader thread parses every answer; ``request`` waits for the answer to its command, ``send``
    does not wait (the RC stream: its acks only count as signs of life). Writes are serialised."""

    def __init__(self, transport, timeout_s: float = 0.5):
        self.transport = transport
        self.timeout_s = timeout_s
        self.parser = MspParser()
        self._write_lock = threading.Lock()
        self._request_lock = threading.Lock()  # one request waits at a time: answers carry no sequence number
        self._waiting: int | None = None
        self._answer: MspFrame | None = None
        self._answered = threading.Event()
        self.last_reply_monotonic: float | None = None
        # the time of the last answer on the owner's clock (a vehicle in simulated time sets its own)
        self.clock = time.monotonic
        self.last_reply_t: float | None = None
        self._listeners: dict[int, object] = {}
        self.replies = 0
        self.error: str | None = None  # why the link died, once it has
        self.closed = False
        self._reader = threading.Thread(target=self._read_loop, name=f"msp-{transport.name}", daemon=True)
        self._reader.start()

    @classmethod
    def connect(cls, url: str, timeout_s: float = 0.5) -> MspClient:
        return cls(open_transport(url), timeout_s)

    @property
    def alive(self) -> bool:
        return self.error is None and not self.closed

    def _read_loop(self) -> None:
        while not self.closed:
            try:
                data = self.transport.read(0.1)
            except (OSError, MspError) as e:
                if not self.closed:
                    self.error = str(e)
                self._answered.set()
                return
            for frame in self.parser.feed(data):
                if frame.direction == "<":
                    continue  # an echo (a loopback or a bridge): not an answer
                self.last_reply_monotonic = time.monotonic()
                self.last_reply_t = self.clock()
                self.replies += 1
                if frame.cmd == self._waiting:
                    self._answer = frame
                    self._answered.set()
                listener = self._listeners.get(frame.cmd)
                if listener is not None:
                    try:
                        listener(frame)
                    except Exception:  # a listener's bug must not kill the link's reader
                        logging.getLogger(__name__).exception("MSP listener for command %d failed", frame.cmd)

    def listen(self, cmd: int, fn) -> None:
        """fn(frame) for every answer to cmd (called on the reader's thread: keep it short)."""
        self._listeners[cmd] = fn

    def _write(self, data: bytes) -> None:
        if not self.alive:
            raise MspError(self.error or "the MSP link is closed")
        try:
            with self._write_lock:
                self.transport.write(data)
        except OSError as e:
            self.error = f"{self.transport.name}: write failed: {e}"
            raise MspError(self.error) from None

    def send(self, cmd: int, payload: bytes = b"") -> None:
        """Fire and forget (MSP_SET_RAW_RC at the RC rate must not wait for a round trip)."""
        self._write(encode(cmd, payload))

    def request(self, cmd: int, payload: bytes = b"", timeout_s: float | None = None) -> bytes:
        """Send one command and return the answer's payload; MspError if refused, MspTimeout if none."""
        timeout_s = self.timeout_s if timeout_s is None else timeout_s
        with self._request_lock:
            self._answer = None
            self._answered.clear()
            self._waiting = cmd
            try:
                self._write(encode(cmd, payload))
                if not self._answered.wait(timeout_s) or self._answer is None:
                    if not self.alive:
                        raise MspError(self.error or "the MSP link is closed")
                    raise MspTimeout(f"{self.transport.name}: no answer to MSP command {cmd} in {timeout_s:.2f} s")
                frame = self._answer
            finally:
                self._waiting = None
        if not frame.ok:
            raise MspError(f"the flight controller refused MSP command {cmd}")
        return frame.payload

    def close(self) -> None:
        self.closed = True
        self.transport.close()
        self._answered.set()
        if self._reader is not threading.current_thread():
            self._reader.join(timeout=1.0)

"""The runner's side of the lockstep exchange over LCM: the state message's encoding, the udpm
link (multicast on the namespace's lo) and the tcpq link (the runner as the hub on 127.0.0.1).
All LCM calls on the runner's one thread."""
from __future__ import annotations

import functools
import select
import socket
import struct
import time
import zlib
from pathlib import Path

from sil import lcm_layout
from sil.errors import Fault
from sil.stop import STOP

LCM_URL = "udpm://239.255.76.67:7667?ttl=0"
SPIN_BACKOFF = 64  # waits without polling after a poll that ran out (the CPU was busy elsewhere)

# state_t's encoding up to its CRC, packed in one call from the layout of sil/lcm/gss_state_t.lcm
# (the generated encoder builds it field by field; tests/python/test_sil.py checks both agree).
STATE_HEAD = lcm_layout.layout("state_t").struct_before("crc")
COMMAND = lcm_layout.layout("command_t")
STEP_FIELD = struct.Struct(">q")  # command_t's and telemetry_t's first field, after the fingerprint
CRC_FIELD = struct.Struct(">I")


@functools.cache
def _fingerprint(state_t) -> bytes:
    return state_t._get_packed_fingerprint()


def encode_state(state_t, k, t, fix_t, r, v, valid):
    """state_t with its CRC-32 (the last field) over the bytes before it (node/node_core.h)."""
    head = STATE_HEAD.pack(_fingerprint(state_t), k, t, fix_t, r[0], r[1], r[2], v[0], v[1], v[2], bool(valid))
    return head + CRC_FIELD.pack(zlib.crc32(head))


class Link:
    """The runner's side of the lockstep exchange over LCM (UDP multicast, udpm://): publish the
    state, wait for the node's command and telemetry of the same step. Writes the event log (the
    one process that sees every message, so none is lost to a lagging UDP receiver). All LCM calls
    on this thread."""

    url = LCM_URL

    def __init__(self, lcm_mod, log_path: Path):
        self.log = lcm_mod.EventLog(str(log_path), "w", overwrite=True)
        self.pending_log = []  # (utime, channel, data) in the order sent or received
        self.replies = {"command": None, "telemetry": None}  # the encoded replies of this step
        self.steps = {"command": -1, "telemetry": -1}  # their step fields
        self._types = {"GSS_COMMAND": "command", "GSS_TELEMETRY": "telemetry"}
        self._open(lcm_mod)

    def _open(self, lcm_mod) -> None:
        self.lc = lcm_mod.LCM(self.url)
        for channel in self._types:
            self.lc.subscribe(channel, self._on_reply)

    def _on_reply(self, channel, data):
        # Decoded later (command: when the plant needs it; telemetry: while the node computes the
        # next step); here only the step field, the first after the 8-byte type fingerprint.
        self.pending_log.append((self.clock_us(), channel, data))
        key = self._types[channel]
        self.replies[key] = data
        self.steps[key] = STEP_FIELD.unpack_from(data, 8)[0] if len(data) >= 16 else -1

    @staticmethod
    def clock_us() -> int:  # the event log's time stamp; run_one sets the simulated clock
        return time.time_ns() // 1000

    def publish(self, channel: str, data: bytes) -> None:
        self.lc.publish(channel, data)
        self.pending_log.append((self.clock_us(), channel, data))

    def flush_log(self) -> None:
        """Write the event log's pending events (deferred off the lockstep's critical path)."""
        write = self.log.write_event
        for event in self.pending_log:
            write(*event)
        self.pending_log.clear()

    def clear(self) -> None:
        self.replies["command"] = self.replies["telemetry"] = None
        self.steps["command"] = self.steps["telemetry"] = -1

    command_fingerprint = b""  # gss.command_t's, set by run_one

    def command(self) -> dict | None:
        """This step's command as {field: value} (sil/lcm_layout.py); None if it is not a
        command_t (size or type fingerprint), as the generated decoder would refuse it."""
        data = self.replies["command"]
        if len(data) != COMMAND.size or data[:8] != self.command_fingerprint:
            return None
        return COMMAND.unpack(data)

    def service(self, timeout_s: float) -> None:
        time.sleep(timeout_s)

    def await_subscriber(self, timeout_s: float) -> bool:
        time.sleep(min(0.2, timeout_s))  # multicast: no way to see the subscription; let it settle
        return True

    lcm_errors = 0  # handle_timeout's -1 returns in a row

    def _handle(self, timeout_s: float) -> None:
        try:
            self.lc.handle_timeout(max(1, int(timeout_s * 1000)))
            self.lcm_errors = 0
        except OSError:
            # LCM's wait returns -1 when a signal interrupts it; the Python handler that records
            # the signal may run only after that, so a few are waited out before it is an error
            self.lcm_errors += 1
            time.sleep(0.001)
            if STOP.signum is None and self.lcm_errors > 50:
                raise Fault("LCM: lcm_handle_timeout() failed 50 times in a row") from None

    def wait_reply(self, k: int, timeout_s: float) -> bool:
        """True when the command and the telemetry of step k arrived within timeout_s (False
        at once when a stop was requested: the caller ends the run there)."""
        deadline = time.monotonic() + timeout_s
        steps = self.steps
        while not (steps["command"] == k and steps["telemetry"] == k):
            remaining = deadline - time.monotonic()
            if remaining <= 0 or STOP.signum is not None:
                return False
            self._handle(remaining)
        return True

    def close(self) -> None:
        self.flush_log()
        self.log.close()


class TcpqLink(Link):
    """The lockstep exchange over LCM's tcpq provider: the runner is the hub (the server side of
    LCM's TCP protocol, lcm/lcm_tcpq.c) on 127.0.0.1, the node an ordinary LCM client
    (--lcm-url tcpq://127.0.0.1:PORT). Messages go straight between the two sockets: no receive
    thread and notification pipe per hop as with udpm, which is most of the lockstep's cost.
    Framing (big-endian uint32): the client opens with MAGIC_CLIENT, VERSION and the hub answers
    MAGIC_SERVER, VERSION; then PUBLISH = (1, channel length, channel, data length, data),
    SUBSCRIBE = (2, channel length, channel), UNSUBSCRIBE = 3; the hub sends PUBLISH frames."""

    MAGIC_SERVER = 0x287617FA
    MAGIC_CLIENT = 0x287617FB
    VERSION = 0x0100

    def _open(self, lcm_mod) -> None:
        self.srv = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.srv.bind(("127.0.0.1", 0))  # loopback only, an ephemeral port
        self.srv.listen(1)
        self.url = f"tcpq://127.0.0.1:{self.srv.getsockname()[1]}"
        self.conn = None
        self.buf = bytearray()
        self.subs = set()
        self.handshaken = False
        self.spin_s = 0.0  # set by run_one (--spin-us)
        self._spin_skip = 0  # waits left without polling after a poll ran out

    def _drop(self) -> None:
        if self.conn is not None:
            self.conn.close()
        self.conn = None
        self.buf.clear()
        self.subs.clear()
        self.handshaken = False

    def _read(self, timeout_s: float) -> None:
        """Accept a (new) node connection or read what it sent, waiting at most timeout_s."""
        fds = [self.srv] + ([self.conn] if self.conn is not None else [])
        ready, _, _ = select.select(fds, [], [], max(timeout_s, 0.0))
        if self.srv in ready:  # a restarted node: the new connection replaces the old one
            self._drop()
            self.conn, _ = self.srv.accept()
            self.conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            return
        if self.conn is not None and self.conn in ready:
            try:
                chunk = self.conn.recv(65536)
            except OSError:
                chunk = b""
            self._take(chunk)

    def _take(self, chunk: bytes) -> None:
        """Bytes from the node (b"": it closed the connection)."""
        if not chunk:
            self._drop()
            return
        self.buf += chunk
        self._parse()

    def _parse(self) -> None:
        buf = self.buf
        while True:
            if not self.handshaken:
                if len(buf) < 8:
                    return
                magic, _version = struct.unpack_from(">II", buf)
                if magic != self.MAGIC_CLIENT:
                    raise Fault(f"tcpq: the node sent {magic:#x}, not the LCM client's magic")
                del buf[:8]
                self.conn.sendall(struct.pack(">II", self.MAGIC_SERVER, self.VERSION))
                self.handshaken = True
                continue
            if len(buf) < 8:
                return
            kind, chlen = struct.unpack_from(">II", buf)
            if kind in (2, 3):
                if len(buf) < 8 + chlen:
                    return
                channel = bytes(buf[8:8 + chlen]).decode()
                del buf[:8 + chlen]
                (self.subs.add if kind == 2 else self.subs.discard)(channel)
                continue
            if kind != 1:
                raise Fault(f"tcpq: unknown message type {kind} from the node")
            if len(buf) < 12 + chlen:
                return
            (dlen,) = struct.unpack_from(">I", buf, 8 + chlen)
            if len(buf) < 12 + chlen + dlen:
                return
            channel = bytes(buf[8:8 + chlen]).decode()
            data = bytes(buf[12 + chlen:12 + chlen + dlen])
            del buf[:12 + chlen + dlen]
            if channel in self._types:
                self._on_reply(channel, data)

    def service(self, timeout_s: float) -> None:
        self._read(timeout_s)

    def await_subscriber(self, timeout_s: float) -> bool:
        deadline = time.monotonic() + timeout_s
        while "GSS_STATE" not in self.subs:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return False
            self._read(remaining)
        return True

    def publish(self, channel: str, data: bytes) -> None:
        self.pending_log.append((self.clock_us(), channel, data))
        if self.conn is None or channel not in self.subs:
            return  # no subscriber: lost, as a multicast message would be
        ch = channel.encode()
        try:
            self.conn.sendall(struct.pack(">II", 1, len(ch)) + ch + struct.pack(">I", len(data)) + data)
        except OSError:  # the node died: its connection is gone
            self._drop()

    def _handle(self, timeout_s: float) -> None:
        """Read the node's reply: poll for up to spin_s first (the reply usually comes within
        ~100 us, and a sleeping process costs a wake-up to resume), then wait in select. A poll
        that ran out means the node did not get a CPU meanwhile (another process has it): the
        next SPIN_BACKOFF waits then sleep at once, since polling would only delay the node."""
        conn = self.conn
        if self.spin_s > 0.0 and conn is not None and self._spin_skip == 0:
            clock = time.perf_counter
            until = clock() + min(self.spin_s, timeout_s)
            while True:
                try:
                    chunk = conn.recv(65536, socket.MSG_DONTWAIT)
                except BlockingIOError:
                    if clock() < until:
                        continue
                    break
                except OSError:
                    chunk = b""
                self._take(chunk)
                return
            self._spin_skip = SPIN_BACKOFF
            timeout_s = max(timeout_s - self.spin_s, 0.0)
        elif self._spin_skip > 0:
            self._spin_skip -= 1
        self._read(timeout_s)

    def close(self) -> None:
        self._drop()
        self.srv.close()
        super().close()

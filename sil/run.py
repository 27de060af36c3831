"""SIL runner: the plant (here) and the flight node in lockstep, with an LCM event log.

    python -m sil.run --scenario sil/scenarios/paper.toml [--duration-days D] [--out DIR]

Network safety: the run happens inside a private network namespace that this runner creates
(unshare -n, then lo up with multicast and a 224.0.0.0/4 route on lo). It refuses to run if it
cannot make one, or if it finds any interface besides lo in it.

Transport (--transport): LCM's tcpq provider with this runner as the hub on 127.0.0.1 (the
default), or LCM's UDP multicast on the namespace's lo (udpm). Both sides poll for up to
--spin-us before sleeping (docs/sil.md, "Software in the loop").

Lockstep: the plant owns time. For step k it publishes the state (step k, t_k, r, v), waits
for the node's command and telemetry with step k, then integrates [t_k, t_k + T] with the
command held. A missing reply within --reply-timeout-s is a recorded error and ends the run
cleanly. The trajectory depends only on the scenario, never on the machine's speed.

Fault injection (the scenario's [faults]): each state message may be dropped, duplicated,
corrupted (bits flipped; the node's CRC must reject it), delayed within the step or reordered
(delivered after the next step's message); the node may be restarted at given steps. When no
command arrives for a step the actuator holds the last one, as the flight software assumes.
"""
from __future__ import annotations

import os
import signal

if __name__ == "__main__":  # a signal during the imports below ends the command quietly (128 + n)
    for _sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(_sig, lambda signum, _frame: os._exit(128 + signum))

import argparse
import functools
import json
import math
import re
import select
import shutil
import socket
import struct
import subprocess
import sys
import tempfile
import time
import zlib
from pathlib import Path

import numpy as np

from gsscommon.cli import EXIT_OK, EXIT_REJECTED, EXIT_USAGE, guarded
from gsscommon.progress import progress
from sil import lcm_layout, pil, report
from sil.onboard import LIB_PATH as FSW_SO
from sil.onboard import OnboardModel
from sil.plant import LIB as PLANT_LIB
from sil.plant import Plant, PlantError
from sil.scenario import Faults, Scenario, ScenarioError, load

ROOT = Path(__file__).resolve().parents[1]

# GSS_NODE_BIN overrides the node binary (make test-sanitize), GSS_NODE_PREFIX prefixes its
# command line (make valgrind: "valgrind --log-file=..."); both only for the test targets.
NODE = Path(os.environ.get("GSS_NODE_BIN", ROOT / "build" / "bin" / "gss-node"))
GSS_DESIGN = ROOT / "build" / "bin" / "gss-design"
NODE_PREFIX = os.environ.get("GSS_NODE_PREFIX", "").split()
LCM_URL = "udpm://239.255.76.67:7667?ttl=0"
NETNS_ENV = "GSS_SIL_NETNS"
MIN_NAV_POS_KM = 1e-6  # the node needs a nonzero initial-knowledge bound: 1 mm
MIN_NAV_VEL_KMPS = 1e-9  # and 1 micrometre/s
# Polling before sleeping (tcpq): the other side's next message usually comes within ~100 us
# (make bench); 300 us covers it with margin and bounds what a slow step wastes.
DEFAULT_SPIN_US = 300
SPIN_BACKOFF = 64  # waits without polling after a poll that ran out (the CPU was busy elsewhere)


class Fault(Exception):
    pass


def in_private_netns() -> bool:
    """True if the only network interface here is lo (a namespace made by unshare -n).
    Asks netlink (ip), not /sys, which still shows the parent's interfaces."""
    res = subprocess.run(["ip", "-o", "link", "show"], capture_output=True, text=True)
    names = [line.split(":")[1].strip().split("@")[0] for line in res.stdout.splitlines() if ":" in line]
    return res.returncode == 0 and names == ["lo"]


def enter_netns(argv: list[str]) -> int:
    """Re-run this command inside a new network namespace; return its exit status."""
    if shutil.which("unshare") is None:
        print("sil.run: unshare not found (util-linux); refusing to use multicast in this namespace",
              file=sys.stderr)
        return 2
    cmd = ["unshare", "-n"] if os.geteuid() == 0 else ["unshare", "-r", "-n"]
    env = dict(os.environ, **{NETNS_ENV: "1"})
    # Ctrl-C reaches the run itself (same terminal process group); SIGTERM sent to this process
    # is passed on. Either way the run ends its step, writes its outputs and exits 130 / 143.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # (the same working folder: relative --scenario and --out paths mean what they meant here)
    proc = subprocess.Popen(cmd + [sys.executable, "-m", "sil.run", *argv], env=env)
    signal.signal(signal.SIGTERM, lambda signum, _frame: proc.send_signal(signum))
    status = proc.wait()
    return 128 - status if status < 0 else status  # killed by signal n (before its handler): 128 + n


def setup_loopback() -> None:
    for args in (["link", "set", "lo", "up"], ["link", "set", "lo", "multicast", "on"],
                 ["route", "add", "224.0.0.0/4", "dev", "lo"]):
        res = subprocess.run(["ip", *args], capture_output=True, text=True)
        if res.returncode != 0 and "File exists" not in res.stderr:
            raise RuntimeError(f"ip {' '.join(args)} failed: {res.stderr.strip()}")


def stop_process(proc: subprocess.Popen | None, timeout_s: float = 5.0) -> int | None:
    if proc is None or proc.poll() is not None:
        return None if proc is None else proc.returncode
    proc.send_signal(signal.SIGTERM)
    try:
        return proc.wait(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        proc.kill()
        return proc.wait(timeout=timeout_s)


FAULT_KINDS = Faults.KINDS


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
    """state_t with its CRC-32 (the last field) over the bytes before it (sil/node/node_core.h)."""
    head = STATE_HEAD.pack(_fingerprint(state_t), k, t, fix_t, r[0], r[1], r[2], v[0], v[1], v[2], bool(valid))
    return head + CRC_FIELD.pack(zlib.crc32(head))


def corrupt_bytes(data: bytes, rng) -> bytes:
    """Flip 1-4 distinct random bits anywhere in the message (header, payload or CRC): distinct,
    so that the message always changes (a bit flipped twice would be no corruption)."""
    buf = bytearray(data)
    n = int(rng.integers(1, 5))
    for bit in rng.choice(8 * len(buf), size=n, replace=False):
        buf[int(bit) // 8] ^= 1 << (int(bit) % 8)
    return bytes(buf)


class NodeProcess:
    """The flight node as a child process; (re)started on demand, its log appended."""

    def __init__(self, cmd, log_path):
        self.cmd = cmd
        self.log_path = log_path
        self.log = open(log_path, "a")
        self.proc = None
        self.starts = 0

    def start(self, link, timeout_s=120.0):
        """Start the node and wait until it is ready and subscribed (link.await_subscriber)."""
        before = self.log_path.read_text().count("ready") if self.log_path.exists() else 0
        # its own session: a Ctrl-C at the terminal stops the runner, which then stops the node
        self.proc = subprocess.Popen(self.cmd, stdout=self.log, stderr=self.log, start_new_session=True)
        self.starts += 1
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise Fault(f"node exited at start with status {self.proc.returncode} (see node.log)")
            link.service(0.02)  # a tcpq hub accepts the node's connection meanwhile
            if self.log_path.read_text().count("ready") > before:
                if not link.await_subscriber(max(deadline - time.monotonic(), 0.0)):
                    raise Fault(f"node did not subscribe to GSS_STATE within {timeout_s:g} s")
                return
        raise Fault(f"node did not become ready within {timeout_s:g} s")

    def kill(self):
        if self.proc is not None and self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait(timeout=5.0)

    def stop(self):
        status = stop_process(self.proc)
        self.log.close()
        return status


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


class FaultInjector:
    """The scenario's faults on the state messages: one draw per step (its own random stream,
    seeded by faults.seed) decides drop, duplicate, corrupt, delay, reorder or invalid."""

    def __init__(self, faults: Faults, link: Link):
        self.faults = faults
        self.link = link
        self.rng = np.random.default_rng(faults.seed)
        self.reordered = None
        self.log = {kind: {"injected": 0} for kind in FAULT_KINDS}
        self.log["corrupt"]["accepted_by_node"] = 0
        self.log["restart"] = {"injected": 0}
        self.active = faults.any()

    def draw(self) -> str | None:
        """This step's fault kind (None: none)."""
        if not self.active:
            return None
        draw = self.rng.random()
        edge = 0.0
        for name in FAULT_KINDS:
            edge += getattr(self.faults, name)
            if draw < edge:
                return name
        return None

    def deliver(self, data: bytes, kind: str | None) -> bool:
        """Send this step's state message as the fault says; True when a reply is expected."""
        publish = self.link.publish
        expect = True
        if kind is not None:
            self.log[kind]["injected"] += 1
        if kind == "drop":
            expect = False
        elif kind == "corrupt":
            publish("GSS_STATE", corrupt_bytes(data, self.rng))
            expect = False
        elif kind == "reorder":
            expect = False
        elif kind == "delay":
            time.sleep(self.faults.delay_s)
            publish("GSS_STATE", data)
        elif kind == "duplicate":
            publish("GSS_STATE", data)
            publish("GSS_STATE", data)
        else:
            publish("GSS_STATE", data)
        if self.reordered is not None:  # last step's held-back message arrives after this one
            publish("GSS_STATE", self.reordered)
            self.reordered = None
        if kind == "reorder":
            self.reordered = data
        return expect


def flight_flags(sc: Scenario, alpha: float) -> list[str]:
    """The flight configuration's flags for this scenario and alpha (gss-node's and gss-design's)."""
    # The oldest fix the flight software accepts defaults to the scenario's navigation latency
    # (plus 1 us for the rounding of the fix time): its cost in q_eff grows with it.
    fix_age = [] if sc.flight.max_fix_age_s is not None else \
        ["--max-fix-age-s", repr(sc.nav_latency_s + 1e-6 if sc.nav_latency_s > 0 else 0.0)]
    return [*sc.control.node_flags(alpha), *sc.control.law_flags(sc.epoch, sc.forces), *sc.flight.node_flags(),
            *fix_age, "--nav-pos-err-km", repr(max(sc.nav_pos_err_km, MIN_NAV_POS_KM)),
            "--nav-vel-err-kmps", repr(max(sc.nav_vel_err_kmps, MIN_NAV_VEL_KMPS))]


def node_command(sc: Scenario, alpha: float, url: str = LCM_URL, spin_us: int = 0,
                 node: list[str] | None = None, design: Path | None = None) -> list[str]:
    """The flight node's command line for this scenario and alpha (node: the program and its own
    flags in place of gss-node's, e.g. the PIL bridge; the flags that follow are gss-node's;
    design: a design blob to load instead of designing at start)."""
    return [*(node if node is not None else [*NODE_PREFIX, str(NODE)]), *flight_flags(sc, alpha),
            "--lcm-url", url, *(["--spin-us", str(spin_us)] if spin_us else []),
            *(["--design", str(design)] if design is not None else [])]


DESIGN_BLOB = "design.gssd"


def export_design(sc: Scenario, alpha: float, out: Path) -> dict:
    """Design on the ground: gss-design --export-design writes out/design.gssd for the node to
    load. Returns what the summary records (the blob's CRC-32, as gss-design printed it)."""
    path = out / DESIGN_BLOB
    # the box law's check flies the plan for a month (gss-design's default is a year: 7 s)
    predict = ["--predict-days", "30"] if sc.control.law == "box" else []
    proc = subprocess.run([str(GSS_DESIGN), *flight_flags(sc, alpha), *predict, "--export-design", str(path), "--json"],
                          capture_output=True, text=True, timeout=600)
    if proc.returncode != 0 or not path.exists():
        msg = proc.stderr.strip().replace("gss-design: ", "") or f"exit status {proc.returncode}"
        raise UsageError(f"the ground design (gss-design --export-design) refuses the scenario: "
                         f"{node_field_message(msg)}")
    blob = json.loads(proc.stdout)["design_blob"]
    return {"file": DESIGN_BLOB, "bytes": blob["bytes"], "format": blob["format"], "crc32": blob["crc32"]}


class StopRequest:
    """SIGINT / SIGTERM during a run: the handler only records the signal; the lockstep loop
    checks it once per step and ends the run there, so the outputs are those of whole steps."""

    def __init__(self):
        self.signum = None

    def __call__(self, signum, _frame):
        self.signum = signum

    def install(self) -> None:
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self)


STOP = StopRequest()


def step_count(duration_days: float, period_s: float) -> int:
    """Steps of the run (MAX_STEPS + 1 for any count beyond it, inf and overflow included)."""
    n = duration_days * 86400.0 / period_s
    return int(round(n)) if math.isfinite(n) and n <= MAX_STEPS else MAX_STEPS + 1


def run_one(sc: Scenario, alpha: float, out: Path, duration_days: float, reply_timeout_s: float,
            kill_node_at: int | None, inject_malformed: int, quiet: bool, transport: str = "tcpq",
            spin_us: int = 0, final_out: Path | None = None, pil_run: bool = False,
            design: str = "onboard") -> dict:
    """One lockstep run for one alpha; writes its outputs to out (a fresh folder) and returns the
    summary. final_out: where the folder will be once complete (what the summary names).
    pil_run: the flight node on the emulated board (sil/pil.py) instead of this host.
    design: "onboard" (the node designs at start) or "ground" (gss-design exports the design into
    out/design.gssd and the node loads it)."""
    import lcm
    from gss import command_t, state_t, telemetry_t

    out.mkdir(parents=True, exist_ok=True)
    period = sc.control.period_s
    n_steps = step_count(duration_days, period)
    plant = Plant(sc.forces, sc.epoch, sc.control.lambda_deg, rtol=sc.rtol, mode=sc.plant_mode)
    # The disturbance the bound assumes: f of the linear model (the paper's law), or the residual
    # of the onboard model the box law's reference flies in (sil/onboard.py; what the node is told)
    onboard = OnboardModel(sc.epoch, cr=sc.forces.cr, area_to_mass_m2pkg=sc.forces.area_to_mass_m2pkg,
                           srp=sc.forces.srp) if sc.control.law == "box" else None
    rng = np.random.default_rng(sc.nav_seed)
    (out / "node.log").write_text("")
    link = (TcpqLink if transport == "tcpq" else Link)(lcm, out / "sil.lcmlog")
    link.spin_s = spin_us * 1e-6
    link.command_fingerprint = command_t._get_packed_fingerprint()
    blob = export_design(sc, alpha, out) if design == "ground" else None
    node = NodeProcess(node_command(sc, alpha, link.url, spin_us, pil.node_prefix(out) if pil_run else None,
                                    out / DESIGN_BLOB if blob else None), out / "node.log")
    # The event log's timestamps are simulated time (the epoch plus t, in microseconds), so that
    # lcm-logplayer replays a run at simulated speed (docs/sil.md).
    link.clock_us = lambda: epoch_us + int(round(t * 1e6))
    epoch_us = int(round(sc.epoch.timestamp() * 1e6))
    injector = FaultInjector(sc.faults, link)
    r = plant.r_station + np.array(sc.deviation_km)
    v = np.array(sc.velocity_kmps)
    rec = report.Recorder(n_steps, plant.r_station, telemetry_t._get_packed_fingerprint())
    errors = []
    crashes = 0
    nonfinite = 0
    held = np.zeros(3)  # the actuator holds the last command until a new one arrives
    restarts = set(sc.faults.restart_node_at_steps)
    t = 0.0
    # Navigation latency: each fix is the state `latency` before the cycle that receives it (the
    # first cycle's fix is current: there is no earlier state).
    latency = sc.nav_latency_s
    fix_t, r_fix, v_fix = t, r, v
    clock = time.perf_counter
    # wall s: publishing the state; the work done while the node computes (the previous step's
    # record, this step's disturbance, the event log); waiting for the rest of its reply; the plant
    split = {"publish": 0.0, "overlapped": 0.0, "wait": 0.0, "plant": 0.0}
    zero = np.zeros(3)
    noisy = bool(sc.nav_pos_err_km or sc.nav_vel_err_kmps)
    pending = None  # the previous step's record, written while the node computes this one
    progress_every = max(n_steps // 1000, 1)  # the bar moves in 0.1 % steps: no write per step
    wall0 = time.monotonic()
    try:
        node.start(link)
        for _ in range(inject_malformed):
            link.publish("GSS_STATE", bytes(rng.integers(0, 256, size=int(rng.integers(1, 40)), dtype=np.uint8)))
        for k in range(n_steps):
            if STOP.signum is not None:
                errors.append(f"interrupted by {signal.Signals(STOP.signum).name} before step {k}")
                break
            if k in restarts:
                node.kill()
                node.start(link)
                injector.log["restart"]["injected"] += 1
            if kill_node_at is not None and k == kill_node_at:
                node.kill()
            r_nav, v_nav = r_fix, v_fix
            if noisy:
                r_nav = r_fix + rng.uniform(-1, 1, 3) * sc.nav_pos_err_km / math.sqrt(3) if sc.nav_pos_err_km else r_fix
                v_nav = v_fix + rng.uniform(-1, 1, 3) * sc.nav_vel_err_kmps / math.sqrt(3) if sc.nav_vel_err_kmps else v_fix
            c0 = clock()
            kind = injector.draw()
            data = encode_state(state_t, k, t, fix_t, r_nav, v_nav, kind != "invalid")
            link.clear()
            expect = injector.deliver(data, kind)
            c1 = clock()
            # While the node computes: f does not depend on the command (it cancels), so it is
            # taken before the reply; the previous step's record and the event log likewise.
            f_dist = plant.disturbance(t, r, v, zero) if onboard is None else \
                plant.accel(t, r, v, zero) - onboard.accel(t, r, v)
            if pending is not None:
                rec.add(*pending)
                pending = None
            link.flush_log()
            c2 = clock()
            got = False
            if expect:
                got = link.wait_reply(k, reply_timeout_s)
                if not got and STOP.signum is not None:
                    errors.append(f"interrupted by {signal.Signals(STOP.signum).name} at step {k}")
                    break
                if not got:
                    status = node.proc.poll()
                    if status is not None:
                        crashes += 1
                        raise Fault(f"timeout: no reply for step {k} within {reply_timeout_s} s "
                                    f"(node exited with status {status})")
                    raise Fault(f"timeout: no reply for step {k} within {reply_timeout_s} s (node hung)")
            elif kind == "corrupt" and link.wait_reply(k, 0.05):
                injector.log["corrupt"]["accepted_by_node"] += 1  # must stay 0: the CRC catches it
                got = True
            c3 = clock()
            cmd = link.command() if got else None
            if cmd is not None:
                accel = cmd["accel_kmps2"]
                if all(map(math.isfinite, accel)):
                    held = np.array(accel)
                else:
                    nonfinite += 1
                    held = np.zeros(3)  # the actuator refuses a non-finite command
            pending = (k, t, r, v, held, f_dist, cmd, link.replies["telemetry"] if got else None)
            if latency > 0.0:  # the period in two parts: the next fix is taken in between
                r_fix, v_fix = plant.step(t, r, v, held, period - latency)  # latency < T
                fix_t = t + period - latency
                r, v = plant.step(fix_t, r_fix, v_fix, held, latency)
            else:
                r, v = plant.step(t, r, v, held, period)
                r_fix, v_fix, fix_t = r, v, t + period
            t += period
            c4 = clock()
            split["publish"] += c1 - c0
            split["overlapped"] += c2 - c1
            split["wait"] += c3 - c2
            split["plant"] += c4 - c3
            if not quiet and ((k + 1) % progress_every == 0 or k + 1 == n_steps):
                progress(f"{'PIL' if pil_run else 'SIL'} {sc.name} alpha={alpha:g}", k + 1, n_steps)
    except (Fault, PlantError) as exc:
        errors.append(str(exc))
        print(f"sil.run: {'fault' if isinstance(exc, Fault) else 'plant'}: {exc}", file=sys.stderr)
    finally:
        wall = time.monotonic() - wall0
        node_status = node.stop()
        link.close()
        if pending is not None:
            rec.add(*pending)
    split["other"] = max(wall - sum(split.values()), 0.0)
    injected = {"faults": injector.log, "crashes": crashes, "nonfinite_commands": nonfinite,
                "node_starts": node.starts, "transport": transport,
                "wall_split_s": split}
    injected["steps_planned"] = n_steps
    injected["flight_node"] = "pil" if pil_run else "host"
    injected["design"] = {"made": design, **(blob or {})}
    if pil_run:
        injected["pil"] = pil.summarize(out)
    injected["interrupted"] = None if STOP.signum is None or rec.n == n_steps else signal.Signals(STOP.signum).name
    summary = report.write_outputs(out, sc, alpha, rec, errors, wall, plant, node_status, injected,
                                   final_out=final_out)
    return summary


# The node's flags and the scenario fields they come from: a preflight refusal names the field.
FLAG_FIELDS = {
    "--lambda-deg": "control.lambda_deg", "--s": "control.s_per_s", "--tau-s": "control.tau_s",
    "--alpha": "control.alpha", "--period-s": "control.period_s (or --period-s)",
    "--q-kmps2": "control.q_kmps2", "--umax-kmps2": "control.umax_kmps2", "--method": "control.method",
    "--box-lon-deg": "control.box_lon_deg", "--box-lat-deg": "control.box_lat_deg",
    "--lon-window-deg": "control.lon_window_deg", "--ecc-radius": "control.ecc_radius",
    "--epoch-jd-tt": "epoch", "--theta0-rad": "epoch",
    "--srp-k-km3ps2": "forces.cr / forces.area_to_mass_m2pkg",
    "--nav-pos-err-km": "navigation.pos_err_km", "--nav-vel-err-kmps": "navigation.vel_err_kmps",
    "--max-dev-pos-km": "flight.max_dev_pos_km", "--max-dev-vel-kmps": "flight.max_dev_vel_kmps",
    "--max-fix-age-s": "flight.max_fix_age_s (default: navigation.latency_s)", "--max-propagated-cycles": "flight.max_propagated_cycles",
    "--safe-exit-cycles": "flight.safe_exit_cycles",
}
# Steps a run may have: a run holds ~1.7 kB per step in memory (a year at T = 10 s, 3.2e6
# steps, took 5.3 GB; docs/sil.md); 5e6 steps is a year at T = 6.3 s, ~8.5 GB.
MAX_STEPS = 5_000_000
RUN_MARKER = ".gss-sil-run"  # in every folder this runner wrote: only such a folder is replaced


class UsageError(Exception):
    """Bad input: exit 2 with this message (it names the field or flag)."""


def node_field_message(text: str) -> str:
    """The node's refusal with each of its flags followed by the scenario field it comes from."""
    for flag in sorted(FLAG_FIELDS, key=len, reverse=True):
        text = re.sub(rf"(?<![\w-]){re.escape(flag)}(?![\w-])", f"{FLAG_FIELDS[flag]} [{flag}]", text)
    return text.replace("gss-node: ", "").strip()


def preflight(sc: Scenario, design: str = "onboard") -> None:
    """Ask the flight software whether it accepts the scenario's design, before any run: the node
    initializes with the run's flags and exits (--pipe, no input); with the ground design,
    gss-design exports it first and the node loads it. UsageError names the field."""
    for alpha in sc.control.alphas:
        with tempfile.TemporaryDirectory(prefix="gss-preflight-") as tmp:
            if design == "ground":
                export_design(sc, alpha, Path(tmp))
            _preflight_node(sc, alpha, Path(tmp) / DESIGN_BLOB if design == "ground" else None)


def _preflight_node(sc: Scenario, alpha: float, blob: Path | None) -> None:
    cmd = [str(NODE), *node_command(sc, alpha, design=blob)[len(NODE_PREFIX) + 1:], "--pipe"]
    try:
        res = subprocess.run(cmd, stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=120)
    except subprocess.TimeoutExpired:
        raise UsageError("the flight software's design did not finish within 120 s") from None
    if res.returncode != 0:
        lines = [ln for ln in res.stderr.splitlines() if ln.strip()] or [f"exit status {res.returncode}"]
        where = f" (alpha = {alpha:g})" if len(sc.control.alphas) > 1 else ""
        raise UsageError(f"the flight software refuses the scenario{where}: "
                         + "; ".join(node_field_message(ln) for ln in lines))


NAME_MAX = 255 - len(".partial.") - 8  # the staging folder's name: .<name>.partial.<pid>


def check_out(out_arg: str | None, sc: Scenario) -> Path:
    """The output folder, checked before the run, creating nothing: a folder (or none yet) in a
    writable place, either new, empty, or one a run wrote (it is replaced whole at the end), not
    a symbolic link, not inside another run's folder, not holding the scenario file."""
    if out_arg is not None and not out_arg.strip():
        raise UsageError("--out: an empty path (give a folder, or leave --out out for out/<scenario>)")
    out = Path(out_arg).expanduser() if out_arg is not None else ROOT / "out" / sc.name
    try:
        return _check_out(Path(os.path.abspath(out)), sc)
    except OSError as exc:  # a name too long, a loop of links, ...
        raise UsageError(f"--out {out}: {exc.strerror or exc}") from None


def _check_out(out: Path, sc: Scenario) -> Path:
    if out == Path(out.anchor):
        raise UsageError(f"--out {out}: the root folder cannot be a run folder")
    if len(out.name.encode()) > NAME_MAX:
        raise UsageError(f"--out {out}: a folder name of at most {NAME_MAX} bytes")
    if out.is_symlink():
        raise UsageError(f"--out {out}: is a symbolic link; give the folder itself (a run replaces it whole)")
    out = out.parent.resolve() / out.name  # the links above it resolved: one real place
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out}: is a file, not a folder")
    existing = None
    for parent in out.parents:
        if existing is None and (parent.exists() or parent.is_symlink()):
            if not parent.is_dir():
                raise UsageError(f"--out {out}: below {parent}, which is a file")
            existing = parent
        if (parent / RUN_MARKER).exists():
            raise UsageError(f"--out {out}: inside the run folder {parent}, which a run replaces whole")
    if out.is_dir() and any(out.iterdir()) and not is_run_folder(out):
        raise UsageError(f"--out {out}: a folder with other files in it (no {RUN_MARKER}): choose a new or "
                         f"empty folder; a run replaces its whole output folder")
    if sc.path is not None and Path(os.path.abspath(sc.path)).resolve().is_relative_to(out):
        raise UsageError(f"--out {out}: holds the scenario file {sc.path}; a run replaces its whole folder")
    probe = existing / f".gss-probe.{os.getpid()}"
    try:
        probe.mkdir()
        probe.rmdir()
    except OSError as exc:
        raise UsageError(f"--out {out}: cannot write in {existing} ({exc.strerror or exc})") from None
    return out


# What runs wrote before they marked their folders (a folder of these only is a run's)
LEGACY_OUTPUTS = {"node.log", "sil.lcmlog", "trajectory.csv", "summary.json", "report.md", "transient.png",
                  "geographic_bounds.png", "delta_v.png", "modes.png", "linear_residual.png", "economy.png",
                  "alpha_sweep.png"}


def is_run_folder(path: Path) -> bool:
    """A folder a run wrote: it has the marker, or (written before the marker existed) a
    summary.json and nothing but a run's outputs and alpha_* folders of them."""
    if (path / RUN_MARKER).exists():
        return True
    if not (path / "summary.json").exists():
        return False

    def only_outputs(folder: Path, depth: int) -> bool:
        for entry in folder.iterdir():
            if entry.is_dir() and not entry.is_symlink() and depth == 0 and entry.name.startswith("alpha_"):
                if not only_outputs(entry, 1):
                    return False
            elif not (entry.is_file() and entry.name in LEGACY_OUTPUTS):
                return False
        return True
    return only_outputs(path, 0)


def clear_stale_staging(out: Path) -> None:
    """Staging folders of runs that were killed (SIGKILL, a crash): their process is gone."""
    for stale in out.parent.glob(f".{glob_escape(out.name)}.partial.*"):
        pid = stale.name.rsplit(".", 1)[-1]
        if pid.isdigit() and not Path(f"/proc/{pid}").exists():
            shutil.rmtree(stale, ignore_errors=True)


def glob_escape(name: str) -> str:
    return re.sub(r"([*?\[])", r"[\1]", name)


def lock_out(out: Path):
    """An exclusive lock on the output folder for the whole run (a file beside it): a second run
    into the same folder at the same time is refused instead of interleaving its files."""
    import fcntl
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(out.parent / f".{out.name}.lock", os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise UsageError(f"--out {out}: {exc.strerror or exc}") from None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        raise UsageError(f"--out {out}: another run is writing into it") from None
    return fd


def swap_in(staging: Path, out: Path) -> None:
    """Replace out by the finished staging folder: renames in one file system, so the folder
    never holds two runs' files, and a reader sees the old run or the new, not a mixture."""
    old = None
    if out.exists():
        old = out.parent / f".{out.name}.old.{os.getpid()}"
        out.rename(old)
    staging.rename(out)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def validate(args, sc: Scenario) -> float:
    """Every run input checked before anything starts; UsageError names the field or flag."""
    if args.duration_days is not None and not 0 < args.duration_days < math.inf:
        raise UsageError(f"--duration-days: a finite number > 0, got {args.duration_days!r}")
    if not 0.01 <= args.reply_timeout_s <= 3600:
        raise UsageError(f"--reply-timeout-s: in [0.01, 3600] s, got {args.reply_timeout_s!r}")
    if args.period_s is not None:
        if not 0 < args.period_s < math.inf:
            raise UsageError(f"--period-s: a finite number > 0, got {args.period_s!r}")
        sc.control.period_s = args.period_s
        if not sc.nav_latency_s < sc.control.period_s:
            raise UsageError(f"--period-s: more than the scenario's navigation.latency_s ({sc.nav_latency_s:g} s), "
                             f"got {args.period_s!r}")
    if args.kill_node_at_step is not None and args.kill_node_at_step < 0:
        raise UsageError(f"--kill-node-at-step: a step >= 0, got {args.kill_node_at_step}")
    if not 0 <= args.inject_malformed <= 100_000:
        raise UsageError(f"--inject-malformed: a count in 0..100000, got {args.inject_malformed}")
    days = args.duration_days or sc.duration_days
    field = "--duration-days" if args.duration_days else "duration_days"
    pfield = "--period-s" if args.period_s is not None else "control.period_s"
    n = step_count(days, sc.control.period_s)
    if days * 86400.0 < sc.control.period_s:
        raise UsageError(f"{field}: {days:g} days is less than one control period ({pfield} = "
                         f"{sc.control.period_s:g} s): no step to run")
    if n > MAX_STEPS:
        raise UsageError(f"{field} / {pfield}: {days * 86400.0 / sc.control.period_s:.3g} steps ({days:g} days "
                         f"at {sc.control.period_s:g} s), at most {MAX_STEPS:.0e}")
    return days


def check_plant(sc: Scenario, days: float) -> None:
    """The plant accepts the scenario's forces and its ephemeris covers the whole run."""
    try:
        plant = Plant(sc.forces, sc.epoch, sc.control.lambda_deg, rtol=sc.rtol, mode=sc.plant_mode)
    except PlantError as exc:
        raise UsageError(f"forces: {exc}") from None
    zero = np.zeros(3)
    for t in (0.0, days * 86400.0):
        try:
            plant.accel(t, plant.r_station, zero, zero)
        except PlantError as exc:
            raise UsageError(f"epoch / duration_days: {exc} (the run spans {sc.epoch:%Y-%m-%d} + {days:g} days)") \
                from None


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(prog="python -m sil.run", description=__doc__ + EXIT_HELP,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenario", required=True, help="scenario TOML file (sil/scenarios/*.toml)")
    parser.add_argument("--duration-days", type=float, help="override the scenario's duration, days")
    parser.add_argument("--period-s", type=float, help="override the control period T, s")
    parser.add_argument("--plant", choices=("fast", "reference"),
                        help="override the scenario's integrator.mode: the compiled plant, or the reference "
                             "(scipy DOP853 on the Python forces; slow)")
    parser.add_argument("--out", help="output folder, replaced whole by the run's [out/<scenario>]")
    parser.add_argument("--reply-timeout-s", type=float, default=5.0, help="lockstep reply timeout, s [5]")
    parser.add_argument("--kill-node-at-step", type=int, help="fault test: kill the node at this step")
    parser.add_argument("--inject-malformed", type=int, default=0, help="fault test: malformed packets to send first")
    parser.add_argument("--transport", choices=("tcpq", "udpm"), default="tcpq",
                        help="LCM provider of the lockstep: tcpq (this runner is the hub on 127.0.0.1; "
                             "the fast one) or udpm (multicast on the private namespace's lo) [tcpq]")
    parser.add_argument("--spin-us", type=int,
                        help="tcpq: the runner and the node poll for up to this many microseconds for the "
                             "other's next message before sleeping (0: sleep at once) [300 with two or more "
                             "CPUs to run on, else 0]")
    parser.add_argument("--pil", action="store_true",
                        help="processor in the loop: the flight node on QEMU's emulated Cortex-M7 (mps2-an500) "
                             "instead of this host (docs/pil.md)")
    parser.add_argument("--design", choices=("onboard", "ground"), default="onboard",
                        help="onboard: the flight software designs at start (gss_flight_init); ground: "
                             "gss-design exports the design (out/design.gssd) and the node loads it "
                             "(gss_flight_design_load; docs/pil.md) [onboard]")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    for path in (NODE, PLANT_LIB, FSW_SO):
        if not path.exists():
            print(f"sil.run: {path} is missing: run `make` first", file=sys.stderr)
            return EXIT_USAGE
    try:
        sc = load(args.scenario)
        days = validate(args, sc)
        spin_us = args.spin_us
        if spin_us is None:
            spin_us = DEFAULT_SPIN_US if args.transport == "tcpq" and len(os.sched_getaffinity(0)) >= 2 else 0
        if not 0 <= spin_us <= 1_000_000:
            raise UsageError(f"--spin-us: in 0..1000000, got {spin_us}")
        if spin_us and args.transport != "tcpq":
            raise UsageError("--spin-us: only with --transport tcpq")
        if args.plant is not None:
            sc.plant_mode = args.plant
        if args.pil and (reason := pil.missing()):
            raise UsageError(f"--pil: {reason}")
        out = check_out(args.out, sc)
        if os.environ.get(NETNS_ENV) != "1":
            check_plant(sc, days)  # once, outside; the run inside the namespace trusts these
            preflight(sc, args.design)
    except ScenarioError as exc:
        print(f"sil.run: scenario {args.scenario}: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except UsageError as exc:
        print(f"sil.run: {exc}", file=sys.stderr)
        return EXIT_USAGE
    if os.environ.get(NETNS_ENV) != "1":
        return enter_netns(argv)
    if not in_private_netns():
        print("sil.run: not in a private network namespace; refusing to send multicast", file=sys.stderr)
        return EXIT_USAGE
    setup_loopback()
    STOP.install()
    try:
        lock = lock_out(out)
    except UsageError as exc:
        print(f"sil.run: {exc}", file=sys.stderr)
        return EXIT_USAGE
    staging = out.parent / f".{out.name}.partial.{os.getpid()}"
    try:
        clear_stale_staging(out)
        staging.mkdir()
        (staging / RUN_MARKER).write_text(json.dumps({"scenario": sc.name, "started_utc":
                                                      time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}) + "\n")
        summaries = []
        for alpha in sc.control.alphas:
            sub = "" if len(sc.control.alphas) == 1 else f"alpha_{alpha:g}"
            summaries.append(run_one(sc, alpha, staging / sub, days, args.reply_timeout_s, args.kill_node_at_step,
                                     args.inject_malformed, args.quiet, args.transport, spin_us,
                                     final_out=out / sub, pil_run=args.pil, design=args.design))
            if STOP.signum is not None:
                break
        if len(summaries) > 1 or len(sc.control.alphas) > 1:
            report.write_sweep(staging, sc, summaries, final_out=out,
                               interrupted=None if STOP.signum is None else signal.Signals(STOP.signum).name)
        swap_in(staging, out)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
        os.close(lock)

    def num(x):
        return "n/a" if x is None else f"{x:.4g}"

    for s in summaries:
        print(f"sil.run: {s['scenario']} alpha={s['alpha']:g}: {s['steps']} steps, "
              f"max |X| {num(s['max_position_error_km'])} km, dV {num(s['delta_v_mps'])} m/s, "
              f"outside onboard ellipsoid {s['outside_onboard_ellipsoid']}, errors {len(s['errors'])}"
              f"{'' if s['complete'] else ' INCOMPLETE'} -> {s['out']}")
    cut_short = len(summaries) < len(sc.control.alphas) or not all(s["complete"] for s in summaries)
    if STOP.signum is not None and cut_short:
        return 128 + STOP.signum  # (a signal after the last step of the last run changes nothing)
    return EXIT_OK if all(not s["errors"] for s in summaries) else EXIT_REJECTED


EXIT_HELP = """
Exit status: 0 the run completed without an error; 1 it ended with a recorded error (a fault,
a timeout, the plant); 2 bad input (the message names the field or flag; nothing was run);
3 an internal error; 130 / 143 stopped by SIGINT / SIGTERM (the outputs of the steps done are
written, summary.json says "complete": false, the report is marked INCOMPLETE).
"""


if __name__ == "__main__":
    sys.exit(guarded("sil.run", main))

"""SIL runner: the plant (here) and the flight node in lockstep, with an LCM event log.

    python -m sil.run --scenario sil/scenarios/paper.toml [--duration-days D] [--out DIR]

Network safety: LCM multicast runs only inside a private network namespace that this runner
creates (unshare -n, then lo up with multicast and a 224.0.0.0/4 route on lo). It refuses to
run if it cannot make one, or if it finds any interface besides lo in it.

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

import argparse
import math
import os
import shutil
import signal
import subprocess
import sys
import time
import zlib
from pathlib import Path

import numpy as np

from gsscommon.progress import progress
from sil import report
from sil.plant import Plant
from sil.scenario import Faults, Scenario, ScenarioError, load

ROOT = Path(__file__).resolve().parents[1]

# GSS_NODE_BIN overrides the node binary (make test-sanitize), GSS_NODE_PREFIX prefixes its
# command line (make valgrind: "valgrind --log-file=..."); both only for the test targets.
NODE = Path(os.environ.get("GSS_NODE_BIN", ROOT / "build" / "bin" / "gss-node"))
NODE_PREFIX = os.environ.get("GSS_NODE_PREFIX", "").split()
LCM_URL = "udpm://239.255.76.67:7667?ttl=0"
NETNS_ENV = "GSS_SIL_NETNS"
MIN_NAV_POS_KM = 1e-6  # the node needs a nonzero initial-knowledge bound: 1 mm
MIN_NAV_VEL_KMPS = 1e-9  # and 1 micrometre/s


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
    proc = subprocess.run(cmd + [sys.executable, "-m", "sil.run", *argv], env=env, cwd=ROOT)
    return proc.returncode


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


def encode_state(state_t, k, t, fix_t, r, v, valid):
    """state_t with its CRC-32 (the last field) over the bytes before it (sil/node/node_core.h)."""
    msg = state_t()
    msg.step = k
    msg.t_s = t
    msg.fix_t_s = fix_t
    msg.r_km = list(r)
    msg.v_kmps = list(v)
    msg.valid = valid
    msg.crc = 0
    head = msg.encode()[:-4]
    crc = zlib.crc32(head)
    msg.crc = crc - (1 << 32) if crc >= (1 << 31) else crc
    data = msg.encode()
    assert data[:-4] == head
    return data


def corrupt_bytes(data: bytes, rng) -> bytes:
    """Flip 1-4 random bits anywhere in the message (header, payload or CRC)."""
    buf = bytearray(data)
    for _ in range(int(rng.integers(1, 5))):
        i = int(rng.integers(0, len(buf)))
        buf[i] ^= 1 << int(rng.integers(0, 8))
    return bytes(buf)


class NodeProcess:
    """The flight node as a child process; (re)started on demand, its log appended."""

    def __init__(self, cmd, log_path):
        self.cmd = cmd
        self.log_path = log_path
        self.log = open(log_path, "a")
        self.proc = None
        self.starts = 0

    def start(self, timeout_s=120.0):
        before = self.log_path.read_text().count("ready") if self.log_path.exists() else 0
        self.proc = subprocess.Popen(self.cmd, stdout=self.log, stderr=self.log)
        self.starts += 1
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise Fault(f"node exited at start with status {self.proc.returncode} (see node.log)")
            if self.log_path.read_text().count("ready") > before:
                time.sleep(0.2)  # let the subscription settle
                return
            time.sleep(0.02)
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
    """The runner's side of the lockstep exchange over LCM: publish the state, wait for the node's
    command and telemetry of the same step. Writes the event log (the one process that sees every
    message, so none is lost to a lagging UDP receiver). All LCM calls on this thread."""

    def __init__(self, lcm_mod, command_t, telemetry_t, log_path: Path):
        self.log = lcm_mod.EventLog(str(log_path), "w", overwrite=True)
        self.lc = lcm_mod.LCM(LCM_URL)
        self.replies = {"command": None, "telemetry": None}
        self._types = {"GSS_COMMAND": ("command", command_t), "GSS_TELEMETRY": ("telemetry", telemetry_t)}
        for channel in self._types:
            self.lc.subscribe(channel, self._on_reply)

    def _on_reply(self, channel, data):
        self.log.write_event(time.time_ns() // 1000, channel, data)
        key, typ = self._types[channel]
        self.replies[key] = typ.decode(data)

    def publish(self, channel: str, data: bytes) -> None:
        self.lc.publish(channel, data)
        self.log.write_event(time.time_ns() // 1000, channel, data)

    def clear(self) -> None:
        self.replies["command"] = None
        self.replies["telemetry"] = None

    def wait_reply(self, k: int, timeout_s: float) -> bool:
        """True when the command and the telemetry of step k arrived within timeout_s."""
        deadline = time.monotonic() + timeout_s
        while not (self.replies["command"] is not None and self.replies["command"].step == k and
                   self.replies["telemetry"] is not None and self.replies["telemetry"].step == k):
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return False
            self.lc.handle_timeout(max(1, int(remaining * 1000)))
        return True

    def close(self) -> None:
        self.log.close()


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

    def draw(self) -> str | None:
        """This step's fault kind (None: none)."""
        if not self.faults.any():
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


def node_command(sc: Scenario, alpha: float) -> list[str]:
    """The flight node's command line for this scenario and alpha."""
    # The oldest fix the flight software accepts defaults to the scenario's navigation latency
    # (plus 1 us for the rounding of the fix time): its cost in q_eff grows with it.
    fix_age = [] if sc.flight.max_fix_age_s is not None else \
        ["--max-fix-age-s", repr(sc.nav_latency_s + 1e-6 if sc.nav_latency_s > 0 else 0.0)]
    return [*NODE_PREFIX, str(NODE), *sc.control.node_flags(alpha), *sc.flight.node_flags(), *fix_age,
            "--lcm-url", LCM_URL,
            "--nav-pos-err-km", repr(max(sc.nav_pos_err_km, MIN_NAV_POS_KM)),
            "--nav-vel-err-kmps", repr(max(sc.nav_vel_err_kmps, MIN_NAV_VEL_KMPS))]


def run_one(sc: Scenario, alpha: float, out: Path, duration_days: float, reply_timeout_s: float,
            kill_node_at: int | None, inject_malformed: int, quiet: bool) -> dict:
    """One lockstep run for one alpha; writes its outputs to out and returns the summary."""
    import lcm
    from gss import command_t, state_t, telemetry_t

    out.mkdir(parents=True, exist_ok=True)
    period = sc.control.period_s
    n_steps = int(round(duration_days * 86400.0 / period))
    plant = Plant(sc.forces, sc.epoch, sc.control.lambda_deg, rtol=sc.rtol)
    rng = np.random.default_rng(7)
    (out / "node.log").write_text("")
    node = NodeProcess(node_command(sc, alpha), out / "node.log")
    link = Link(lcm, command_t, telemetry_t, out / "sil.lcmlog")
    injector = FaultInjector(sc.faults, link)
    r = plant.r_station + np.array(sc.deviation_km)
    v = np.array(sc.velocity_kmps)
    rec = report.Recorder(n_steps)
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
    wall0 = time.monotonic()
    try:
        node.start()
        for _ in range(inject_malformed):
            link.publish("GSS_STATE", bytes(rng.integers(0, 256, size=int(rng.integers(1, 40)), dtype=np.uint8)))
        for k in range(n_steps):
            if k in restarts:
                node.kill()
                node.start()
                injector.log["restart"]["injected"] += 1
            if kill_node_at is not None and k == kill_node_at:
                node.kill()
            noise_r = rng.uniform(-1, 1, 3) * sc.nav_pos_err_km / math.sqrt(3) if sc.nav_pos_err_km else 0.0
            noise_v = rng.uniform(-1, 1, 3) * sc.nav_vel_err_kmps / math.sqrt(3) if sc.nav_vel_err_kmps else 0.0
            kind = injector.draw()
            data = encode_state(state_t, k, t, fix_t, r_fix + noise_r, v_fix + noise_v, kind != "invalid")
            link.clear()
            expect = injector.deliver(data, kind)
            got = False
            if expect:
                got = link.wait_reply(k, reply_timeout_s)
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
            cmd = link.replies["command"] if got else None
            tel = link.replies["telemetry"] if got else None
            if cmd is not None:
                u = np.array(cmd.accel_kmps2)
                if not np.all(np.isfinite(u)):
                    nonfinite += 1
                    u = np.zeros(3)  # the actuator refuses a non-finite command
                held = u
            f_dist, held_small = plant.period_start(t, r, v, held)
            rec.add(k, t, r, v, held, f_dist, cmd, tel, plant.r_station)
            if latency > 0.0:  # the period in two parts: the next fix is taken in between
                r_fix, v_fix = plant.step(t, r, v, held, period - latency, held_small)  # latency < T
                fix_t = t + period - latency
                r, v = plant.step(fix_t, r_fix, v_fix, held, latency, held_small)
            else:
                r, v = plant.step(t, r, v, held, period, held_small)
                r_fix, v_fix, fix_t = r, v, t + period
            t += period
            if not quiet:
                progress(f"SIL {sc.name} alpha={alpha:g}", k + 1, n_steps)
    except Fault as exc:
        errors.append(str(exc))
        print(f"sil.run: fault: {exc}", file=sys.stderr)
    finally:
        wall = time.monotonic() - wall0
        node_status = node.stop()
        link.close()
    injected = {"faults": injector.log, "crashes": crashes, "nonfinite_commands": nonfinite,
                "node_starts": node.starts}
    summary = report.write_outputs(out, sc, alpha, rec, errors, wall, plant, node_status, injected)
    return summary


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(prog="python -m sil.run", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenario", required=True, help="scenario TOML file (sil/scenarios/*.toml)")
    parser.add_argument("--duration-days", type=float, help="override the scenario's duration, days")
    parser.add_argument("--period-s", type=float, help="override the control period T, s")
    parser.add_argument("--out", help="output directory [out/<scenario>]")
    parser.add_argument("--reply-timeout-s", type=float, default=5.0, help="lockstep reply timeout, s [5]")
    parser.add_argument("--kill-node-at-step", type=int, help="fault test: kill the node at this step")
    parser.add_argument("--inject-malformed", type=int, default=0, help="fault test: malformed packets to send first")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    try:
        sc = load(args.scenario)
    except ScenarioError as exc:
        print(f"sil.run: scenario: {exc}", file=sys.stderr)
        return 2
    if args.duration_days is not None and not args.duration_days > 0:
        print("sil.run: --duration-days: must be > 0", file=sys.stderr)
        return 2
    if args.period_s is not None:
        if not args.period_s > 0:
            print("sil.run: --period-s: must be > 0", file=sys.stderr)
            return 2
        sc.control.period_s = args.period_s
    if not NODE.exists():
        print(f"sil.run: {NODE} is missing: run `make` first", file=sys.stderr)
        return 2
    if os.environ.get(NETNS_ENV) != "1":
        return enter_netns(argv)
    if not in_private_netns():
        print("sil.run: not in a private network namespace; refusing to send multicast", file=sys.stderr)
        return 2
    setup_loopback()
    out = Path(args.out or ROOT / "out" / sc.name)
    days = args.duration_days or sc.duration_days
    summaries = []
    for alpha in sc.control.alphas:
        sub = out if len(sc.control.alphas) == 1 else out / f"alpha_{alpha:g}"
        summaries.append(run_one(sc, alpha, sub, days, args.reply_timeout_s, args.kill_node_at_step,
                                 args.inject_malformed, args.quiet))
    if len(summaries) > 1:
        report.write_sweep(out, sc, summaries)
    for s in summaries:
        print(f"sil.run: {s['scenario']} alpha={s['alpha']:g}: {s['steps']} steps, "
              f"max |X| {s['max_position_error_km']:.4g} km, dV {s['delta_v_mps']:.4g} m/s, "
              f"outside onboard ellipsoid {s['outside_onboard_ellipsoid']}, errors {len(s['errors'])}"
              f" -> {s['out']}")
    return 0 if all(not s["errors"] for s in summaries) else 1


if __name__ == "__main__":
    sys.exit(main())

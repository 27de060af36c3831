"""SIL runner: the plant (here), the flight node and an LCM logger, in lockstep.

    python -m sil.run --scenario sil/scenarios/paper.toml [--duration-days D] [--out DIR]

Network safety: LCM multicast runs only inside a private network namespace that this runner
creates (unshare -n, then lo up with multicast and a 224.0.0.0/4 route on lo). It refuses to
run if it cannot make one, or if it finds any interface besides lo in it.

Lockstep: the plant owns time. For step k it publishes the state (step k, t_k, r, v), waits
for the node's command and telemetry with step k, then integrates [t_k, t_k + T] with the
command held. A missing reply within --reply-timeout-s is a recorded fault and ends the run
cleanly. The trajectory depends only on the scenario, never on the machine's speed.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "build" / "lcmgen" / "python"))

from sil import report  # noqa: E402
from sil.plant import Plant  # noqa: E402
from sil.scenario import Scenario, ScenarioError, load  # noqa: E402
from tools.progress import progress  # noqa: E402

NODE = ROOT / "build" / "bin" / "gss-node"
LCM_BIN = ROOT / ".venv" / "lib" / "python3.11" / "site-packages" / "bin"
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
    node_log = open(out / "node.log", "w")
    node_cmd = [str(NODE), *sc.control.node_flags(alpha), "--lcm-url", LCM_URL,
                "--nav-pos-err-km", repr(max(sc.nav_pos_err_km, MIN_NAV_POS_KM)),
                "--nav-vel-err-kmps", repr(max(sc.nav_vel_err_kmps, MIN_NAV_VEL_KMPS))]
    logger = subprocess.Popen([str(LCM_BIN / "lcm-logger"), f"--lcm-url={LCM_URL}", "-f", "-q",
                               str(out / "sil.lcmlog")], stdout=subprocess.DEVNULL, stderr=node_log)
    node = subprocess.Popen(node_cmd, stdout=node_log, stderr=node_log)
    lc = lcm.LCM(LCM_URL)
    replies = {"command": None, "telemetry": None}

    def on_command(_ch, data):
        msg = command_t.decode(data)
        replies["command"] = msg

    def on_telemetry(_ch, data):
        replies["telemetry"] = telemetry_t.decode(data)

    lc.subscribe("GSS_COMMAND", on_command)
    lc.subscribe("GSS_TELEMETRY", on_telemetry)

    # Wait until the node has designed its loop and subscribed (it logs 'ready').
    r = plant.r_station + np.array(sc.deviation_km)
    v = np.array(sc.velocity_kmps)
    rec = report.Recorder(n_steps)
    faults = []
    t = 0.0
    wall0 = time.monotonic()
    try:
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline:
            if node.poll() is not None:
                raise Fault(f"node exited at start with status {node.returncode} (see node.log)")
            if "ready" in (out / "node.log").read_text():
                break
            time.sleep(0.05)
        time.sleep(0.2)  # let the node's and the logger's subscriptions settle
        for _ in range(inject_malformed):
            lc.publish("GSS_STATE", bytes(rng.integers(0, 256, size=int(rng.integers(1, 40)), dtype=np.uint8)))
        for k in range(n_steps):
            if kill_node_at is not None and k == kill_node_at:
                node.kill()
            msg = state_t()
            msg.step = k
            msg.t_s = t
            noise_r = rng.uniform(-1, 1, 3) * sc.nav_pos_err_km / math.sqrt(3) if sc.nav_pos_err_km else 0.0
            noise_v = rng.uniform(-1, 1, 3) * sc.nav_vel_err_kmps / math.sqrt(3) if sc.nav_vel_err_kmps else 0.0
            msg.r_km = list(r + noise_r)
            msg.v_kmps = list(v + noise_v)
            msg.valid = True
            replies["command"] = None
            replies["telemetry"] = None
            lc.publish("GSS_STATE", msg.encode())
            deadline = time.monotonic() + reply_timeout_s
            while not (replies["command"] is not None and replies["command"].step == k and
                       replies["telemetry"] is not None and replies["telemetry"].step == k):
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    raise Fault(f"timeout: no reply for step {k} within {reply_timeout_s} s")
                lc.handle_timeout(max(1, int(remaining * 1000)))
            u = np.array(replies["command"].accel_kmps2)
            if not np.all(np.isfinite(u)):
                raise Fault(f"non-finite command at step {k}")
            f, held = plant.period_start(t, r, v, u)
            rec.add(k, t, r, v, u, f, replies["command"], replies["telemetry"], plant.r_station)
            r, v = plant.step(t, r, v, u, period, held)
            t += period
            if not quiet:
                progress(f"SIL {sc.name} alpha={alpha:g}", k + 1, n_steps)
    except Fault as exc:
        faults.append(str(exc))
        print(f"sil.run: fault: {exc}", file=sys.stderr)
    finally:
        wall = time.monotonic() - wall0
        node_status = stop_process(node)
        stop_process(logger)
        node_log.close()
    summary = report.write_outputs(out, sc, alpha, rec, faults, wall, plant, node_status)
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
              f"outside onboard ellipsoid {s['outside_onboard_ellipsoid']}, faults {len(s['faults'])}"
              f" -> {s['out']}")
    return 0 if all(not s["faults"] for s in summaries) else 1


if __name__ == "__main__":
    sys.exit(main())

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
import json
import math
import shutil
import sys
import time
from pathlib import Path

import numpy as np

from gsscommon.cli import EXIT_OK, EXIT_REJECTED, EXIT_USAGE, guarded
from gsscommon.progress import progress
from sil import netns, pil, report
from sil.errors import Fault, UsageError
from sil.faults import FaultInjector
from sil.links import Link, TcpqLink, encode_state
from sil.node_process import DESIGN_BLOB, NODE, NodeProcess, export_design, node_command, preflight
from sil.onboard import LIB_PATH as FSW_SO
from sil.onboard import OnboardModel
from sil.outputs import RUN_MARKER, check_out, clear_stale_staging, lock_out, swap_in
from sil.plant import LIB as PLANT_LIB
from sil.plant import Plant, PlantError
from sil.scenario import Scenario, ScenarioError, load
from sil.stop import STOP

ROOT = Path(__file__).resolve().parents[1]
# Polling before sleeping (tcpq): the other side's next message usually comes within ~100 us
# (make bench); 300 us covers it with margin and bounds what a slow step wastes.
DEFAULT_SPIN_US = 300
# Steps a run may have: a run holds ~1.7 kB per step in memory (a year at T = 10 s, 3.2e6
# steps, took 5.3 GB; docs/sil.md); 5e6 steps is a year at T = 6.3 s, ~8.5 GB.
MAX_STEPS = 5_000_000
WALL_PARTS = ("publish", "overlapped", "wait", "plant")


def step_count(duration_days: float, period_s: float) -> int:
    """Steps of the run (MAX_STEPS + 1 for any count beyond it, inf and overflow included)."""
    n = duration_days * 86400.0 / period_s
    return int(round(n)) if math.isfinite(n) and n <= MAX_STEPS else MAX_STEPS + 1


def local_frame(r, v) -> np.ndarray:
    """Rows: the radial, along-track and cross-track unit vectors at (r, v) (Greenwich frame; the
    along-track axis completes the right-handed set, cross-track along r x v, or the Earth's axis
    when the satellite is at rest in the rotating frame)."""
    rad = r / np.linalg.norm(r)
    h = np.cross(r, v)
    if np.linalg.norm(h) < 1e-12 * np.linalg.norm(r):
        h = np.array([0.0, 0.0, 1.0])
    cross = h - (h @ rad) * rad
    cross /= np.linalg.norm(cross)
    return np.array([rad, np.cross(cross, rad), cross])


class TruthEffects:
    """What the plant does that the flight software is not told (the scenario's [truth]): the
    thrusters' execution of a command, the extra accelerations and impulses, the navigation errors
    (sil/scenario.py, Truth). Nothing here is drawn unless the scenario asks for it, so that a
    scenario without [truth] gives the trajectory it always gave, byte for byte."""

    def __init__(self, sc: Scenario, period: float, r_station):
        self.tr, self.period, self.sc = sc.truth, period, sc
        self.rng = np.random.default_rng(sc.truth.seed)
        self.walk = np.zeros(3)                        # the random walk's acceleration, local frame
        self.impulses = sorted(zip(sc.truth.impulse_t_s, sc.truth.impulse_dv_rtn_kmps, strict=True))
        self.nav_state = None                          # the correlated navigation error (6)
        angle = math.radians(sc.truth.thrust_pointing_deg)
        self.cos, self.sin = math.cos(angle), math.sin(angle)
        self.log = {"impulses_applied": 0}

    def thrust(self, u: np.ndarray) -> np.ndarray:
        """The acceleration the thrusters produce for command u: scaled and turned about the axis
        perpendicular to u and to the Earth's axis (the orbit normal at GEO)."""
        tr = self.tr
        if not tr.thrust_error():
            return u
        out = tr.thrust_scale * u
        n = np.linalg.norm(u)
        if self.sin != 0.0 and n > 0.0:
            axis = np.cross(u, [0.0, 0.0, 1.0])
            if np.linalg.norm(axis) < 1e-9 * n:
                axis = np.cross(u, [1.0, 0.0, 0.0])
            axis /= np.linalg.norm(axis)
            out = self.cos * out + self.sin * np.cross(axis, out)  # Rodrigues, axis perpendicular to u
        return out

    def applied(self, t: float, r, v, u) -> tuple[np.ndarray, np.ndarray | None]:
        """(thrust, extra): the thrust the plant applies over the coming period and the truth's extra
        acceleration (None: none), both held over the period in the Greenwich frame."""
        tr = self.tr
        thrust = self.thrust(u)
        if not (any(tr.extra_accel_rtn_kmps2) or tr.random_walk_kmps2_per_sqrt_s > 0):
            return thrust, None
        if tr.random_walk_kmps2_per_sqrt_s > 0:
            self.walk = self.walk + self.rng.normal(0.0, tr.random_walk_kmps2_per_sqrt_s * math.sqrt(self.period), 3)
        rtn = np.asarray(tr.extra_accel_rtn_kmps2) + self.walk
        return thrust, local_frame(np.asarray(r), np.asarray(v)).T @ rtn

    def impulse(self, t: float, r, v) -> np.ndarray:
        """The velocity after the impulses due at or before t (each once, at the first step at or
        after its time)."""
        while self.impulses and self.impulses[0][0] <= t + 1e-9:
            _, dv = self.impulses.pop(0)
            v = v + local_frame(np.asarray(r), np.asarray(v)).T @ np.asarray(dv)
            self.log["impulses_applied"] += 1
        return v

    def navigation(self, r_fix, v_fix, rng) -> tuple[np.ndarray, np.ndarray]:
        """The fix with the truth's navigation errors (the scenario's [truth.navigation]) about the
        bound the flight software is told ([navigation])."""
        nav, sc = self.tr.navigation, self.sc
        e = np.array([sc.nav_pos_err_km] * 3 + [sc.nav_vel_err_kmps] * 3)
        if nav.model == "uniform":
            rand = rng.uniform(-1, 1, 6) * e / math.sqrt(3)
        else:
            white = rng.normal(0.0, 1.0, 6) * e / 3.0
            if nav.correlation_time_s > 0:
                phi = math.exp(-self.period / nav.correlation_time_s)
                self.nav_state = white if self.nav_state is None else \
                    phi * self.nav_state + math.sqrt(1 - phi * phi) * white
                rand = self.nav_state
            else:
                rand = white
        frame = local_frame(np.asarray(r_fix), np.asarray(v_fix)).T
        err = nav.scale * rand
        return (r_fix + err[:3] + frame @ np.asarray(nav.bias_pos_km),
                v_fix + err[3:] + frame @ np.asarray(nav.bias_vel_kmps))


class Lockstep:
    """One lockstep run for one alpha: the plant's true state, the navigation the node is told,
    the link, the node process, the fault injector and the recorder. step(k) is one period."""

    def __init__(self, sc: Scenario, alpha: float, out: Path, n_steps: int, transport: str, spin_us: int,
                 pil_run: bool, design: str):
        import lcm
        from gss import command_t, state_t, telemetry_t

        self.sc, self.alpha, self.out, self.n_steps = sc, alpha, out, n_steps
        self.state_t = state_t
        self.period = sc.control.period_s
        # The plant flies the truth's forces ([truth], else [forces]); the flight is told [forces].
        self.plant = Plant(sc.plant_forces, sc.epoch, sc.control.lambda_deg, rtol=sc.rtol, mode=sc.plant_mode)
        # The disturbance the bound assumes: f of the linear model (the paper's law), or the
        # residual of the onboard model the box law's reference flies in (sil/onboard.py; what
        # the node is told)
        self.onboard = OnboardModel(sc.epoch, cr=sc.forces.cr, area_to_mass_m2pkg=sc.forces.area_to_mass_m2pkg,
                                    srp=sc.forces.srp) if sc.control.law == "box" else None
        self.rng = np.random.default_rng(sc.nav_seed)
        self.truth = TruthEffects(sc, self.period, self.plant.r_station)
        (out / "node.log").write_text("")
        self.link = (TcpqLink if transport == "tcpq" else Link)(lcm, out / "sil.lcmlog")
        self.link.spin_s = spin_us * 1e-6
        self.link.command_fingerprint = command_t._get_packed_fingerprint()
        self.blob = export_design(sc, alpha, out) if design == "ground" else None
        self.node = NodeProcess(node_command(sc, alpha, self.link.url, spin_us, pil.node_prefix(out) if pil_run
                                             else None, out / DESIGN_BLOB if self.blob else None), out / "node.log")
        # The event log's timestamps are simulated time (the epoch plus t, in microseconds), so
        # that lcm-logplayer replays a run at simulated speed (docs/sil.md).
        epoch_us = int(round(sc.epoch.timestamp() * 1e6))
        self.link.clock_us = lambda: epoch_us + int(round(self.t * 1e6))
        self.injector = FaultInjector(sc.faults, self.link)
        self.r = self.plant.r_station + np.array(sc.deviation_km)
        self.v = np.array(sc.velocity_kmps)
        self.rec = report.Recorder(n_steps, self.plant.r_station, telemetry_t._get_packed_fingerprint())
        self.errors = []
        self.crashes = 0
        self.nonfinite = 0
        self.held = np.zeros(3)  # the actuator holds the last command until a new one arrives
        self.t = 0.0
        # Navigation latency: each fix is the state `latency` before the cycle that receives it
        # (the first cycle's fix is current: there is no earlier state).
        self.fix_t, self.r_fix, self.v_fix = self.t, self.r, self.v
        # wall s: publishing the state; the work done while the node computes (the previous
        # step's record, this step's disturbance, the event log); waiting for the rest of its
        # reply; the plant
        self.split = dict.fromkeys(WALL_PARTS, 0.0)
        self.noisy = bool(sc.nav_pos_err_km or sc.nav_vel_err_kmps)
        self.pending = None  # the previous step's record, written while the node computes this one

    def navigation(self):
        """The fix the node is told this step: the true fix with the navigation's errors."""
        sc = self.sc
        r_nav, v_nav = self.r_fix, self.v_fix
        if not self.sc.truth.navigation.default():
            return self.truth.navigation(self.r_fix, self.v_fix, self.rng)
        if self.noisy:
            rng = self.rng
            r_nav = self.r_fix + rng.uniform(-1, 1, 3) * sc.nav_pos_err_km / math.sqrt(3) if sc.nav_pos_err_km \
                else self.r_fix
            v_nav = self.v_fix + rng.uniform(-1, 1, 3) * sc.nav_vel_err_kmps / math.sqrt(3) if sc.nav_vel_err_kmps \
                else self.v_fix
        return r_nav, v_nav

    def disturbance(self):
        """f the bound assumes at this step: it does not depend on the command (it cancels), so
        it is taken before the reply."""
        zero = np.zeros(3)
        if self.onboard is None:
            return self.plant.disturbance(self.t, self.r, self.v, zero)
        return self.plant.accel(self.t, self.r, self.v, zero) - self.onboard.accel(self.t, self.r, self.v)

    def await_reply(self, k: int, kind: str | None, expect: bool, reply_timeout_s: float) -> bool | None:
        """Wait for step k's reply. True: it came; False: none expected (or a corrupt message
        the node rightly ignored); None: interrupted. A missing expected reply is a Fault."""
        link = self.link
        if expect:
            if link.wait_reply(k, reply_timeout_s):
                return True
            if STOP.signum is not None:
                self.errors.append(f"interrupted by {signal.Signals(STOP.signum).name} at step {k}")
                return None
            status = self.node.proc.poll()
            if status is not None:
                self.crashes += 1
                raise Fault(f"timeout: no reply for step {k} within {reply_timeout_s} s "
                            f"(node exited with status {status})")
            raise Fault(f"timeout: no reply for step {k} within {reply_timeout_s} s (node hung)")
        if kind == "corrupt" and link.wait_reply(k, 0.05):
            self.injector.log["corrupt"]["accepted_by_node"] += 1  # must stay 0: the CRC catches it
            return True
        return False

    def actuate(self, got: bool) -> dict | None:
        """The command the actuator holds from now on (the last one when none came)."""
        cmd = self.link.command() if got else None
        if cmd is not None:
            accel = cmd["accel_kmps2"]
            if all(map(math.isfinite, accel)):
                self.held = np.array(accel)
            else:
                self.nonfinite += 1
                self.held = np.zeros(3)  # the actuator refuses a non-finite command
        return cmd

    def advance(self, applied) -> None:
        """The plant over the period with the applied acceleration (the held command as the
        thrusters execute it, plus the truth's extra; in two parts under a navigation latency: the
        next fix is taken in between)."""
        latency, period, plant = self.sc.nav_latency_s, self.period, self.plant
        if latency > 0.0:
            self.r_fix, self.v_fix = plant.step(self.t, self.r, self.v, applied, period - latency)  # latency < T
            self.fix_t = self.t + period - latency
            self.r, self.v = plant.step(self.fix_t, self.r_fix, self.v_fix, applied, latency)
        else:
            self.r, self.v = plant.step(self.t, self.r, self.v, applied, period)
            self.r_fix, self.v_fix, self.fix_t = self.r, self.v, self.t + period
        self.t += period

    def step(self, k: int, reply_timeout_s: float) -> bool:
        """Step k: the state out, the node's reply in, the plant over the period. False when a
        stop request ended the run at this step."""
        clock, link = time.perf_counter, self.link
        r_nav, v_nav = self.navigation()
        c0 = clock()
        kind = self.injector.draw()
        data = encode_state(self.state_t, k, self.t, self.fix_t, r_nav, v_nav, kind != "invalid")
        link.clear()
        expect = self.injector.deliver(data, kind)
        c1 = clock()
        f_dist = self.disturbance()  # while the node computes, with the previous step's record
        if self.pending is not None:
            self.rec.add(*self.pending)
            self.pending = None
        link.flush_log()
        c2 = clock()
        got = self.await_reply(k, kind, expect, reply_timeout_s)
        if got is None:
            return False
        c3 = clock()
        cmd = self.actuate(got)
        thrust, extra = self.truth.applied(self.t, self.r, self.v, self.held)
        if thrust is not self.held or extra is not None:
            # the residual the bound assumes includes the actuation error and the extra acceleration
            f_dist = f_dist + (thrust - self.held) + (extra if extra is not None else 0.0)
        self.pending = (k, self.t, self.r, self.v, thrust, f_dist, cmd, link.replies["telemetry"] if got else None)
        # an impulse due now acts just after the instant of this step's fix and record (t_k+)
        self.v = self.truth.impulse(self.t, self.r, self.v)
        self.advance(thrust if extra is None else thrust + extra)
        c4 = clock()
        for part, dt in zip(WALL_PARTS, (c1 - c0, c2 - c1, c3 - c2, c4 - c3), strict=True):
            self.split[part] += dt
        return True

    def loop(self, reply_timeout_s: float, kill_node_at: int | None, inject_malformed: int, quiet: bool,
             label: str) -> None:
        """Every step, with the test actions (node restarts, a kill, malformed packets first)."""
        rng, node, n_steps = self.rng, self.node, self.n_steps
        restarts = set(self.sc.faults.restart_node_at_steps)
        progress_every = max(n_steps // 1000, 1)  # the bar moves in 0.1 % steps: no write per step
        node.start(self.link)
        for _ in range(inject_malformed):
            self.link.publish("GSS_STATE", bytes(rng.integers(0, 256, size=int(rng.integers(1, 40)), dtype=np.uint8)))
        for k in range(n_steps):
            if STOP.signum is not None:
                self.errors.append(f"interrupted by {signal.Signals(STOP.signum).name} before step {k}")
                break
            if k in restarts:
                node.kill()
                node.start(self.link)
                self.injector.log["restart"]["injected"] += 1
            if kill_node_at is not None and k == kill_node_at:
                node.kill()
            if not self.step(k, reply_timeout_s):
                break
            if not quiet and ((k + 1) % progress_every == 0 or k + 1 == n_steps):
                progress(label, k + 1, n_steps)

    def injected(self, wall: float, transport: str, pil_run: bool, design: str) -> dict:
        """What the run did besides the plant and the node's telemetry (the summary's)."""
        self.split["other"] = max(wall - sum(self.split.values()), 0.0)
        injected = {"faults": self.injector.log, "crashes": self.crashes, "nonfinite_commands": self.nonfinite,
                    "node_starts": self.node.starts, "transport": transport, "wall_split_s": self.split,
                    "steps_planned": self.n_steps, "flight_node": "pil" if pil_run else "host",
                    "design": {"made": design, **(self.blob or {})}}
        if pil_run:
            injected["pil"] = pil.summarize(self.out)
        stopped = STOP.signum is not None and self.rec.n != self.n_steps
        injected["interrupted"] = signal.Signals(STOP.signum).name if stopped else None
        return injected


def run_one(sc: Scenario, alpha: float, out: Path, duration_days: float, reply_timeout_s: float,
            kill_node_at: int | None, inject_malformed: int, quiet: bool, transport: str = "tcpq",
            spin_us: int = 0, final_out: Path | None = None, pil_run: bool = False,
            design: str = "onboard") -> dict:
    """One lockstep run for one alpha; writes its outputs to out (a fresh folder) and returns the
    summary. final_out: where the folder will be once complete (what the summary names).
    pil_run: the flight node on the emulated board (sil/pil.py) instead of this host.
    design: "onboard" (the node designs at start) or "ground" (gss-design exports the design into
    out/design.gssd and the node loads it)."""
    out.mkdir(parents=True, exist_ok=True)
    run = Lockstep(sc, alpha, out, step_count(duration_days, sc.control.period_s), transport, spin_us, pil_run,
                   design)
    wall0 = time.monotonic()
    try:
        run.loop(reply_timeout_s, kill_node_at, inject_malformed, quiet,
                 f"{'PIL' if pil_run else 'SIL'} {sc.name} alpha={alpha:g}")
    except (Fault, PlantError) as exc:
        run.errors.append(str(exc))
        print(f"sil.run: {'fault' if isinstance(exc, Fault) else 'plant'}: {exc}", file=sys.stderr)
    finally:
        wall = time.monotonic() - wall0
        node_status = run.node.stop()
        run.link.close()
        if run.pending is not None:
            run.rec.add(*run.pending)
    return report.write_outputs(out, sc, alpha, run.rec, run.errors, wall, run.plant, node_status,
                                run.injected(wall, transport, pil_run, design), final_out=final_out)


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
        plant = Plant(sc.plant_forces, sc.epoch, sc.control.lambda_deg, rtol=sc.rtol, mode=sc.plant_mode)
    except PlantError as exc:
        raise UsageError(f"forces: {exc}") from None
    zero = np.zeros(3)
    for t in (0.0, days * 86400.0):
        try:
            plant.accel(t, plant.r_station, zero, zero)
        except PlantError as exc:
            raise UsageError(f"epoch / duration_days: {exc} (the run spans {sc.epoch:%Y-%m-%d} + {days:g} days)") \
                from None


def parse_args(argv: list[str]):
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
    return parser.parse_args(argv)


def prepare(args, argv: list[str]) -> tuple[Scenario, float, int, Path]:
    """Every input checked before anything runs (UsageError / ScenarioError name the field):
    the scenario, the run's flags, the output folder, the plant and, outside the namespace, the
    flight software's verdict on the design (preflight)."""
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
    out = check_out(args.out, ROOT / "out" / sc.name, sc.path)
    if os.environ.get(netns.NETNS_ENV) != "1":
        check_plant(sc, days)  # once, outside; the run inside the namespace trusts these
        preflight(sc, args.design)
    return sc, days, spin_us, out


def run_all(args, sc: Scenario, days: float, spin_us: int, out: Path) -> list[dict]:
    """Every alpha's run into a staging folder beside out, swapped in whole at the end."""
    lock = lock_out(out)
    staging = out.parent / f".{out.name}.partial.{os.getpid()}"
    summaries = []
    try:
        clear_stale_staging(out)
        staging.mkdir()
        (staging / RUN_MARKER).write_text(json.dumps({"scenario": sc.name, "started_utc":
                                                      time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}) + "\n")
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
    return summaries


def print_summaries(summaries: list[dict]) -> None:
    def num(x):
        return "n/a" if x is None else f"{x:.4g}"

    for s in summaries:
        print(f"sil.run: {s['scenario']} alpha={s['alpha']:g}: {s['steps']} steps, "
              f"max |X| {num(s['max_position_error_km'])} km, dV {num(s['delta_v_mps'])} m/s, "
              f"outside onboard ellipsoid {s['outside_onboard_ellipsoid']}, errors {len(s['errors'])}"
              f"{'' if s['complete'] else ' INCOMPLETE'} -> {s['out']}")


def not_certified(summaries: list[dict]) -> list[dict]:
    """The runs whose truth was outside a set the flight reported as guaranteed (said on stderr)."""
    bad = [s for s in summaries if s.get("steps_outside_guaranteed_set")]
    for s in bad:
        print(f"sil.run: {s['scenario']} alpha={s['alpha']:g}: NOT CERTIFIED: the true state was outside the set "
              f"the flight software reported as guaranteed on {s['steps_outside_guaranteed_set']} steps (first "
              f"{s['first_step_outside_guaranteed_set']}, last {s['last_step_outside_guaranteed_set']})", file=sys.stderr)
    return bad


def exit_status(sc: Scenario, summaries: list[dict]) -> int:
    """128 + the signal of a run cut short; 1 for a recorded error or a run not certified; else 0."""
    cut_short = len(summaries) < len(sc.control.alphas) or not all(s["complete"] for s in summaries)
    if STOP.signum is not None and cut_short:
        return 128 + STOP.signum  # (a signal after the last step of the last run changes nothing)
    uncertified = not_certified(summaries)
    return EXIT_OK if all(not s["errors"] for s in summaries) and not uncertified else EXIT_REJECTED


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    args = parse_args(argv)
    for path in (NODE, PLANT_LIB, FSW_SO):
        if not path.exists():
            print(f"sil.run: {path} is missing: run `make` first", file=sys.stderr)
            return EXIT_USAGE
    try:
        sc, days, spin_us, out = prepare(args, argv)
    except ScenarioError as exc:
        print(f"sil.run: scenario {args.scenario}: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except UsageError as exc:
        print(f"sil.run: {exc}", file=sys.stderr)
        return EXIT_USAGE
    if os.environ.get(netns.NETNS_ENV) != "1":
        return netns.enter_netns(argv)
    if not netns.in_private_netns():
        print("sil.run: not in a private network namespace; refusing to send multicast", file=sys.stderr)
        return EXIT_USAGE
    netns.setup_loopback()
    STOP.install()
    try:
        summaries = run_all(args, sc, days, spin_us, out)
    except UsageError as exc:  # the lock (another run writes into the folder), the ground design's refusal
        print(f"sil.run: {exc}", file=sys.stderr)
        return EXIT_USAGE
    print_summaries(summaries)
    return exit_status(sc, summaries)


EXIT_HELP = """
Exit status: 0 the run completed without an error; 1 it ended with a recorded error (a fault,
a timeout, the plant) or is not certified (the true state was outside a set the flight software
reported as guaranteed on some step: summary.json steps_outside_guaranteed_set); 2 bad input (the message names the field or flag; nothing was run);
3 an internal error; 130 / 143 stopped by SIGINT / SIGTERM (the outputs of the steps done are
written, summary.json says "complete": false, the report is marked INCOMPLETE).
"""


if __name__ == "__main__":
    sys.exit(guarded("sil.run", main))

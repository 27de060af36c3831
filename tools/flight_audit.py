"""Adversarial audit of the onboard guarantee: the real flight step against an independent plant.

The flight software runs as `gss-node --pipe` (the same fsw/ flight step the SIL flies, over
stdin/stdout instead of LCM). This module is the other side: a plant written here in numpy/scipy
from seed 000's equations (gsscommon/model.py), exact for piecewise-constant accelerations (matrix
exponentials of the augmented system) or, with `plant="nonlinear"`, the point-mass motion of
eq. (5) itself integrated by scipy's DOP853; adversarial disturbances |f| = q_dist and navigation
errors at their bounds; fix ages, gaps, invalid fixes, saturation and inhibited thrusters.

On every cycle the flight software reports as guaranteed (bound_valid = 1) the true state must be
inside the ellipsoid and every interval of both families, the geographic ones for the *true*
longitude, latitude and radius (atan2, asin, norm). `audit()` returns the worst use of each.

    python -m tools.flight_audit --help
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import scipy.integrate
import scipy.linalg

from gsscommon import names
from gsscommon.model import MU_KM3PS2, RATE_RADPS, geo_model, output_directions

ROOT = Path(__file__).resolve().parents[1]

GSS_NODE = ROOT / "build" / "bin" / "gss-node"
N_SUB = 8  # sub-intervals per period on which the adversary may change f (realizable exactly)
# Adversaries: "worst_<output>" (the worst case along that output at the last cycle) or "random".
WORST_OUTPUT = {"worst_x": 0, "worst_y": 1, "worst_z": 2, "worst_vx": 3, "worst_vy": 4, "worst_vz": 5,
                "worst_lon": 6, "worst_lat": 7, "worst_radius": 8}


@dataclasses.dataclass
class Case:
    """One audited run. Units: deg, 1/s, s, km/s^2, km, km/s."""
    lambda_deg: float = 45.0
    s: tuple = (5e-4, 2e-4, 1.5e-4)
    tau_s: float = 2500.0
    alpha: float = 1.0
    period_s: float = 60.0
    q_kmps2: float = 2e-8
    umax_kmps2: float = 1e-4
    method: str = "normalized"
    nav_pos_err_km: float = 1e-3
    nav_vel_err_kmps: float = 1e-6
    max_dev_pos_km: float = 50.0
    max_dev_vel_kmps: float = 0.1
    q_adapt_max: float = 10.0      # the self-check's ceiling (its steady set must fit the region)
    steps: int = 400
    z0: tuple = (20.0, -30.0, 10.0, 5e-3, 3e-3, -2e-3)
    adversary: str = "worst_x"     # a key of WORST_OUTPUT, or "random"
    fix_age_frac: float = 0.0      # fix age as a fraction of T (0 .. 1)
    fix_age_jitter: bool = False   # each cycle's age drawn uniformly in [0, fix_age_frac T]
    gap_every: int = 0             # every n-th cycle is missed (no state sent), 0: never
    invalid_every: int = 0         # every n-th fix flagged invalid, 0: never
    inhibit_from: int = -1         # thrusters inhibited from this step on, -1: never
    extra_q_factor: float = 1.0    # the adversary's |f| in units of q + q_lin (> 1: outside the budget)
    plant: str = "linear"          # "linear" (exact sampled) or "nonlinear" (eq. 5, DOP853)
    seed: int = 1
    # The truth apart from what the flight software is told (it is told none of these):
    nav_scale: float = 1.0         # navigation errors at this multiple of the told bound (0: exact fixes)
    thrust_scale: float = 1.0      # the plant applies this multiple of the command ...
    thrust_pointing_deg: float = 0.0  # ... turned by this angle (about the axis normal to it and to z)
    extra_accel_kmps2: tuple = (0.0, 0.0, 0.0)  # a constant extra acceleration (Greenwich frame)
    impulse_step: int = -1         # a velocity change just after this step's fix, -1: none
    impulse_dv_kmps: tuple = (0.0, 0.0, 0.0)

    def flags(self) -> list[str]:
        """The node's flags of the fields above that are flight parameters (a field named as the
        flag, with "_" for "-": gss_params.h's declarations, gsscommon.names)."""
        return [arg for p in names.params() if hasattr(self, key := p["flag"].replace("-", "_"))
                for arg in ("--" + p["flag"], names.flag_text(getattr(self, key)))]


class PipeNode:
    """gss-node --pipe as a child process, one cycle per call."""

    def __init__(self, flags: list[str], timeout_s: float = 30.0):
        if not GSS_NODE.exists():
            raise FileNotFoundError(f"{GSS_NODE} is missing: run `make` first")
        self.proc = subprocess.Popen([str(GSS_NODE), "--pipe", *flags], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, bufsize=1)
        self.timeout_s = timeout_s
        head = self.proc.stdout.readline().split()
        if len(head) < 2 or head[0] != "gss-node-pipe":
            err = self.proc.stderr.read()
            self.close()
            raise RuntimeError(f"gss-node --pipe did not start: {err.strip()}")
        v = np.array([float(x) for x in head[2:]])
        self.q_eff, self.q_lin, self.q_age, self.x_reach, self.v_reach, self.u_bound = v[0:6]
        self.r_station = v[6:9]
        self.phi = v[9:45].reshape(6, 6)
        self.k = v[45:63].reshape(3, 6)
        self.box = v[63:72]
        self.box_tight = v[72:81]

    def step(self, k: int, t: float, fix_t: float, r, vel, valid: bool, inhibited: bool) -> dict:
        fields = [str(k), repr(t), repr(fix_t), *(repr(float(x)) for x in r), *(repr(float(x)) for x in vel),
                  "1" if valid else "0", "1" if inhibited else "0"]
        self.proc.stdin.write(" ".join(fields) + "\n")
        self.proc.stdin.flush()
        line = self.proc.stdout.readline().split()
        if not line:
            raise RuntimeError(f"gss-node --pipe stopped: {self.proc.stderr.read().strip()}")
        ints = [int(x) for x in line[:6]]
        v = np.array([float(x) for x in line[6:]])
        return {"status": ints[1], "mode": ints[2], "degraded": ints[3], "bound_valid": ints[4],
                "saturated": ints[5], "u": v[0:3], "center": v[3:12], "half_width": v[12:21],
                "tight_half_width": v[21:30], "z_center": v[30:36], "h": v[36:72].reshape(6, 6),
                "fix_level": float(v[72]), "q_used": float(v[73])}

    def close(self):
        if self.proc.poll() is None:
            self.proc.stdin.close()
            try:
                self.proc.wait(timeout=self.timeout_s)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


def true_outputs(z: np.ndarray, r_station: np.ndarray) -> np.ndarray:
    """The nine outputs of a deviation z, the geographic ones exact (not linearized)."""
    r_s = float(np.linalg.norm(r_station))
    lam = math.atan2(r_station[1], r_station[0])
    r = r_station + z[:3]
    radial = math.cos(lam) * r[0] + math.sin(lam) * r[1]
    along = -math.sin(lam) * r[0] + math.cos(lam) * r[1]
    rn = float(np.linalg.norm(r))
    return np.array([*z[:6], math.degrees(math.atan2(along, radial)), math.degrees(math.asin(r[2] / rn)), rn - r_s])


class LinearPlant:
    """Exact deviation dynamics dZ/dt = A Z + B (u + f) for f constant on each sub-interval."""

    def __init__(self, lambda_deg: float, period_s: float):
        _, _, self.a = geo_model(lambda_deg)
        self.period_s = period_s
        self.cache: dict[float, tuple] = {}

    def maps(self, dt: float):
        if dt not in self.cache:
            aug = np.zeros((9, 9))
            aug[:6, :6] = self.a
            aug[3:6, 6:] = np.eye(3)
            e = scipy.linalg.expm(aug * dt)
            self.cache[dt] = (e[:6, :6], e[:6, 6:])
        return self.cache[dt]

    def advance(self, z: np.ndarray, u: np.ndarray, f_subs: np.ndarray, duration: float) -> np.ndarray:
        """Advance by `duration` (<= T) with f_subs[j] on the j-th of N_SUB equal sub-intervals of T."""
        dt = self.period_s / N_SUB
        t = 0.0
        j = 0
        while t < duration * (1 - 1e-12) and j < N_SUB:
            h = min(dt, duration - t)
            e, g = self.maps(h)
            z = e @ z + g @ (u + f_subs[j])
            t += h
            j += 1
        return z


class NonlinearPlant(LinearPlant):
    """Eq. (5) in the Greenwich frame, point-mass Earth, integrated by DOP853 (rtol 1e-12)."""

    def __init__(self, lambda_deg: float, period_s: float, r_station: np.ndarray):
        super().__init__(lambda_deg, period_s)
        self.r_station = r_station

    def advance(self, z, u, f_subs, duration):
        dt = self.period_s / N_SUB
        w = np.array([0.0, 0.0, RATE_RADPS])
        t = 0.0
        j = 0
        y = np.concatenate([self.r_station + z[:3], z[3:]])
        while t < duration * (1 - 1e-12) and j < N_SUB:
            h = min(dt, duration - t)
            acc = u + f_subs[j]

            def rhs(_, s, acc=acc):
                r, v = s[:3], s[3:]
                return np.concatenate([v, -MU_KM3PS2 * r / np.linalg.norm(r) ** 3 - 2 * np.cross(w, v)
                                       - np.cross(w, np.cross(w, r)) + acc])
            sol = scipy.integrate.solve_ivp(rhs, (0.0, h), y, method="DOP853", rtol=1e-12, atol=1e-12)
            y = sol.y[:, -1]
            t += h
            j += 1
        return np.concatenate([y[:3] - self.r_station, y[3:]])


def _unit(v: np.ndarray) -> np.ndarray:
    n = float(np.linalg.norm(v))
    return v / n if n > 0 else np.zeros_like(v)


def audit(case: Case, node_flags: list[str] | None = None) -> dict:
    """Fly one case; return the worst level / interval use over the guaranteed cycles."""
    rng = np.random.default_rng(case.seed)
    # The oldest fix allowed is the case's own age (its cost is in q_eff: no unused budget).
    node = PipeNode(case.flags() + ["--max-fix-age-s", repr(case.fix_age_frac * case.period_s)] +
                    (node_flags or []))
    try:
        return _fly(case, node, rng)
    finally:
        node.close()


def _adversary_maps(case: Case, node: PipeNode, lin):
    """The effect on Z of f on each sub-interval of a period, Gamma(T), and the adjoint row of each
    period for the worst-case adversaries (None for the random one): z of cycle n-1 is reached
    n-1-k periods after the f of period k, adj[k] = l^T Phi^(n-2-k)."""
    period = case.period_s
    dt = period / N_SUB
    subs = []
    for j in range(N_SUB):
        e_rest, _ = lin.maps(period - (j + 1) * dt) if j < N_SUB - 1 else (np.eye(6), None)
        _, g = lin.maps(dt)
        subs.append(e_rest @ g)
    _, gamma_t = lin.maps(period)
    n = case.steps
    adj = [None] * n
    if case.adversary in WORST_OUTPUT:
        m = output_directions(case.lambda_deg)[WORST_OUTPUT[case.adversary]].copy()
        for k in range(n - 2, -1, -1):
            adj[k] = m
            m = m @ node.phi
    return subs, gamma_t, adj


class _Tally:
    """What the audit counts over the cycles: the worst levels and interval uses, the guaranteed
    cycles, the degradation flags."""

    def __init__(self):
        # level_predicted leaves out the cycles where a bound (re)starts from a fix, whose level
        # is 1 by construction when the navigation error sits at the corner of its set.
        self.worst = {"level": 0.0, "level_predicted": 0.0, "single": np.zeros(9), "tight": np.zeros(9)}
        self.was_valid = False
        self.guaranteed = 0
        self.cycles = 0
        # guaranteed cycles no fix checked, after a disturbance above the flight's ceiling since
        # the last checked one: out of its promise (gss_flight.h, "Self-check"), counted apart
        self.out_of_scope = 0
        self.out_of_scope_worst = 0.0
        self.flags = {"saturated": 0, "propagated": 0, "outside": 0, "inflated": 0, "inconsistent": 0,
                      "adapted": 0, "ceiling": 0}

    def add(self, out: dict, z, r_station, in_scope: bool = True) -> None:
        self.cycles += 1
        self.flags["saturated"] += out["saturated"]
        for name, bit in (("propagated", 1), ("inflated", 2), ("outside", 4), ("inconsistent", 16),
                          ("adapted", 32), ("ceiling", 64)):
            self.flags[name] += (out["degraded"] & bit) != 0
        if out["bound_valid"] and not in_scope:
            self.guaranteed += 1
            self.out_of_scope += 1
            apart = {"level": 0.0, "single": np.zeros(9), "tight": np.zeros(9)}
            _check(out, z, r_station, apart)
            self.out_of_scope_worst = max(self.out_of_scope_worst, apart["level"], apart["single"].max(),
                                          apart["tight"].max())
        elif out["bound_valid"]:
            self.guaranteed += 1
            level = _check(out, z, r_station, self.worst)
            if self.was_valid:
                self.worst["level_predicted"] = max(self.worst["level_predicted"], level)
        self.was_valid = bool(out["bound_valid"])

    def result(self, q_eff: float) -> dict:
        worst = dict(self.worst, guaranteed=self.guaranteed, cycles=self.cycles, q_eff=q_eff,
                     out_of_scope=self.out_of_scope, out_of_scope_worst=self.out_of_scope_worst, **self.flags)
        worst["single"] = worst["single"].tolist()
        worst["tight"] = worst["tight"].tolist()
        return worst


def _fly(case: Case, node: PipeNode, rng) -> dict:
    period = case.period_s
    lin = LinearPlant(case.lambda_deg, period)
    plant = NonlinearPlant(case.lambda_deg, period, node.r_station) if case.plant == "nonlinear" else lin
    # The disturbance budget the flight software must cover: q plus the linearization term, all
    # of it used by the adversary on the linear plant (the nonlinear plant makes its own).
    q_dist = case.extra_q_factor * (case.q_kmps2 + (node.q_lin if case.plant == "linear" else 0.0))
    subs, gamma_t, adj = _adversary_maps(case, node, lin)
    z = np.array(case.z0, dtype=float)
    u = np.zeros(3)
    u_applied = u
    z_prev, f_prev = z, None  # the previous period's start and disturbance (used from k = 1)
    tally = _Tally()
    # The flight's ceiling on |f| (its q_used at q_adapt_max, less what is not a disturbance): a
    # cycle no fix checks is promised only while |f| stayed below it since the last checked one.
    # (the nonlinear plant makes its own linearization remainder: the adversary's ceiling is q's)
    ceiling_f = case.q_adapt_max * case.q_kmps2 + (node.q_lin if case.plant == "linear" else 0.0)
    since_check = 0.0  # the largest |f| (disturbance, extra, thrust error) since the last checked cycle
    for k in range(case.steps):
        f_subs = _disturbance(adj[k], subs, q_dist, rng)  # one f per sub-interval, before and after the fix
        if not (case.gap_every > 0 and k % case.gap_every == case.gap_every - 1):  # not a missed cycle
            out = _cycle(case, node, plant, k, (z, z_prev, u_applied, f_prev), gamma_t, adj[k], rng)
            u = out["u"]
            # in the promise: a fix of this instant checked, or |f| below the ceiling since the last
            # checked cycle (an aged fix's own age included: no fix sees it)
            aged = case.fix_age_frac > 0 and k > 0
            tally.add(out, z, node.r_station, in_scope=(out["fix_level"] >= 0 and not aged) or since_check <= ceiling_f)
            if out["fix_level"] >= 0 or (out["bound_valid"] and (out["degraded"] & 1) == 0):
                since_check = 0.0  # checked (or restarted from this fix)
        if k == case.impulse_step:
            z = z + np.concatenate([np.zeros(3), case.impulse_dv_kmps])
        u_applied = applied_thrust(case, u)
        z_prev, f_prev = z, f_subs + np.asarray(case.extra_accel_kmps2)
        since_check = max(since_check, float(np.max(np.linalg.norm(f_prev + (u_applied - u), axis=1))))
        z = plant.advance(z, u_applied, f_prev, period)
    return tally.result(node.q_eff)


def _disturbance(adj_k, subs, q_dist: float, rng) -> np.ndarray:
    """A period's disturbance: against the worst-case direction of each sub-interval when there is
    one, random otherwise."""
    if adj_k is not None:
        return np.array([q_dist * _unit(sub.T @ adj_k) for sub in subs])
    return np.array([q_dist * _unit(rng.normal(size=3)) for _ in range(N_SUB)])


def _cycle(case: Case, node: PipeNode, plant, k: int, motion, gamma_t, adj_k, rng) -> dict:
    """Cycle k: the fix (the true state `age` before the cycle, from the previous period's motion
    (z, z_prev, u_applied, f_prev), with its navigation error) through the flight step."""
    z, z_prev, u_applied, f_prev = motion
    period = case.period_s
    t = k * period
    age = case.fix_age_frac * period if k > 0 else 0.0
    if case.fix_age_jitter:
        age *= float(rng.uniform())
    z_fix_true = z if age == 0.0 else plant.advance(z_prev, u_applied, f_prev, period - age)
    zf = z_fix_true + _nav_error(case, node, gamma_t, adj_k, rng)
    invalid = case.invalid_every > 0 and k % case.invalid_every == case.invalid_every - 1
    return node.step(k, t, t - age, node.r_station + zf[:3], zf[3:], not invalid, 0 <= case.inhibit_from <= k)


def applied_thrust(case: Case, u: np.ndarray) -> np.ndarray:
    """The thrust the plant applies for command u: scaled and turned (Rodrigues, about the axis
    normal to u and to the Earth's axis)."""
    out = case.thrust_scale * np.asarray(u, dtype=float)
    n = np.linalg.norm(u)
    if case.thrust_pointing_deg and n > 0:
        axis = np.cross(u, [0.0, 0.0, 1.0])
        if np.linalg.norm(axis) < 1e-9 * n:
            axis = np.cross(u, [1.0, 0.0, 0.0])
        axis /= np.linalg.norm(axis)
        a = np.radians(case.thrust_pointing_deg)
        out = np.cos(a) * out + np.sin(a) * np.cross(axis, out)
    return out


def _nav_error(case: Case, node: PipeNode, gamma_t, adj_k, rng) -> np.ndarray:
    """Navigation error at its bounds: against the worst-case direction when there is one
    (the command error K e pushes like an acceleration), random otherwise."""
    if adj_k is not None:
        g = node.k.T @ (gamma_t.T @ adj_k)
        er, ev = _unit(g[:3]), _unit(g[3:])
    else:
        er, ev = _unit(rng.normal(size=3)), _unit(rng.normal(size=3))
    return case.nav_scale * np.concatenate([case.nav_pos_err_km * er, case.nav_vel_err_kmps * ev])


def _check(out: dict, z: np.ndarray, r_station: np.ndarray, worst: dict) -> None:
    d = z - out["z_center"]
    level = float(d @ np.linalg.solve(out["h"], d))
    worst["level"] = max(worst["level"], level)
    g = true_outputs(z, r_station)
    dev = np.abs(g - out["center"])
    worst["single"] = np.maximum(worst["single"], dev / out["half_width"])
    worst["tight"] = np.maximum(worst["tight"], dev / out["tight_half_width"])
    return level


def grid_cases(steps: int = 300) -> list[Case]:
    """Configurations away from the paper's point (lambda, alpha, s scale, tau, T) x adversaries."""
    configs = [
        dict(),
        dict(lambda_deg=-120.0, alpha=0.8),
        dict(lambda_deg=179.0, alpha=1.2, period_s=300.0),
        dict(s=(1.5e-4, 6e-5, 4.5e-5), tau_s=5000.0, q_adapt_max=5.0),      # s x 0.3 (10 q would not fit)
        dict(s=(1.5e-3, 6e-4, 4.5e-4), tau_s=1000.0, period_s=10.0),        # s x 3
        dict(tau_s=1000.0, period_s=5.0, alpha=0.9),
        dict(lambda_deg=-75.0, s=(1.5e-4, 6e-5, 4.5e-5), tau_s=1000.0, alpha=0.8, period_s=1200.0,
             max_dev_vel_kmps=0.02),
    ]
    cases = []
    for i, c in enumerate(configs):
        for adv in (*WORST_OUTPUT, "random"):
            for age in (0.0, 0.5, 1.0):
                cases.append(Case(steps=steps, adversary=adv, fix_age_frac=age, seed=i + 1, **c))
    return cases


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools.flight_audit", description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=300, help="cycles per case (default 300)")
    ap.add_argument("--out", type=Path, default=None, help="write the results as JSON here")
    args = ap.parse_args(argv)
    if args.steps < 10:
        ap.error("--steps: at least 10")
    cases = grid_cases(args.steps)
    rows = []
    t0 = time.monotonic()
    fail = 0
    for i, c in enumerate(cases):
        r = audit(c)
        use = max(r["level"], max(r["single"]), max(r["tight"]))
        fail += use > 1.0 + 1e-9
        rows.append({"case": dataclasses.asdict(c), **r})
        eta = (time.monotonic() - t0) / (i + 1) * (len(cases) - i - 1)
        print(f"[{i + 1}/{len(cases)}] lambda {c.lambda_deg:7.1f} alpha {c.alpha:.1f} T {c.period_s:6.0f} "
              f"{c.adversary:12s} age {c.fix_age_frac:.1f}T: worst use {use:.6f} (intervals "
              f"{max(max(r['single']), max(r['tight'])):.4f}, level after a start {r['level_predicted']:.4f}) "
              f"({r['guaranteed']}/{r['cycles']} guaranteed)  ETA {eta:5.0f} s", file=sys.stderr)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(rows, indent=1))
    print(f"{len(cases) - fail} passed, {fail} failed")
    return 1 if fail else 0


if __name__ == "__main__":
    from gsscommon.cli import guarded

    sys.exit(guarded("python -m tools.flight_audit", main))
